"""benchmarks/agents.py: the runs it trains, and training them several at a time."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import pytest

from agents.cli import FROM_SCRATCH, _train_parser, build_train_config
from agents.config import TrainConfig


@pytest.fixture(scope="module")
def bench(load_script):
    return load_script("agents")


@pytest.mark.parametrize("name", ["ppo", "sac", "ppo_plain", "ppo_teacher"])
def test_each_entry_trains_train_pys_defaults_with_its_flags(bench, name, tmp_path):
    spec = bench.RUNS[name]
    cmd = bench.train_command(name, 2, tmp_path / "run")
    assert Path(cmd[1]).name == "train.py" and Path(cmd[1]).is_file()
    got = build_train_config(_train_parser().parse_args(cmd[2:]))
    # A policy that drives alone without a teacher trains as train.py's --no-residual does.
    alone = {} if spec.residual or spec.teacher else FROM_SCRATCH._asdict()
    want = TrainConfig(algo=spec.algo, seed=2, out=str(tmp_path / "run"),
                       residual=spec.residual, teacher=spec.teacher, progress_bar=False,
                       **alone)
    assert got == want


def _job(bench, tmp_path: Path, k: int, code: str):
    # Each job marks itself running, notes how many are, and unmarks itself.
    script = (f"import pathlib, time; d = pathlib.Path({str(tmp_path)!r}); "
              f"(d / 'running{k}').touch(); time.sleep(0.2); "
              f"(d / 'seen{k}').write_text(str(len(list(d.glob('running*'))))); "
              f"(d / 'running{k}').unlink(); {code}")
    return bench.Job(f"job {k}", [sys.executable, "-c", script], tmp_path / "logs" / f"{k}.log")


@pytest.mark.parametrize("parallel", [1, 2])
def test_jobs_run_at_most_parallel_at_once_and_each_is_timed(bench, tmp_path, parallel):
    jobs = [_job(bench, tmp_path, k, "print('done')") for k in range(4)]
    seconds = {}
    bench.run_jobs(jobs, parallel, seconds.__setitem__, poll_s=0.01)
    assert sorted(seconds) == [0, 1, 2, 3]
    assert all(math.isfinite(s) and s > 0.0 for s in seconds.values())
    seen = [int((tmp_path / f"seen{k}").read_text()) for k in range(4)]
    assert max(seen) <= parallel
    assert all((tmp_path / "logs" / f"{k}.log").read_text().strip() == "done" for k in range(4))


def test_a_failing_job_names_itself_and_its_log_and_the_jobs_done_are_kept(bench, tmp_path):
    jobs = [_job(bench, tmp_path, 0, "pass"),
            _job(bench, tmp_path, 1, "raise SystemExit('no such road')"),
            _job(bench, tmp_path, 2, "pass")]
    done = {}
    with pytest.raises(RuntimeError, match=r"job 1 failed \(exit status 1\); its output is in "
                                           r".*1\.log"):
        bench.run_jobs(jobs, 1, done.__setitem__, poll_s=0.01)
    assert "no such road" in (tmp_path / "logs" / "1.log").read_text()
    # One at a time: the first was reported before the second failed, the third never ran.
    assert list(done) == [0] and not (tmp_path / "seen2").exists()


def test_parallel_must_be_positive(bench):
    with pytest.raises(ValueError, match=r"parallel=0: expected >= 1"):
        bench.run_jobs([], 0, lambda k, s: None)


def test_models_are_grouped_by_the_id_they_trained_on_oldest_first(bench):
    from agents.evaluation import TrainedAgent

    models = {("ppo_plain", 0): TrainedAgent(None, env_id="TyreWear-v3"),
              ("ppo", 0): TrainedAgent(None), ("ppo", 1): TrainedAgent(None),
              ("ppo_plain", 1): TrainedAgent(None, env_id="TyreWear-v3")}
    assert bench.env_groups(models) == {
        "TyreWear-v0": [("ppo", 0), ("ppo", 1)],
        "TyreWear-v3": [("ppo_plain", 0), ("ppo_plain", 1)]}


def test_each_entry_is_checked_against_the_cruise_of_its_own_env(bench):
    row = {"success": 1.0, "return": 100.0, "gap": 1.0}
    rows = {"cruise": [{"return": 50.0}], "cruise (TyreWear-v3)": [{"return": 150.0}],
            "ppo": [row], "ppo_plain": [row]}
    out = bench.checks(rows, ["ppo", "ppo_plain"],
                       {"ppo": "cruise", "ppo_plain": "cruise (TyreWear-v3)"})
    beats = {line.split(":")[0]: (ok, line) for ok, line in out if "beats cruise" in line}
    assert beats["ppo"] == (True, "ppo: every seed's return beats cruise's 50.0: 100.0")
    assert beats["ppo_plain"] == (
        False, "ppo_plain: every seed's return beats cruise's 150.0: 100.0")
