"""Running a sweep on Ray Tune: start or join Ray, run the trials, write what they found.

A sweep folder holds::

    sweep.yml                    the sweep as it was started (``--resume`` reads it)
    tune/                        Ray Tune's experiment state (results, trial logs)
    runs/<trial id>/             each trial's run folder, as train.py writes one
    results.csv, results.md      one row per trial, best first
    best.yml                     the best trial's TrainConfig: python train.py --config best.yml
    best_hyperparams.yml         its hyperparameters in rl-baselines3-zoo's layout
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import re
import shutil
import socket
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import yaml

from agents.config import ConfigError
from agents.yaml_io import read_yaml
from tyrewear_gym.outputs import OutputFolderError, check_output_folder

from .results import TrialRow, sort_rows, write_best, write_tables
from .space import METRICS, PROGRESS_KEYS, SweepSpec, dump_sweep, parse_sweep
from .trial import run_trial

SPEC_FILE = "sweep.yml"
TUNE_DIR = "tune"
RUNS_DIR = "runs"
#: A Tune trial id inside its folder's name (``run_trial_1a2b3_00001_1_algo=ppo,...``).
_TRIAL_ID = re.compile(r"_([0-9a-f]{5}_\d{5})(?:_|$)")
#: Seconds a cluster address has to accept a TCP connection: Ray itself retries for minutes.
ADDRESS_TIMEOUT_S = 3.0
#: Ray's resource names for the sweep file's lower-case ``resources`` keys.
_RAY_RESOURCES = {"cpu": "CPU", "gpu": "GPU"}


@dataclasses.dataclass(frozen=True)
class SweepResult:
    """A finished sweep: its rows (best first), its tables and its best configuration
    (None when no trial reported the metric)."""

    rows: list[TrialRow]
    results_csv: Path
    results_md: Path
    best_config: Path | None
    best_hyperparams: Path | None


@dataclasses.dataclass(frozen=True)
class HostPort:
    """A cluster's address as a TCP endpoint."""

    host: str
    port: int


def parse_address(address: str) -> HostPort:
    """``HOST:PORT`` (or ``ray://HOST:PORT``) as a :class:`HostPort`; ConfigError naming the
    address otherwise."""
    text = address.removeprefix("ray://")
    host, sep, port = text.rpartition(":")
    host = host.strip("[]")  # an IPv6 literal
    if not sep or not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise ConfigError(f"--address {address!r}: expected 'auto' or HOST:PORT of a running "
                          "Ray cluster (such as 10.0.0.1:6379)")
    return HostPort(host, int(port))


def find_local_cluster() -> str | None:
    """The address ``ray.init(address="auto")`` would join (RAY_ADDRESS, the last
    ``ray start`` on this machine, or a running GCS process), or None when there is none."""
    from ray._private import services

    try:
        return services.get_ray_address_from_environment("auto", None)
    except ConnectionError:
        return None


def check_address(address: str, timeout_s: float = ADDRESS_TIMEOUT_S) -> str:
    """The address to join, once it answers a TCP connection within ``timeout_s``: ``auto``
    resolved to the local cluster's. ConfigError, in one line, when there is no cluster
    there: ``ray.init`` would raise a ConnectionError traceback ('auto') or retry for minutes
    (an address nobody listens on)."""
    resolved = address
    if address == "auto":
        found = find_local_cluster()
        if found is None:
            raise ConfigError("--address auto: no running Ray cluster found on this machine "
                              "(RAY_ADDRESS unset, no `ray start`); expected a cluster: start "
                              "one with `ray start --head`, or leave --address out to start "
                              "Ray here")
        resolved = found
    target = parse_address(resolved)
    shown = address if resolved == address else f"auto ({resolved})"
    try:
        with socket.create_connection((target.host, target.port), timeout=timeout_s):
            pass
    except OSError as exc:
        why = "no answer" if isinstance(exc, TimeoutError) else (exc.strerror or str(exc))
        raise ConfigError(f"--address {shown}: no Ray cluster answers there within "
                          f"{timeout_s:g} s ({why}); expected the address of a running "
                          "cluster's head (ray start --head prints it)") from None
    return resolved


def ray_resources(resources: Mapping[str, float]) -> dict[str, float]:
    """A trial's ``resources`` under Ray's names (``cpu`` -> ``CPU``)."""
    return {_RAY_RESOURCES.get(name, name): amount for name, amount in resources.items()}


def check_resources(spec: SweepSpec, available: Mapping[str, float], where: str) -> None:
    """ConfigError if one trial asks for more of a resource than ``available`` holds (Tune
    would wait for it for ever): names both numbers."""
    for name, amount in ray_resources(spec.resources).items():
        have = float(available.get(name, 0.0))
        if amount > have:
            key = next(k for k in spec.resources if _RAY_RESOURCES.get(k, k) == name)
            raise ConfigError(f"resources.{key}={amount:g}: a trial asks for more than {where} "
                              f"has ({have:g} {name}); expected at most {have:g}, or more "
                              f"{name} (--num-cpus, or a larger cluster)")


def _init_ray(address: str | None, num_cpus: int | None) -> None:
    """Joins the cluster at ``address``, or starts Ray here with ``num_cpus`` (None: every
    core); a Ray already started in this process (a test's) is used as it is. ConfigError
    in one line if Ray does not start or join."""
    import ray

    if ray.is_initialized():
        return
    try:
        if address is not None:
            ray.init(address=address, log_to_driver=True)
        else:
            # "local": a Ray of its own even where `ray start` left a cluster on this machine
            # (ray.init would join that one, and refuse num_cpus).
            ray.init(address="local", num_cpus=num_cpus, include_dashboard=False,
                     log_to_driver=True)
    except (ConnectionError, RuntimeError, ValueError, TimeoutError) as exc:
        where = f"--address {address}" if address is not None else "Ray (started here)"
        raise ConfigError(f"{where}: Ray did not start: {' '.join(str(exc).split())[:300]}"
                          ) from None


def _tuner(spec: SweepSpec, out: Path, resume: bool, verbose: int) -> Any:
    from ray import tune
    from ray.tune.schedulers import ASHAScheduler

    trainable = tune.with_resources(
        tune.with_parameters(run_trial, spec=spec, runs_dir=str(out / RUNS_DIR)),
        dict(spec.resources))
    if resume:
        return tune.Tuner.restore(str(out / TUNE_DIR), trainable, resume_unfinished=True,
                                  resume_errored=True)
    scheduler = None
    if spec.asha is not None:
        # Rungs up to the largest budget any trial has (a searched timesteps or algo sets
        # it), and no stop at max_t: each trial ends at its own budget, having saved its
        # model, not at the budget of the train section.
        scheduler = ASHAScheduler(time_attr="env_steps", max_t=spec.max_budget(),
                                  grace_period=spec.asha.grace_period,
                                  reduction_factor=spec.asha.reduction_factor,
                                  stop_last_trials=False)
    return tune.Tuner(
        trainable, param_space=spec.param_space(),
        tune_config=tune.TuneConfig(metric=spec.metric, mode=spec.mode,
                                    num_samples=spec.num_samples, scheduler=scheduler,
                                    max_concurrent_trials=spec.max_concurrent),
        run_config=tune.RunConfig(name=TUNE_DIR, storage_path=str(out), verbose=verbose,
                                  failure_config=tune.FailureConfig(max_failures=0)))


def _trial_values(result: Any, spec: SweepSpec) -> dict[str, Any]:
    """The searched values of a trial: from its last report, else from the ``params.json``
    Tune writes when it starts the trial (a trial interrupted before its first report has no
    report, and Result.config is then None)."""
    config = result.config
    if not config and result.path and (Path(result.path) / "params.json").is_file():
        try:
            config = json.loads((Path(result.path) / "params.json").read_text())
        except (OSError, ValueError):
            config = None
    config = config if isinstance(config, Mapping) else {}
    return {k: config.get(k) for k in spec.space}


def _rows(grid: Any, spec: SweepSpec, out: Path) -> list[TrialRow]:
    rows = []
    for result in grid:
        metrics = result.metrics or {}
        name = Path(result.path).name if result.path else ""
        found = _TRIAL_ID.search(name)
        tid = metrics.get("trial_id") or (found.group(1) if found else name or "?")
        values = _trial_values(result, spec)
        # Tune marks a trial its scheduler stopped "done" too: compare with its own budget.
        try:
            budget: int | None = spec.trial_budget(
                {k: v for k, v in values.items() if v is not None})
        except ConfigError:  # values unknown (interrupted before Tune recorded them)
            budget = None
        steps = metrics.get("env_steps", 0)
        status = ("ERROR" if result.error else
                  "DONE" if budget is not None and steps >= budget else "STOPPED")
        rows.append(TrialRow(
            trial_id=tid, status=status, values=values,
            metrics={k: metrics[k] for k in (*METRICS, *PROGRESS_KEYS) if k in metrics},
            time_s=float(metrics.get("time_total_s", float("nan"))),
            run_dir=str(out / RUNS_DIR / tid)))
    return sort_rows(rows, spec.metric, spec.mode)


def _output_folder(out: str | Path) -> Path:
    """``out``, resolved, once it can be written (ConfigError naming --out otherwise)."""
    try:
        return check_output_folder(out, "--out").resolve()
    except OutputFolderError as exc:
        raise ConfigError(str(exc)) from None


def load_sweep_folder(out: Path) -> SweepSpec:
    """The sweep of the sweep folder ``out`` (its ``sweep.yml``), for ``--resume``."""
    if not (out / SPEC_FILE).is_file() or not (out / TUNE_DIR).is_dir():
        raise ConfigError(f"--resume {out}: not a sweep folder (no {SPEC_FILE} and "
                          f"{TUNE_DIR}/); expected the --out of an earlier sweep")
    data = read_yaml(out / SPEC_FILE, f"--resume {out}: {SPEC_FILE}")
    if not isinstance(data, Mapping) or len(data) != 1:
        raise ConfigError(f"--resume {out}: {SPEC_FILE} holds no sweep; expected the file "
                          "sweep.py wrote")
    return parse_sweep(next(iter(data.values())) or {}, source=str(out / SPEC_FILE))


def _local_cpus(num_cpus: int | None) -> int:
    """The CPUs a Ray started here gets: ``num_cpus``, else every core."""
    return num_cpus if num_cpus is not None else (os.cpu_count() or 1)


def run_sweep(spec: SweepSpec | None, out: str | Path, *, resume: bool = False,
              address: str | None = None, num_cpus: int | None = None,
              verbose: int = 1) -> SweepResult:
    """Run ``spec`` (or, with ``resume``, continue the sweep in ``out`` with its own
    ``sweep.yml``) and write the tables and the best configuration into ``out``.

    Everything is checked before anything is written: the folder, the sweep, the cluster's
    address and the resources Ray has. A fresh sweep's folder is made only then, so a
    failed start leaves nothing that would refuse the next try."""
    import ray

    out = _output_folder(out)
    if resume:
        spec = load_sweep_folder(out)
    else:
        if spec is None:
            raise ConfigError("run_sweep: a sweep or resume=True is needed")
        if out.exists() and any(out.iterdir()):
            raise ConfigError(f"sweep folder {out} exists; pass --resume {out} to continue "
                              "it or choose another --out")
        spec.check_asha()
    if address is not None and not ray.is_initialized():
        address = check_address(address)
    elif address is None and not ray.is_initialized():
        check_resources(spec, {"CPU": float(_local_cpus(num_cpus))},
                        f"--num-cpus {_local_cpus(num_cpus)}")
    _init_ray(address, num_cpus)
    where = (f"the cluster at {address}" if address is not None else
             "the Ray started here")
    check_resources(spec, ray.cluster_resources(), where)
    created = not out.exists()
    if not resume:
        out.mkdir(parents=True, exist_ok=True)
        (out / SPEC_FILE).write_text(yaml.safe_dump(dump_sweep(spec), sort_keys=False))
    try:
        grid = _tuner(spec, out, resume, verbose).fit()
    except BaseException:
        if not resume and not (out / RUNS_DIR).exists():
            _remove_started(out, created)  # no trial began: nothing of value is lost
        raise
    rows = _rows(grid, spec, out)
    csv_path, md_path = write_tables(rows, list(spec.space), out)
    value = rows[0].metrics.get(spec.metric, math.nan) if rows else math.nan
    best = rows[0] if math.isfinite(value) else None  # sort_rows puts NaN last
    paths = write_best(spec, best, out, out.name) if best is not None else (None, None)
    return SweepResult(rows, csv_path, md_path, *paths)


def _remove_started(out: Path, created: bool) -> None:
    """Remove what this run wrote into ``out`` before Ray failed (its sweep.yml and Tune's
    first state), and the folder itself if this run made it and it is then empty."""
    (out / SPEC_FILE).unlink(missing_ok=True)
    if (out / TUNE_DIR).is_dir():
        shutil.rmtree(out / TUNE_DIR, ignore_errors=True)
    if created and out.is_dir() and not any(out.iterdir()):
        out.rmdir()
