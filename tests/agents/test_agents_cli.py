"""train.py and evaluate.py: bad input fails at once and clearly; evaluate writes its outputs."""

from __future__ import annotations

import csv
import math
import shutil
import zipfile

import numpy as np
import pytest
import yaml

from agents.artefact import CONFIG_ENTRY
from agents.cli import evaluate_main, train_main
from agents.config import ConfigError, parse_key_values
from agents.evaluation import COLUMNS, ModelLoadError, load_trained_agent


def _fails(capsys, argv, message, main=train_main):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert message in err, err


@pytest.mark.parametrize(("argv", "message"), [
    (["--algo", "dqn"], "invalid choice: 'dqn'"),
    (["--route", "moon"], "invalid choice: 'moon'"),
    (["--timesteps", "ten"], "invalid int value"),
    (["--n-envs", "0"], "n_envs=0"),
    (["--env-kwargs", "reward={wear: -1}"], "RewardWeights.wear"),
    (["--env-kwargs", "no_such_arg=1"], "no_such_arg"),
    (["--env-kwargs", "reward"], "expected key=value"),
    (["--hyperparams", "learning_rat=1e-3"], "learning_rat"),
    (["--config", "missing.yml"], "no such file"),
    (["--resume", "nowhere"], "not a run directory"),
])
def test_bad_flags_fail_before_training(capsys, tmp_path, argv, message):
    out = tmp_path / "run"
    _fails(capsys, [*argv, "--out", str(out)], message)
    assert not out.exists()  # nothing was started


def test_existing_output_folder_needs_resume_or_force(capsys, tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    (out / "config.yaml").write_text("{}")
    (out / "model.zip").write_text("an earlier run")
    _fails(capsys, ["--out", str(out)], "--force")
    (out / "checkpoints").mkdir()
    (out / "checkpoints" / "rl_model_64_steps.zip").write_text("a checkpoint")
    _fails(capsys, ["--out", str(out)], "--resume")
    assert (out / "model.zip").read_text() == "an earlier run"


def test_config_file_and_flags(tmp_path, capsys):
    cfg = tmp_path / "c.yml"
    cfg.write_text(yaml.safe_dump({"algo": "sac", "bogus": 1}))
    _fails(capsys, ["--config", str(cfg), "--out", str(tmp_path / "r")], "bogus")


def test_key_values_nest_and_never_evaluate():
    got = parse_key_values(["reward={wear: 1.0}", "reward.time=2", "initial_speed=10",
                            "route_name=__import__('os')"])
    assert got == {"reward": {"wear": 1.0, "time": 2}, "initial_speed": 10,
                   "route_name": "__import__('os')"}
    with pytest.raises(ConfigError):
        parse_key_values(["a=[1, 2"])


def test_evaluate_writes_table_and_figures(tmp_path, capsys):
    out = tmp_path / "results"
    profile = tmp_path / "profile.csv"
    profile.write_text("distance_m,speed_mps\n0,15\n1000,15\n")
    assert evaluate_main(["--agents", "cruise", "eco", "random", "--route", "straight",
                          "--episodes", "2", "--seed", "3", "--out", str(out),
                          "--env-kwargs", "time_limit=80",  # the random agent's episodes
                          "--profile", str(profile)]) == 0
    printed = capsys.readouterr().out
    assert "| cruise |" in printed
    for name in ("summary.csv", "summary.md", "traces.png", "wear_vs_time.png"):
        assert (out / name).is_file(), name
    with open(out / "summary.csv") as f:
        rows = list(csv.DictReader(f))
    assert [r["agent"] for r in rows] == ["cruise", "eco", "random", "profile"]
    for col, _ in COLUMNS:
        assert f"{col}_mean" in rows[0] and f"{col}_std" in rows[0]
    cruise = rows[0]
    assert float(cruise["success_rate_mean"]) == 1.0
    # Every column holds a measured number for a car that finished, and they agree: its mean
    # speed times its trip time is the 1000 m of the straight (to the last step's overshoot).
    for col, _ in COLUMNS:
        assert math.isfinite(float(cruise[f"{col}_mean"])), col
    assert float(cruise["mean_speed_mean"]) * float(cruise["trip_time_mean"]) == \
        pytest.approx(1000.0, rel=0.01)
    assert float(cruise["tyre_life_mean"]) > 0 and float(cruise["energy_mean"]) > 0
    assert np.isclose(sum(float(cruise[f"wear_per_km_{t}_mean"]) for t in "FL FR RL RR".split()),
                      float(cruise["wear_per_km_mean"]))


def test_evaluate_names_a_missing_or_corrupt_model(tmp_path, capsys):
    missing = tmp_path / "none" / "model.zip"
    _fails(capsys, ["--agents", str(missing), "--out", str(tmp_path / "o")], str(missing),
           main=evaluate_main)
    corrupt = tmp_path / "model.zip"
    corrupt.write_text("not a zip")
    _fails(capsys, ["--agents", str(corrupt), "--out", str(tmp_path / "o")], str(corrupt),
           main=evaluate_main)


def test_model_of_another_layout_is_refused(tmp_path):
    """A run whose config lists other observation names: the error names the file."""
    from agents.config import TrainConfig
    from agents.training import train

    run = train(TrainConfig(algo="ppo", route="straight", timesteps=64, n_envs=1,
                            out=str(tmp_path / "run"), env_kwargs={"time_limit": 3.0},
                            checkpoint_freq=64, eval_freq=64, eval_episodes=1,
                            hyperparams_overrides={"n_steps": 64, "batch_size": 64,
                                                   "n_epochs": 1,
                                                   "policy_kwargs": {"net_arch": [4]}},
                            progress_bar=False)).run_dir
    other = tmp_path / "other"
    shutil.copytree(run, other)
    # The config the model carries (agents.artefact) is the one evaluation reads.
    with zipfile.ZipFile(run / "model.zip") as src, \
            zipfile.ZipFile(other / "model.zip", "w") as dst:
        for name in src.namelist():
            data = src.read(name)
            if name == CONFIG_ENTRY:
                config = yaml.safe_load(data)
                config["observation"]["names"] = ["speed", "something_else"]
                data = yaml.safe_dump(config)
            dst.writestr(name, data)
    with pytest.raises(ModelLoadError, match=f"observation layout .*{CONFIG_ENTRY}"):
        load_trained_agent(other / "model.zip")
    assert load_trained_agent(run / "model.zip").path == run / "model.zip"
