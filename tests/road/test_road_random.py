"""Random routes: determinism, exact length, corner limits, no self-overlap."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from road_helpers import min_far_distance

from tyrewear_gym.road import Arc, random_route
from tyrewear_gym.road.random_route import (
    DEFAULT_LATERAL_ACCELERATION,
    DEFAULT_MAX_GRADE,
    GRADE_RUN_RANGE,
    MAX_NET_HEADING,
)
from tyrewear_gym.road.route import R_Z


def test_same_seed_same_route_other_seed_other_route():
    a, b = random_route(42), random_route(42)
    assert a == b
    np.testing.assert_array_equal(a.arrays.x, b.arrays.x)
    assert random_route(43) != a


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), length=st.floats(200.0, 4000.0))
def test_random_routes_are_valid(seed, length):
    route = random_route(seed, length)
    assert route.length == pytest.approx(length, abs=1e-6)
    assert route.name == f"random-{seed}" and not route.closed
    assert np.abs(route.arrays.heading).max() <= MAX_NET_HEADING + 1e-9
    assert min_far_distance(route) > 2.0 * route.half_width
    for seg in route.segments:
        if isinstance(seg, Arc):
            corner = math.sqrt(DEFAULT_LATERAL_ACCELERATION * seg.radius)
            limit = seg.speed_limit if seg.speed_limit is not None else route.speed_limit
            assert limit == pytest.approx(min(corner, route.speed_limit))


def test_parameters_are_honoured():
    route = random_route(1, 3000.0, speed_limit=20.0, min_radius=50.0, max_radius=60.0, name="r")
    radii = [s.radius for s in route.segments if isinstance(s, Arc)]
    assert radii and all(50.0 <= r <= 60.0 for r in radii)
    assert route.name == "r" and route.arrays.speed_limit.max() == 20.0


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"seed": -1}, "seed must be a non-negative integer, got -1"),
        ({"seed": 1.5}, "seed must be a non-negative integer, got 1.5"),
        ({"seed": 0, "length": 0.0}, r"random_route\.length must be > 0, got 0"),
        ({"seed": 0, "min_radius": 80.0, "max_radius": 50.0}, "max_radius must be >= min_radius"),
        ({"seed": 0, "min_radius": 2.0}, "min_radius must exceed half_width = 3.0 m, got 2.0"),
        ({"seed": 0, "max_grade": -0.01}, r"max_grade must be in \[0, 0\.4\], got -0\.01"),
        ({"seed": 0, "max_grade": 0.5}, r"max_grade must be in \[0, 0\.4\], got 0\.5"),
        ({"seed": 0, "length": 5.0}, r"is 5\.0 m long; a route must be at least"),
    ],
)
def test_bad_parameters(kwargs, match):
    with pytest.raises(ValueError, match=match):
        random_route(**kwargs)


# ------------------------------------------------------------------------------- heights

@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), length=st.floats(200.0, 6000.0),
       max_grade=st.floats(0.001, 0.12))
def test_heights_are_bounded_and_fit(seed, length, max_grade):
    route = random_route(seed, length, max_grade=max_grade)
    profile = route.elevation
    assert max(abs(g) for g in profile.grades) <= max_grade
    assert np.abs(route.arrays.grade).max() <= max_grade + 1e-12
    assert profile.end_of_curves <= route.length
    runs = np.diff([0.0, *profile.pvi_stations])
    assert np.all(runs >= GRADE_RUN_RANGE[0]) and np.all(runs <= GRADE_RUN_RANGE[1])


def test_heights_on_by_default_and_reproducible():
    a = random_route(5)
    assert DEFAULT_MAX_GRADE == 0.04 and not a.elevation.is_flat
    assert 0.0 < np.abs(a.arrays.grade).max() <= DEFAULT_MAX_GRADE
    assert a.elevation == random_route(5).elevation
    assert a.elevation != random_route(6).elevation


def test_heights_leave_the_plan_alone():
    hilly, level = random_route(9, 2500.0), random_route(9, 2500.0, max_grade=0.0)
    assert level.elevation.is_flat and hilly.segments == level.segments
    np.testing.assert_array_equal(hilly.arrays.table[:R_Z], level.arrays.table[:R_Z])


def test_coarse_spacing_is_refused():
    # Issue 11 item 6: sample_spacing=1000 left the road at 17.6 m.
    with pytest.raises(ValueError, match=r"Route 'random-0': sample_spacing = 1000\.0 m is too "
                                         r"coarse for its geometry: it must be <= 1\.98"):
        random_route(0, sample_spacing=1000.0)


def _seconds(length: float, repeats: int) -> float:
    """CPU seconds of the best of ``repeats`` builds (CPU time: other work on a loaded machine
    does not count)."""
    best = math.inf
    for _ in range(repeats):
        start = time.thread_time()
        random_route(0, length)
        best = min(best, time.thread_time() - start)
    return best


def test_a_long_route_builds_in_linear_time():
    # Issue 11 item 6: 1e6 m took more than 20 s, the build costing samples x segments.
    small, large = _seconds(2e5, 2), _seconds(1e6, 2)
    # Linear: 5 (a little more from caches, as the table outgrows them); samples x segments: 25.
    assert large / small < 12.0


def test_the_last_straight_is_never_a_sliver():
    # Seed 2117 at 6 km once ended its last bend 0.12 m before the end: a straight the
    # route's samples cannot resolve, so the route could not be built.
    from tyrewear_gym.road.random_route import MIN_LAST_STRAIGHT

    route = random_route(2117, 6000.0, max_grade=0.0625)
    assert route.length == pytest.approx(6000.0)
    assert route.segments[-1].length >= MIN_LAST_STRAIGHT
