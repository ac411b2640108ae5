"""Friction laws (MODEL.md section 3; thesis 4-9, 6-39, Table 6.2, section 4.3)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tyrewear_gym.physics import FrictionLaw, TyreParams, friction_coefficients, savkoor_mu
from tyrewear_gym.physics.friction import (
    SAVKOOR_MIN_PRESSURE_RATIO,
    friction_held_kernel,
    friction_kernel,
    friction_law_kernel,
    pressure_factor_kernel,
)

P = TyreParams()
pressures = st.floats(0.5e5, 5e5)
slip_speeds = st.floats(0.0, 100.0)


def test_savkoor_at_reference_state_is_mu0():
    assert savkoor_mu(P.p_ref, 0.0) == pytest.approx(P.mu0)


def test_savkoor_value():
    # (P_ref / P)^k mu0 / (1 + a_mu |v|) at P = 2 bar, v = 5 m/s.
    expected = (2.2476 / 2.0) ** 0.08 * 1.2 / (1.0 + 0.04 * 5.0)
    assert savkoor_mu(2.0e5, 5.0) == pytest.approx(expected)
    assert savkoor_mu(2.0e5, -5.0) == pytest.approx(expected)  # |v|


@settings(max_examples=100, deadline=None)
@given(p1=pressures, p2=pressures, v=slip_speeds)
def test_higher_pressure_lower_friction(p1, p2, v):
    lo, hi = sorted((p1, p2))
    if hi > lo * (1 + 1e-9):
        assert savkoor_mu(hi, v) < savkoor_mu(lo, v)


@settings(max_examples=100, deadline=None)
@given(p=pressures, v1=slip_speeds, v2=slip_speeds)
def test_higher_slip_speed_lower_friction(p, v1, v2):
    lo, hi = sorted((v1, v2))
    if hi > lo + 1e-9:
        assert savkoor_mu(p, hi) < savkoor_mu(p, lo)
        _, mu_lo = friction_coefficients(p, lo)
        _, mu_hi = friction_coefficients(p, hi)
        assert mu_hi < mu_lo


@settings(max_examples=50, deadline=None)
@given(p=pressures, v=slip_speeds, surface=st.floats(0.05, 1.0))
def test_static_friction_is_mu0_and_surface_scales_both(p, v, surface):
    mu_s, mu_k = friction_coefficients(p, v, surface)
    assert mu_s == pytest.approx(surface * P.mu0)  # independent of pressure and speed
    assert mu_k == pytest.approx(surface * savkoor_mu(p, v))


def test_coulomb_is_constant():
    params = P.replace(friction_law=FrictionLaw.COULOMB)
    mu_s, mu_k = friction_coefficients([1e5, 2e5, 4e5], [0.0, 10.0, 50.0], params=params)
    np.testing.assert_allclose(mu_k, P.mu0)
    np.testing.assert_allclose(mu_s, P.mu0)


def test_stribeck_limits_and_monotone():
    params = P.replace(friction_law=FrictionLaw.STRIBECK)
    v = np.linspace(0.0, 200.0, 401)
    _, mu_k = friction_coefficients(2.2e5, v, params=params)
    assert mu_k[0] == pytest.approx(params.mu0)
    assert mu_k[-1] == pytest.approx(params.stribeck_mu_c, rel=1e-9)
    assert np.all(np.diff(mu_k) <= 0)
    # Independent of pressure.
    _, other = friction_coefficients(3.0e5, v, params=params)
    np.testing.assert_allclose(other, mu_k)
    # Even in the sliding speed.
    _, neg = friction_coefficients(2.2e5, -v, params=params)
    np.testing.assert_allclose(neg, mu_k)


def test_invalid_inputs():
    with pytest.raises(ValueError, match="pressure"):
        savkoor_mu(0.0, 1.0)
    with pytest.raises(ValueError, match="pressure"):
        friction_coefficients(-1.0, 1.0)
    with pytest.raises(ValueError, match="surface"):
        friction_coefficients(2e5, 1.0, surface=0.0)
    with pytest.raises(ValueError, match="slip_speed"):
        savkoor_mu(2e5, np.nan)


def test_broadcasting():
    assert np.ndim(savkoor_mu(2e5, 1.0)) == 0
    assert savkoor_mu(np.full((3, 1), 2e5), np.arange(4.0)).shape == (3, 4)
    mu_s, mu_k = friction_coefficients(np.full((3, 1), 2e5), np.arange(4.0))
    assert mu_s.shape == mu_k.shape == (3, 4)


@settings(max_examples=100, deadline=None)
@given(p=st.floats(1e3, 5e5), v=slip_speeds, surface=st.floats(0.05, 1.0),
       law=st.sampled_from(list(FrictionLaw)))
def test_the_pressure_factor_is_savkoors_power_and_the_held_law_uses_it(p, v, surface, law):
    """The factor the vehicle's substeps hold (docs/MODEL.md section 10.1) is Savkoor's
    ``(P_ref / P)^k``, floored at a tenth of ``P_ref``, and 1 for the laws that do not see the
    pressure; friction at the factor of ``P`` is friction at ``P``, bit for bit."""
    c = P.replace(friction_law=law).consts()
    factor = pressure_factor_kernel(p, c)
    if law == FrictionLaw.SAVKOOR:
        floor = SAVKOOR_MIN_PRESSURE_RATIO * P.p_ref
        assert factor == pytest.approx((P.p_ref / max(p, floor)) ** P.k, rel=1e-14)
    else:
        assert factor == 1.0
    assert friction_held_kernel(factor, v, surface, c) == friction_kernel(p, v, surface, c)
    mu_s, mu_k = friction_coefficients(p, v, surface, params=P.replace(friction_law=law))
    assert friction_held_kernel(factor, v, surface, c) == (mu_s, mu_k)
    # The law given apart (the vehicle's wheel loop passes it as a constant) is c's law.
    assert friction_law_kernel(int(law), factor, v, surface, c) == (mu_s, mu_k)
