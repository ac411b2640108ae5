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


# -- a model's own env settings (issue 29 item 3) ----------------------------------------------
@pytest.fixture(scope="module")
def slip_model(tmp_path_factory):
    """A model trained with ``action_mode=slip control_period=0.2`` (a few steps)."""
    from agents.config import TrainConfig
    from agents.training import train

    out = tmp_path_factory.mktemp("slip") / "run"
    return train(TrainConfig(algo="ppo", route="straight", timesteps=64, n_envs=1,
                             out=str(out), residual=False,
                             env_kwargs={"action_mode": "slip", "control_period": 0.2,
                                         "time_limit": 3.0},
                             checkpoint_freq=64, eval_freq=64, eval_episodes=1,
                             hyperparams_overrides={"n_steps": 64, "batch_size": 64,
                                                    "n_epochs": 1,
                                                    "policy_kwargs": {"net_arch": [4]}},
                             progress_bar=False)).model_path


def test_a_model_is_evaluated_in_the_env_settings_it_was_trained_with(slip_model, tmp_path):
    """It was driven in torque mode at 0.1 s steps, with no warning."""
    from agents.evaluation import evaluate_agents, evaluation_env_kwargs

    agent = load_trained_agent(slip_model)
    trained = {"action_mode": "slip", "control_period": 0.2, "time_limit": 3.0}
    assert agent.env_kwargs.items() >= trained.items()
    # The plain hyperparameters' rolling starts and 3 s stall rule are training's: evaluation
    # draws its own episodes (from rest), the same for every agent.
    assert agent.env_kwargs["stall_grace"] == 3.0 and "randomisation" in agent.env_kwargs
    assert evaluation_env_kwargs({"slip": agent}, {}, "straight") == trained
    assert evaluation_env_kwargs({"slip": agent}, {"randomisation": {}}, "straight") == {
        **trained, "randomisation": {}}
    (ep,) = evaluate_agents({"slip": agent}, route="straight", episodes=1, seed=0)["slip"]
    assert ep.time == pytest.approx(0.2 * len(ep.distance))  # 0.2 s steps
    out = tmp_path / "o"
    assert evaluate_main(["--agents", str(slip_model), "--route", "straight", "--episodes", "1",
                          "--no-gap", "--no-figures", "--out", str(out),
                          "--env-kwargs", "control_period=0.2", "laps=1"]) == 0
    summary = (out / "summary.md").read_text()
    assert "action_mode: slip" in summary and "control_period: 0.2" in summary


@pytest.mark.parametrize(("pairs", "message"), [
    (["control_period=0.1"], "--env-kwargs control_period=0.1 conflicts with model {model}, "
                             "trained with control_period=0.2"),
    (["action_mode=torque"], "--env-kwargs action_mode='torque' conflicts with model "
                             "{model}, trained with action_mode='slip'"),
    (["reward.wear=0.5"], "--env-kwargs reward.wear=0.5 conflicts with model {model}, "
                          "trained with reward.wear={default_wear}"),
])
def test_an_env_kwargs_override_that_conflicts_with_the_models_is_refused(
        slip_model, capsys, tmp_path, pairs, message):
    from tyrewear_gym.envs import RewardWeights

    out = tmp_path / "o"
    _fails(capsys, ["--agents", str(slip_model), "--route", "straight", "--out", str(out),
                    "--env-kwargs", *pairs],
           message.format(model=slip_model, default_wear=RewardWeights().wear),  # the model's
           main=evaluate_main)
    assert not out.exists()


def test_models_of_different_env_settings_are_not_evaluated_side_by_side():
    from agents.evaluation import EnvSettingsConflict, TrainedAgent, evaluation_env_kwargs

    slow = TrainedAgent(None, env_kwargs={"control_period": 0.2}, path="a/model.zip")
    plain = TrainedAgent(None, env_kwargs={}, path="b/model.zip")
    with pytest.raises(EnvSettingsConflict, match=r"model a/model.zip and model b/model.zip "
                       r"were trained with different env settings \(control_period=0.2 "
                       r"against control_period=0.1\)"):
        evaluation_env_kwargs({"a": slow, "b": plain}, {}, "straight")
    # The default given explicitly is the same setting; the threads step nothing differently.
    same = TrainedAgent(None, env_kwargs={"control_period": 0.1, "threads": 2})
    assert evaluation_env_kwargs({"b": plain, "c": same}, {}, "straight") == {}
    assert evaluation_env_kwargs({"a": slow}, {"threads": 1}, "straight") == {
        "control_period": 0.2, "threads": 1}


def test_a_torque_controller_is_refused_in_a_models_slip_env():
    from agents.evaluation import EnvSettingsConflict, TrainedAgent, evaluation_env_kwargs
    from tyrewear_gym.drivers import CruiseController, RandomAgent

    slip = TrainedAgent(None, env_kwargs={"action_mode": "slip"}, path="s/model.zip")
    with pytest.raises(EnvSettingsConflict, match="agent 'cruise' drives torque actions, but "
                       "the evaluation's env has action_mode='slip' \\(from model s/model.zip"):
        evaluation_env_kwargs({"s": slip, "cruise": CruiseController()}, {}, "straight")
    assert evaluation_env_kwargs({"s": slip, "random": RandomAgent(0)}, {}, "straight") == {
        "action_mode": "slip"}


def test_an_angle_steering_controller_is_refused_in_a_models_lane_keeping_env():
    from agents.evaluation import EnvSettingsConflict, TrainedAgent, evaluation_env_kwargs
    from tyrewear_gym.drivers import CruiseController, LaneTarget

    lane = TrainedAgent(None, env_kwargs={"steering_keeps_lane": True}, path="k/model.zip")
    with pytest.raises(EnvSettingsConflict, match="agent 'cruise' steers by road-wheel angle, "
                       r"but the evaluation's env has steering_keeps_lane=True \(from model "
                       "k/model.zip"):
        evaluation_env_kwargs({"k": lane, "cruise": CruiseController()}, {}, "straight")
    kept = CruiseController(steering=LaneTarget())
    assert evaluation_env_kwargs({"k": lane, "cruise": kept}, {}, "straight") == {
        "steering_keeps_lane": True}


# -- evaluate.py --out that cannot be written (issue 29 item 12) -------------------------------
def _no_episode(*args, **kwargs):
    raise AssertionError("an episode ran before --out was checked")


def test_evaluate_refuses_an_out_below_a_file_before_any_episode(capsys, tmp_path,
                                                                 monkeypatch):
    monkeypatch.setattr("agents.evaluation.suite.run_episode", _no_episode)
    afile = tmp_path / "afile"
    afile.write_text("not a folder")
    for out in (afile, afile / "sub"):
        _fails(capsys, ["--route", "straight", "--episodes", "1", "--out", str(out)],
               f"--out {str(out)!r}: ", main=evaluate_main)
    assert afile.read_text() == "not a folder"


def test_evaluate_refuses_a_folder_it_cannot_write_before_any_episode(capsys, tmp_path,
                                                                      monkeypatch):
    """The tests run as root, whom permission bits do not stop: the write probe is made to
    fail as a read-only folder (or mount) makes it fail."""
    import errno
    import os

    def refused(*args, **kwargs):
        raise PermissionError(errno.EACCES, os.strerror(errno.EACCES))

    monkeypatch.setattr("agents.evaluation.suite.run_episode", _no_episode)
    monkeypatch.setattr("tyrewear_gym.outputs.tempfile.mkstemp", refused)
    out = tmp_path / "locked"
    out.mkdir()
    _fails(capsys, ["--route", "straight", "--episodes", "1", "--out", str(out)],
           f"--out {str(out)!r}: {out} cannot be written (Permission denied)",
           main=evaluate_main)
    assert list(out.iterdir()) == []


# -- a policy that drives alone: random roads, the newest ID (issue 25 item 2) -----------------
def test_no_residual_defaults_to_a_road_per_car_on_the_newest_id():
    import tyrewear_gym
    from agents.cli import _train_parser, build_train_config

    def cfg(*flags):
        return build_train_config(_train_parser().parse_args([*flags, "--out", "runs/x"]))

    alone = cfg("--no-residual")
    assert (alone.route, alone.env_id) == ("random", tyrewear_gym.LATEST_ENV_ID)
    assert alone.vec_env == "batched" and alone.eval_freq == alone.checkpoint_freq == 500_000
    assert (cfg().route, cfg().env_id) == ("country", tyrewear_gym.ENV_ID)  # residual: as was
    given = cfg("--no-residual", "--route", "country", "--env-id", "TyreWear-v0")
    assert (given.route, given.env_id) == ("country", "TyreWear-v0")
    # A teacher's demonstrations are driven on one road by an angle-steering driver.
    taught = cfg("--no-residual", "--teacher", "cruise")
    assert (taught.route, taught.env_id) == ("country", tyrewear_gym.ENV_ID)


def test_an_unknown_env_id_is_refused_naming_the_known_ones(capsys):
    from agents.config import TrainConfig

    with pytest.raises(ConfigError, match=r"env_id='TyreWear-v9': expected one of "
                       r"\['TyreWear-v0', "):
        TrainConfig(env_id="TyreWear-v9")
    _fails(capsys, ["--env-id", "TyreWear-v9"], "invalid choice: 'TyreWear-v9'")


def test_a_model_of_the_newest_id_is_evaluated_in_it_beside_the_controllers(tmp_path):
    """Trained as train.py --no-residual trains (a road per car, the newest ID), the model
    carries the ID's settings; cruise and eco are driven beside it steering to the centreline
    the env's lane keeping holds."""
    import tyrewear_gym
    from tyrewear_gym.envs.versions import VERSIONS

    out = tmp_path / "run"
    assert train_main(["--no-residual", "--timesteps", "64", "--n-envs", "2", "--out", str(out),
                       "--checkpoint-freq", "64", "--eval-freq", "64", "--eval-episodes", "1",
                       "--hyperparams", "n_steps=32", "batch_size=64", "n_epochs=1",
                       "policy_kwargs={net_arch: [4]}", "--no-progress-bar"]) == 0
    config = yaml.safe_load((out / "config.yaml").read_text())
    assert config["env_id"] == config["train"]["env_id"] == tyrewear_gym.LATEST_ENV_ID
    assert config["train"]["route"] == "random"
    agent = load_trained_agent(out / "model.zip")
    for key, value in VERSIONS[tyrewear_gym.LATEST_ENV_ID].items():
        if key != "reward":
            assert agent.env_kwargs[key] == value
    assert agent.env_kwargs["reward"]["braking"] == VERSIONS[tyrewear_gym.LATEST_ENV_ID][
        "reward"]["braking"]
    results = tmp_path / "o"
    assert evaluate_main(["--agents", str(out / "model.zip"), "cruise", "eco", "--route",
                          "straight", "--episodes", "1", "--no-gap", "--no-figures",
                          "--out", str(results)]) == 0
    with open(results / "episodes.csv") as f:
        rows = {row["agent"]: row for row in csv.DictReader(f)}
    assert rows["cruise"]["success"] in ("True", "1") and rows["eco"]["success"] in ("True", "1")
