"""The study and its report: the optimum against a constant cruise of the same trip time, the
Pareto front, CSV files, figures, Markdown and the command line
(``python -m tyrewear_gym.studies.speed_profile``), written through the studies' report layer
(:mod:`tyrewear_gym.studies.report`)."""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from tyrewear_gym.road import Route, resolve_route

from ..report import (
    Column,
    markdown_table,
    new_figure,
    prepare_out,
    study_parser,
    write_columns_csv,
)
from .constants import (
    CRUISE_FRACTION,
    DEFAULT_DS_M,
    DEFAULT_DV_MPS,
    DEFAULT_PARETO_POINTS,
    INITIAL_TIME_WEIGHT,
)
from .evaluate import ProfileEvaluation, evaluate
from .model import nodes, positive, track
from .pareto import ParetoFront, default_weights, sweep
from .solver import Problem, SpeedProfile, warm_up


@dataclasses.dataclass(frozen=True)
class StudyResult:
    """What :func:`run_study` computed.

    optimum: the wear-optimal profile at the cruise's trip time. cruise: the constant-speed
    cruise of the same trip time, evaluated by :func:`evaluate_profile`. cruise_speed_mps: its
    speed. pareto: the front. node_limit_mps, curvature_per_m: the route at the nodes / steps.
    solve_s: wall time of the optimum's solve (including its temperature iterations), s.
    warm_up_s: time the kernels took to compile or load before it, s (not in ``solve_s``).
    trip_time_source: how the trip time was chosen.
    """

    optimum: SpeedProfile
    cruise: ProfileEvaluation
    cruise_speed_mps: float
    pareto: ParetoFront
    node_limit_mps: np.ndarray
    curvature_per_m: np.ndarray
    solve_s: float
    warm_up_s: float
    trip_time_source: str

    @property
    def saving_mm3(self) -> float:
        """Wear the optimum saves against the cruise, mm^3."""
        return self.cruise.wear_mm3 - self.optimum.total_wear_mm3

    @property
    def saving_fraction(self) -> float:
        """The saving as a fraction of the cruise's wear."""
        return self.saving_mm3 / self.cruise.wear_mm3


def run_study(route: Route | str = "country", trip_time: float | None = None, *,
              v_start: float | None = None, v_end: float | None = None,
              pareto_weights: Sequence[float] | None = None,
              pareto_points: int = DEFAULT_PARETO_POINTS, **solver: object) -> StudyResult:
    """The optimum at a trip time against a constant-speed cruise of the same trip time.

    ``trip_time`` defaults to that of a constant cruise at :data:`CRUISE_FRACTION` of the
    route's lowest speed limit (so the cruise is legal everywhere); otherwise the cruise speed
    is the route's length over ``trip_time``. The optimum starts and ends at the cruise speed
    (the cruise's own boundary speeds, a like-for-like comparison) unless ``v_start`` /
    ``v_end`` say otherwise. The Pareto front shares those settings; its weights default to
    :func:`default_weights` around the optimum's weight.
    """
    route = resolve_route(route)
    if "ds" in solver:
        node_s = nodes(route, positive("ds", solver["ds"], "m"))  # type: ignore[arg-type]
    else:
        node_s = nodes(route, DEFAULT_DS_M)
    road = track(route, node_s)
    if trip_time is None:
        cruise_speed = CRUISE_FRACTION * float(road.node_limit.min())
        trip_time = route.length / cruise_speed
        source = (f"constant cruise at {CRUISE_FRACTION:.0%} of the route's lowest speed limit "
                  f"({road.node_limit.min():.4g} m/s)")
    else:
        trip_time = positive("trip_time", trip_time, "s")
        cruise_speed = route.length / trip_time
        source = "given"
    warm_up_s = warm_up()
    problem = Problem(route, v_start=cruise_speed if v_start is None else v_start,
                       v_end=cruise_speed if v_end is None else v_end, **solver)
    start = time.perf_counter()
    optimum = problem.optimise(trip_time, None)
    solve_s = time.perf_counter() - start
    cruise = evaluate(problem.track, np.full(problem.track.distance_m.shape, cruise_speed),
                       problem.model)
    weights = (default_weights(optimum.time_weight if math.isfinite(optimum.time_weight)
                               and optimum.time_weight > 0 else INITIAL_TIME_WEIGHT,
                               pareto_points)
               if pareto_weights is None else list(pareto_weights))
    pareto = sweep(problem, weights)
    return StudyResult(optimum, cruise, cruise_speed, pareto, problem.track.node_limit,
                       problem.track.curvature, solve_s, warm_up_s, source)


def write_profile_csv(profile: SpeedProfile, path: Path) -> None:
    """``distance_m,speed_mps,time_s,wear_mm3``, one row per node."""
    write_columns_csv(path, ("distance_m", "speed_mps", "time_s", "wear_mm3"),
                      (profile.distance_m, profile.speed_mps, profile.time_s, profile.wear_mm3))


def write_pareto_csv(front: ParetoFront, path: Path) -> None:
    """``time_weight_mm3_per_s,trip_time_s,wear_mm3``, one row per weight."""
    write_columns_csv(path, ("time_weight_mm3_per_s", "trip_time_s", "wear_mm3"),
                      (front.time_weight, front.trip_time_s, front.wear_mm3))


#: Figure sizes, inches (the resolution is the report layer's).
FIGURE_SIZE_IN: tuple[float, float] = (9.0, 6.0)
PARETO_SIZE_IN: tuple[float, float] = (6.0, 4.5)


def plot_profile(result: StudyResult, path: Path) -> None:
    """Speed against distance (optimum, cruise, speed limit) over the curvature."""
    p = result.optimum
    fig = new_figure(FIGURE_SIZE_IN)
    top, bottom = fig.subplots(2, 1, sharex=True, height_ratios=(2, 1))
    top.step(p.distance_m, result.node_limit_mps, where="mid", color="tab:red",
             linewidth=1.0, label="speed limit")
    top.plot(p.distance_m, p.speed_mps, color="tab:blue", label=(
        f"wear-optimal: {p.total_wear_mm3:.1f} mm$^3$ in {p.trip_time_s:.0f} s"))
    top.plot(p.distance_m, np.full_like(p.distance_m, result.cruise_speed_mps),
             color="tab:gray", linestyle="--", label=(
                 f"constant cruise: {result.cruise.wear_mm3:.1f} mm$^3$ in "
                 f"{result.cruise.time_s:.0f} s"))
    top.set_ylabel("Speed (m/s)")
    top.set_ylim(bottom=0.0)
    top.grid(True, alpha=0.3)
    top.legend(fontsize="small", loc="lower right")
    top.set_title(f"Wear-optimal speed profile, route {p.route_name!r}")
    mid = 0.5 * (p.distance_m[:-1] + p.distance_m[1:])
    bottom.plot(mid, result.curvature_per_m, color="tab:green")
    bottom.axhline(0.0, color="black", linewidth=0.5)
    bottom.set_xlabel("Distance (m)")
    bottom.set_ylabel("Curvature (1/m)")
    bottom.grid(True, alpha=0.3)
    fig.savefig(path)


def plot_pareto(result: StudyResult, path: Path) -> None:
    """Wear against trip time along the sweep, with the optimum and the cruise marked."""
    front, p = result.pareto, result.optimum
    fig = new_figure(PARETO_SIZE_IN)
    ax = fig.subplots()
    ax.plot(front.trip_time_s, front.wear_mm3, "o-", color="tab:blue",
            label="wear-optimal (time-weight sweep)")
    ax.plot([p.trip_time_s], [p.total_wear_mm3], "*", markersize=12, color="tab:orange",
            label="optimum at the study's trip time")
    ax.plot([result.cruise.time_s], [result.cruise.wear_mm3], "s", color="tab:gray",
            label="constant cruise")
    ax.set_xlabel("Trip time (s)")
    ax.set_ylabel("Tyre wear, four tyres (mm$^3$)")
    ax.set_yscale("log")
    ax.grid(True, alpha=0.3, which="both")
    ax.legend(fontsize="small")
    ax.set_title(f"Wear against trip time, route {p.route_name!r}")
    fig.savefig(path)


#: The summary's tables: the optimum beside the cruise, and the Pareto front.
COMPARISON_COLUMNS: tuple[Column, ...] = (Column("quantity", ""),
                                          Column("optimum", "Wear-optimal"),
                                          Column("cruise", "Constant cruise"))
PARETO_COLUMNS: tuple[Column, ...] = (Column("time_weight", "Time weight (mm^3/s)", ".4g"),
                                      Column("trip_time", "Trip time (s)", ".2f"),
                                      Column("wear", "Wear (mm^3)", ".3f"))


def summary_markdown(result: StudyResult) -> str:
    """The study's numbers as Markdown."""
    p, c = result.optimum, result.cruise
    rows = [
        ("Wear, four tyres (mm^3)", f"{p.total_wear_mm3:.3f}", f"{c.wear_mm3:.3f}"),
        ("Trip time (s)", f"{p.trip_time_s:.2f}", f"{c.time_s:.2f}"),
        ("Wear per km (mm^3/km)", f"{p.total_wear_mm3 / p.distance_m[-1] * 1e3:.3f}",
         f"{c.wear_mm3 / p.distance_m[-1] * 1e3:.3f}"),
        ("Wear per tyre FL/FR/RL/RR (mm^3)", "/".join(f"{w:.2f}" for w in p.tyre_wear_mm3),
         "/".join(f"{w:.2f}" for w in c.tyre_wear_mm3)),
        ("Feasible", "yes", "yes" if c.feasible else f"no: {c.reason}"),
    ]
    front = result.pareto
    pareto_rows = [{"time_weight": float(w), "trip_time": float(t), "wear": float(q)}
                   for w, t, q in zip(front.time_weight, front.trip_time_s, front.wear_mm3)]
    lines = [
        f"# Wear-optimal speed profile: route {p.route_name!r}",
        "",
        f"Route length {p.distance_m[-1]:.1f} m in {p.distance_m.size - 1} steps; trip time "
        f"{p.trip_time_s:.2f} s ({result.trip_time_source}); start and end at "
        f"{p.speed_mps[0]:.4g} and {p.speed_mps[-1]:.4g} m/s.",
        "",
        f"Saving against the constant cruise at {result.cruise_speed_mps:.4g} m/s of the same "
        f"trip time: **{result.saving_mm3:.3f} mm^3 ({result.saving_fraction:.1%})**.",
        "",
        markdown_table([dict(zip(("quantity", "optimum", "cruise"), r)) for r in rows],
                       COMPARISON_COLUMNS),
        "",
        f"Solve: {result.solve_s:.3f} s (one core; kernels compiled or loaded beforehand in "
        f"{result.warm_up_s:.2f} s), {p.iterations} temperature iteration(s), "
        f"temperature residual {p.temperature_residual:.2e}, time weight "
        f"{p.time_weight:.4g} mm^3/s; the lattice optimum before refinement wore "
        f"{p.lattice_wear_mm3:.3f} mm^3; the fastest feasible trip "
        f"{p.fastest_trip_time_s:.2f} s.",
        "",
        "## Pareto front (wear against trip time)",
        "",
        markdown_table(pareto_rows, PARETO_COLUMNS),
    ]
    return "\n".join(lines) + "\n"


def write_study(result: StudyResult, out_dir: Path) -> str:
    """Write ``profile.csv``, ``profile.png``, ``pareto.csv``, ``pareto.png`` and
    ``summary.md`` into ``out_dir`` (created); returns the summary."""
    out_dir.mkdir(parents=True, exist_ok=True)
    write_profile_csv(result.optimum, out_dir / "profile.csv")
    write_pareto_csv(result.pareto, out_dir / "pareto.csv")
    plot_profile(result, out_dir / "profile.png")
    plot_pareto(result, out_dir / "pareto.png")
    text = summary_markdown(result)
    (out_dir / "summary.md").write_text(text)
    return text


def main(argv: Sequence[str] | None = None) -> None:
    """``python -m tyrewear_gym.studies.speed_profile --route NAME [--trip-time T] --out DIR``."""
    parser = study_parser(
        "python -m tyrewear_gym.studies.speed_profile",
        "Wear-optimal speed profile of a route against a constant cruise of the same trip "
        "time, and the Pareto front of wear against trip time.",
        out_default=Path("results/speed_profile"),
        out_help="directory for the CSV files, figures and summary.md (created)")
    parser.add_argument("--route", default="country",
                        help="built-in route name or route .json file (default %(default)s)")
    parser.add_argument("--trip-time", type=float, default=None,
                        help="trip time, s (default: a constant cruise at "
                             f"{CRUISE_FRACTION * 100:.0f}%% of the route's lowest speed "
                             "limit)")
    parser.add_argument("--ds", type=float, default=DEFAULT_DS_M, help="distance step, m")
    parser.add_argument("--dv", type=float, default=DEFAULT_DV_MPS, help="speed step, m/s")
    parser.add_argument("--v-start", type=float, default=None,
                        help="start speed, m/s (default: the cruise speed)")
    parser.add_argument("--v-end", type=float, default=None,
                        help="end speed, m/s (default: the cruise speed)")
    parser.add_argument("--pareto-points", type=int, default=DEFAULT_PARETO_POINTS,
                        help="time weights of the Pareto sweep (default %(default)s)")
    args = parser.parse_args(argv)
    prepare_out(parser, args.out)
    result = run_study(args.route, args.trip_time, v_start=args.v_start, v_end=args.v_end,
                       pareto_points=args.pareto_points, ds=args.ds, dv=args.dv)
    text = write_study(result, args.out)
    p, c = result.optimum, result.cruise
    print(f"optimum: {p.total_wear_mm3:.3f} mm^3 in {p.trip_time_s:.2f} s; constant cruise at "
          f"{result.cruise_speed_mps:.4g} m/s: {c.wear_mm3:.3f} mm^3 in {c.time_s:.2f} s; "
          f"saving {result.saving_mm3:.3f} mm^3 ({result.saving_fraction:.1%}); "
          f"solve {result.solve_s:.3f} s")
    print(text)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
