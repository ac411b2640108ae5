"""sweep.py's bad input: everything that can be checked is refused before Ray starts, in one
line that names the bad value and what was expected, and leaves no folder behind.

No test here starts Ray: :func:`_no_ray` makes starting it a test failure, so a check that
lets a bad sweep through fails at once instead of running trials.
"""

from __future__ import annotations

import os
import socket
import types
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from agents.config import ConfigError
from agents.sweep.space import DISTRIBUTIONS, dump_sweep, load_sweep, parse_sweep

pytest.importorskip("ray", reason="Ray Tune: pip install -e '.[ray]'")

from _sweep_spec import TINY  # noqa: E402

from agents.sweep import cli, runner  # noqa: E402 (after the skip: they need Ray at run time)

#: Hypothesis settings of the spec properties: each example parses a sweep (a few ms per
#: checked combination), no deadline (a loaded machine is slower, not wrong).
PROPERTY = settings(max_examples=40, deadline=None,
                    suppress_health_check=[HealthCheck.function_scoped_fixture])


@pytest.fixture(autouse=True)
def _no_ray(monkeypatch):
    def refuse(*args, **kwargs):
        raise AssertionError("Ray was started: the bad input passed the checks")
    monkeypatch.setattr(runner, "_init_ray", refuse)


def _write(path: Path, entry: object) -> Path:
    path.write_text(yaml.safe_dump({"TyreWear-v0": entry}))
    return path


def _refused(capsys, argv: list[str]) -> str:
    """sweep.py's one-line error for ``argv`` (it exits 2 through parser.error)."""
    with pytest.raises(SystemExit) as exc:
        cli.sweep_main(argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert "Traceback" not in "\n".join(err)
    # argparse's usage, then the error in one line.
    assert err[0].startswith("usage:") and err[-1].startswith("sweep.py: error: "), err
    assert not any(line.startswith("sweep.py") for line in err[:-1]), err
    return err[-1]


# ---------------------------------------------------------------------------------------------
# Sweep specs: a bad value of any searched key is refused before Ray starts (item 8)
# ---------------------------------------------------------------------------------------------
#: Searched keys and values that train.py refuses (or SB3 would, seconds into every trial).
BAD_VALUES = {
    "hyperparams.gamma": st.one_of(st.floats(1.0, 10.0, exclude_min=True),
                                   st.floats(-1.0, 0.0)),
    "hyperparams.gae_lambda": st.floats(1.0, 5.0, exclude_min=True),
    "hyperparams.learning_rate": st.floats(-1.0, 0.0),
    "hyperparams.n_steps": st.integers(-64, 0),
    "hyperparams.batch_size": st.integers(-64, 0),
    "hyperparams.n_epochs": st.integers(-5, 0),
    "seed": st.integers(-100, -1),
    "timesteps": st.integers(-1000, 0),
    "n_envs": st.integers(-4, 0),
    "algo": st.sampled_from(["ppo2", "dqn", "PPO"]),
    "env_kwargs.reward.wear": st.floats(-10.0, -1e-3),
    "env_kwargs.time_limit": st.floats(-10.0, 0.0),
}
GOOD_VALUES = {
    "hyperparams.gamma": [0.9, 0.99], "hyperparams.gae_lambda": [0.9, 0.95],
    "hyperparams.learning_rate": [1e-4, 3e-4], "hyperparams.n_steps": [32, 64],
    "hyperparams.batch_size": [32, 64], "hyperparams.n_epochs": [1, 2], "seed": [0, 1],
    "timesteps": [128, 256], "n_envs": [1, 2], "algo": ["ppo"],
    "env_kwargs.reward.wear": [0.01, 0.03], "env_kwargs.time_limit": [5.0, 10.0],
}


@st.composite
def bad_spaces(draw):
    """A sweep's space with one bad value of one key, among good values, in a grid or a
    choice, beside another searched key."""
    key = draw(st.sampled_from(sorted(BAD_VALUES)))
    bad = draw(BAD_VALUES[key])
    values = list(draw(st.lists(st.sampled_from(GOOD_VALUES[key]), max_size=2)))
    values.insert(draw(st.integers(0, len(values))), bad)
    kind = draw(st.sampled_from(["grid", "choice"]))
    space = {key: {kind: values}}
    if key != "seed":
        space["seed"] = {"grid": draw(st.lists(st.integers(0, 3), min_size=1, max_size=2))}
    return key, bad, space


@PROPERTY
@given(bad_spaces())
def test_a_bad_value_of_any_searched_key_is_refused_naming_it(case):
    key, bad, space = case
    with pytest.raises(ConfigError) as exc:
        parse_sweep({**TINY, "space": space})
    message = str(exc.value)
    assert "\n" not in message
    assert key in message and repr(bad) in message


@PROPERTY
@given(st.sampled_from(["hyperparams.learning_rate", "hyperparams.gamma"]),
       st.floats(-1.0, 0.0), st.floats(0.01, 0.5))
def test_a_range_reaching_a_bad_value_is_refused(key, low, high):
    with pytest.raises(ConfigError, match=key.split(".")[1]):
        parse_sweep({**TINY, "space": {key: {"uniform": [low, high]}}})


@st.composite
def misspellings(draw):
    """A distribution's name with a typo a user makes: a separator inserted, another case,
    a letter doubled or dropped, a plural."""
    name = draw(st.sampled_from(sorted(DISTRIBUTIONS)))
    i = draw(st.integers(1, len(name) - 1))
    typo = draw(st.sampled_from([
        name[:i] + "_" + name[i:], name[:i] + "-" + name[i:], name.upper(), name.title(),
        name[:i] + name[i] + name[i:], name[:i] + name[i + 1:], name + "s"]))
    return name, typo


@PROPERTY
@given(misspellings())
def test_a_misspelt_distribution_is_refused_naming_the_right_one(case):
    name, typo = case
    if typo in DISTRIBUTIONS:  # "choice" without its "s" is a real one
        return
    with pytest.raises(ConfigError) as exc:
        parse_sweep({**TINY, "space": {"env_kwargs.reward.wear": {typo: [0.01, 0.02]}}})
    assert repr(typo) in str(exc.value) and "is not a distribution" in str(exc.value)


@PROPERTY
@given(st.sampled_from(["wear", "time", "progress", "temperature", "speeding"]),
       st.floats(0.0, 2.0))
def test_a_fixed_mapping_of_the_envs_own_keys_is_a_value_not_a_typo(term, weight):
    spec = parse_sweep({**TINY, "space": {"env_kwargs.reward": {term: weight}}})
    (value,) = spec.space["env_kwargs.reward"].args
    assert spec.space["env_kwargs.reward"].kind == "fixed" and value == {term: weight}
    assert spec.trial_config({"env_kwargs.reward": value}, out="x").env_kwargs["reward"] == {
        term: weight}


def test_misspelt_log_uniform_is_refused():
    with pytest.raises(ConfigError, match="'log_uniform' is not a distribution; expected "
                                          "'loguniform'"):
        parse_sweep({**TINY, "space": {"hyperparams.learning_rate":
                                       {"log_uniform": [1e-4, 1e-3]}}})


def test_the_teacher_is_checked_against_the_trials_env():
    train = {**TINY["train"], "residual": False,
             "env_kwargs": {"time_limit": 10.0, "action_mode": "slip"}}
    with pytest.raises(ConfigError, match="teacher='cruise' with action_mode='slip'"):
        parse_sweep({**TINY, "train": train, "space": {"teacher": {"grid": ["cruise"]}}})


def test_a_relative_route_under_space_is_made_absolute(tmp_path, monkeypatch):
    from tyrewear_gym.road import get_route, save_route

    monkeypatch.chdir(tmp_path)
    save_route(get_route("straight"), tmp_path / "road.json")
    spec = parse_sweep({**TINY, "space": {"route": {"grid": ["road.json"]},
                                          "eval_route": "road.json"}})
    assert spec.space["route"].args == (str(tmp_path / "road.json"),)
    assert spec.space["eval_route"].args == (str(tmp_path / "road.json"),)
    # A trial runs in a working directory of its own.
    monkeypatch.chdir(tmp_path.parent)
    assert spec.trial_config({"route": spec.space["route"].args[0]}, out="x").route == str(
        tmp_path / "road.json")
    assert parse_sweep(dump_sweep(spec)["TyreWear-v0"]).space == spec.space


def test_asha_grace_beyond_every_budget_is_refused():
    with pytest.raises(ConfigError, match=r"grace_period=5000: expected at most the largest "
                                          r"trial budget, 512 env steps"):
        parse_sweep({**TINY, "space": {"timesteps": {"grid": [128, 512]}},
                     "early_stopping": {"asha": {"grace_period": 5000}}})


def test_the_largest_budget_follows_searched_timesteps_and_algo():
    """ASHA's max_t (item 4): the largest budget any trial has, not the train section's."""
    spec = parse_sweep({**TINY, "space": {"timesteps": {"grid": [3072, 128]}}})
    assert spec.max_budget() == 3072 and spec.trial_budget({"timesteps": 128}) == 128
    ranged = parse_sweep({**TINY, "space": {"timesteps": {"randint": [100, 900]}}})
    assert ranged.max_budget() == 899
    # Without timesteps, each algorithm's own hyperparameter file sets the budget.
    train = {k: v for k, v in TINY["train"].items() if k != "timesteps"}
    by_algo = parse_sweep({**TINY, "train": train, "hyperparams": {},
                           "space": {"algo": {"grid": ["ppo", "a2c"]}}})
    assert by_algo.max_budget() == max(by_algo.trial_budget({"algo": a}) for a in ("ppo", "a2c"))


def test_asha_scheduler_gets_the_largest_budget_and_leaves_each_trial_its_own(tmp_path):
    spec = parse_sweep({**TINY, "space": {"timesteps": {"grid": [3072]}},
                        "early_stopping": {"asha": {"grace_period": 128}}})
    tuner = runner._tuner(spec, tmp_path, resume=False, verbose=0)
    scheduler = tuner._local_tuner._tune_config.scheduler
    assert scheduler._max_t == 3072 and scheduler._stop_last_trials is False


# ---------------------------------------------------------------------------------------------
# Sweep files and --out: one line, not a traceback (item 11)
# ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("entry, expected", [
    ({**TINY, "train": [1, 2]}, "train: [1, 2]: expected a mapping"),
    ({**TINY, "space": [1]}, "space: [1]: expected a mapping"),
    ({**TINY, "hyperparams": 3}, "hyperparams: 3: expected a mapping"),
    ([1, 2], "expected a mapping"),
    ({**TINY, "train": {**TINY["train"], "env_kwargs": {"reward": None}},
      "space": {"env_kwargs.reward.wear": {"grid": [0.01]}}},
     "env_kwargs.reward is None, not a mapping; expected a mapping to set 'wear' in"),
    ({**TINY, "train": {**TINY["train"], "env_kwargs": 5},
      "space": {"env_kwargs.reward.wear": {"grid": [0.01]}}},
     "train.env_kwargs=5: expected a mapping"),
    ({**TINY, "space": {"env_kwargs.reward": 1.0, "env_kwargs.reward.wear": 0.01}},
     "env_kwargs.reward is 1.0, not a mapping"),
])
def test_a_bad_sweep_file_is_one_line(tmp_path, capsys, entry, expected):
    line = _refused(capsys, [str(_write(tmp_path / "s.yml", entry)),
                             "--out", str(tmp_path / "out")])
    assert expected in line
    assert not (tmp_path / "out").exists()


def test_a_sweep_file_that_is_not_utf8_is_one_line(tmp_path, capsys):
    path = tmp_path / "s.yml"
    path.write_bytes(b"TyreWear-v0:\n  metric: r\xe9turn\n")
    line = _refused(capsys, [str(path), "--out", str(tmp_path / "out")])
    assert "not UTF-8" in line and str(path) in line


def test_a_duplicate_key_in_a_sweep_file_is_refused(tmp_path):
    path = tmp_path / "s.yml"
    path.write_text("TyreWear-v0:\n  metric: return\n  metric: wear_mm3_per_km\n")
    with pytest.raises(ConfigError, match="'metric' is given twice"):
        load_sweep(path)


def test_out_below_a_file_is_one_line(tmp_path, capsys):
    (tmp_path / "file").write_text("x")
    line = _refused(capsys, [str(_write(tmp_path / "s.yml", TINY)),
                             "--out", str(tmp_path / "file" / "x")])
    assert "--out" in line and "is a file" in line


def test_out_that_cannot_be_written_is_one_line(tmp_path, capsys, monkeypatch):
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    if os.geteuid() == 0:  # root writes anywhere: make the probe see what a user would
        import tyrewear_gym.outputs as outputs

        real = outputs._probe_writable
        monkeypatch.setattr(outputs, "_probe_writable", lambda folder: (
            "Permission denied" if Path(folder) == locked else real(folder)))
    try:
        line = _refused(capsys, [str(_write(tmp_path / "s.yml", TINY)),
                                 "--out", str(locked / "sweep")])
    finally:
        locked.chmod(0o700)
    assert "--out" in line and "cannot be written" in line
    assert not (locked / "sweep").exists()


def test_rows_of_trials_interrupted_before_their_first_report():
    """Ctrl-C before the first report: Tune's results have no metrics and no config (item 11:
    an AttributeError in _rows before)."""
    spec = parse_sweep(TINY)
    unreported = types.SimpleNamespace(metrics={}, config=None, path=None, error=None)
    started = types.SimpleNamespace(metrics=None, config=None, error=None,
                                    path="/nowhere/run_trial_1a2b3_00001_1_seed=1")
    rows = runner._rows([unreported, started], spec, Path("/tmp/out"))
    assert [r.status for r in rows] == ["STOPPED", "STOPPED"]
    assert {r.trial_id for r in rows} == {"?", "1a2b3_00001"}


# ---------------------------------------------------------------------------------------------
# Ray's resources and the cluster's address, checked before anything is written (items 6, 7)
# ---------------------------------------------------------------------------------------------
def test_a_trial_asking_for_more_cpus_than_ray_gets_is_refused(tmp_path, capsys):
    spec = _write(tmp_path / "s.yml", {**TINY, "resources": {"cpu": 3}})
    line = _refused(capsys, [str(spec), "--num-cpus", "2", "--out", str(tmp_path / "out")])
    assert "resources.cpu=3" in line and "--num-cpus 2" in line and "at most 2" in line
    assert not (tmp_path / "out").exists()


def test_resources_are_checked_against_a_clusters():
    spec = parse_sweep({**TINY, "resources": {"cpu": 1, "gpu": 1}})
    runner.check_resources(spec, {"CPU": 8.0, "GPU": 1.0}, "the cluster")
    with pytest.raises(ConfigError, match=r"resources.gpu=1: .*the cluster has \(0 GPU\)"):
        runner.check_resources(spec, {"CPU": 8.0}, "the cluster")


def _closed_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_an_address_nobody_answers_is_refused_at_once_and_leaves_no_folder(tmp_path, capsys):
    spec = _write(tmp_path / "s.yml", TINY)
    out = tmp_path / "out"
    for address in (f"127.0.0.1:{_closed_port()}", "127.0.0.1:1"):
        line = _refused(capsys, [str(spec), "--address", address, "--out", str(out)])
        assert f"--address {address}: no Ray cluster answers there" in line
        assert not out.exists(), "a half-made sweep folder refuses the next try"


@pytest.mark.parametrize("address", ["nonsense", "host:", "host:99999", ":6379"])
def test_an_address_that_is_no_host_and_port_is_refused(tmp_path, capsys, address):
    line = _refused(capsys, [str(_write(tmp_path / "s.yml", TINY)), "--address", address,
                             "--out", str(tmp_path / "out")])
    assert f"--address {address!r}: expected 'auto' or HOST:PORT" in line


def test_address_auto_without_a_cluster_is_one_line(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(runner, "find_local_cluster", lambda: None)
    line = _refused(capsys, [str(_write(tmp_path / "s.yml", TINY)), "--address", "auto",
                             "--out", str(tmp_path / "out")])
    assert "--address auto: no running Ray cluster found" in line
    assert not (tmp_path / "out").exists()


def test_address_auto_resolves_to_the_local_cluster_and_checks_it_answers(monkeypatch):
    with socket.socket() as server:
        server.bind(("127.0.0.1", 0))
        server.listen()
        port = server.getsockname()[1]
        monkeypatch.setattr(runner, "find_local_cluster", lambda: f"127.0.0.1:{port}")
        assert runner.check_address("auto") == f"127.0.0.1:{port}"
        assert runner.check_address(f"ray://127.0.0.1:{port}") == f"ray://127.0.0.1:{port}"
    closed = _closed_port()
    monkeypatch.setattr(runner, "find_local_cluster", lambda: f"127.0.0.1:{closed}")
    with pytest.raises(ConfigError, match=rf"--address auto \(127.0.0.1:{closed}\): no Ray"):
        runner.check_address("auto")


# ---------------------------------------------------------------------------------------------
# --resume with flags it cannot follow (item 13)
# ---------------------------------------------------------------------------------------------
def _sweep_folder(path: Path, entry: dict) -> Path:
    path.mkdir()
    (path / runner.SPEC_FILE).write_text(yaml.safe_dump(dump_sweep(parse_sweep(entry))))
    (path / runner.TUNE_DIR).mkdir()
    return path


def test_resume_refuses_asha_and_out(tmp_path, capsys):
    folder = _sweep_folder(tmp_path / "sweep", TINY)
    line = _refused(capsys, ["--resume", str(folder), "--asha", "--out", str(tmp_path / "x")])
    assert "--asha cannot go with --resume" in line
    assert f"--out {tmp_path / 'x'} cannot go with --resume" in line
    assert not (tmp_path / "x").exists()


def test_resume_accepts_what_the_sweep_already_has(tmp_path):
    entry = {**TINY, "early_stopping": {"asha": {"grace_period": 128}}}
    folder = _sweep_folder(tmp_path / "sweep", entry)
    args = types.SimpleNamespace(resume=folder, asha=True, out=folder)
    assert cli.resume_conflicts(args, runner.load_sweep_folder(folder)) == []


def test_resume_of_a_folder_that_is_not_a_sweep_is_one_line(tmp_path, capsys):
    (tmp_path / "other").mkdir()
    line = _refused(capsys, ["--resume", str(tmp_path / "other")])
    assert "not a sweep folder" in line
