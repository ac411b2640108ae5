"""agents.optimum: the wear-optimal front as driven in the env (issue 13 item 2).

Hand-made fronts check the interpolation and the flags; a coarse grid on the straight checks
that the optimum's own row lands on the front it is measured against (within +-3 %), that
fronts are cached by the episode's conditions, and that random routes work.
"""

from __future__ import annotations

import collections
import math
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from agents.evaluation import (
    OPTIMUM_LABEL,
    RANDOM_ROUTE,
    evaluate_agents,
    make_env,
)
from agents.optimum import (
    DrivenFront,
    DrivenPoint,
    FrontSettings,
    FrontUnavailable,
    OptimumFronts,
    Planner,
    nondominated,
    reward_time_weight,
)
from tyrewear_gym.drivers import CruiseController, EcoController
from tyrewear_gym.envs import RewardWeights

#: The coarse grid of the integration tests (the straight solves in tenths of a second).
COARSE = FrontSettings(points=3, ds=20.0, dv=1.0)
#: The issue's bound on the optimum's own gap, %.
OWN_GAP_PERCENT = 3.0
KM = 1.0  # the hand-made points drive exactly one km


def _point(trip_time: float, wear_per_km: float, success: bool = True) -> DrivenPoint:
    profile = SimpleNamespace(distance_m=np.array([0.0, 1000.0 * KM]))
    return DrivenPoint(trip_time, trip_time, wear_per_km * KM, trip_time, wear_per_km * KM,
                       1000.0 * KM, success, profile)


def _front(*points: DrivenPoint) -> DrivenFront:
    return DrivenFront(conditions=None, points=points)


# --- the gap on a hand-made front ------------------------------------------------------------
def test_gap_at_a_node_and_between_nodes_is_log_linear():
    front = _front(_point(100.0, 100.0), _point(200.0, 25.0))
    assert front.gap(100.0, 110.0).percent == pytest.approx(10.0)
    # Halfway in trip time, the geometric mean in wear: sqrt(100 * 25) = 50.
    assert front.wear_per_km_at(150.0) == pytest.approx(50.0)
    assert front.gap(150.0, 60.0).percent == pytest.approx(20.0)
    assert front.gap(200.0, 20.0).percent == pytest.approx(-20.0)
    assert front.gap(150.0, 60.0).note == ""


def test_a_trip_time_outside_the_front_is_flagged_not_extrapolated():
    front = _front(_point(100.0, 100.0), _point(200.0, 25.0))
    fast, slow = front.gap(99.0, 50.0), front.gap(201.0, 10.0)
    assert math.isnan(fast.percent) and "faster (99.0 s)" in fast.note and "100.0 s" in fast.note
    # What can be said without extrapolating: bounds from the front's ends.
    assert "at most -50.0 %" in fast.note
    assert math.isnan(slow.percent) and "slower (201.0 s)" in slow.note
    assert "at least -60.0 %" in slow.note
    assert math.isnan(front.wear_per_km_at(99.0)) and math.isnan(front.wear_per_km_at(201.0))
    empty = DrivenFront(None, (_point(100.0, 10.0, success=False),), notes=("it crashed",))
    assert math.isnan(empty.gap(100.0, 10.0).percent)
    assert "it crashed" in empty.gap(100.0, 10.0).note


def test_dominated_and_unfinished_drives_are_not_on_the_front():
    fast, slow = _point(100.0, 100.0), _point(200.0, 25.0)
    worse = _point(150.0, 120.0)  # slower than `fast` and wears more
    crashed = _point(120.0, 1.0, success=False)
    assert nondominated([slow, worse, crashed, fast]) == (fast, slow)


@settings(max_examples=80, deadline=None)
@given(st.lists(st.tuples(st.floats(10.0, 1000.0), st.floats(1.0, 1e4), st.booleans()),
                min_size=1, max_size=12),
       st.floats(10.0, 1000.0))
def test_the_front_is_monotone_whatever_the_drives(drives, t):
    front = _front(*(_point(a, b, ok) for a, b, ok in drives))
    f = front.front
    assert all(p.success for p in f)
    times = [p.trip_time_s for p in f]
    wear = [p.wear_per_km for p in f]
    assert times == sorted(times) and len(set(times)) == len(times)
    assert all(a > b for a, b in zip(wear, wear[1:]))
    if f:
        lo, hi = front.trip_time_range_s
        inside = lo <= t <= hi
        assert math.isfinite(front.wear_per_km_at(t)) == inside
        if inside:  # no faster drive wears less than the front says
            assert front.wear_per_km_at(t) <= min(w for s, w in zip(times, wear) if s <= t) \
                * (1 + 1e-12)


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"points": 1}, "FrontSettings.points=1"),
    ({"points": 2.5}, "FrontSettings.points=2.5"),
    ({"ds": -5.0}, "FrontSettings.ds=-5.0"),
    ({"dv": 0.0}, "FrontSettings.dv=0.0"),
    ({"margin": 1.0}, "FrontSettings.margin=1.0"),
    ({"extensions": -1}, "FrontSettings.extensions=-1"),
    ({"aim": "yes"}, "FrontSettings.aim='yes'"),
])
def test_bad_settings_name_the_value(kwargs, message):
    with pytest.raises((ValueError, TypeError), match=message.replace(".", r"\.")):
        FrontSettings(**kwargs)


# --- driven in the env (the straight, coarse grid) -------------------------------------------
#: One car on one day for every episode (the default env draws payload and air): one front
#: serves them all.
FIXED = {"randomisation": {}, "air_temperature": 295.0}


@pytest.fixture(scope="module")
def straight():
    fronts = OptimumFronts(COARSE)
    results = evaluate_agents({"cruise": CruiseController(), "eco": EcoController()},
                              route="straight", episodes=2, seed=3, fronts=fronts,
                              optimum_at="cruise", env_kwargs=FIXED)
    return fronts, results


def test_the_optimum_row_lies_on_the_front_it_is_measured_against(straight):
    _, results = straight
    for ep in results[OPTIMUM_LABEL]:
        assert ep.success
        assert abs(ep.wear_gap_to_optimum) <= OWN_GAP_PERCENT, ep.gap_note
    # ... at the trip time it was asked for (cruise's), to the drive's own 0.5 %.
    for opt, cruise in zip(results[OPTIMUM_LABEL], results["cruise"]):
        assert opt.time == pytest.approx(cruise.time, rel=0.005)


def test_every_finished_agent_gets_a_gap_from_the_driven_front(straight):
    fronts, results = straight
    (front,) = fronts.fronts
    for ep in results["cruise"] + results["eco"]:
        assert math.isfinite(ep.wear_gap_to_optimum), ep.gap_note
        expected = (ep.wear_per_km.sum() / front.wear_per_km_at(ep.time) - 1.0) * 100.0
        assert ep.wear_gap_to_optimum == pytest.approx(expected)
    # The cruise brakes for nothing on a straight, but it holds the limit from the start where
    # the optimum eases: it wears more than the optimum at its own trip time.
    assert results["cruise"][0].wear_gap_to_optimum > 0.0


def test_fronts_are_cached_by_the_episodes_conditions(straight):
    fronts, results = straight
    assert len(fronts.fronts) == 1  # two seeds of an unrandomised env: one front
    solves, seconds = fronts.solves, fronts.seconds
    env = make_env("straight", FIXED)
    cruise_time = results["cruise"][0].time
    front = fronts.front(env, 99, None, [cruise_time])  # another seed, the same car and air
    assert fronts.solves == solves and fronts.seconds == pytest.approx(seconds)
    assert front.conditions.payload_kg == 0.0 and seconds > 0.0
    heavy = make_env("straight", {**FIXED, "randomisation": {"payload": (200.0, 300.0)}})
    other = fronts.front(heavy, 99, None, [cruise_time])
    assert other.conditions != front.conditions and len(fronts.fronts) == 2
    assert 200.0 <= other.conditions.payload_kg <= 300.0
    # The heavier car's optimum wears more at the same trip time.
    assert other.wear_per_km_at(cruise_time) > front.wear_per_km_at(cruise_time)


def test_random_routes_have_their_own_fronts():
    fronts = OptimumFronts(FrontSettings(points=2, ds=25.0, dv=1.0))
    results = evaluate_agents({"eco": EcoController()}, route=RANDOM_ROUTE, episodes=2, seed=5,
                              fronts=fronts)
    assert [ep.route for ep in results["eco"]] == ["random-5", "random-6"]
    assert len(fronts.fronts) == 2
    for ep in results["eco"]:
        assert ep.success and math.isfinite(ep.wear_gap_to_optimum), ep.gap_note


def test_a_target_asked_again_is_solved_and_driven_once(monkeypatch):
    """``--optimum-at 300`` on the straight asks for a trip the optimiser cannot reach: the
    extensions asked the same slowest target again and again (issue 29 item 16: four solves
    and four drives of one trip time). Solves are cached by their inputs."""
    from tyrewear_gym.studies.speed_profile.solver import Problem

    asked: collections.Counter = collections.Counter()
    optimise = Problem.optimise

    def counted(self, trip_time, time_weight):
        asked[(id(self), trip_time if trip_time is None else round(trip_time, 6),
               time_weight)] += 1
        return optimise(self, trip_time, time_weight)

    monkeypatch.setattr(Problem, "optimise", counted)
    fronts = OptimumFronts(COARSE)
    results = evaluate_agents({"cruise": CruiseController()}, route="straight", episodes=2,
                              seed=3, fronts=fronts, optimum_at=300.0, env_kwargs=FIXED)
    assert asked and max(asked.values()) == 1, asked
    assert fronts.solves == sum(asked.values())
    (front,) = fronts.fronts
    targets = [p.target_trip_time_s for p in front.points]
    assert len(targets) == len(set(targets)) == fronts.drives
    assert "the slowest optimum driven" in results[OPTIMUM_LABEL][0].gap_note


# --- the planner: the optimum at the reward's own price of a second ------------------------
def test_the_rewards_price_of_a_second_is_its_time_over_its_wear_weight():
    assert reward_time_weight(RewardWeights(time=2.0, wear=0.05)) == pytest.approx(40.0)
    with pytest.raises(FrontUnavailable, match="reward.wear=0.0"):
        reward_time_weight(RewardWeights(wear=0.0))


def test_the_planner_plans_before_it_drives():
    with pytest.raises(RuntimeError, match="before start_episode"):
        Planner(COARSE).predict(np.zeros(10))


def test_the_planner_solves_each_episodes_car_and_beats_cruises_return():
    # Two payloads: two solves; the planner trades time against wear at the reward's price,
    # which is what the return measures, so it returns more than the cruise on the straight.
    planner = Planner(COARSE)
    env_kwargs = {**FIXED, "randomisation": {"payload": (0.0, 300.0)}}
    results = evaluate_agents({"planner": planner, "cruise": CruiseController()},
                              route="straight", episodes=2, seed=3, env_kwargs=env_kwargs)
    assert len(planner._profiles) == 2
    for mine, cruise in zip(results["planner"], results["cruise"], strict=True):
        assert mine.success and mine.ret > cruise.ret
