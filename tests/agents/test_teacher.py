"""``--teacher``: a policy cloned from a driver before RL (agents/teacher.py)."""

from __future__ import annotations

import dataclasses
import json

import gymnasium as gym
import numpy as np
import pytest
import torch
from hypothesis import given, settings
from hypothesis import strategies as st
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

from agents.cli import _train_parser, build_train_config
from agents.config import ConfigError, TrainConfig
from agents.teacher import (
    ActionSpread,
    TeacherCallback,
    TeacherConfig,
    TeacherError,
    TeacherRehearsal,
    clone,
    demonstrations,
    make_teacher,
    optimum_speed_time_weight,
    steering_gain_of,
    teach,
    training_env_config,
)
from agents.training import TEACHER_FILE, train
from agents.vec_env import BatchedVecEnv, make_vec_env
from agents.wrappers import SteeringGain, SteeringGainVecEnv, SteeringGainWrapper
from tyrewear_gym import ENV_ID
from tyrewear_gym.drivers import CruiseController
from tyrewear_gym.envs import make_config


# -- configuration ------------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["profile", "", "Cruise"])
def test_an_unknown_teacher_is_named(name):
    with pytest.raises(TeacherError, match=f"teacher={name!r}: expected one of"):
        TeacherConfig(name)
    with pytest.raises(ConfigError, match=f"teacher={name!r}"):
        TrainConfig(residual=False, teacher=name)


def test_a_teacher_needs_a_policy_that_drives_alone():
    with pytest.raises(ConfigError, match="pass --no-residual"):
        TrainConfig(teacher="cruise")
    assert TrainConfig(residual=False, teacher="cruise").teacher == "cruise"


def test_the_flag_sets_it():
    args = _train_parser().parse_args(["--no-residual", "--teacher", "eco", "--out", "runs/x"])
    assert build_train_config(args).teacher == "eco"
    with pytest.raises(SystemExit):
        _train_parser().parse_args(["--teacher", "nobody"])


@given(torque=st.floats(max_value=-1e-9, allow_nan=False) | st.just(float("nan")))
@settings(max_examples=20, deadline=None)
def test_a_bad_spread_is_named(torque):
    with pytest.raises(ValueError, match=r"ActionSpread\.torque"):
        ActionSpread(torque=torque)


def test_a_std_of_zero_is_refused_but_noise_of_zero_is_not():
    TeacherConfig("cruise", noise=ActionSpread(0.0, 0.0))
    with pytest.raises(TeacherError, match=r"std=.*expected > 0"):
        TeacherConfig("cruise", std=ActionSpread(0.3, 0.0))
    with pytest.raises(TeacherError, match="expected an ActionSpread"):
        TeacherConfig("cruise", noise=(0.3, 0.05))


def test_teachers_drive_torque_actions_only():
    with pytest.raises(TeacherError, match="action_mode='slip'"):
        make_teacher("cruise", make_config(route="straight", action_mode="slip"))


def test_the_optimum_is_priced_at_the_rewards_time_and_needs_wear_priced():
    config = make_config(route="straight", reward={"time": 2.0, "wear": 0.05})
    assert optimum_speed_time_weight(config) == pytest.approx(40.0)
    with pytest.raises(TeacherError, match="reward.wear=0.0"):
        make_teacher("optimum", make_config(route="straight", reward={"wear": 0.0}))


# -- demonstrations and cloning -----------------------------------------------------------------
def test_demonstrations_record_the_teachers_action_not_the_noisy_one():
    venv = BatchedVecEnv(2, route="straight")
    venv.seed(3)
    controller = CruiseController()
    teacher = make_teacher("cruise", venv.config)
    demo = demonstrations(venv, teacher, TeacherConfig("cruise", steps=300),
                          np.random.default_rng(0))
    venv.close()
    obs, actions = demo.obs.reshape(300, -1), demo.actions.reshape(300, 2)
    assert demo.obs.shape == (150, 2, venv.observation_space.shape[0])
    np.testing.assert_allclose(actions, np.clip(controller.predict(obs)[0], -1, 1), atol=1e-6)
    # The noise moved the cars off the teacher's own path: its states differ from a clean drive.
    clean = BatchedVecEnv(2, route="straight")
    clean.seed(3)
    obs_clean = demonstrations(clean, teacher, TeacherConfig(
        "cruise", steps=300, noise=ActionSpread(0.0, 0.0)), np.random.default_rng(0)).obs
    clean.close()
    assert not np.allclose(demo.obs, obs_clean)


def test_a_finished_demonstration_is_counted():
    venv = BatchedVecEnv(1, route="straight")
    venv.seed(0)
    teacher = make_teacher("cruise", venv.config)
    demo = demonstrations(
        venv, teacher, TeacherConfig("cruise", steps=3000, noise=ActionSpread(0.0, 0.0)),
        np.random.default_rng(0))
    venv.close()
    assert demo.episodes >= 1 and demo.finished == 1.0
    # The episode's end is where its reward carried the success bonus.
    end = int(np.flatnonzero(demo.dones[:, 0])[0])
    assert demo.rewards[end, 0] > demo.rewards[end - 1, 0] + 10


def _ppo(seed: int = 0) -> PPO:
    venv = BatchedVecEnv(1, route="straight")
    return PPO("MlpPolicy", venv, seed=seed, device="cpu", n_steps=64, batch_size=32)


def test_cloning_fits_the_policys_mean_and_sets_its_std():
    model = _ppo()
    rng = np.random.default_rng(1)
    obs = rng.uniform(-1, 1, (2000, model.observation_space.shape[0])).astype(np.float32)
    # A smooth target inside the bounds, as a controller's actions are.
    actions = np.tanh(obs[:, :2] * 0.8 + 0.1).astype(np.float32)
    with torch.no_grad():
        before = model.policy.get_distribution(torch.as_tensor(obs)).distribution.mean
    loss_before = float(torch.mean((before - torch.as_tensor(actions)) ** 2))
    loss = clone(model, obs, actions, TeacherConfig("cruise", epochs=30,
                                                    std=ActionSpread(0.2, 0.04)), seed=0)
    assert loss < 0.01 < loss_before
    np.testing.assert_allclose(model.policy.log_std.exp().detach().numpy(), [0.2, 0.04],
                               rtol=1e-6)


def test_training_with_a_teacher_starts_from_the_clone(tmp_path):
    cfg = TrainConfig(residual=False, teacher="cruise", route="straight", timesteps=64,
                      out=str(tmp_path / "run"), progress_bar=False, eval_freq=10_000,
                      checkpoint_freq=10_000, eval_episodes=1,
                      hyperparams_overrides={"n_steps": 64, "batch_size": 32})
    # A short teaching, so that the test runs in seconds.
    result = train(cfg, force=True, teacher=TeacherConfig("cruise", steps=1000, cars=1,
                                                                     epochs=3))
    taught = json.loads((result.run_dir / TEACHER_FILE).read_text())
    assert taught["result"]["steps"] == 1000 and taught["result"]["episodes"] >= 1
    assert taught["config"]["teacher"] == "cruise" and taught["config"]["noise"]["steer"] == 0.05
    model = PPO.load(result.model_path, device="cpu")
    # 64 RL steps move the std a little from the clone's, nowhere near SB3's initial 1.
    assert np.all(model.policy.log_std.exp().detach().numpy() < 0.5)



def test_cloning_refuses_a_policy_it_cannot_fit():
    from stable_baselines3 import SAC
    model = SAC("MlpPolicy", BatchedVecEnv(1, route="straight"), device="cpu", buffer_size=100)
    obs = np.zeros((4, model.observation_space.shape[0]), dtype=np.float32)
    with pytest.raises(TeacherError, match="SAC: cloning fits an actor-critic"):
        clone(model, obs, np.zeros((4, 2), dtype=np.float32), TeacherConfig("cruise"), 0)


def test_the_config_reads_back_what_the_run_wrote():
    cfg = TeacherConfig("eco", noise=ActionSpread(0.2, 0.01), rehearsal=8)
    assert TeacherConfig.from_dict(json.loads(json.dumps(dataclasses.asdict(cfg)))) == cfg


def test_rehearsal_pulls_the_policy_back_to_the_teacher():
    model = _ppo()
    rng = np.random.default_rng(2)
    obs = rng.uniform(-1, 1, (1000, model.observation_space.shape[0])).astype(np.float32)
    actions = np.full((1000, 2), 0.5, dtype=np.float32)
    rehearsal = TeacherRehearsal(model.policy, obs, actions,
                                 TeacherConfig("cruise", rehearsal=50), seed=0)
    first = rehearsal.step()
    for _ in range(5):
        last = rehearsal.step()
    assert last < 0.1 * first


def test_a_resumed_teacher_run_rehearses_again(tmp_path):
    from agents.training import resume
    cfg = TrainConfig(residual=False, teacher="cruise", route="straight", timesteps=128,
                      out=str(tmp_path / "run"), progress_bar=False, eval_freq=10_000,
                      checkpoint_freq=64, eval_episodes=1,
                      hyperparams_overrides={"n_steps": 64, "batch_size": 32})
    how = TeacherConfig("cruise", steps=600, cars=1, epochs=2, rehearsal=2)
    train(cfg, force=True, teacher=how)
    (tmp_path / "run" / "model.zip").unlink()
    result = resume(tmp_path / "run", timesteps=192)
    assert result.timesteps == 192


def test_the_callback_takes_settings_or_a_config_not_both():
    cb = TeacherCallback("eco", steps=100, noise={"torque": 0.1, "steer": 0.01})
    assert cb.config == TeacherConfig("eco", steps=100, noise=ActionSpread(0.1, 0.01))
    with pytest.raises(TeacherError, match=r"settings \['steps'\] given beside"):
        TeacherCallback(TeacherConfig("eco"), steps=100)
    with pytest.raises(TypeError, match="nonsense"):
        TeacherCallback("eco", nonsense=1)


def test_the_teacher_needs_a_tyrewear_env():
    import gymnasium as gym
    from stable_baselines3.common.vec_env import DummyVecEnv
    with pytest.raises(TeacherError, match="DummyVecEnv: its first env has no TyreWear-v0"):
        training_env_config(DummyVecEnv([lambda: gym.make("CartPole-v1")]))


# -- the plain policy's steering gain -----------------------------------------------------------
def test_the_gain_is_found_below_our_wrappers_and_around_the_zoos_envs():
    gain = SteeringGain(5.0)
    ours = VecNormalize(SteeringGainVecEnv(BatchedVecEnv(1, route="straight"), gain))
    assert steering_gain_of(ours) == gain
    zoo = DummyVecEnv([lambda: SteeringGainWrapper(gym.make(ENV_ID, route="straight"),
                                                   full_range_speed=5.0)])
    assert steering_gain_of(zoo) == gain
    assert steering_gain_of(make_vec_env(1, {"route": "straight"})) is None


def test_a_policy_steering_through_the_gain_is_taught_the_teachers_steering():
    config = make_config(route="country")
    how = TeacherConfig("cruise", steps=400, cars=2, epochs=1, rehearsal=1)
    lessons = {}
    for gain in (None, SteeringGain()):
        venv = BatchedVecEnv(1, route="country")
        model = PPO("MlpPolicy", venv if gain is None else SteeringGainVecEnv(venv, gain),
                    seed=0, device="cpu", n_steps=64, batch_size=32)
        lessons[gain] = teach(model, config, how, seed=0).rehearsal
    plain, geared = lessons[None], lessons[SteeringGain()]
    np.testing.assert_array_equal(plain.x, geared.x)  # the same demonstrations
    np.testing.assert_array_equal(plain.y[:, 0], geared.y[:, 0])
    # Through the gain, the policy's steering target is the teacher's steering action, up to
    # the full action (the gain's reach: beyond it the target is the full action).
    gain = SteeringGain().gain(plain.x.numpy())
    target, want = geared.y[:, 1].numpy(), plain.y[:, 1].numpy()
    inside = np.abs(target) < 1.0
    assert inside.mean() > 0.9
    np.testing.assert_allclose(gain[inside] * target[inside], want[inside], rtol=1e-5, atol=1e-7)
    np.testing.assert_array_equal(target[~inside], np.sign(want[~inside]))
    assert np.all(np.abs(want[~inside]) > gain[~inside])


# -- cloning under VecNormalize (issue 29 item 15) ---------------------------------------------
def _torque_rms(model: PPO, normalizer: VecNormalize, obs: np.ndarray,
                actions: np.ndarray) -> float:
    """RMS error of the policy's mean torque against ``actions`` at raw ``obs``, scaled by
    ``normalizer``'s statistics as they are now."""
    x = torch.as_tensor(normalizer.normalize_obs(obs))
    with torch.no_grad():
        mean = model.policy.get_distribution(x).distribution.mean.numpy()
    return float(np.sqrt(np.mean((mean[:, 0] - actions[:, 0]) ** 2)))


def test_a_clone_under_vecnormalize_stays_close_once_the_statistics_adapt():
    """Fitted on VecNormalize's initial statistics (mean 0, variance 1), the cloned torque's
    RMS error was 0.07 at the start and 0.5 once RL's observations had moved them: the
    statistics now take in the demonstrations before the fit."""
    venv = VecNormalize(BatchedVecEnv(2, route="straight"), norm_obs=True, norm_reward=False)
    model = PPO("MlpPolicy", venv, seed=0, device="cpu", n_steps=64, batch_size=64)
    teach(model, venv.venv.config, TeacherConfig("cruise", steps=2000, cars=2, epochs=20,
                                                 rehearsal=0), seed=0)
    held_out = BatchedVecEnv(2, route="straight")
    held_out.seed(7)
    demo = demonstrations(held_out, make_teacher("cruise", venv.venv.config),
                          TeacherConfig("cruise", steps=1000, cars=2), np.random.default_rng(7))
    obs, actions = demo.obs.reshape(-1, demo.obs.shape[-1]), demo.actions.reshape(-1, 2)
    assert _torque_rms(model, venv, obs, actions) < 0.15
    # The statistics adapt as RL drives the clone (VecNormalize in training mode).
    seen = venv.reset()
    for _ in range(500):
        seen, *_ = venv.step(model.predict(seen, deterministic=True)[0])
    assert _torque_rms(model, venv, obs, actions) < 0.15


def test_the_rehearsal_scales_the_demonstrations_by_the_statistics_of_the_moment():
    venv = VecNormalize(BatchedVecEnv(1, route="straight"), norm_obs=True, norm_reward=False)
    model = PPO("MlpPolicy", venv, seed=0, device="cpu", n_steps=64, batch_size=32)
    rehearsal = teach(model, venv.venv.config, TeacherConfig("cruise", steps=300, cars=1,
                                                             epochs=1, rehearsal=1),
                      seed=0).rehearsal
    np.testing.assert_allclose(rehearsal.x.numpy(), venv.normalize_obs(rehearsal.obs))
    before = rehearsal.x.numpy().copy()
    venv.obs_rms.update(rehearsal.obs * 3.0 + 1.0)  # RL moves the statistics
    np.testing.assert_allclose(rehearsal.x.numpy(), venv.normalize_obs(rehearsal.obs))
    assert not np.allclose(rehearsal.x.numpy(), before)
