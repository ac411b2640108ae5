"""Environment configuration: keyword arguments, validation messages naming the field."""

from __future__ import annotations

import dataclasses
import math

import gymnasium as gym
import pytest

import tyrewear_gym  # noqa: F401  (registers TyreWear-v0)
from tyrewear_gym.envs import (
    ActionMode,
    EnvConfig,
    Randomisation,
    RewardWeights,
    TyreWearEnv,
    TyreWearVectorEnv,
)
from tyrewear_gym.physics import TyreParams
from tyrewear_gym.road import list_routes
from tyrewear_gym.vehicle import VehicleParams

BOTH = [TyreWearEnv, lambda **kw: TyreWearVectorEnv(num_envs=2, **kw)]
BOTH_IDS = ["single", "vector"]


@pytest.fixture(params=BOTH, ids=BOTH_IDS)
def make(request):
    return request.param


def test_unknown_kwarg_is_type_error_listing_known(make):
    with pytest.raises(TypeError, match="unknown keyword") as e:
        make(route="straight", max_speed=3)
    msg = str(e.value)
    assert "max_speed" in msg
    for name in ("time_limit", "action_mode", "randomisation", "reward", "vehicle", "tyre",
                 "air_temperature"):
        assert name in msg


def test_unknown_kwarg_through_gym_make():
    with pytest.raises(TypeError, match="max_speed"):
        gym.make("TyreWear-v0", route="straight", max_speed=3)


def test_unknown_route_lists_known_names(make):
    with pytest.raises(ValueError, match="nowhere") as e:
        make(route="nowhere")
    for name in list_routes():
        assert name in str(e.value)


def test_route_of_wrong_type():
    with pytest.raises(TypeError, match="route"):
        TyreWearEnv(route=42)


def test_laps_on_open_route(make):
    with pytest.raises(ValueError, match="laps") as e:
        make(route="straight", laps=2)
    assert "straight" in str(e.value) and "open" in str(e.value)
    # On a closed route the laps count: two laps finish at twice the route's length, and the
    # time limit allows for them.
    one, two = make(route="oval").config, make(route="oval", laps=2).config
    assert two.laps == 2 and two.finish_distance == 2 * one.route.length
    assert one.finish_distance == one.route.length
    assert two.episode_time_limit > one.episode_time_limit


@pytest.mark.parametrize("laps", [0, -1, 1.5, True])
def test_bad_laps(laps):
    with pytest.raises(ValueError, match="laps"):
        TyreWearEnv(route="oval", laps=laps)


def test_bad_action_mode(make):
    with pytest.raises(ValueError, match="action_mode") as e:
        make(route="straight", action_mode="throttle")
    assert "torque" in str(e.value) and "slip" in str(e.value)


def test_action_mode_accepts_enum_and_value():
    assert TyreWearEnv(route="straight", action_mode="slip").config.action_mode is ActionMode.SLIP
    assert EnvConfig(route="straight", action_mode=ActionMode.TORQUE).action_mode \
        is ActionMode.TORQUE


@pytest.mark.parametrize("field", [f.name for f in dataclasses.fields(RewardWeights)])
@pytest.mark.parametrize("value", [-1.0, math.nan, math.inf, "1"])
def test_bad_reward_weight(field, value):
    with pytest.raises(ValueError, match=rf"RewardWeights\.{field}="):
        RewardWeights(**{field: value})
    with pytest.raises(ValueError, match=field):
        TyreWearEnv(route="straight", reward={field: value})


def test_reward_mapping_unknown_field():
    with pytest.raises(ValueError, match="weer") as e:
        TyreWearEnv(route="straight", reward={"weer": 1.0})
    assert "wear" in str(e.value)


def test_reward_mapping_and_dataclass_accepted():
    env = TyreWearEnv(route="straight", reward={"wear": 2.0})
    assert env.config.reward.wear == 2.0
    env = TyreWearEnv(route="straight", reward=RewardWeights(time=0.0))
    assert env.config.reward.time == 0.0
    with pytest.raises(TypeError, match="reward"):
        TyreWearEnv(route="straight", reward=[1.0])


@pytest.mark.parametrize("field, value", [
    ("payload", (100.0, 50.0)), ("payload", (-10.0, 10.0)), ("payload", (0.0, 5000.0)),
    ("payload", (0.0, math.nan)), ("payload", (1.0, 2.0, 3.0)), ("payload", "heavy"),
    ("initial_tyre_temperature", (100.0, 300.0)), ("initial_tyre_temperature", (350.0, 300.0)),
    ("road_friction", (0.0, 1.0)), ("road_friction", (0.5, 2.0)),
])
def test_bad_randomisation_range(field, value):
    with pytest.raises(ValueError, match=rf"Randomisation\.{field}"):
        Randomisation(**{field: value})
    with pytest.raises(ValueError, match=field):
        TyreWearVectorEnv(num_envs=2, route="straight", randomisation={field: value})


def test_randomisation_value_becomes_range():
    r = Randomisation(payload=100.0, road_friction=[0.6, 0.9])
    assert r.payload == (100.0, 100.0) and r.road_friction == (0.6, 0.9)
    assert r.initial_tyre_temperature is None
    with pytest.raises(ValueError, match="unknown field"):
        TyreWearEnv(route="straight", randomisation={"mass": (0, 1)})


@pytest.mark.parametrize("value", [(300.0, 250.0), (100.0, 300.0), 400.0, math.nan, None])
def test_bad_air_temperature(value):
    with pytest.raises(ValueError, match="air_temperature"):
        TyreWearEnv(route="straight", air_temperature=value)


@pytest.mark.parametrize("kwargs, field", [
    ({"time_limit": 0.0}, "time_limit"), ({"time_limit": -5.0}, "time_limit"),
    ({"time_limit": math.inf}, "time_limit"), ({"control_period": 0.0}, "control_period"),
    ({"control_period": math.nan}, "control_period"), ({"n_substeps": 0}, "n_substeps"),
    ({"n_substeps": 2.0}, "n_substeps"), ({"threads": 0}, "threads"),
    ({"threads": 2.0}, "threads"), ({"threads": True}, "threads"),
    ({"initial_speed": -1.0}, "initial_speed"),
    ({"initial_speed": 100.0}, "initial_speed"), ({"time_margin": -1.0}, "time_margin"),
    ({"min_average_speed": 0.0}, "min_average_speed"),
    ({"slip_ratio_range": 0.0}, "slip_ratio_range"),
    ({"slip_angle_range": -0.1}, "slip_angle_range"),
    ({"vehicle": {"mass": -1.0}}, "mass"), ({"vehicle": {"drivetrain": 9}}, "drivetrain"),
    ({"vehicle": {"abs_slip": 0.2}}, "abs_slip"), ({"tyre": {"mu0": 0.0}}, "mu0"),
    ({"vehicle": {"weight": 3.0}}, "weight"), ({"tyre": {"grip": 1.0}}, "grip"),
])
def test_bad_scalar_options_name_the_field(kwargs, field):
    with pytest.raises(ValueError, match=field):
        TyreWearEnv(route="straight", **kwargs)


def test_bad_render_mode():
    with pytest.raises(ValueError, match="render_mode"):
        TyreWearEnv(route="straight", render_mode="ascii")
    with pytest.raises(ValueError, match="render"):
        TyreWearVectorEnv(num_envs=2, route="straight", render_mode="rgb_array")


@pytest.mark.parametrize("n", [0, -1, 1.5, True])
def test_bad_num_envs(n):
    with pytest.raises(ValueError, match="num_envs"):
        TyreWearVectorEnv(num_envs=n, route="straight")


def test_tyre_overrides_vehicle_tyre():
    env = TyreWearEnv(route="straight", vehicle={"mass": 1600.0}, tyre={"mu0": 1.0})
    assert env.config.vehicle.mass == 1600.0 and env.config.tyre.mu0 == 1.0
    env = TyreWearEnv(route="straight", vehicle=VehicleParams(tyre=TyreParams(mu0=0.9)))
    assert env.config.tyre.mu0 == 0.9


def test_time_limit_default_and_explicit():
    cfg = EnvConfig(route="straight")
    assert cfg.episode_time_limit == pytest.approx(1000.0 / 5.0 + 30.0)
    assert EnvConfig(route="straight", time_limit=12.0).episode_time_limit == 12.0
    oval = EnvConfig(route="oval", laps=3)
    assert oval.finish_distance == pytest.approx(3 * oval.route.length)


def test_config_is_frozen_and_replace_validates():
    cfg = EnvConfig(route="straight")
    with pytest.raises(AttributeError):
        cfg.laps = 2  # type: ignore[misc]
    with pytest.raises(ValueError, match="laps"):
        cfg.replace(laps=2)
    assert cfg.replace(route="oval", laps=2).laps == 2
