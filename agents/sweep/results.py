"""What a sweep leaves: a table of its trials (CSV and Markdown, one row per trial) and its
best configuration as a YAML file that ``train.py --config`` reads, with the hyperparameters
in rl-baselines3-zoo's layout beside it."""

from __future__ import annotations

import csv
import dataclasses
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import yaml

import tyrewear_gym
from agents.config import run_env_kwargs

from .space import METRICS, PROGRESS_KEYS, SweepSpec, plain

RESULTS_CSV = "results.csv"
RESULTS_MD = "results.md"
BEST_CONFIG = "best.yml"
BEST_HYPERPARAMS = "best_hyperparams.yml"
#: Columns of a row besides the searched keys and the metrics.
_HEAD = ("trial_id", "status")
_TAIL = (*PROGRESS_KEYS, "time_s", "run_dir")


@dataclasses.dataclass(frozen=True)
class TrialRow:
    """One trial: its id; its status ("DONE": trained its whole budget, "STOPPED": early
    stopping or an interrupt ended it before, "ERROR": it raised); its searched values
    (dotted keys); its last report (:data:`~agents.sweep.space.METRICS` and
    :data:`~agents.sweep.space.PROGRESS_KEYS`; empty if it never reported); its wall time,
    s; its run folder."""

    trial_id: str
    status: str
    values: dict[str, Any]
    metrics: dict[str, Any]
    time_s: float
    run_dir: str

    def cells(self, keys: Sequence[str]) -> dict[str, Any]:
        m = self.metrics
        return {"trial_id": self.trial_id, "status": self.status,
                **{k: self.values.get(k) for k in keys},
                **{k: m.get(k, math.nan) for k in (*METRICS, *PROGRESS_KEYS)},
                "time_s": self.time_s, "run_dir": self.run_dir}


def sort_rows(rows: Sequence[TrialRow], metric: str, mode: str) -> list[TrialRow]:
    """Best first by ``metric`` (``mode`` "min" or "max"); trials without it last."""
    def key(row: TrialRow) -> tuple[bool, float]:
        v = row.metrics.get(metric, math.nan)
        ok = isinstance(v, (int, float)) and math.isfinite(v)
        return (not ok, (v if mode == "min" else -v) if ok else 0.0)
    return sorted(rows, key=key)


def _format(value: Any) -> str:
    if isinstance(value, float):
        return "nan" if math.isnan(value) else f"{value:.4g}"
    return str(value)


def write_tables(rows: Sequence[TrialRow], keys: Sequence[str], out: str | Path
                 ) -> tuple[Path, Path]:
    """``results.csv`` (full precision) and ``results.md`` (4 significant digits)."""
    out = Path(out)
    columns = [*_HEAD, *keys, *METRICS, *_TAIL]
    csv_path, md_path = out / RESULTS_CSV, out / RESULTS_MD
    with csv_path.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=columns)
        writer.writeheader()
        for row in rows:
            writer.writerow(row.cells(keys))
    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    lines += ["| " + " | ".join(_format(row.cells(keys)[c]) for c in columns) + " |"
              for row in rows]
    md_path.write_text("\n".join(lines) + "\n")
    return csv_path, md_path


def write_best(spec: SweepSpec, best: TrialRow, out: str | Path, name: str) -> tuple[Path, Path]:
    """``best.yml`` (TrainConfig fields, for ``train.py --config``; its ``out`` is a fresh
    ``runs/<name>_best``) and ``best_hyperparams.yml`` (the zoo's layout, for
    ``rl_zoo3.train --conf-file``)."""
    out = Path(out)
    cfg = dataclasses.replace(spec.trial_config(best.values, out=f"runs/{name}_best"),
                              progress_bar=True)
    header = (f"# Best trial of the sweep in {out} by {spec.metric} ({spec.mode}): "
              f"{best.trial_id}, {spec.metric} = {_format(best.metrics.get(spec.metric))}\n"
              f"# Train it again: python train.py --config {out / BEST_CONFIG}\n")
    best_path = out / BEST_CONFIG
    best_path.write_text(header + yaml.safe_dump(plain(cfg.to_dict()), sort_keys=False))
    hp = cfg.hyperparams()
    # The env the trial trained on: the file's env_kwargs under the trial's own (a searched
    # reward weight among them); without them the zoo would train another setup.
    hp = dataclasses.replace(hp, env_kwargs=run_env_kwargs(cfg, hp))
    if cfg.timesteps is not None:  # the budget the trial had, not the file's default
        hp = dataclasses.replace(hp, n_timesteps=cfg.timesteps)
    zoo_path = out / BEST_HYPERPARAMS
    zoo_path.write_text(
        f"# {cfg.algo.upper()} hyperparameters of {best.trial_id} (rl-baselines3-zoo layout)\n"
        f"# Route: {cfg.route} (the run's, not an env_kwargs key here; give it to the zoo "
        f"with --env-kwargs route:{cfg.route!r})\n"
        + yaml.safe_dump({tyrewear_gym.ENV_ID: plain(hp.to_zoo_dict())}, sort_keys=False))
    return best_path, zoo_path

