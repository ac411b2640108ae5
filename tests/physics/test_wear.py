"""Archard wear and tread geometry (MODEL.md section 7; thesis 4-2, 6-33, 7-5)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tyrewear_gym.physics import TyreParams, archard_wear, projected_life, tread_depth

P = TyreParams()
works = st.floats(0.0, 1e9)


@settings(max_examples=50, deadline=None)
@given(w=works, scale=st.floats(0.0, 100.0))
def test_archard_is_linear_in_work(w, scale):
    q = archard_wear(w)
    assert q == pytest.approx(P.archard_k * w / P.hardness)
    assert archard_wear(scale * w) == pytest.approx(scale * q)
    assert q >= 0.0


def test_archard_is_linear_in_k_over_h():
    doubled = P.replace(archard_k=2 * P.archard_k, hardness=P.hardness / 2)
    assert archard_wear(10.0, doubled) == pytest.approx(4 * archard_wear(10.0))


def test_tread_depth_end_points():
    assert tread_depth(0.0) == P.tread_new
    # Dunlop's reference volume (thesis 7-5) leaves exactly the worn-out tread.
    assert tread_depth(P.reference_wear_volume) == pytest.approx(P.tread_min, rel=1e-12)


def test_tread_depth_monotone_and_first_order_consistent():
    q = np.linspace(0.0, 2 * P.reference_wear_volume, 101)
    d = tread_depth(q)
    assert np.all(np.diff(d) < 0)
    # A thin layer: depth lost = volume / land area of the tread band.
    dq = 1e-9
    band = P.land_ratio * 2 * np.pi * P.r_new * P.width
    assert P.tread_new - tread_depth(dq) == pytest.approx(dq / band, rel=1e-6)


def test_projected_life_consistent_with_reference():
    # At Dunlop's rate a new tyre lasts Dunlop's distance.
    assert projected_life(P.tread_new, P.reference_wear_rate) == pytest.approx(P.reference_life,
                                                                              rel=1e-9)
    assert projected_life(P.tread_min, P.reference_wear_rate) == 0.0
    assert projected_life(0.0, P.reference_wear_rate) == 0.0


@settings(max_examples=50, deadline=None)
@given(fraction=st.floats(0.0, 1.0), rate=st.floats(1e-12, 1e-8))
def test_projected_life_inverts_tread_depth(fraction, rate):
    worn = fraction * P.reference_wear_volume
    left = projected_life(tread_depth(worn), rate)
    assert left == pytest.approx((P.reference_wear_volume - worn) / rate, rel=1e-6,
                                 abs=1e-6 * P.reference_life)


def test_invalid_and_broadcasting():
    with pytest.raises(ValueError, match="sliding_work"):
        archard_wear(-1.0)
    with pytest.raises(ValueError, match="wear_volume"):
        tread_depth(-1e-9)
    with pytest.raises(ValueError, match="wear_rate"):
        projected_life(P.tread_new, 0.0)
    with pytest.raises(ValueError, match="sliding_work"):
        archard_wear(np.nan)
    assert np.ndim(archard_wear(1.0)) == 0 and np.ndim(tread_depth(0.0)) == 0
    assert projected_life(np.full((3, 1), P.tread_new), np.full(4, 1e-11)).shape == (3, 4)
    assert tread_depth(np.zeros((2, 5))).shape == (2, 5)
