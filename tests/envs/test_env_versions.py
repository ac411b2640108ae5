"""The registered interfaces: ``TyreWear-v3`` (the newest), ``TyreWear-v2`` and ``TyreWear-v1``
against ``TyreWear-v0``.

v1 departs from v0 only in :data:`~tyrewear_gym.envs.versions.V1_DEFAULTS`: its steering
action is a share of the steering the car can use at its speed, relative to the road's bend
under the car (:mod:`tyrewear_gym.envs.steering`), its stall rule applies from 3 s, and it
shapes the reward for keeping to the lane (docs/MODEL.md section 13). v2 departs from v0 only
in :data:`~tyrewear_gym.envs.versions.V2_DEFAULTS`: its steering action is the lateral offset
a lane-keeping law steers to, and it shapes the reward for braking ahead of lower limits too
(section 13.5). v3 departs from v2 only in the speed at which the kept offset may move
(:data:`~tyrewear_gym.envs.versions.V3_DEFAULTS`, section 13.6).
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import tyrewear_gym
from tyrewear_gym.envs import make_config
from tyrewear_gym.envs.config import NATURALISTIC_LANE_CHANGE_SPEED
from tyrewear_gym.envs.steering import steering_gain
from tyrewear_gym.envs.versions import VERSIONS, v1_kwargs, v2_kwargs
from tyrewear_gym.vehicle import VehicleParams

V1, V2, V3 = "TyreWear-v1", "TyreWear-v2", "TyreWear-v3"
ACTIONS = np.random.default_rng(5).uniform(-1.0, 1.0, (120, 2)).astype(np.float32)


def _drive(env: gym.Env, seed: int = 3) -> list[np.ndarray]:
    obs, _ = env.reset(seed=seed)
    out = [obs]
    for a in ACTIONS:
        obs, reward, terminated, truncated, _ = env.step(a)
        out += [obs, np.array([reward])]
        if terminated or truncated:
            break
    return out


def test_v1_is_v0_with_its_two_defaults():
    v1 = gym.make(V1).unwrapped.config
    assert v1.steering_full_range_speed == 6.0 and v1.stall_grace == 3.0
    assert v1.steering_follows_road is True
    assert v1.reward.lane == 100.0
    assert v1 == make_config(**v1_kwargs({}))
    v0 = gym.make(tyrewear_gym.ENV_ID).unwrapped.config
    assert v0.steering_full_range_speed is None and v0.stall_grace == 10.0


def test_the_raw_interface_is_one_keyword_away_and_bit_identical_to_v0():
    raw = gym.make(V1, steering_full_range_speed=None,
                   steering_follows_road=False, stall_grace=10.0, reward={"lane": 0.0})
    for a, b in zip(_drive(raw), _drive(gym.make(tyrewear_gym.ENV_ID)), strict=True):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("speed", [0.0, 5.0, 20.0, 35.0])
@pytest.mark.parametrize("action", [1.0, -0.4])
def test_v1_steering_is_the_angle_times_the_gain_at_the_cars_speed(speed, action):
    env = gym.make(V1, route="straight", initial_speed=speed,
                   steering_follows_road=False)
    env.reset(seed=0)
    env.step(np.array([0.0, action], dtype=np.float32))
    max_steer = VehicleParams().max_steer
    asked = env.unwrapped.batch.cars.u1[0]
    expected = float(np.float32(action)) * max_steer * steering_gain(speed, 6.0)
    assert asked == pytest.approx(expected, rel=1e-12)


def test_a_full_v1_action_asks_about_the_same_lateral_acceleration_at_any_speed():
    # Kinematically a_y = v^2 delta / L; at speed it tends to max_steer v0^2 / L (8.2 m/s^2).
    car = VehicleParams()
    limit = car.max_steer * 36.0 / car.wheelbase
    for v in (15.0, 25.0, 40.0):
        a_y = v * v * car.max_steer * steering_gain(v, 6.0) / car.wheelbase
        assert 0.85 * limit < a_y < limit


def test_v1_steering_is_relative_to_the_bend_under_the_car():
    # A zero action asks atan(L kappa) of the road under the car (the oval bends from 190 m).
    env = gym.make(V1, route="oval")
    env.reset(seed=0)
    batch, route = env.unwrapped.batch, env.unwrapped.config.route
    wheelbase, bends = VehicleParams().wheelbase, 0
    for _ in range(400):
        kappa = float(batch.cars.curvature[0])
        _, _, terminated, truncated, _ = env.step(np.array([0.3, 0.0], dtype=np.float32))
        assert batch.cars.u1[0] == pytest.approx(math.atan(wheelbase * kappa), abs=1e-12)
        assert batch.cars.curvature[0] == pytest.approx(
            route.curvature_at(batch.cars.s_local[0]), abs=1e-9)
        bends += kappa != 0.0
        if terminated or truncated:
            break
    assert bends > 10


def test_slip_mode_steering_is_never_scaled():
    env = gym.make(V1, action_mode="slip", route="straight",
                   initial_speed=20.0)
    env.reset(seed=0)
    env.step(np.array([0.0, 0.5], dtype=np.float32))
    assert env.unwrapped.batch.cars.u1[0] == pytest.approx(0.5 * 0.15)


@settings(max_examples=30, deadline=None)
@given(st.one_of(st.floats(allow_nan=True, allow_infinity=True).filter(
    lambda v: not (0.0 < v <= 70.0)), st.just("6"), st.just(True)))
def test_a_bad_full_range_speed_is_refused_naming_it(value):
    with pytest.raises((ValueError, TypeError), match="steering_full_range_speed"):
        make_config(steering_full_range_speed=value)


@pytest.mark.parametrize("value", [1, 0, "yes", None, 1.0])
def test_steering_follows_road_takes_only_a_bool(value):
    with pytest.raises(TypeError, match=rf"steering_follows_road={value!r}: expected True or "
                                        "False"):
        make_config(steering_follows_road=value)


def test_steering_gain_is_one_at_rest_and_falls_as_one_over_v_squared():
    assert steering_gain(0.0, 6.0) == 1.0
    assert steering_gain(60.0, 6.0) == pytest.approx(36.0 / 3636.0)
    v = np.linspace(0.0, 50.0, 11)
    assert np.all(np.diff(steering_gain(v, 6.0)) < 0.0)
    assert math.isfinite(steering_gain(1e200, 6.0))


def test_a_driver_told_the_gain_drives_v1_as_it_drives_v0():
    from tyrewear_gym.drivers import CruiseController, PathFollower

    trips = []
    for env_id, driver in ((tyrewear_gym.ENV_ID, CruiseController()),
                           (V1,
                            CruiseController(steering=PathFollower(full_range_speed=6.0)))):
        env = gym.make(env_id, route="city", steering_follows_road=False)
        obs, _ = env.reset(seed=1)
        done = False
        while not done:
            obs, _, terminated, truncated, info = env.step(driver.predict(obs)[0])
            done = terminated or truncated
        trips.append((info["is_success"], info["time"], float(np.sum(info["wear_mm3"]))))
    (done0, t0, w0), (done1, t1, w1) = trips
    assert done0 and done1 and t1 == pytest.approx(t0, abs=0.11)
    assert w1 == pytest.approx(w0, rel=1e-2)  # the gain read at the float32 speed


def test_a_reward_mapping_keeps_v1s_lane_shaping_and_an_instance_replaces_it():
    from tyrewear_gym.envs import RewardWeights

    merged = gym.make(V1, reward={"wear": 0.1}).unwrapped.config
    assert merged.reward.wear == 0.1 and merged.reward.lane == 100.0
    given = gym.make(V1, reward=RewardWeights(wear=0.1)).unwrapped
    assert given.config.reward.lane == 0.0


def _lane_terms(steps: int, steer: float) -> tuple[float, dict, bool]:
    env = gym.make(V1, route="straight")
    env.reset(seed=0)
    total, terminated = 0.0, False
    for _ in range(steps):
        *_, terminated, truncated, info = env.step(np.array([0.4, steer], dtype=np.float32))
        total += info["reward_terms"]["lane"]
        if terminated or truncated:
            break
    return total, info, terminated


def test_the_lane_term_is_the_change_in_its_potential():
    # Phi = -lane (offset / half_width)^2: the terms so far sum to Phi where the car is.
    total, info, terminated = _lane_terms(40, 0.05)
    offset, half = info["lateral_offset"], 3.0
    assert not terminated and abs(offset) > 1.0
    assert total == pytest.approx(-100.0 * (offset / half) ** 2, rel=1e-9)


def test_a_terminated_episodes_lane_terms_sum_to_zero():
    # Off the road, the terminal state's potential is 0: leaving costs what it costs in v0.
    total, info, terminated = _lane_terms(400, 0.3)
    assert terminated and not info["is_success"] and abs(info["lateral_offset"]) > 6.0
    assert total == pytest.approx(0.0, abs=1e-9)


def test_the_newest_id_is_the_last_version_and_every_version_is_registered():
    assert tyrewear_gym.LATEST_ENV_ID == V3 == list(VERSIONS)[-1]
    for env_id in VERSIONS:
        assert env_id in gym.registry and gym.registry[env_id].vector_entry_point


def test_v2_is_v0_with_its_defaults():
    v2 = gym.make(V2).unwrapped.config
    assert v2.steering_keeps_lane is True and v2.stall_grace == 3.0 == v2.stall_time
    assert v2.steering_full_range_speed is None and v2.steering_follows_road is False
    assert (v2.reward.lane, v2.reward.braking, v2.reward.braking_floor) == (100.0, 20.0, 0.5)
    assert v2 == make_config(**v2_kwargs({}))


def test_v2s_raw_interface_is_one_keyword_away_and_bit_identical_to_v0():
    raw = gym.make(V2, steering_keeps_lane=False, stall_grace=10.0, stall_time=0.0,
                   reward={"lane": 0.0, "braking": 0.0})
    for a, b in zip(_drive(raw), _drive(gym.make(tyrewear_gym.ENV_ID)), strict=True):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("action", [1.0, -0.5])
def test_a_v2_steering_action_is_the_offset_the_car_settles_at(action):
    env = gym.make(V2, route="straight", initial_speed=15.0)
    env.reset(seed=0)
    for _ in range(100):
        *_, info = env.step(np.array([0.2, action], dtype=np.float32))
    assert info["lateral_offset"] == pytest.approx(action * 3.0, abs=0.05)


@pytest.mark.parametrize("setting", [dict(steering_full_range_speed=6.0),
                                     dict(steering_follows_road=True),
                                     dict(action_mode="slip")])
def test_lane_keeping_refuses_the_settings_it_would_override(setting):
    (name, value), = setting.items()
    with pytest.raises(ValueError, match=rf"steering_keeps_lane=True with {name}="):
        make_config(steering_keeps_lane=True, **setting)


# -- TyreWear-v3: the kept offset moves no faster than a lane change --------------------------
def test_v3_is_v2_with_the_lane_change_speed():
    v3 = gym.make(V3).unwrapped.config
    assert v3.lane_change_speed == NATURALISTIC_LANE_CHANGE_SPEED == 0.56
    assert v3 == make_config(**v2_kwargs({"lane_change_speed": 0.56}))


def test_v3s_raw_interface_is_one_keyword_away_and_bit_identical_to_v2():
    for a, b in zip(_drive(gym.make(V3, lane_change_speed=0.0)), _drive(gym.make(V2)),
                    strict=True):
        np.testing.assert_array_equal(a, b)


@given(actions=st.lists(st.floats(-1.0, 1.0), min_size=1, max_size=40))
@settings(max_examples=20, deadline=None)
def test_the_kept_offset_moves_toward_the_action_at_the_lane_change_speed(actions):
    env = gym.make(V3, route="straight", initial_speed=15.0).unwrapped
    env.reset(seed=0)
    step = 0.56 * env.config.control_period
    kept = 0.0
    for a in actions:
        env.step(np.array([0.2, a], dtype=np.float32))
        kept = min(max(float(np.float32(a)) * 3.0, kept - step), kept + step)
        assert env.batch.cars.lane_target[0] == pytest.approx(kept, abs=1e-12)


def test_a_v3_steering_action_is_still_the_offset_the_car_settles_at():
    env = gym.make(V3, route="straight", initial_speed=15.0)
    env.reset(seed=0)
    for _ in range(200):  # 1.5 m at 0.56 m/s takes 2.7 s
        *_, info = env.step(np.array([0.2, 0.5], dtype=np.float32))
    assert info["lateral_offset"] == pytest.approx(1.5, abs=0.05)


def test_steering_that_jumps_every_step_barely_moves_a_v3_car():
    """White noise on the steering for 30 s: v2's car swings out past the road's edge and
    wears its tyres by the gram, v3's stays within 0.6 m of the centreline."""
    drives = {}
    for env_id in (V2, V3):
        rng = np.random.default_rng(0)
        env = gym.make(env_id, route="straight", initial_speed=15.0)
        env.reset(seed=0)
        widest = 0.0
        for _ in range(300):
            *_, info = env.step(np.array([0.2, rng.uniform(-1.0, 1.0)], dtype=np.float32))
            widest = max(widest, abs(info["lateral_offset"]))
        drives[env_id] = (widest, float(np.sum(info["wear_mm3"])))
    assert drives[V2][0] > 3.0 > 0.6 > drives[V3][0]
    assert drives[V2][1] > 20 * drives[V3][1]


def test_a_lane_change_speed_without_lane_keeping_is_refused_naming_it():
    with pytest.raises(ValueError, match=r"lane_change_speed=0.5 with steering_keeps_lane=False"):
        make_config(lane_change_speed=0.5)
    with pytest.raises(ValueError, match="lane_change_speed"):
        make_config(steering_keeps_lane=True, lane_change_speed=-1.0)
