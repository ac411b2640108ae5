"""Everything an evaluation writes: tables, figures and videos, through the studies' report
layer (:func:`write_outputs`)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from tyrewear_gym.studies import report

from ..optimum import DrivenFront, OptimumFronts
from .episodes import Episode
from .tables import (
    EPISODE_COLUMNS,
    FRONT_KEYS,
    Row,
    env_settings_markdown,
    episode_rows,
    front_rows,
    gap_notes_markdown,
    markdown_table,
    summarise,
    write_csv,
)

#: Figure sizes, inches.
TRACES_SIZE_IN: tuple[float, float] = (9.0, 9.0)
WEAR_TIME_SIZE_IN: tuple[float, float] = (6.5, 4.5)
#: Fronts drawn in ``wear_vs_time.png`` at most (random routes give one per episode).
MAX_FRONTS_DRAWN: int = 4
#: Points of a front's interpolated curve.
FRONT_CURVE_POINTS: int = 100


def _draw_front(ax, front: DrivenFront, label: str, color: str) -> None:
    pts = front.front
    if not pts:
        return
    lo, hi = front.trip_time_range_s
    t = np.linspace(lo, hi, FRONT_CURVE_POINTS)
    ax.plot(t, [front.wear_per_km_at(x) for x in t], "-", color=color, linewidth=1.2,
            label=f"optimum as driven{label}")
    ax.plot([p.trip_time_s for p in pts], [p.wear_per_km for p in pts], "o", color=color,
            markerfacecolor="none")
    predicted = sorted(front.points, key=lambda p: p.predicted_trip_time_s)
    ax.plot([p.predicted_trip_time_s for p in predicted],
            [p.predicted_wear_per_km for p in predicted], ":", color=color, linewidth=1.0,
            label=f"optimum as predicted{label}")


def write_figures(results: Mapping[str, Sequence[Episode]], rows: Sequence[Row],
                  out: Path, fronts: Sequence[DrivenFront] = ()) -> list[Path]:
    """Speed, max tyre temperature and cumulative wear against distance (first episode of
    each agent), and the agents on the wear-per-km against trip-time plane with the fronts of
    the optimum (as driven, and as the optimiser predicted)."""
    paths = []
    fig = report.new_figure(TRACES_SIZE_IN)
    axes = fig.subplots(3, 1, sharex=True)
    for name, eps in results.items():
        ep = eps[0]
        axes[0].plot(ep.distance, ep.speed, label=name)
        axes[1].plot(ep.distance, ep.temperature.max(axis=1), label=name)
        axes[2].plot(ep.distance, ep.wear_mm3.sum(axis=1), label=name)
    axes[0].set_ylabel("speed [m/s]")
    axes[1].set_ylabel("hottest tyre [K]")
    axes[2].set_ylabel("cumulative wear, 4 tyres [mm³]")
    axes[2].set_xlabel("distance [m]")
    axes[0].legend()
    for ax in axes:
        ax.grid(alpha=0.3)
    paths.append(out / "traces.png")
    fig.savefig(paths[-1])

    fig = report.new_figure(WEAR_TIME_SIZE_IN)
    ax = fig.subplots()
    drawn = [f for f in fronts if f.front][:MAX_FRONTS_DRAWN]
    for i, f in enumerate(drawn):
        label = "" if len(drawn) == 1 else f" ({i})"
        _draw_front(ax, f, label, f"C{(len(rows) + i) % 10}")
    for i, r in enumerate(rows):
        ax.errorbar(r.mean["trip_time"], r.mean["wear_per_km"], xerr=r.std["trip_time"],
                    yerr=r.std["wear_per_km"], fmt="o", capsize=3, label=r.agent,
                    color=f"C{i % 10}")
    ax.set_xlabel("trip time [s]")
    ax.set_ylabel("wear, 4 tyres [mm³/km]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small")
    paths.append(out / "wear_vs_time.png")
    fig.savefig(paths[-1])
    return paths


def write_video(name: str, frames: Sequence[np.ndarray], out: Path, fps: int = 10) -> Path:
    """An MP4 through imageio when it is installed, else numbered PNGs in a folder."""
    safe = "".join(ch if ch.isalnum() or ch in "-_" else "_" for ch in name)
    try:
        import imageio.v2 as imageio

        path = out / f"{safe}.mp4"
        imageio.mimsave(path, list(frames), fps=fps)
        return path
    except (ImportError, ValueError, RuntimeError, OSError):
        from matplotlib.image import imsave

        folder = out / f"{safe}_frames"
        folder.mkdir(parents=True, exist_ok=True)
        for i, frame in enumerate(frames):
            imsave(folder / f"{i:05d}.png", frame)
        return folder


def write_outputs(results: Mapping[str, Sequence[Episode]], out: str | Path,
                  figures: bool = True, fronts: OptimumFronts | None = None,
                  env_kwargs: Mapping[str, Any] | None = None,
                  ) -> tuple[list[Row], dict[str, Path]]:
    """Tables (``summary.csv``/``.md``, ``episodes.csv``/``.md``, with ``fronts`` also
    ``fronts.csv``), figures and videos of ``results`` under ``out``. ``summary.md`` says the
    ``env_kwargs`` every episode was driven in."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    rows = summarise(results)
    files = {"csv": out / "summary.csv", "markdown": out / "summary.md",
             "episodes": out / "episodes.csv", "episodes_markdown": out / "episodes.md"}
    write_csv(rows, files["csv"])
    notes = gap_notes_markdown(rows)
    files["markdown"].write_text(markdown_table(rows) + "\n\n" + env_settings_markdown(env_kwargs)
                                 + "\n" + (f"\n{notes}\n" if notes else ""))
    per_episode = episode_rows(results)
    report.write_csv(files["episodes"], per_episode, [c.key for c in EPISODE_COLUMNS])
    files["episodes_markdown"].write_text(
        report.markdown_table(per_episode, EPISODE_COLUMNS) + "\n")
    driven = fronts.fronts if fronts is not None else []
    if fronts is not None:
        files["fronts"] = out / "fronts.csv"
        report.write_csv(files["fronts"], front_rows(driven), FRONT_KEYS)
    if figures:
        for p in write_figures(results, rows, out, driven):
            files[p.stem] = p
    for name, eps in results.items():
        if eps and eps[0].frames:
            files[f"video_{name}"] = write_video(name, eps[0].frames, out)
    return rows, files
