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
STEPS = 256
TINY = {
    "train": {"route": "straight", "timesteps": STEPS, "n_envs": 2,
              "env_kwargs": {"time_limit": 10.0}, "checkpoint_freq": 128, "eval_freq": STEPS,
              "eval_episodes": 1},
    "hyperparams": {"ppo": {"n_steps": 64, "batch_size": 64, "n_epochs": 1,
                            "policy_kwargs": {"net_arch": [8]}}},
    "space": {"seed": {"grid": [0, 1]}},
    "metric": "return", "mode": "max", "report_freq": 128,
}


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
    result = run_sweep(parse_sweep(TINY), out, verbose=0)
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


def _wait_for(path_glob: str, root: Path, proc: subprocess.Popen, timeout: float) -> None:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if list(root.glob(path_glob)):
            return
        if proc.poll() is not None:
            raise AssertionError(f"sweep.py ended early:\n{proc.stdout.read()[-3000:]}")
        time.sleep(0.2)
    raise AssertionError(f"no {path_glob} after {timeout} s")


def test_interrupted_sweep_resumes(local_ray, tmp_path):
    from agents.sweep.runner import run_sweep

    # One trial at a time, and more steps, so that the interrupt finds the second unfinished.
    entry = {**TINY, "max_concurrent": 1,
             "train": {**TINY["train"], "timesteps": 4 * STEPS, "eval_freq": 4 * STEPS}}
    spec_file = _write(tmp_path / "sweep.yml", entry)
    out = tmp_path / "sweep"
    proc = subprocess.Popen(
        [sys.executable, str(ROOT / "sweep.py"), str(spec_file), "--out", str(out),
         "--num-cpus", "1", "--quiet"], cwd=tmp_path, stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT, text=True, env={**os.environ, "PYTHONUNBUFFERED": "1"})
    try:
        _wait_for(f"runs/*/{MODEL_FILE}", out, proc, timeout=180)
        proc.send_signal(signal.SIGINT)  # Ctrl-C: Tune saves its state and stops
        proc.wait(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    finished = [p.parent for p in out.glob(f"runs/*/{MODEL_FILE}")]
    assert len(finished) == 1, "the interrupt came after both trials had finished"
    stamp = (finished[0] / MODEL_FILE).stat().st_mtime_ns
    # A trial the interrupt caught after its first checkpoint continues from it (train would
    # rewrite its config.yaml; resume keeps it).
    started = {p.parent.parent: (p.parent.parent / "config.yaml").read_text()
               for p in out.glob("runs/*/checkpoints/*_steps.zip")
               if p.parent.parent != finished[0]}

    result = run_sweep(None, out, resume=True, verbose=0)
    rows = _rows(out)
    assert len(rows) == 2 and all(r["status"] == "DONE" for r in rows)
    assert all(int(r["env_steps"]) >= 4 * STEPS for r in rows)
    assert (finished[0] / MODEL_FILE).stat().st_mtime_ns == stamp, "a finished trial re-ran"
    for run_dir, config in started.items():
        assert (run_dir / "config.yaml").read_text() == config, "restarted, not resumed"
    assert result.best_config is not None and result.best_config.is_file()
    with pytest.raises(ConfigError, match="exists"):
        run_sweep(parse_sweep(TINY), out, verbose=0)


def test_asha_stops_the_worse_trial(local_ray, tmp_path):
    """Early stopping: the second trial (one at a time) pays 100 per second of driving, so its
    return falls below the first's at the first rung and ASHA stops it there."""
    from agents.sweep.runner import run_sweep

    entry = {**TINY, "max_concurrent": 1,
             "space": {"env_kwargs.reward.time": {"grid": [1.0, 100.0]}},
             "train": {**TINY["train"], "timesteps": 4 * STEPS, "eval_freq": 4 * STEPS},
             "early_stopping": {"asha": {"grace_period": 128, "reduction_factor": 2}}}
    result = run_sweep(parse_sweep(entry), tmp_path / "asha", verbose=0)
    by_weight = {row.values["env_kwargs.reward.time"]: row for row in result.rows}
    assert by_weight[1.0].status == "DONE" and by_weight[1.0].metrics["env_steps"] >= 4 * STEPS
    assert by_weight[100.0].status == "STOPPED"
    assert by_weight[100.0].metrics["env_steps"] < 4 * STEPS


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
