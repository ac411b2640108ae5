"""train.py's run folder (issue 29, items 1 and 9): --force replaces only a run folder that
train.py wrote, removing only its own entries, and everything that can refuse a run does so
before the folder is touched."""

from __future__ import annotations

from pathlib import Path

import pytest

from agents.cli import train_main
from agents.config import ConfigError
from agents.training import CONFIG_FILE, RUN_ENTRIES, check_run_dir, prepare_run_dir


def _fake_run(path: Path) -> Path:
    path.mkdir(parents=True)
    (path / CONFIG_FILE).write_text("{}")
    (path / "model.zip").write_text("an earlier model")
    (path / "checkpoints").mkdir()
    (path / "checkpoints" / "rl_model_64_steps.zip").write_text("a checkpoint")
    return path


def test_an_empty_out_with_force_deletes_nothing(one_line_error, tmp_path, monkeypatch):
    """The reported data loss: ``--out '' --force`` in a folder of the user's emptied it."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "notes.txt").write_text("x")
    one_line_error(train_main, ["--out", "", "--force", "--timesteps", "64"],
                    "out='': expected the path of a run folder")
    assert (tmp_path / "notes.txt").read_text() == "x"


@pytest.mark.parametrize("out", [".", "./", "sub/.."])
def test_force_never_replaces_the_current_folder(one_line_error, tmp_path, monkeypatch, out):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "sub").mkdir()
    (tmp_path / "notes.txt").write_text("x")
    one_line_error(train_main, ["--out", out, "--force", "--timesteps", "64"],
                    "--force replaces only a run folder of this project")
    assert (tmp_path / "notes.txt").read_text() == "x"


def test_force_refuses_a_folder_that_is_not_a_run(one_line_error, tmp_path):
    folder = tmp_path / "photos"
    folder.mkdir()
    (folder / "a.jpg").write_text("a photo")
    err = one_line_error(train_main, ["--out", str(folder), "--force", "--timesteps", "64"],
                          f"has no {CONFIG_FILE}")
    assert "choose another --out" in err
    assert (folder / "a.jpg").read_text() == "a photo"


def test_without_force_a_foreign_folder_is_not_offered_force(one_line_error, tmp_path):
    folder = tmp_path / "photos"
    folder.mkdir()
    (folder / "a.jpg").write_text("a photo")
    err = one_line_error(train_main, ["--out", str(folder), "--timesteps", "64"],
                          "not a run folder of this project")
    assert "--force" not in err


def test_force_refuses_a_run_folder_holding_the_users_files(one_line_error, tmp_path):
    run = _fake_run(tmp_path / "run")
    (run / "notes.txt").write_text("mine")
    one_line_error(train_main, ["--out", str(run), "--force", "--timesteps", "64"],
                    "did not write (notes.txt)")
    assert (run / "notes.txt").read_text() == "mine"
    assert (run / "model.zip").read_text() == "an earlier model"


def test_force_removes_the_runs_own_entries_and_keeps_the_folder(tmp_path):
    run = _fake_run(tmp_path / "run")
    assert prepare_run_dir(run, force=True) == run
    assert run.is_dir() and list(run.iterdir()) == []


def test_a_run_folder_without_force_is_offered_resume_and_force(tmp_path):
    run = _fake_run(tmp_path / "run")
    with pytest.raises(ConfigError, match=r"pass --resume .* or --force to replace it"):
        check_run_dir(run, force=False)


def test_every_entry_a_run_writes_is_declared(tmp_path):
    """What ``--force`` may remove is exactly what a run writes: a run folder of a real
    (tiny) run holds nothing outside :data:`RUN_ENTRIES`, so a later ``--force`` is never
    refused over the project's own files."""
    out = tmp_path / "run"
    train_main(["--route", "straight", "--timesteps", "64", "--out", str(out),
                "--no-progress-bar", "--checkpoint-freq", "32", "--eval-freq", "32",
                "--eval-episodes", "1", "--no-residual", "--teacher", "cruise",
                "--hyperparams", "n_steps=32", "batch_size=32", "n_epochs=1",
                "--env-kwargs", "time_limit=2"])
    assert {p.name for p in out.iterdir()} <= set(RUN_ENTRIES)
    check_run_dir(out, force=True)


@pytest.mark.parametrize(("env_kwargs", "teacher", "route", "message"), [
    (["action_mode=slip"], "cruise", "straight", "the teachers drive torque actions only"),
    (["reward.wear=0"], "optimum", "straight", "wear must be priced"),
    (["laps=2"], "optimum", "oval", "laps=2: the optimiser plans one lap"),
])
def test_a_teacher_that_cannot_drive_is_refused_before_the_folder(
        one_line_error, tmp_path, env_kwargs, teacher, route, message):
    out = tmp_path / "run"
    one_line_error(train_main, ["--no-residual", "--teacher", teacher, "--route", route,
                             "--out", str(out), "--env-kwargs", *env_kwargs], message)
    assert not out.exists()
