"""agents.evaluation and evaluate.py against the optimum (issue 13 item 2): the gap column on a
hand-made front, the flags of a trip time outside it, the optimum's row, and bad flags."""

from __future__ import annotations

import contextlib
import csv
import io
import json
import math
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from agents.cli import evaluate_main
from agents.evaluation import (
    COLUMNS,
    EPISODE_COLUMNS,
    OPTIMUM_LABEL,
    evaluate_agents,
    measure_gaps,
    summarise,
    write_outputs,
)
from agents.optimum import DrivenFront, DrivenPoint, FrontSettings, OptimumFronts, wear_per_km
from tyrewear_gym.drivers import CruiseController
from tyrewear_gym.road import load_route

#: The straight at a coarse optimiser grid: the CLI's whole run takes seconds.
COARSE_FLAGS = ["--route", "straight", "--front-ds", "20", "--front-dv", "1",
                "--front-points", "3"]


class HandFronts:
    """A stand-in for OptimumFronts that answers one hand-made front for every episode."""

    def __init__(self, front: DrivenFront) -> None:
        self.fronts = [front]

    def front(self, env, seed, options, trip_times) -> DrivenFront:
        return self.fronts[0]


def _point(trip_time: float, wear_per_km: float) -> DrivenPoint:
    profile = SimpleNamespace(distance_m=np.array([0.0, 1000.0]))
    return DrivenPoint(trip_time, trip_time, wear_per_km, trip_time, wear_per_km, 1000.0, True,
                       profile)


@pytest.fixture(scope="module")
def cruise():
    return evaluate_agents({"cruise": CruiseController()}, route="straight", episodes=1, seed=0)


def test_the_gap_column_is_the_wear_over_a_hand_made_front(cruise, tmp_path):
    ep = cruise["cruise"][0]
    wear = float(ep.wear_per_km.sum())
    # Points 5 s either side, at 1.2 and 0.8 times the cruise's wear: halfway in time, the
    # log-linear front is their geometric mean.
    front = DrivenFront(None, (_point(ep.time - 5.0, 1.2 * wear), _point(ep.time + 5.0,
                                                                         0.8 * wear)))
    expected = (1.0 / math.sqrt(1.2 * 0.8) - 1.0) * 100.0
    measured = measure_gaps(cruise, HandFronts(front), route="straight")
    assert measured["cruise"][0].wear_gap_to_optimum == pytest.approx(expected)
    assert measured["cruise"][0].gap_note == ""
    (row,) = summarise(measured)
    assert row.mean["wear_gap_to_optimum"] == pytest.approx(expected)
    assert row.gap_episodes == 1
    write_outputs(measured, tmp_path, figures=False)
    with open(tmp_path / "episodes.csv") as f:
        (line,) = list(csv.DictReader(f))
    assert list(line) == [c.key for c in EPISODE_COLUMNS]
    assert float(line["wear_gap_to_optimum"]) == pytest.approx(expected)
    with open(tmp_path / "summary.csv") as f:
        (summary,) = list(csv.DictReader(f))
    assert float(summary["wear_gap_to_optimum_mean"]) == pytest.approx(expected)
    assert "wear_gap_to_optimum [%]" in (tmp_path / "summary.md").read_text()


def test_a_trip_time_outside_the_front_is_flagged(cruise, tmp_path):
    ep = cruise["cruise"][0]
    wear = float(ep.wear_per_km.sum())
    slower = DrivenFront(None, (_point(ep.time + 1.0, wear), _point(ep.time + 9.0, wear / 2)))
    measured = measure_gaps(cruise, HandFronts(slower), route="straight")
    got = measured["cruise"][0]
    assert math.isnan(got.wear_gap_to_optimum)
    assert "faster" in got.gap_note and "fastest optimum as driven" in got.gap_note
    (row,) = summarise(measured)
    assert math.isnan(row.mean["wear_gap_to_optimum"]) and row.gap_episodes == 0
    write_outputs(measured, tmp_path, figures=False)
    assert "no gap in 1 of 1 episode(s): faster" in (tmp_path / "summary.md").read_text()
    with open(tmp_path / "episodes.csv") as f:
        (line,) = list(csv.DictReader(f))
    assert line["wear_gap_to_optimum"] == "nan" and "faster" in line["gap_note"]


def test_a_car_that_did_not_finish_has_no_gap(tmp_path):
    results = evaluate_agents({"cruise": CruiseController()}, route="straight", episodes=1,
                              seed=0, env_kwargs={"time_limit": 5.0})
    front = DrivenFront(None, (_point(1.0, 10.0), _point(1e4, 1.0)))
    got = measure_gaps(results, HandFronts(front), route="straight",
                       env_kwargs={"time_limit": 5.0})["cruise"][0]
    assert not got.success and math.isnan(got.wear_gap_to_optimum)
    assert got.gap_note == "did not finish"


def test_evaluate_with_the_optimum_writes_its_row_and_the_front(tmp_path, capsys):
    out = tmp_path / "results"
    assert evaluate_main(["--agents", "cruise", "eco", "--episodes", "1", "--optimum",
                          "--out", str(out), *COARSE_FLAGS]) == 0
    printed = capsys.readouterr().out
    assert "| optimum |" in printed and "optimum fronts: 1 front(s)" in printed
    for name in ("summary.csv", "summary.md", "episodes.csv", "episodes.md", "fronts.csv",
                 "traces.png", "wear_vs_time.png"):
        assert (out / name).is_file(), name
    with open(out / "episodes.csv") as f:
        rows = {r["agent"]: r for r in csv.DictReader(f)}
    assert set(rows) == {"cruise", "eco", OPTIMUM_LABEL}
    assert abs(float(rows[OPTIMUM_LABEL]["wear_gap_to_optimum"])) <= 3.0
    assert float(rows[OPTIMUM_LABEL]["trip_time"]) == pytest.approx(
        float(rows["cruise"]["trip_time"]), rel=0.005)
    for agent in ("cruise", "eco"):
        assert math.isfinite(float(rows[agent]["wear_gap_to_optimum"])), rows[agent]
    with open(out / "summary.csv") as f:
        summary = list(csv.DictReader(f))
    assert [r["agent"] for r in summary] == ["cruise", "eco", OPTIMUM_LABEL]
    assert all(f"{c}_mean" in summary[0] for c, _ in COLUMNS)
    with open(out / "fronts.csv") as f:
        driven = list(csv.DictReader(f))
    assert len(driven) >= 3 and any(r["on_front"] == "True" for r in driven)


def test_a_short_route_divides_wear_by_the_same_distance_on_both_sides(tmp_path):
    """On a 10 m JSON route, the episodes' wear per km divided by at least 100 m while the
    front's points divided by the real distance: the optimum's own row had a gap of -90 %
    (111.8 against 1,118 mm^3/km; issue 29 item 2). One wear per km serves both."""
    path = tmp_path / "ten.json"
    path.write_text(json.dumps({"name": "ten", "speed_limit": 20.0,
                                "segments": [{"type": "straight", "length": 10}]}))
    fronts = OptimumFronts(FrontSettings(points=3, ds=1.0, dv=0.5))
    results = evaluate_agents({"cruise": CruiseController()}, route=load_route(path),
                              episodes=1, seed=0, fronts=fronts, optimum_at="cruise")
    cruise, own = results["cruise"][0], results[OPTIMUM_LABEL][0]
    assert cruise.success and own.success
    # Over the distance it drove: 10 m, not a floor of 100 m.
    assert float(cruise.wear_per_km.sum()) == pytest.approx(
        cruise.wear_mm3[-1].sum() / (cruise.distance[-1] / 1000.0))
    assert abs(own.wear_gap_to_optimum) <= 3.0, own.gap_note
    (front,) = fronts.fronts
    fastest = front.front[0]
    assert fastest.wear_per_km == pytest.approx(
        float(wear_per_km(fastest.wear_mm3, fastest.distance_m, 10.0)))


def test_one_wear_per_km_keeps_a_stalled_cars_rate_finite():
    assert wear_per_km(1.0, 10.0, 10.0) == pytest.approx(100.0)  # a finished 10 m trip
    assert wear_per_km(1.0, 0.0, 10.0) == pytest.approx(200.0)  # stalled: half the route
    assert wear_per_km(1.0, 0.0, 5000.0) == pytest.approx(10.0)  # the env's 100 m floor
    assert wear_per_km(1.0, 2000.0) == pytest.approx(0.5)


def _fails(capsys, argv, message, tmp_path):
    out = tmp_path / "o"
    with pytest.raises(SystemExit) as exc:
        evaluate_main([*argv, "--out", str(out)])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err, err
    assert not out.exists()  # nothing was started


@pytest.mark.parametrize(("argv", "message"), [
    (["--front-points", "1"], "--front-points 1: FrontSettings.points=1: expected an integer"),
    (["--front-ds", "-5"], "--front-ds -5.0: FrontSettings.ds=-5.0"),
    (["--front-dv", "0"], "--front-dv 0.0: FrontSettings.dv=0.0"),
    (["--front-dv", "nan"], "--front-dv nan"),
    (["--optimum", "--optimum-at", "nobody"], "--optimum-at nobody: expected one of the "
                                              "agents ['cruise', 'eco']"),
    (["--optimum", "--optimum-at", "-3"], "--optimum-at -3: expected a trip time > 0 s"),
    (["--optimum", "--optimum-at", "inf"], "--optimum-at inf"),
    (["--optimum-at", "cruise"], "--optimum-at cruise: goes with --optimum"),
    (["--optimum", "--no-gap"], "--optimum cannot go with --no-gap"),
    (["--route", "random", "--profile", "p.csv"], "--profile p.csv: a profile is of one route"),
])
def test_bad_optimum_flags_fail_before_any_episode(capsys, tmp_path, argv, message):
    _fails(capsys, argv, message, tmp_path)


@settings(max_examples=15, deadline=None)
@given(st.integers(max_value=1))
def test_any_front_points_below_two_is_refused_naming_it(points):
    err = io.StringIO()
    with pytest.raises(SystemExit) as exc, contextlib.redirect_stderr(err):
        evaluate_main(["--front-points", str(points), "--out", "/nonexistent/never-made"])
    assert exc.value.code == 2
    assert f"--front-points {points}: FrontSettings.points={points}" in err.getvalue()
