"""``train.py --no-residual``: a policy that drives alone, on SB3's PPO defaults."""

from __future__ import annotations

import pytest

from agents.cli import _train_parser, build_train_config
from agents.config import (
    HYPERPARAMS_DIR,
    PLAIN_SUFFIX,
    ConfigError,
    TrainConfig,
    load_hyperparams,
    merged,
    parse_hyperparams,
    run_env_kwargs,
)
from tyrewear_gym.envs import make_config


def test_no_residual_reads_the_plain_file_and_keeps_sb3s_defaults():
    hp = TrainConfig(residual=False).hyperparams()
    assert hp.residual is None
    # Every PPO setting at stable-baselines3's default: nothing passed to the constructor.
    assert hp.algo_kwargs == {} and hp.policy_kwargs == {}
    assert hp.normalize is not None and not hp.normalize.norm_obs and hp.normalize.norm_reward
    # Training starts rolling; the payload stays the default env's.
    rnd = hp.env_kwargs["randomisation"]
    assert rnd["initial_speed"] == [0.0, 25.0] and rnd["payload"] == [0.0, 300.0]
    assert rnd["standing_starts"] == 0.5
    # The stall rule applies sooner in training than in the default env, evaluation's.
    assert make_config(**hp.env_kwargs).stall_grace < make_config().stall_grace


def test_the_default_run_is_residual():
    assert TrainConfig().hyperparams().residual is not None


def test_no_residual_without_a_plain_file_names_those_there_are():
    plain = sorted(p.stem.removesuffix(PLAIN_SUFFIX)
                   for p in HYPERPARAMS_DIR.glob(f"*{PLAIN_SUFFIX}.yml"))
    assert "ppo" in plain and "sac" not in plain
    with pytest.raises(ConfigError, match=r"algo='sac'.*plain hyperparameters exist for ppo"):
        TrainConfig(algo="sac", residual=False).hyperparams()


def test_no_residual_refuses_a_file_that_wraps_a_controller():
    ppo = HYPERPARAMS_DIR / "ppo.yml"
    with pytest.raises(ConfigError, match="--no-residual: .*env_wrapper"):
        TrainConfig(residual=False, hyperparams_file=str(ppo)).hyperparams()


@pytest.mark.parametrize("value", ["yes", 1, None])
def test_residual_must_be_a_bool(value):
    with pytest.raises(ConfigError, match=f"residual={value!r}: expected true or false"):
        TrainConfig(residual=value)


def test_the_flag_sets_it():
    args = _train_parser().parse_args(["--no-residual", "--out", "runs/x"])
    assert build_train_config(args).residual is False
    args = _train_parser().parse_args(["--out", "runs/x"])
    assert build_train_config(args).residual is True


# --- env_kwargs in a hyperparameter file, as the zoo reads them ------------------------------
def test_env_kwargs_are_merged_under_the_runs_own():
    cfg = TrainConfig(residual=False, env_kwargs={"randomisation": {"payload": [0.0, 100.0]},
                                                  "reward": {"wear": 0.05}})
    kwargs = run_env_kwargs(cfg, cfg.hyperparams())
    assert kwargs["randomisation"] == {"payload": [0.0, 100.0], "initial_speed": [0.0, 25.0],
                                       "standing_starts": 0.5}
    assert kwargs["reward"] == {"wear": 0.05}


def test_merged_merges_nested_mappings_and_replaces_the_rest():
    assert merged({"a": {"x": 1, "y": 2}, "b": 1}, {"a": {"y": 3}, "b": [2]}) == \
        {"a": {"x": 1, "y": 3}, "b": [2]}


@pytest.mark.parametrize("env_kwargs, message", [
    ({"route": "city"}, "the route is the run's"),
    ([1, 2], "expected a mapping"),
    ({"stall_speed": -1.0}, "stall_speed=-1.0"),
    ({"randomisation": {"initial_speed": [30.0, 10.0]}}, "initial_speed"),
    ({"verge": 1.0}, "unknown keyword argument"),
])
def test_bad_env_kwargs_in_a_file_are_refused_by_name(env_kwargs, message):
    entry = {"n_envs": 1, "n_timesteps": 10, "env_kwargs": env_kwargs}
    with pytest.raises(ConfigError, match=message):
        parse_hyperparams("ppo", entry, source="f.yml")


def test_env_kwargs_round_trip():
    hp = load_hyperparams("ppo", HYPERPARAMS_DIR / "ppo_plain.yml")
    assert parse_hyperparams("ppo", hp.to_yaml_dict()) == hp
