"""Ideal-gas inflation pressure (MODEL.md section 6; thesis 5.2, 6-38)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tyrewear_gym.physics import P_ATM, R_GAS, TyreParams, gauge_pressure

P = TyreParams()
temperatures = st.floats(150.0, 500.0)


def test_cold_pressure_at_cold_temperature():
    assert gauge_pressure(P.t_cold) == pytest.approx(P.p_cold)


@settings(max_examples=100, deadline=None)
@given(t1=temperatures, t2=temperatures)
def test_absolute_pressure_proportional_to_absolute_temperature(t1, t2):
    p1, p2 = gauge_pressure(t1) + P_ATM, gauge_pressure(t2) + P_ATM
    assert p1 / p2 == pytest.approx(t1 / t2, rel=1e-12)


@settings(max_examples=50, deadline=None)
@given(t=temperatures)
def test_ideal_gas_with_constant_amount(t):
    assert (gauge_pressure(t) + P_ATM) * P.air_volume == pytest.approx(P.air_moles * R_GAS * t)


def test_gauge_pressure_is_not_proportional():
    """MODEL.md section 6: P ~ T on gauge pressure understates the rise by about a third."""
    rise = gauge_pressure(P.t_cold + 10.0) - P.p_cold
    assert rise == pytest.approx(P.p_cold_abs * 10.0 / P.t_cold)
    assert rise > 1.4 * P.p_cold * 10.0 / P.t_cold


def test_invalid_and_broadcasting():
    with pytest.raises(ValueError, match="temperature"):
        gauge_pressure(0.0)
    with pytest.raises(ValueError, match="temperature"):
        gauge_pressure([300.0, np.nan])
    assert np.ndim(gauge_pressure(300.0)) == 0
    assert gauge_pressure(np.full((3, 4), 300.0)).shape == (3, 4)
