"""Figures of the studies (matplotlib, Agg canvas, no pyplot state).

matplotlib is imported inside the functions, so importing the studies (and the physics) never
imports it. The functions take plain arrays and labels; what to plot is decided by the study.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from .report import FIGURE_DPI, new_figure

#: Figure width per panel and height, inches; resolution, dots per inch.
PANEL_WIDTH_IN: float = 5.0
FIGURE_HEIGHT_IN: float = 4.0
DPI: int = FIGURE_DPI
#: Style of reference (Dunlop) and fitted lines.
REFERENCE_STYLE: dict = {"color": "black", "linestyle": "--", "linewidth": 1.2}
FIT_STYLE: dict = {"color": "tab:gray", "linestyle": ":", "linewidth": 1.2}


@dataclasses.dataclass(frozen=True)
class Panel:
    """One panel of a series figure: one line per run against distance (or time).

    ylabel: axis label with unit. values: one array per run. against_time: plot against time
    instead of distance. reference_slope: if given, a reference line ``slope * distance``
    (labelled ``reference_label``), e.g. Dunlop's wear per metre.
    """

    ylabel: str
    values: Sequence[np.ndarray]
    against_time: bool = False
    reference_slope: float | None = None
    reference_label: str = "Dunlop reference"


def _figure(n_panels: int):
    fig = new_figure((PANEL_WIDTH_IN * n_panels, FIGURE_HEIGHT_IN), DPI)
    return fig, fig.subplots(1, n_panels, squeeze=False)[0]


def plot_series(path: Path, title: str, distance_m: Sequence[np.ndarray],
                time_s: Sequence[np.ndarray], labels: Sequence[str],
                panels: Sequence[Panel]) -> None:
    """Quantities against distance (m) or time (s), one line per run, one panel each."""
    fig, axes = _figure(len(panels))
    for ax, panel in zip(axes, panels):
        xs = time_s if panel.against_time else distance_m
        for x, y, label in zip(xs, panel.values, labels):
            ax.plot(x, y, label=label)
        if panel.reference_slope is not None:
            x_max = max(float(np.max(x)) for x in distance_m)
            ax.plot([0.0, x_max], [0.0, panel.reference_slope * x_max],
                    label=panel.reference_label, **REFERENCE_STYLE)
        ax.set_xlabel("Time (s)" if panel.against_time else "Distance (m)")
        ax.set_ylabel(panel.ylabel)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize="small")
    fig.suptitle(title)
    fig.savefig(path)


def plot_final(path: Path, title: str, x: np.ndarray, y: np.ndarray, xlabel: str, ylabel: str,
               reference: float, reference_label: str,
               fit: tuple[float, float] | None = None) -> None:
    """Final values against the swept setting, a horizontal reference line and, if given, the
    power law ``fit = (prefactor, exponent)``."""
    fig, (ax,) = _figure(1)
    ax.plot(x, y, "o-", label="this model")
    ax.axhline(reference, label=reference_label, **REFERENCE_STYLE)
    if fit is not None:
        prefactor, exponent = fit
        xs = np.linspace(0.0, float(np.max(x)), 200)
        ax.plot(xs, prefactor * xs**exponent, label=f"power law, exponent {exponent:.2f}",
                **FIT_STYLE)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    ax.set_title(title)
    fig.savefig(path)
