"""Rolling resistance and the lumped thermal model (MODEL.md sections 4, 5; thesis 5-9)."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tyrewear_gym.physics import TyreParams
from tyrewear_gym.physics.thermal import rolling_resistance_kernel, temperature_kernel

P = TyreParams()
C = P.consts()
HA = P.convection * P.cooling_area
TAU = P.mass * P.heat_capacity / HA

temperatures = st.floats(200.0, 450.0)
powers = st.floats(0.0, 1e5)
dts = st.floats(1e-4, 1e4)


def steady(t_air, power, c=C, speed=0.0):
    h = c.convection + c.convection_speed_coeff * abs(speed)
    return t_air + power / (h * c.cooling_area)


@settings(max_examples=100, deadline=None)
@given(t_air=temperatures, power=powers)
def test_exact_steady_state(t_air, power):
    t_inf = steady(t_air, power)
    # A step of many time constants lands on T_inf = T_air + P / (h A) ...
    assert temperature_kernel(t_air, power, t_air, 10.0, 1e3 * TAU, C) == pytest.approx(t_inf)
    # ... which is a fixed point.
    assert temperature_kernel(t_inf, power, t_air, 10.0, 1.0, C) == pytest.approx(t_inf,
                                                                                   abs=1e-9)


@settings(max_examples=100, deadline=None)
@given(t0=temperatures, t_air=temperatures, power=powers, dt=dts)
def test_monotone_approach_without_overshoot(t0, t_air, power, dt):
    t_inf = steady(t_air, power)
    t = t0
    for _ in range(5):
        t_next = temperature_kernel(t, power, t_air, 0.0, dt, C)
        assert abs(t_next - t_inf) <= abs(t - t_inf) + 1e-9  # closer each step
        assert (t_next - t_inf) * (t0 - t_inf) >= -1e-9  # never past T_inf
        t = t_next


@settings(max_examples=100, deadline=None)
@given(t0=temperatures, t_air=temperatures, power=powers, dt=dts)
def test_two_half_steps_equal_one_step(t0, t_air, power, dt):
    """The exponential step is the exact solution for inputs held over the step."""
    half = temperature_kernel(temperature_kernel(t0, power, t_air, 0.0, dt / 2, C), power,
                              t_air, 0.0, dt / 2, C)
    assert half == pytest.approx(temperature_kernel(t0, power, t_air, 0.0, dt, C), rel=1e-12)


def test_time_constant():
    t = temperature_kernel(300.0, 0.0, 290.0, 0.0, TAU, C)
    assert t - 290.0 == pytest.approx(10.0 / math.e)


@pytest.mark.parametrize("dt", [1e6, 1e12, 1e300])
def test_stable_for_huge_dt(dt):
    t = temperature_kernel(450.0, 5e3, 250.0, 30.0, dt, C)
    assert t == pytest.approx(steady(250.0, 5e3))


def test_speed_dependent_convection_cools_more():
    c = P.replace(convection_speed_coeff=5.0).consts()
    slow = temperature_kernel(295.0, 2e3, 295.0, 5.0, 1e9, c)
    fast = temperature_kernel(295.0, 2e3, 295.0, 30.0, 1e9, c)
    assert fast < slow
    assert fast == pytest.approx(steady(295.0, 2e3, c, 30.0))


def test_rolling_resistance():
    v_ref = P.rr_speed_ref
    assert rolling_resistance_kernel(0.0, 3750.0, 0.02, v_ref) == pytest.approx(75.0)
    assert rolling_resistance_kernel(v_ref, 3750.0, 0.02, v_ref) == pytest.approx(150.0)
    assert rolling_resistance_kernel(-10.0, 3750.0, 0.02, v_ref) == rolling_resistance_kernel(
        10.0, 3750.0, 0.02, v_ref)
    assert rolling_resistance_kernel(10.0, -5.0, 0.02, v_ref) == 0.0
    # Wong's factor at 60 km/h: f_r = 0.02 (1 + 60 / 160).
    assert rolling_resistance_kernel(60 / 3.6, 3750.0, 0.02, v_ref) == pytest.approx(
        0.02 * (1 + 60 / 160) * 3750.0)
