"""agents.wrappers: residual control on a hand-written controller or on the planner, and the
plain policy's steering gain."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import tyrewear_gym
from agents.config import TrainConfig
from agents.optimum import Conditions, FrontSettings, Planner
from agents.vec_env import BatchedVecEnv, make_vec_env
from agents.wrappers import (
    ResidualConfig,
    ResidualVecEnv,
    ResidualWrapper,
    SteeringGain,
    SteeringGainVecEnv,
    SteeringGainWrapper,
    residual_action,
    steering_gain_action,
    steering_gain_inverse,
)
from tyrewear_gym.drivers import CruiseController
from tyrewear_gym.envs import make_config
from tyrewear_gym.envs.observation import LAYOUT

#: Two cars of differing payload on the straight: one road, two cars.
ENV = {"route": "straight", "air_temperature": (285.0, 305.0),
       "randomisation": {"payload": (0.0, 300.0)}}
PLANNER = ResidualConfig(controller="planner")


def test_a_zero_correction_drives_the_batch_on_the_roads_typical_plan():
    venv = ResidualVecEnv(BatchedVecEnv(2, **ENV), PLANNER)
    venv.seed(0)
    obs = venv.reset()
    # The base plans once for the middle of the ranges: 150 kg and 295 K.
    conditions = Conditions.typical(make_config(**ENV))
    assert conditions.payload_kg == 150.0 and conditions.air_temperature_K == 295.0
    reference = Planner()
    reference.plan(conditions, make_config(**ENV).reward)
    for _ in range(30):
        want, _ = reference.predict(obs)
        venv.step_async(np.zeros((2, 2)))
        np.testing.assert_array_equal(venv.venv._actions, np.clip(want, -1, 1))
        obs, _, dones, _ = venv.step_wait()
        assert not dones.any()


def test_a_single_env_plans_its_roads_typical_car_once():
    env = ResidualWrapper(gym.make(tyrewear_gym.ENV_ID, **ENV), controller="planner")
    base = env._base
    for seed in (0, 1):
        env.reset(seed=seed)
        env.step(np.zeros(2))
    # Two episodes of two payloads, one road: one plan, for the middle of the range.
    ((conditions, _),) = base._profiles
    assert conditions == Conditions.typical(make_config(**ENV))


def test_the_planner_base_needs_one_road_for_its_cars():
    venv = ResidualVecEnv(make_vec_env(2, {"route": "straight"}, kind="dummy"), PLANNER)
    with pytest.raises(ValueError, match="expected the batched env"):
        venv.reset()


def test_the_planner_base_uses_the_default_grid():
    assert isinstance(PLANNER.base(), Planner)
    assert PLANNER.base().settings == FrontSettings()


class _Zero:
    """A model whose policy corrects nothing."""

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        return np.zeros(np.shape(obs)[:-1] + (2,), dtype=np.float32), state


def test_a_trained_agent_on_the_planner_plans_each_evaluation_episode():
    from agents.config import Hyperparams
    from agents.evaluation import TrainedAgent, evaluate_agents

    agent = TrainedAgent(_Zero(), hyperparams=Hyperparams(n_envs=1, n_timesteps=1,
                                                          normalize=None, residual=PLANNER))
    planner = Planner()
    car = {k: v for k, v in ENV.items() if k != "route"}
    results = evaluate_agents({"residual": agent, "planner": planner}, route="straight",
                              episodes=2, seed=0, env_kwargs=car)
    # With no correction it drives each episode exactly as the planner does.
    for mine, its in zip(results["residual"], results["planner"], strict=True):
        assert mine.success and mine.ret == its.ret and mine.time == its.time
    assert len(agent._base._profiles) == 2


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"env_kwargs": {"action_mode": "slip"}}, r"action_mode='slip', laps=1; name controller"),
    ({"route": "oval", "env_kwargs": {"laps": 2}}, r"laps=2; name controller: cruise"),
    ({"route": "random", "vec_env": "dummy"}, r"route='random': it plans one road"),
])
def test_a_run_the_planner_cannot_plan_is_refused_before_training(kwargs, message):
    from agents.config import ConfigError, TrainConfig, check_residual_base

    cfg = TrainConfig(**kwargs)
    with pytest.raises(ConfigError, match=message):
        check_residual_base(cfg, cfg.hyperparams())
    check_residual_base(TrainConfig(), TrainConfig().hyperparams())  # the default plans


def test_planners_share_what_they_solved():
    # The envs of a vector env each have a planner of their own; one road is solved once.
    import agents.optimum as optimum

    config = make_config(**ENV)
    first, second = Planner(), Planner()
    first.plan_batch(config)
    solved = len(optimum._SOLVED)
    second.plan_batch(config)
    assert len(optimum._SOLVED) == solved
    assert next(iter(second._profiles.values())) is next(iter(first._profiles.values()))


@settings(max_examples=50, deadline=None)
@given(pedal=st.floats(-3.0, 3.0), steer=st.floats(-3.0, 3.0))
def test_with_no_steering_authority_the_controller_steers_alone(pedal, steer):
    # SAC's default (agents/hyperparams/sac.yml): the policy trims the pedal only.
    obs, _ = gym.make(tyrewear_gym.ENV_ID, route="country").reset(seed=3)
    base = CruiseController()
    want, _ = base.predict(obs)
    got = residual_action(base, ResidualConfig(pedal_scale=0.1, steer_scale=0.0).scale, obs,
                          np.array([pedal, steer]))
    assert got[1] == np.float32(np.clip(want[1], -1.0, 1.0))
    assert got[0] == np.float32(np.clip(want[0] + 0.1 * np.clip(pedal, -1.0, 1.0), -1.0, 1.0))


def test_sacs_default_corrects_only_the_planners_pedal():
    hp = TrainConfig(algo="sac").hyperparams()
    assert hp.residual.controller == "planner" and hp.residual.steer_scale == 0.0
    # Trained at the discount's price of a second; measured on the default env's return.
    assert make_config(**hp.env_kwargs).reward.progress < make_config().reward.progress


# ---------------------------------------------------------------------------------------------
# The plain policy's steering gain
# ---------------------------------------------------------------------------------------------
GAIN = SteeringGain(full_range_speed=6.0)


def _at_speed(v: float) -> np.ndarray:
    obs = np.zeros(LAYOUT.size, dtype=np.float32)
    obs[LAYOUT.slice("speed")] = v / LAYOUT.entries[0].scale
    return obs


@settings(max_examples=100, deadline=None)
@given(v=st.floats(0.0, 70.0), steer=st.floats(-3.0, 3.0), pedal=st.floats(-3.0, 3.0))
def test_a_full_steering_action_asks_for_the_same_lateral_acceleration_at_speed(v, steer,
                                                                                 pedal):
    got = steering_gain_action(GAIN, _at_speed(v), np.array([pedal, steer]))
    assert got[0] == np.float32(np.clip(pedal, -1.0, 1.0))  # the pedal as it is
    v32 = float(_at_speed(v)[0]) * LAYOUT.entries[0].scale
    gain = 36.0 / (v32 * v32 + 36.0)
    assert got[1] == pytest.approx(np.clip(steer, -1.0, 1.0) * gain, rel=1e-6, abs=1e-7)
    assert abs(got[1]) <= 1.0
    if v > 20.0:  # at speed, a full action asks for at most ~8 m/s^2 on the default car
        full = steering_gain_action(GAIN, _at_speed(v), np.array([0.0, 1.0]))[1]
        vehicle = make_config().vehicle
        lateral = v32 * v32 * full * vehicle.max_steer / vehicle.wheelbase
        assert lateral == pytest.approx(0.6 * 36.0 / vehicle.wheelbase, rel=0.1)


@settings(max_examples=100, deadline=None)
@given(v=st.floats(0.0, 40.0), steer=st.floats(-1.0, 1.0))
def test_the_inverse_gives_back_the_policys_action(v, steer):
    obs = _at_speed(v)
    env_action = steering_gain_action(GAIN, obs, np.array([0.3, steer]))
    back = steering_gain_inverse(GAIN, obs, env_action)
    assert back[0] == np.float32(0.3)
    assert back[1] == pytest.approx(steer, abs=1e-5 * (1.0 + v * v / 36.0))


def test_an_env_action_the_gain_cannot_reach_is_clipped():
    at_speed = _at_speed(30.0)
    assert steering_gain_inverse(GAIN, at_speed, np.array([0.0, 0.5]))[1] == 1.0
    assert steering_gain_inverse(GAIN, at_speed, np.array([0.0, -0.5]))[1] == -1.0


@pytest.mark.parametrize("v0", [0.0, -1.0, float("nan"), float("inf")])
def test_a_bad_full_range_speed_is_named(v0):
    with pytest.raises(ValueError, match=rf"SteeringGain.full_range_speed={v0!r}: expected a "
                                         r"finite number > 0"):
        SteeringGain(full_range_speed=v0)


@pytest.mark.parametrize("v0", [True, "6", None])
def test_a_full_range_speed_that_is_no_number_is_named(v0):
    # A TypeError, and a ValueError too (ArgumentTypeError), for callers that catch either.
    with pytest.raises(TypeError, match=rf"full_range_speed={v0!r}: expected a real number"):
        SteeringGain(full_range_speed=v0)
    with pytest.raises(ValueError):
        SteeringGain(full_range_speed=v0)


@pytest.mark.parametrize("name", ["pedal_scale", "steer_scale"])
@pytest.mark.parametrize("bad", [-0.1, 2.5, float("nan"), True, "0.5"])
def test_a_bad_residual_scale_is_named(name, bad):
    with pytest.raises(ValueError, match=rf"ResidualConfig.{name}={bad!r}: expected a"):
        ResidualConfig(**{name: bad})


def test_residual_scales_at_their_bounds_are_kept_as_floats():
    config = ResidualConfig(pedal_scale=0, steer_scale=2)
    assert (config.pedal_scale, config.steer_scale) == (0.0, 2.0)
    assert isinstance(config.pedal_scale, float)


def test_the_single_env_and_the_vec_env_wrappers_steer_alike():
    single = SteeringGainWrapper(gym.make(tyrewear_gym.ENV_ID, **ENV))
    venv = SteeringGainVecEnv(BatchedVecEnv(1, **ENV), GAIN)
    venv.seed(4)
    obs_v = venv.reset()
    obs_s, _ = single.reset(seed=4)
    np.testing.assert_array_equal(obs_s, obs_v[0])
    rng = np.random.default_rng(0)
    for _ in range(40):
        a = rng.uniform(-1, 1, 2).astype(np.float32)
        obs_s, *_ = single.step(a)
        obs_v, *_ = venv.step(a[None])
        np.testing.assert_array_equal(obs_s, obs_v[0])
    assert single.unwrapped.batch.cars.u1[0] == venv.venv.batch.cars.u1[0] != 0.0


def test_a_hyperparameter_file_names_the_gain_and_evaluation_applies_it():
    from agents.config import Hyperparams, parse_hyperparams
    from agents.evaluation import TrainedAgent

    entry = {"n_envs": 1, "n_timesteps": 10,
             "env_wrapper": [{"agents.wrappers.SteeringGainWrapper": {"full_range_speed": 4.0}}]}
    hp = parse_hyperparams("ppo", entry, "test")
    assert hp.steering == SteeringGain(4.0) and hp.residual is None
    assert parse_hyperparams("ppo", hp.to_yaml_dict(), "test") == hp

    class _Full:
        def predict(self, obs, state=None, episode_start=None, deterministic=True):
            return np.array([0.5, 1.0], dtype=np.float32), state

    agent = TrainedAgent(_Full(), hyperparams=Hyperparams(n_envs=1, n_timesteps=1,
                                                          normalize=None, steering=GAIN))
    action, _ = agent.predict(_at_speed(12.0))
    np.testing.assert_allclose(action, [0.5, 36.0 / (144.0 + 36.0)], rtol=1e-6)


@pytest.mark.parametrize(("wrappers", "message"), [
    ([{"agents.wrappers.SteeringGainWrapper": {"full_range_speed": 0}}],
     r"SteeringGainWrapper: SteeringGain.full_range_speed=0"),
    (["agents.wrappers.SteeringGainWrapper", "agents.wrappers.ResidualWrapper"],
     r"names both .* expected one of them"),
    (["agents.wrappers.SteeringGainWrapper"] * 2, r"named twice"),
    (["gymnasium.wrappers.ClipAction"], r"env_wrapper 'gymnasium.wrappers.ClipAction': expected"),
])
def test_a_bad_wrapper_entry_is_named(wrappers, message):
    from agents.config import ConfigError, parse_hyperparams

    with pytest.raises(ConfigError, match=message):
        parse_hyperparams("ppo", {"n_envs": 1, "n_timesteps": 10, "env_wrapper": wrappers},
                          "test")
