"""sweep.py on a local Ray: a two-trial sweep, an interrupted and resumed one, the sweep file.

The trials are train.py's training with tiny budgets (256 env steps on a 10 s straight); one
Ray instance serves the module (starting Ray costs 5-10 s), except for the interrupted sweep,
which runs sweep.py in a process of its own so that it can be interrupted as a user would.
"""

from __future__ import annotations

import csv
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from agents.cli import train_main
from agents.config import ConfigError, load_hyperparams
from agents.sweep import INSTALL_RAY
from agents.sweep.results import BEST_CONFIG, BEST_HYPERPARAMS, RESULTS_CSV, RESULTS_MD
from agents.sweep.space import METRICS, load_sweep, parse_sweep
from agents.sweep.trial import TuneReportCallback
from agents.training import MODEL_FILE

ray = pytest.importorskip("ray", reason="Ray Tune: pip install -e '.[ray]'")

ROOT = Path(__file__).resolve().parents[2]
from _sweep_spec import STEPS, TINY  # noqa: E402


@pytest.fixture(scope="module")
def local_ray():
    ray.init(address="local", num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield
    ray.shutdown()


def _write(path: Path, entry: dict) -> Path:
    path.write_text(yaml.safe_dump({"TyreWear-v0": entry}))
    return path


def _rows(out: Path) -> list[dict]:
    with (out / RESULTS_CSV).open() as f:
        return list(csv.DictReader(f))


def test_two_trial_sweep_writes_the_table_and_a_best_config_train_py_accepts(
        local_ray, tmp_path):
    from agents.sweep.runner import run_sweep

    out = tmp_path / "sweep"
    entry = {**TINY, "space": {**TINY["space"], "env_kwargs.reward.wear": {"choice": [0.01]}}}
    result = run_sweep(parse_sweep(entry), out, verbose=0)
    rows = _rows(out)
    assert len(rows) == 2 and sorted(r["seed"] for r in rows) == ["0", "1"]
    for r in rows:
        assert r["status"] == "DONE" and int(r["env_steps"]) == STEPS
        assert int(r["episodes"]) >= 1, "no episode finished: the metrics are empty"
        for m in METRICS:
            assert math.isfinite(float(r[m])), m
        assert (Path(r["run_dir"]) / MODEL_FILE).is_file(), "a trial's own run folder"
        assert 100 < float(r["max_rss_mb"]) < 10_000 and float(r["time_s"]) > 0
    returns = [float(r["return"]) for r in rows]
    assert returns == sorted(returns, reverse=True), "best first"
    md = (out / RESULTS_MD).read_text().splitlines()
    assert md[0].startswith("| trial_id | status | seed |") and len(md) == 2 + 2
    # The best configuration: train.py --config trains it again.
    assert result.best_config == out.resolve() / BEST_CONFIG
    best = yaml.safe_load(result.best_config.read_text())
    assert best["seed"] == int(rows[0]["seed"]) and best["hyperparams_overrides"]["n_steps"] == 64
    again = tmp_path / "again"
    assert train_main(["--config", str(result.best_config), "--out", str(again),
                       "--no-progress-bar"]) == 0
    assert (again / MODEL_FILE).is_file()
    zoo = load_hyperparams("ppo", out / BEST_HYPERPARAMS)
    assert zoo.n_timesteps == STEPS and zoo.algo_kwargs["n_steps"] == 64
    # The zoo trains the best trial's env: its searched reward weight and the shared kwargs.
    assert zoo.env_kwargs == {"time_limit": 10.0, "reward": {"wear": 0.01}}
    assert best["env_kwargs"] == zoo.env_kwargs


#: A bound on a wait for a sweep's progress, far above what it takes on a loaded machine:
#: it only keeps a broken sweep from hanging the suite, and asserts nothing about speed.
WAIT_LIMIT_S = 900


def _interruptible(out: Path) -> bool:
    """One trial has finished and another has written a checkpoint but not its model: an
    interrupt now finds a trial to resume, whichever trial Ray ran first."""
    runs = [p for p in (out / "runs").glob("*") if p.is_dir()]
    done = [p for p in runs if (p / MODEL_FILE).is_file()]
    started = [p for p in runs if not (p / MODEL_FILE).is_file()
               and list(p.glob("checkpoints/*_steps.zip"))]
    return len(done) == 1 and len(started) == 1


def _wait_until(ready, proc: subprocess.Popen) -> None:
    end = time.monotonic() + WAIT_LIMIT_S
    while time.monotonic() < end:
        if ready():
            return
        if proc.poll() is not None:
            raise AssertionError(f"sweep.py ended early:\n{proc.stdout.read()[-3000:]}")
        time.sleep(0.05)
    raise AssertionError(f"the sweep did not get there in {WAIT_LIMIT_S} s")


def test_interrupted_sweep_resumes(local_ray, tmp_path):
    from agents.sweep.runner import run_sweep

    # One trial at a time. The interrupt comes once the first has finished and the second has
    # checkpointed, with most of its budget ahead: it finds the second unfinished however the
    # machine's load paces the two processes.
    budget = 8 * STEPS
    entry = {**TINY, "max_concurrent": 1,
             "train": {**TINY["train"], "timesteps": budget, "eval_freq": budget}}
    spec_file = _write(tmp_path / "sweep.yml", entry)
    out = tmp_path / "sweep"
    proc = subprocess.Popen(
        [sys.executable, str(ROOT / "sweep.py"), str(spec_file), "--out", str(out),
         "--num-cpus", "1", "--quiet"], cwd=tmp_path, stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT, text=True, env={**os.environ, "PYTHONUNBUFFERED": "1"})
    try:
        _wait_until(lambda: _interruptible(out), proc)
        proc.send_signal(signal.SIGINT)  # Ctrl-C: Tune saves its state and stops
        proc.wait(timeout=WAIT_LIMIT_S)
    finally:
        if proc.poll() is None:
            proc.kill()
    finished = [p.parent for p in out.glob(f"runs/*/{MODEL_FILE}")]
    assert len(finished) == 1, "the interrupt came after both trials had finished"
    stamp = (finished[0] / MODEL_FILE).stat().st_mtime_ns
    # The trial the interrupt caught after its first checkpoint continues from it (train
    # would rewrite its config.yaml; resume keeps it).
    started = {p.parent.parent: (p.parent.parent / "config.yaml").read_text()
               for p in out.glob("runs/*/checkpoints/*_steps.zip")
               if p.parent.parent != finished[0]}
    assert started, "no unfinished trial had checkpointed"

    result = run_sweep(None, out, resume=True, verbose=0)
    rows = _rows(out)
    assert len(rows) == 2 and all(r["status"] == "DONE" for r in rows)
    assert all(int(r["env_steps"]) >= budget for r in rows)
    assert (finished[0] / MODEL_FILE).stat().st_mtime_ns == stamp, "a finished trial re-ran"
    for run_dir, config in started.items():
        assert (run_dir / "config.yaml").read_text() == config, "restarted, not resumed"
        assert (run_dir / MODEL_FILE).is_file()
    assert result.best_config is not None and result.best_config.is_file()
    with pytest.raises(ConfigError, match="exists"):
        run_sweep(parse_sweep(TINY), out, verbose=0)


def test_asha_stops_the_worse_trial_and_gives_each_trial_its_searched_budget(
        local_ray, tmp_path):
    """Early stopping: one trial pays 100 per second of driving, so at the first rung its
    return falls below the other's and ASHA stops it. The budget is searched (4x the train
    section's), and the better trial trains all of it and saves its model (item 4: ASHA's
    max_t came from the train section, and stopped every trial there)."""
    from agents.sweep.runner import run_sweep

    entry = {**TINY, "max_concurrent": 1,
             "space": {"env_kwargs.reward.time": {"grid": [1.0, 100.0]},
                       "timesteps": 4 * STEPS},
             "train": {**TINY["train"], "eval_freq": 4 * STEPS},
             "early_stopping": {"asha": {"grace_period": 128, "reduction_factor": 2}}}
    result = run_sweep(parse_sweep(entry), tmp_path / "asha", verbose=0)
    by_weight = {row.values["env_kwargs.reward.time"]: row for row in result.rows}
    good, bad = by_weight[1.0], by_weight[100.0]
    assert good.status == "DONE" and good.metrics["env_steps"] >= 4 * STEPS
    assert (Path(good.run_dir) / MODEL_FILE).is_file(), "stopped at max_t before saving"
    # ASHA lets the first trial at a rung pass (there is nothing to compare it with): the
    # worse trial is stopped where it reached the rungs after the better one. Tune numbers
    # its trials in the order it starts them (one at a time here).
    if bad.trial_id > good.trial_id:
        assert bad.status == "STOPPED" and bad.metrics["env_steps"] < 4 * STEPS
    else:
        assert bad.status == "DONE" and bad.metrics["env_steps"] >= 4 * STEPS
    md = (tmp_path / "asha" / RESULTS_MD).read_text()
    assert md.count("| DONE |") + md.count("| STOPPED |") == 2


def test_resources_beyond_the_rays_and_a_failed_start_leave_no_folder(
        local_ray, tmp_path, monkeypatch):
    """The resources are checked against the Ray the sweep runs on (the test's has 2 CPUs),
    and a Tune that fails before any trial takes back the folder it made (item 6, 7)."""
    from agents.sweep import runner

    out = tmp_path / "sweep"
    with pytest.raises(ConfigError, match=r"resources.cpu=3: .* \(2 CPU\); expected at most 2"):
        runner.run_sweep(parse_sweep({**TINY, "resources": {"cpu": 3}}), out, verbose=0)
    assert not out.exists()

    class Failing:
        def fit(self):
            (out / runner.TUNE_DIR).mkdir()
            raise RuntimeError("Tune did not start")

    monkeypatch.setattr(runner, "_tuner", lambda *args: Failing())
    with pytest.raises(RuntimeError, match="Tune did not start"):
        runner.run_sweep(parse_sweep(TINY), out, verbose=0)
    assert not out.exists(), "a half-made sweep folder refuses the next try"


def test_sweep_file_errors_name_the_key(tmp_path):
    bad = {**TINY, "space": {"sed": {"grid": [0, 1]}}}
    with pytest.raises(ConfigError, match="'sed'"):
        parse_sweep(bad)
    with pytest.raises(ConfigError, match="low < high"):
        parse_sweep({**TINY, "space": {"env_kwargs.reward.wear": {"uniform": [1.0, 0.5]}}})
    # A hyperparameter one of the swept algorithms does not take fails before Ray starts.
    with pytest.raises(ConfigError, match="SAC"):
        parse_sweep({**TINY, "space": {"algo": {"grid": ["ppo", "sac"]},
                                       "hyperparams.n_epochs": 2}})
    with pytest.raises(ConfigError, match="env_kwargs"):
        parse_sweep({**TINY, "space": {"env_kwargs.reward.wear": {"choice": [-1.0]}}})
    with pytest.raises(ConfigError, match="metric"):
        parse_sweep({**TINY, "metric": "speed"})


def test_trial_config_merges_the_layers():
    spec = parse_sweep({**TINY, "space": {"seed": {"grid": [3]},
                                          "env_kwargs.reward.wear": {"loguniform": [1e-3, 1e-2]},
                                          "hyperparams.policy_kwargs.net_arch": [4, 4]}})
    cfg = spec.trial_config({"seed": 3, "env_kwargs.reward.wear": 2e-3,
                             "hyperparams.policy_kwargs.net_arch": [4, 4]}, out="x")
    assert cfg.seed == 3 and cfg.env_kwargs == {"time_limit": 10.0, "reward": {"wear": 2e-3}}
    assert cfg.hyperparams_overrides["policy_kwargs"] == {"net_arch": [4, 4]}
    assert cfg.hyperparams_overrides["n_steps"] == 64
    assert spec.n_trials() == 1


def test_example_sweep_parses():
    spec = load_sweep(ROOT / "agents" / "sweeps" / "example.yml")
    assert spec.n_trials() == 4 and spec.metric == "wear_mm3_per_km" and spec.mode == "min"


def test_report_callback_averages_finished_episodes():
    from agents.vec_env import EpisodeMetrics

    sent = []
    cb = TuneReportCallback(every=10, report=sent.append, window=2)
    metrics = [EpisodeMetrics(**{**_metric_fields(), "wear_mm3_per_km": w, "success": s})
               for w, s in ((100.0, True), (200.0, False), (400.0, True))]
    cb.num_timesteps = 10
    cb.locals = {"infos": [{}, {}]}
    cb._on_step()
    assert sent == [], "a report before the first finished episode"
    for i, m in enumerate(metrics):
        cb.num_timesteps = 10 * (i + 2)
        cb.locals = {"infos": [{"tyre_metrics": m, "episode": {"r": float(i)}}, {}]}
        cb._on_step()
    assert len(sent) == 3 and sent[-1]["episodes"] == 3 and sent[-1]["env_steps"] == 40
    assert sent[-1]["wear_mm3_per_km"] == pytest.approx(300.0)  # the latest two
    assert sent[-1]["success_rate"] == pytest.approx(0.5) and sent[-1]["return"] == 1.5


def _metric_fields() -> dict:
    import dataclasses

    from agents.vec_env import EpisodeMetrics

    return {f.name: 1.0 for f in dataclasses.fields(EpisodeMetrics)}


def test_without_ray_sweep_py_names_the_install_command(tmp_path):
    code = ("import sys; sys.modules['ray'] = None\n"
            "from agents.sweep.cli import sweep_main\n"
            "raise SystemExit(sweep_main(['x.yml']))")
    proc = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 1
    assert proc.stderr.strip().splitlines() == [f"sweep.py needs Ray Tune: {INSTALL_RAY}"]


def test_rllib_ppo_trains_on_the_registered_env(local_ray):
    """RLlib has an extra of its own (its gymnasium pin): skipped where it is not installed."""
    pytest.importorskip("ray.rllib", reason="RLlib: pip install -e '.[rllib]'")
    from agents.sweep.rllib import train_rllib_ppo

    reports = train_rllib_ppo(2, {"route": "straight", "time_limit": 10.0,
                                  "residual": {"controller": "cruise"}},
                              num_env_runners=1, train_batch_size=200, minibatch_size=100,
                              num_epochs=1)
    assert [r.env_steps for r in reports] == [200, 400]
    last = reports[-1]
    for value in (last.episode_return, last.wear_mm3_per_km, last.mean_speed_mps):
        assert math.isfinite(value)


def test_rllibs_env_corrects_a_controller_or_steers_through_the_gain():
    # RLlib's env runners build these; no Ray needed to check them.
    from agents.sweep.rllib import make_env
    from agents.wrappers import ResidualWrapper, SteeringGain, SteeringGainWrapper

    residual = make_env({"route": "straight", "residual": {"controller": "cruise"}})
    assert isinstance(residual, ResidualWrapper) and residual.residual.controller == "cruise"
    plain = make_env({"route": "straight", "steering": {"full_range_speed": 5.0}})
    assert isinstance(plain, SteeringGainWrapper) and plain.steering == SteeringGain(5.0)
    bare = make_env({"route": "straight", "steering": None})
    assert not isinstance(bare, (ResidualWrapper, SteeringGainWrapper))
    plain.reset(seed=0)
    assert plain.step(plain.action_space.sample())[0].shape == plain.observation_space.shape
