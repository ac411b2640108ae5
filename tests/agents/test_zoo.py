"""rl-baselines3-zoo reads agents/hyperparams/*.yml unchanged, and agrees with agents.config.

The zoo is a real client (the dev extra installs it): its ExperimentManager reads every file
and builds the model, with the residual wrapper and the callback the files name; a tiny
``rl_zoo3.train`` run is loaded again by ``rl_zoo3.enjoy``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3 import PPO

import tyrewear_gym
from agents.config import ALGORITHMS, HYPERPARAMS_DIR, algo_arguments, load_hyperparams
from agents.training import TyreMetricsCallback
from agents.wrappers import ResidualWrapper

rl_zoo3 = pytest.importorskip("rl_zoo3", reason="rl-baselines3-zoo: pip install -e '.[zoo]'")
from rl_zoo3.exp_manager import ExperimentManager  # noqa: E402

ENV_ID = tyrewear_gym.ENV_ID
#: Progress points at which schedules are compared (start, middle).
_PROGRESS = (1.0, 0.5)


def _comparable(value):
    """Schedules by their values, action noise by type and sigma, arrays as lists."""
    if hasattr(value, "_sigma"):
        return (type(value).__name__, np.asarray(value._sigma).tolist())
    if callable(value) and not isinstance(value, type):
        return ("schedule", tuple(float(value(p)) for p in _PROGRESS))
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value)
    if isinstance(value, dict):
        return {k: _comparable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return type(value)(_comparable(v) for v in value)
    return value


def _constant(value):
    """Our float hyperparameters where the zoo makes a constant schedule."""
    return ("schedule", tuple(float(value) for _ in _PROGRESS))


def _manager(algo: str, folder: Path) -> ExperimentManager:
    return ExperimentManager(argparse.Namespace(), algo, ENV_ID, str(folder), seed=0,
                             eval_freq=-1, verbose=0, device="cpu",
                             config=str(HYPERPARAMS_DIR / f"{algo}.yml"))


@pytest.mark.parametrize("algo", sorted(ALGORITHMS))
def test_zoo_and_our_parser_agree(algo, tmp_path):
    exp = _manager(algo, tmp_path)
    setup = exp.setup_experiment()  # the zoo's whole path: envs, wrappers, callbacks, model
    assert setup is not None
    model, _ = setup
    # The algorithms add to the policy_kwargs they are given (A2C its optimizer): compare
    # what the zoo makes of the file before a model sees it.
    fresh = _manager(algo, tmp_path / "fresh")
    read, saved = fresh.read_hyperparameters()
    zoo, *_ = fresh._preprocess_hyperparams(read)
    zoo = fresh._preprocess_action_noise(zoo, saved, model.get_env())
    hp = load_hyperparams(algo)
    ours = algo_arguments(hp)

    assert exp.n_envs == hp.n_envs == model.n_envs
    assert exp.n_timesteps == hp.n_timesteps
    assert exp.normalize is (hp.normalize is not None)
    if hp.normalize is not None:
        for key in ("norm_obs", "norm_reward"):
            assert exp.normalize_kwargs.get(key, True) == getattr(hp.normalize, key)
    assert zoo.pop("policy") == hp.policy
    # The residual wrapper the YAML names, with the same settings, in the zoo's envs too.
    wrapped = exp.env_wrapper(gym.make(ENV_ID))
    assert isinstance(wrapped, ResidualWrapper) and wrapped.residual == hp.residual
    wrapped.close()
    assert [type(cb) for cb in exp.callbacks] == [TyreMetricsCallback] * len(hp.callbacks)
    for key in ("learning_rate", "clip_range", "clip_range_vf"):
        if key in ours and not callable(ours[key]):
            ours[key] = _constant(ours[key])
    assert _comparable(zoo) == _comparable(ours)
    # The policy the zoo built is the one the file describes.
    for key, value in ours.get("policy_kwargs", {}).items():
        assert model.policy_kwargs[key] == value, key
    model.get_env().close()


def test_the_zoo_steers_the_plain_policy_through_its_gain(tmp_path):
    from agents.config import TrainConfig
    from agents.wrappers import SteeringGainWrapper

    exp = ExperimentManager(argparse.Namespace(), "ppo", ENV_ID, str(tmp_path), seed=0,
                            eval_freq=-1, verbose=0, device="cpu",
                            config=str(HYPERPARAMS_DIR / "ppo_plain.yml"))
    _, env_wrapper, *_ = exp._preprocess_hyperparams(exp.read_hyperparameters()[0])
    wrapped = env_wrapper(gym.make(ENV_ID))
    assert isinstance(wrapped, SteeringGainWrapper)
    assert wrapped.steering == TrainConfig(residual=False).hyperparams().steering is not None
    wrapped.close()


def _run(args: list[str], cwd: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    return subprocess.run([sys.executable, "-m", *args], cwd=cwd, env=env, capture_output=True,
                          text=True, timeout=900)


def test_zoo_train_then_enjoy_round_trip(tmp_path):
    """The README's commands, with the file unchanged and a tiny budget on the command line."""
    conf = str(HYPERPARAMS_DIR / "ppo.yml")
    common = ["--algo", "ppo", "--env", ENV_ID, "--gym-packages", "tyrewear_gym", "-f", "logs"]
    train = _run(["rl_zoo3.train", *common, "--conf-file", conf, "-n", "256",
                  "--eval-freq", "-1", "--seed", "0",
                  "--hyperparams", "n_envs:2", "n_steps:64", "batch_size:64", "n_epochs:1"],
                 tmp_path)
    assert train.returncode == 0, train.stdout[-3000:] + train.stderr[-3000:]
    run = tmp_path / "logs" / "ppo" / f"{ENV_ID}_1"
    assert (run / f"{ENV_ID}.zip").is_file()
    assert (run / ENV_ID / "vecnormalize.pkl").is_file(), "normalisation statistics not saved"
    enjoy = _run(["rl_zoo3.enjoy", *common, "--exp-id", "1", "-n", "200", "--no-render",
                  "--deterministic"], tmp_path)
    assert enjoy.returncode == 0, enjoy.stdout[-3000:] + enjoy.stderr[-3000:]
    assert "Loading running average" in enjoy.stdout, "enjoy did not load the normalisation"


def test_zoo_trains_a_policy_cloned_from_a_teacher(tmp_path):
    """The README's zoo command for ``--teacher``: the callback from the command line."""
    conf = str(HYPERPARAMS_DIR / "ppo_plain.yml")
    teacher = ("callback:[{'agents.teacher.TeacherCallback': {'teacher': 'cruise', "
               "'steps': 500, 'cars': 1, 'epochs': 2, 'record': 'teacher.json'}}]")
    train = _run(["rl_zoo3.train", "--algo", "ppo", "--env", ENV_ID, "--gym-packages",
                  "tyrewear_gym", "-f", "logs", "--conf-file", conf, "-n", "256",
                  "--eval-freq", "-1", "--seed", "0", "--hyperparams", "n_steps:128",
                  "batch_size:64", "n_epochs:1", teacher], tmp_path)
    assert train.returncode == 0, train.stdout[-3000:] + train.stderr[-3000:]
    record = json.loads((tmp_path / "teacher.json").read_text())
    assert record["config"]["teacher"] == "cruise" and record["result"]["steps"] == 500
    model = PPO.load(tmp_path / "logs" / "ppo" / f"{ENV_ID}_1" / f"{ENV_ID}.zip", device="cpu")
    # Cloned with std (0.3, 0.05) and trained 256 steps: nowhere near SB3's initial std of 1.
    assert np.all(model.policy.log_std.exp().detach().numpy() < 0.5)


def test_zoo_trains_and_enjoys_the_newest_id_at_sb3s_defaults(tmp_path):
    """The newest ID's entry of zoo_ppo.yml: SB3's PPO at its defaults, nothing from agents/
    (the README's command, with a tiny budget on the command line)."""
    latest = tyrewear_gym.LATEST_ENV_ID
    entry = load_hyperparams("ppo", HYPERPARAMS_DIR / "zoo_ppo.yml", env_id=latest)
    assert entry.to_zoo_dict().get("env_wrapper") is None
    assert entry.algo_kwargs == {} and entry.policy_kwargs == {}
    common = ["--algo", "ppo", "--env", latest, "--gym-packages", "tyrewear_gym", "-f", "logs"]
    train = _run(["rl_zoo3.train", *common, "--conf-file",
                  str(HYPERPARAMS_DIR / "zoo_ppo.yml"), "-n", "256", "--eval-freq", "-1",
                  "--seed", "0", "--hyperparams", "n_steps:128", "batch_size:64",
                  "n_epochs:1"], tmp_path)
    assert train.returncode == 0, train.stdout[-3000:] + train.stderr[-3000:]
    enjoy = _run(["rl_zoo3.enjoy", *common, "--exp-id", "1", "-n", "100", "--no-render",
                  "--deterministic"], tmp_path)
    assert enjoy.returncode == 0, enjoy.stdout[-3000:] + enjoy.stderr[-3000:]
