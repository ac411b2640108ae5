"""The report layer of the studies and of agents' evaluation: tables as CSV and Markdown,
figures, and the command-line frame.

A table is a sequence of rows, each a mapping from column name to value; :class:`Column` says
how a column is headed and formatted. Studies build rows; this module writes them. Figures are
matplotlib ``Figure`` objects on the Agg canvas (:func:`new_figure`), never pyplot's global
state, and matplotlib is imported only when one is drawn, so importing a study never imports
it.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import math
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..outputs import OutputFolderError, check_output_folder

Row = Mapping[str, Any]

#: Resolution of every figure, dots per inch.
FIGURE_DPI: int = 120
#: Numbers in a column CSV (:func:`write_columns_csv`): ten significant digits.
CSV_NUMBER_FORMAT: str = "%.10g"
#: A mean of this magnitude or more is shown without decimals by :func:`mean_std_cell`.
WHOLE_NUMBER_FROM: float = 100.0
#: Decimals :func:`mean_std_cell` shows below :data:`WHOLE_NUMBER_FROM`.
SMALL_NUMBER_DECIMALS: int = 2
#: How a value that was not measured (NaN) is shown in a table.
MISSING: str = "-"


@dataclasses.dataclass(frozen=True)
class Column:
    """One column: the row key, its heading, and a format spec for numbers (``".3g"``)."""

    key: str
    heading: str
    fmt: str = ".3g"

    def cell(self, row: Row) -> str:
        value = row.get(self.key, "")
        if isinstance(value, bool):
            return "yes" if value else "no"
        if isinstance(value, float):
            if math.isnan(value):
                return MISSING
            return format(value, self.fmt)
        return str(value)


def markdown_table(rows: Sequence[Row], columns: Sequence[Column]) -> str:
    """A GitHub-flavoured Markdown table of ``rows``; pipes inside cells are escaped."""
    lines = ["| " + " | ".join(c.heading for c in columns) + " |",
             "|" + "---|" * len(columns)]
    # A pipe inside a cell (as in ``|n - 1|``) would end it: escaped.
    lines += ["| " + " | ".join(c.cell(r).replace("|", "\\|") for c in columns) + " |"
              for r in rows]
    return "\n".join(lines)


def mean_std_cell(mean: float, std: float) -> str:
    """``mean ± std``, whole numbers from :data:`WHOLE_NUMBER_FROM` up, else two decimals;
    ``inf`` for an infinite mean, :data:`MISSING` for NaN."""
    if math.isnan(mean):
        return MISSING
    if not math.isfinite(mean):
        return "inf"
    digits = 0 if abs(mean) >= WHOLE_NUMBER_FROM else SMALL_NUMBER_DECIMALS
    return f"{mean:.{digits}f} ± {std:.{digits}f}"


def write_csv(path: Path, rows: Sequence[Row], keys: Sequence[str]) -> None:
    """``rows`` as CSV with the columns ``keys``, numbers at full precision."""
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(keys), extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)


def write_columns_csv(path: Path, names: Sequence[str], columns: Sequence[np.ndarray],
                      fmt: str = CSV_NUMBER_FORMAT) -> None:
    """Equal-length numeric arrays as the CSV columns ``names`` (a header line, then one row
    per element, each number in ``fmt``)."""
    if len(names) != len(columns):
        raise ValueError(f"{len(names)} names for {len(columns)} columns: expected one each")
    np.savetxt(path, np.column_stack(columns), delimiter=",", header=",".join(names),
               comments="", fmt=fmt)


def new_figure(size_in: tuple[float, float], dpi: int = FIGURE_DPI):
    """A matplotlib ``Figure`` of ``size_in`` (width, height in inches) on the Agg canvas with
    the constrained layout; ``fig.savefig(path)`` writes it."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size_in, dpi=dpi, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def out_dir_problem(path: Path) -> str | None:
    """Why ``path`` cannot be an output folder (empty, a file or below one, or not writable:
    :func:`tyrewear_gym.outputs.check_output_folder`), or None. Creates nothing."""
    try:
        check_output_folder(path)
    except OutputFolderError as exc:
        return str(exc)
    return None


def study_parser(prog: str, description: str, out_default: Path | None = None,
                 out_help: str = "folder for the outputs") -> argparse.ArgumentParser:
    """The parser every study starts from: ``--out DIR``, required unless ``out_default``."""
    parser = argparse.ArgumentParser(prog=prog, description=description)
    if out_default is None:
        parser.add_argument("--out", type=Path, required=True, help=out_help)
    else:
        parser.add_argument("--out", type=Path, default=out_default,
                            help=f"{out_help} (default %(default)s)")
    return parser


def prepare_out(parser: argparse.ArgumentParser, out: Path) -> Path:
    """``out`` made (with its parents) if missing; a parser error, before any work, if it
    cannot be an output folder (:func:`out_dir_problem`)."""
    problem = out_dir_problem(out)
    if problem is not None:
        parser.error(problem)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        parser.error(f"--out {str(out)!r}: {exc.strerror or exc}")
    return out


def study_main(prog: str, description: str, run: Callable[[Path], int],
               argv: Sequence[str] | None = None) -> int:
    """The command line every study shares: ``--out DIR`` (made if missing), then
    ``run(DIR)``, whose return value is the exit status."""
    parser = study_parser(prog, description)
    args = parser.parse_args(argv)
    return run(prepare_out(parser, args.out))
