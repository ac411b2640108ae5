"""Bad input to training and evaluation (issue 11, items 3 and 8-10): each test failed before
its fix. Command-line flags are kept as property tests: every bad value ends the program with
status 2 and one line, before anything is written."""

from __future__ import annotations

import shutil
import zipfile

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from stable_baselines3 import PPO

from agents.artefact import CONFIG_ENTRY, VECNORMALIZE_ENTRY, model_timesteps, read_embedded
from agents.cli import evaluate_main, train_main
from agents.config import TrainConfig
from agents.evaluation import ModelLoadError, evaluate_agents, load_trained_agent, summarise
from agents.training import checkpoints, train

STEPS = 128
TINY = {"n_steps": 64, "batch_size": 64, "n_epochs": 1, "policy_kwargs": {"net_arch": [4]}}
ENV = {"time_limit": 3.0}


@pytest.fixture(scope="module")
def finished_run(tmp_path_factory):
    """A finished PPO run with the default (residual, normalised) hyperparameters."""
    out = tmp_path_factory.mktemp("runs") / "ppo"
    train(TrainConfig(algo="ppo", route="straight", timesteps=STEPS, n_envs=1, seed=2,
                      out=str(out), env_kwargs=ENV, checkpoint_freq=64, eval_freq=64,
                      eval_episodes=1, hyperparams_overrides=TINY, progress_bar=False))
    return out


# --- 3. a model carries what evaluation needs -------------------------------------------------
def test_every_saved_model_carries_its_config_and_statistics(finished_run):
    for path in [finished_run / "model.zip", finished_run / "best_model.zip",
                 *(p for _, p in checkpoints(finished_run))]:
        embedded = read_embedded(path)
        assert embedded.config is not None and embedded.vecnormalize is not None, path
        PPO.load(path, device="cpu")  # SB3's loader ignores the extra entries
    assert model_timesteps(finished_run / "model.zip") == STEPS


def test_a_moved_model_drives_as_in_its_folder(finished_run, tmp_path):
    alone = tmp_path / "elsewhere" / "model.zip"
    alone.parent.mkdir()
    shutil.copy(finished_run / "model.zip", alone)
    moved, home = load_trained_agent(alone), load_trained_agent(finished_run / "model.zip")
    assert moved.obs_rms is not None and moved.hyperparams == home.hyperparams
    assert moved.hyperparams.residual is not None
    runs = evaluate_agents({"moved": moved, "home": home}, route="straight", episodes=1, seed=3,
                           env_kwargs=ENV)
    np.testing.assert_array_equal(runs["moved"][0].speed, runs["home"][0].speed)
    assert summarise(runs)[0].mean["mean_speed"] > 1.0  # it drove (it crawled at 0.02 m/s)


def test_a_model_without_its_config_is_refused_by_name(finished_run, tmp_path):
    bare = tmp_path / "bare.zip"
    with zipfile.ZipFile(finished_run / "model.zip") as src, zipfile.ZipFile(bare, "w") as dst:
        for name in src.namelist():
            if not name.startswith("tyrewear/"):
                dst.writestr(name, src.read(name))
    with pytest.raises(ModelLoadError, match=f"{bare}.*{CONFIG_ENTRY}"):
        load_trained_agent(bare)


def test_a_model_without_its_statistics_is_refused_by_name(finished_run, tmp_path):
    partial = tmp_path / "partial.zip"
    with zipfile.ZipFile(finished_run / "model.zip") as src, zipfile.ZipFile(partial, "w") as dst:
        for name in src.namelist():
            if name != VECNORMALIZE_ENTRY:
                dst.writestr(name, src.read(name))
    with pytest.raises(ModelLoadError, match=VECNORMALIZE_ENTRY):
        load_trained_agent(partial)


# --- 8. bad hyperparameters refused before anything is written --------------------------------
@pytest.mark.parametrize(("override", "message"), [
    ("n_steps=0", "n_steps=0"), ("batch_size=-1", "batch_size=-1"),
    ("learning_rate=abc", "abc"), ("gamma=1.5", "gamma=1.5"), ("n_epochs=true", "n_epochs"),
])
def test_bad_hyperparameters_write_nothing(one_line_error, tmp_path, override, message):
    out = tmp_path / "run"
    one_line_error(train_main, ["--route", "straight", "--out", str(out),
                                         "--hyperparams", override], message)
    assert not out.exists()


def test_a_folder_without_checkpoints_does_not_suggest_resume(one_line_error, tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    (out / "config.yaml").write_text("{}")
    err = one_line_error(train_main, ["--out", str(out)], "--force")
    assert "--resume" not in err


# --- 9. --resume ------------------------------------------------------------------------------
@pytest.mark.parametrize(("flags", "message"), [
    (["--timesteps", "-5"], "--timesteps -5"), (["--algo", "sac"], "--algo sac"),
    (["--env-kwargs", "bogus=1"], "--env-kwargs bogus=1"),
    (["--env-kwargs", "time_limit=4"], "--env-kwargs time_limit=4"),
    (["--hyperparams", "n_epochs=3"], "--hyperparams"), (["--force"], "--force"),
    (["--seed", "9"], "--seed 9"), (["--teacher", "eco"], "--teacher eco differs"),
])
def test_resume_refuses_conflicting_flags(one_line_error, finished_run, flags, message):
    before = (finished_run / "model.zip").read_bytes()
    one_line_error(train_main, ["--resume", str(finished_run), *flags], message)
    assert (finished_run / "model.zip").read_bytes() == before


def test_resume_of_a_finished_run_keeps_its_model(one_line_error, finished_run):
    before = (finished_run / "model.zip").read_bytes()
    one_line_error(train_main, ["--resume", str(finished_run), "--algo", "ppo",
                                         "--env-kwargs", "time_limit=3.0"], "finished")
    one_line_error(train_main, ["--resume", str(finished_run), "--timesteps",
                                         str(STEPS)], f"holds {STEPS} steps")
    assert (finished_run / "model.zip").read_bytes() == before


# --- 10. one line, no traceback ---------------------------------------------------------------
def test_train_out_is_a_file(one_line_error, tmp_path):
    existing = tmp_path / "file"
    existing.write_text("x")
    one_line_error(train_main, ["--out", str(existing)], "not a folder")
    one_line_error(train_main, ["--out", str(existing / "sub")], "is a file")
    assert existing.read_text() == "x"


@pytest.mark.parametrize(("argv", "message"), [
    (["--env-kwargs", "foo=1"], "foo"), (["--env-kwargs", "route=city"], "--route"),
    (["--env-kwargs", "time_limit=abc"], "time_limit='abc'"), (["--seed", "-1"], "--seed -1"),
])
def test_evaluate_bad_flags(one_line_error, tmp_path, argv, message):
    out = tmp_path / "results"
    one_line_error(evaluate_main, ["--agents", "cruise", "--out", str(out), *argv],
                    message)
    assert not out.exists()


def test_evaluate_out_is_a_file(one_line_error, tmp_path):
    existing = tmp_path / "file"
    existing.write_text("x")
    one_line_error(evaluate_main, ["--agents", "cruise", "--out", str(existing)],
                    "not a folder")


_TRAIN_INT_FLAGS = {"--timesteps": 1, "--n-envs": 1, "--seed": 0, "--checkpoint-freq": 1,
                    "--eval-freq": 1, "--eval-episodes": 1}


@settings(max_examples=40, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.sampled_from(sorted(_TRAIN_INT_FLAGS)), st.data())
def test_any_bad_integer_flag_fails_in_one_line(one_line_error, tmp_path, flag, data):
    value = data.draw(st.integers(-10**12, _TRAIN_INT_FLAGS[flag] - 1))
    out = tmp_path / f"run{abs(value)}"
    one_line_error(train_main, [flag, str(value), "--out", str(out)], str(value))
    assert not out.exists()


@settings(max_examples=20, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.sampled_from(["n_steps", "batch_size", "n_epochs"]),
       st.one_of(st.integers(-10**6, 0), st.just("x"), st.just("1.5"), st.just("[1]")))
def test_any_bad_count_hyperparameter_fails_in_one_line(one_line_error, tmp_path, key, value):
    out = tmp_path / "run"
    one_line_error(train_main, ["--route", "straight", "--out", str(out),
                                         "--hyperparams", f"{key}={value}"], key)
    assert not out.exists()
