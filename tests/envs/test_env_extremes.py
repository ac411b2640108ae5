"""Vehicle and tyre extremes through ``gym.make`` (issue 29, items 5 and 16).

Any legal parameter value drives without NaN or inf, within the power it is given (the drive's
energy at most ``max_power`` times the time, docs/MODEL.md section 10.7), with tyres no colder
than the coldest of their start and the air (heat flows from the warmer body), or is refused
with an error naming the parameter and what was expected (docs/MODEL.md section 6.1).
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import tyrewear_gym  # noqa: F401 - registers the environments
from tyrewear_gym.physics.constants import MAX_AIR_TEMPERATURE, MIN_AIR_TEMPERATURE

#: Steps of each drive (3 s at the default 0.1 s): from rest to past the power limit's speed.
STEPS = 30
#: Round-off allowed on the energy bound, relative.
ENERGY_RTOL = 1e-9
#: Vehicle fields and the decades they are drawn from (log-uniform), beyond every real car.
VEHICLE_DECADES = {
    "max_drive_torque": (-2.0, 9.0), "max_power": (0.0, 8.0), "wheel_inertia": (-4.0, 3.0),
    "mass": (0.0, 6.0), "max_brake_torque": (-2.0, 9.0), "load_transfer_time": (-4.0, 2.0),
}
#: Tyre fields, likewise.
TYRE_DECADES = {"t_cold": (0.0, 3.0), "p_cold": (3.0, 7.0)}


def _drive(section: str, name: str, value: float, action: np.ndarray) -> None:
    """Drive ``STEPS`` steps of ``action`` with ``section`` (vehicle or tyre) ``name=value``,
    checking every step; or check that the value is refused, naming it."""
    try:
        handle = gym.make("TyreWear-v0", **{section: {name: value}})
    except (ValueError, TypeError) as error:
        assert name in str(error) and "expected" in str(error)
        return
    base = handle.unwrapped
    handle.reset(seed=0)
    start = np.min(base.batch.state.temperature)
    air = float(base.batch.cars.t_air[0])
    for _ in range(STEPS):
        obs, reward, terminated, truncated, info = handle.step(action)
        assert np.all(np.isfinite(obs)) and np.isfinite(reward)
        for key in ("speed", "energy_J", "wear_mm3", "temperature", "pressure"):
            assert np.all(np.isfinite(info[key])), key
        power = base.config.vehicle.max_power
        assert info["energy_J"] <= power * info["time"] * (1.0 + ENERGY_RTOL)
        assert np.all(np.asarray(info["temperature"]) >= min(start, air) - 1e-6)
        if terminated or truncated:
            break


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(name=st.sampled_from(sorted(VEHICLE_DECADES)), exponent=st.floats(0.0, 1.0),
       throttle=st.sampled_from([1.0, 0.5, -1.0]))
def test_any_vehicle_value_drives_within_its_power(name, exponent, throttle):
    lo, hi = VEHICLE_DECADES[name]
    value = 10.0 ** (lo + exponent * (hi - lo))
    _drive("vehicle", name, value, np.array([throttle, 0.0], dtype=np.float32))


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(name=st.sampled_from(sorted(TYRE_DECADES)), exponent=st.floats(0.0, 1.0))
def test_any_tyre_value_drives_or_is_refused(name, exponent):
    lo, hi = TYRE_DECADES[name]
    value = 10.0 ** (lo + exponent * (hi - lo))
    _drive("tyre", name, value, np.array([1.0, 0.0], dtype=np.float32))


@pytest.mark.parametrize("torque", [1e5, 1e7])
def test_a_huge_drive_torque_keeps_the_power_limit(torque):
    """Issue 29, item 5: 1e7 N m took the car to 379 m/s and 255 MJ in 3 s (0.27 MJ allowed);
    the power's bound was taken at the spin a substep starts with."""
    env = gym.make("TyreWear-v0", vehicle={"max_drive_torque": torque})
    env.reset(seed=0)
    for _ in range(STEPS):
        *_, info = env.step(np.array([1.0, 0.0], dtype=np.float32))
    assert info["energy_J"] <= 90e3 * info["time"]
    assert info["speed"] < 20.0  # full power from rest for 3 s: ~13 m/s


@pytest.mark.parametrize("t_cold", [1.0, 100.0, 400.0, 1000.0])
def test_an_unearthly_inflation_temperature_is_refused(t_cold):
    """Issue 29, item 16: t_cold=1 K was accepted (the tyres started at 1 K and 130 bar)."""
    with pytest.raises(ValueError, match=rf"t_cold={t_cold!r} K: expected "
                                         rf"{MIN_AIR_TEMPERATURE} K <= t_cold <= "
                                         rf"{MAX_AIR_TEMPERATURE} K"):
        gym.make("TyreWear-v0", tyre={"t_cold": t_cold})


@pytest.mark.parametrize("torque", [None, 1e5])
def test_slip_mode_drives_as_hard_as_torque_mode_within_the_power(torque):
    """The slip controller's spin cap (docs/MODEL.md section 10.7) keeps its drive within the
    power limit without starving it: its full action from rest reaches the speed full throttle
    does in torque mode."""
    vehicle = {} if torque is None else {"vehicle": {"max_drive_torque": torque}}
    speeds = {}
    for mode in ("torque", "slip"):
        env = gym.make("TyreWear-v0", action_mode=mode, **vehicle)
        env.reset(seed=0)
        for _ in range(STEPS):
            *_, info = env.step(np.array([1.0, 0.0], dtype=np.float32))
        assert info["energy_J"] <= env.unwrapped.config.vehicle.max_power * info["time"]
        speeds[mode] = info["speed"]
    assert speeds["slip"] >= 0.95 * speeds["torque"] > 10.0
