"""The evaluation's tables: per-episode values, per-agent rows (mean and standard deviation over
episodes), CSV, Markdown and the printed table."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from tyrewear_gym.studies import report
from tyrewear_gym.studies.report import Column, mean_std_cell
from tyrewear_gym.vehicle import WHEEL_LABELS

from ..optimum import DrivenFront
from .episodes import Episode

#: Joules in a kilojoule (the energy column's unit).
J_PER_KJ = 1e3


#: Columns of the table: (name, unit, value of an episode).
COLUMNS: tuple[tuple[str, str], ...] = (
    ("return", "-"), ("success_rate", "-"), ("trip_time", "s"), ("mean_speed", "m/s"),
    ("wear_per_km", "mm^3/km"),
    *((f"wear_per_km_{t}", "mm^3/km") for t in WHEEL_LABELS),
    ("wear_gap_to_optimum", "%"),
    ("tyre_life", "km"), ("max_tyre_temperature", "K"), ("energy", "kJ"),
)
#: Columns of the per-episode table (``episodes.csv``, ``episodes.md``).
EPISODE_COLUMNS: tuple[Column, ...] = (
    Column("agent", "agent"), Column("episode", "episode"), Column("seed", "seed"),
    Column("route", "route"), Column("payload_kg", "payload [kg]", ".0f"),
    Column("air_temperature_K", "air [K]", ".1f"), Column("success", "finished"),
    Column("return", "return [-]", ".1f"), Column("trip_time", "trip_time [s]", ".1f"),
    Column("wear_per_km", "wear_per_km [mm^3/km]", ".1f"),
    Column("wear_gap_to_optimum", "wear_gap_to_optimum [%]", "+.1f"),
    Column("gap_note", "gap_note"),
)


def episode_values(ep: Episode) -> dict[str, float]:
    """The table's quantities for one episode. tyre_life: the first tyre to reach the limit."""
    per_tyre = ep.wear_per_km
    values = {"return": ep.ret, "success_rate": float(ep.success), "trip_time": ep.time,
              "mean_speed": float(ep.distance[-1]) / max(ep.time, 1e-9),
              "wear_per_km": float(per_tyre.sum()),
              "wear_gap_to_optimum": ep.wear_gap_to_optimum,
              "tyre_life": float(np.min(ep.life_km)),
              "max_tyre_temperature": float(ep.temperature.max()),
              "energy": ep.energy_J / J_PER_KJ}
    values.update({f"wear_per_km_{t}": float(per_tyre[i]) for i, t in enumerate(WHEEL_LABELS)})
    return values


def episode_rows(results: Mapping[str, Sequence[Episode]]) -> list[dict[str, Any]]:
    """One row per episode of every agent, keyed by :data:`EPISODE_COLUMNS`."""
    return [{"agent": name, "episode": k, "seed": ep.seed, "route": ep.route,
             "payload_kg": ep.payload_kg, "air_temperature_K": ep.air_temperature_K,
             "success": ep.success, **episode_values(ep), "gap_note": ep.gap_note}
            for name, eps in results.items() for k, ep in enumerate(eps)]


@dataclasses.dataclass(frozen=True)
class Row:
    """One agent's line: mean and standard deviation (over episodes) of each column; the gap
    over the episodes where it was measured (``gap_notes``: why not, for the others)."""

    agent: str
    episodes: int
    mean: dict[str, float]
    std: dict[str, float]
    gap_notes: tuple[str, ...] = ()

    @property
    def gap_episodes(self) -> int:
        """Episodes whose gap to the optimum was measured."""
        return self.episodes - len(self.gap_notes)


def summarise(results: Mapping[str, Sequence[Episode]]) -> list[Row]:
    rows = []
    for name, eps in results.items():
        vals = [episode_values(e) for e in eps]
        mean, std = {}, {}
        for col, _ in COLUMNS:
            x = np.array([v[col] for v in vals])
            finite = x[np.isfinite(x)]
            # Over the finite values; none: infinite (a tyre that never wears), or NaN where
            # nothing was measured (a gap with no optimum to compare with).
            none = math.nan if np.isnan(x).all() else math.inf
            mean[col] = float(finite.mean()) if finite.size else none
            std[col] = float(finite.std()) if finite.size else 0.0
        notes = tuple(e.gap_note for e in eps if not math.isfinite(e.wear_gap_to_optimum))
        rows.append(Row(name, len(eps), mean, std, notes))
    return rows


def _cells(r: Row) -> dict[str, str]:
    return {"agent": r.agent, "episodes": str(r.episodes),
            **{c: mean_std_cell(r.mean[c], r.std[c]) for c, _ in COLUMNS}}


def markdown_table(rows: Sequence[Row]) -> str:
    columns = [Column("agent", "agent"), Column("episodes", "episodes"),
               *(Column(c, f"{c} [{u}]") for c, u in COLUMNS)]
    return report.markdown_table([_cells(r) for r in rows], columns)


def gap_notes_markdown(rows: Sequence[Row]) -> str:
    """Why a gap is missing, per agent (the first reason and how many episodes); empty if
    every gap was measured."""
    lines = [f"- {r.agent}: no gap in {len(r.gap_notes)} of {r.episodes} episode(s): "
             f"{r.gap_notes[0] or 'not measured'}" for r in rows if r.gap_notes]
    return "\n".join(["Gaps not measured (`episodes.csv` has every episode's reason):", "",
                      *lines]) if lines else ""


def env_settings_markdown(env_kwargs: Mapping[str, Any] | None) -> str:
    """The env settings every row was driven in (the trained models' own, with
    ``--env-kwargs`` over them: :mod:`.settings`), one line, so that a table says what its
    episodes were."""
    shown = yaml.safe_dump(dict(env_kwargs or {}), default_flow_style=True,
                           sort_keys=True).strip()
    return (f"Env settings (every agent, the same episodes): `{shown}` "
            "(the trained models' own, with `--env-kwargs` over them; `{}`: the defaults)")


#: Keys of ``summary.csv``: agent, episodes, then each column's mean and standard deviation.
def _summary_keys() -> list[str]:
    return ["agent", "episodes", *(f"{c}_{stat}" for c, _ in COLUMNS
                                   for stat in ("mean", "std")), "gap_episodes"]


def write_csv(rows: Sequence[Row], path: Path) -> None:
    report.write_csv(path, [{"agent": r.agent, "episodes": r.episodes,
                             **{f"{c}_mean": r.mean[c] for c, _ in COLUMNS},
                             **{f"{c}_std": r.std[c] for c, _ in COLUMNS},
                             "gap_episodes": r.gap_episodes} for r in rows], _summary_keys())


def print_table(rows: Sequence[Row], title: str = "TyreWear-v0 evaluation") -> None:
    from rich.console import Console
    from rich.table import Table

    table = Table(title=title)
    table.add_column("agent")
    shown = ("return", "success_rate", "trip_time", "mean_speed", "wear_per_km",
             "wear_gap_to_optimum", "tyre_life", "max_tyre_temperature", "energy")
    units = dict(COLUMNS)
    for c in shown:
        table.add_column(f"{c} [{units[c]}]", justify="right")
    for r in rows:
        table.add_row(r.agent, *(mean_std_cell(r.mean[c], r.std[c]) for c in shown))
    Console(width=200).print(table)


#: Keys of ``fronts.csv``, one row per optimum driven.
FRONT_KEYS: tuple[str, ...] = (
    "front", "route", "payload_kg", "air_temperature_K", "target_trip_time_s",
    "predicted_trip_time_s", "predicted_wear_per_km", "trip_time_s", "wear_per_km", "finished",
    "on_front")


def front_rows(fronts: Sequence[DrivenFront]) -> list[dict[str, Any]]:
    """Every driven optimum of ``fronts``, keyed by :data:`FRONT_KEYS`."""
    rows = []
    for i, f in enumerate(fronts):
        on = {id(p) for p in f.front}
        c = f.conditions
        rows += [{"front": i, "route": c.route.name, "payload_kg": c.payload_kg,
                  "air_temperature_K": c.air_temperature_K,
                  "target_trip_time_s": p.target_trip_time_s,
                  "predicted_trip_time_s": p.predicted_trip_time_s,
                  "predicted_wear_per_km": p.predicted_wear_per_km,
                  "trip_time_s": p.trip_time_s, "wear_per_km": p.wear_per_km,
                  "finished": p.success, "on_front": id(p) in on} for p in f.points]
    return rows
