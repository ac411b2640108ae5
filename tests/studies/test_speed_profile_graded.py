"""The optimiser on graded routes up to the route validator's 40 % (issue 29, item 10).

Properties: the fastest feasible profile passes its own simulation (its temperatures included),
so no trip time from it up is refused; a time weight never finds a trip faster than it; and the
least wear never rises as the trip time allowed rises (a bound, not a target: a quicker profile
that wears less is within it). The temperature bounds of docs/MODEL.md section 6.1 hold for
the optimiser's inputs.
"""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import tyrewear_gym.studies.speed_profile as sp
from tyrewear_gym.physics.constants import kmh
from tyrewear_gym.road import Route, Straight, VerticalProfile
from tyrewear_gym.road.vertical import MAX_GRADE

#: A coarse grid: every solve here takes about a second.
GRID = {"ds": 10.0, "dv": 1.0}
#: Allowance on the monotone wear: the temperature iteration's 1 % tolerance, doubled.
WEAR_RTOL = 0.02
#: The trip times' tolerance of the optimiser, and a little round-off.
TIME_RTOL = sp.DEFAULT_TIME_RTOL + 1e-6


def climb(grade: float, length: float = 400.0) -> Route:
    """A straight of constant ``grade``."""
    return Route([Straight(length)], f"grade {grade:+.0%}", speed_limit=kmh(100.0),
                 elevation=VerticalProfile(grades=(grade,)))


def crest(up: float, down: float, length: float = 600.0) -> Route:
    """Up ``up`` then down ``down`` (rise over run), joined at mid-route by a 60 m curve."""
    return Route([Straight(length)], f"crest {up:+.0%}/{down:+.0%}", speed_limit=kmh(100.0),
                 elevation=VerticalProfile(grades=(up, down), pvi_stations=(length / 2,),
                                           curve_lengths=(60.0,)))


def check_route(route: Route) -> None:
    fastest = sp.fastest_trip_time(route, **GRID)
    weighted = sp.optimal_speed_profile(route, time_weight=100.0, **GRID)
    assert weighted.trip_time_s >= fastest * (1.0 - TIME_RTOL)
    near = sp.optimal_speed_profile(route, trip_time=fastest * 1.01, **GRID)
    slow = sp.optimal_speed_profile(route, trip_time=fastest * 1.3, **GRID)
    assert near.trip_time_s <= fastest * 1.01 * (1.0 + TIME_RTOL)
    assert slow.trip_time_s <= fastest * 1.3 * (1.0 + TIME_RTOL)
    assert slow.total_wear_mm3 <= near.total_wear_mm3 * (1.0 + WEAR_RTOL)


def test_the_steepest_climb_accepts_every_trip_time_from_its_fastest():
    """At 40 % the fastest profile's own temperatures broke its friction wall a node further
    on at each pass; trip times just above it were refused ("cannot be made feasible")."""
    route = climb(MAX_GRADE, 1000.0)
    problem = sp.solver.Problem(route, **GRID)
    assert problem.fastest().evaluation.feasible
    check_route(route)


@settings(max_examples=4, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(up=st.floats(0.0, MAX_GRADE), down=st.floats(-MAX_GRADE, 0.0))
def test_graded_routes_keep_the_trip_time_properties(up, down):
    check_route(crest(up, down))


@pytest.mark.parametrize("temperature", [1.0, 100.0, 1000.0])
def test_an_unphysical_tyre_temperature_is_refused(temperature):
    """Issue 29, item 16: tyre_temperature=1000 K was accepted."""
    with pytest.raises(ValueError, match=rf"tyre_temperature={temperature!r} K: expected"):
        sp.optimal_speed_profile("straight", time_weight=1.0, tyre_temperature=temperature)
