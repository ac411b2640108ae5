"""Random routes: determinism, exact length, corner limits, no self-overlap."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from road_helpers import min_far_distance

from tyrewear_gym.road import Arc, random_route
from tyrewear_gym.road.random_route import DEFAULT_LATERAL_ACCELERATION, MAX_NET_HEADING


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
    ],
)
def test_bad_parameters(kwargs, match):
    with pytest.raises(ValueError, match=match):
        random_route(**kwargs)
