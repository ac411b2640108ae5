"""Route: sampling against analytic geometry, closure, queries, immutability, pickling."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest

from tyrewear_gym.road import Arc, Clothoid, Route, RouteArrays, Straight, get_route
from tyrewear_gym.road.route import SAMPLED_FIELDS, wrap_angle_np
from tyrewear_gym.road.segments import LEFT, RIGHT, bend

RADIUS = 40.0
TURN = 2.0  # rad


@pytest.fixture(scope="module")
def arc_route():
    """A 100 m straight, then a left arc of RADIUS turning TURN rad (centre at (100, R))."""
    return Route([Straight(100.0), Arc(RADIUS * TURN, RADIUS, LEFT)], "arc")


def test_arc_curvature_chord_and_circle(arc_route):
    s = np.linspace(100.0, arc_route.length, 301)
    assert arc_route.curvature_at(s[1:]) == pytest.approx(1.0 / RADIUS)
    x, y, h = arc_route.pose_at(s)
    # Every point, sampled or interpolated, lies on the circle.
    np.testing.assert_allclose(np.hypot(x - 100.0, y - RADIUS), RADIUS, atol=1e-6)
    chord = math.hypot(x[-1] - x[0], y[-1] - y[0])
    assert chord == pytest.approx(2.0 * RADIUS * math.sin(TURN / 2.0), abs=1e-9)
    np.testing.assert_allclose(h, wrap_angle_np((s - 100.0) / RADIUS), atol=1e-12)


def test_sampling_is_uniform_and_ends_exactly(arc_route):
    ra = arc_route.arrays
    assert isinstance(ra, RouteArrays)
    assert arc_route.n_samples == ra.s.shape[0] and ra.ds <= arc_route.sample_spacing
    np.testing.assert_allclose(np.diff(ra.s), ra.ds)
    assert ra.s[-1] == arc_route.length == 100.0 + RADIUS * TURN
    assert ra.table.shape == (len(SAMPLED_FIELDS), ra.s.shape[0])
    assert ra.table.dtype == np.float64 and not ra.table.flags.writeable
    assert np.all(np.isfinite(ra.table))
    for row, name in enumerate(SAMPLED_FIELDS):
        assert getattr(ra, name) is not None and np.array_equal(getattr(ra, name), ra.table[row])


@pytest.mark.parametrize("name", ["oval", "country", "city", "mountain"])
def test_headings_continuous(name):
    ra = get_route(name).arrays
    step = np.abs(np.diff(ra.heading))
    assert step.max() <= np.abs(ra.curvature).max() * ra.ds * (1 + 1e-9)


def test_oval_closes():
    route = get_route("oval")
    ra = route.arrays
    assert route.closed
    assert (ra.x[-1], ra.y[-1]) == (ra.x[0], ra.y[0])
    assert ra.heading[-1] - ra.heading[0] == pytest.approx(2.0 * math.pi)
    x0, y0, h0 = route.pose_at(0.0)
    x1, y1, h1 = route.pose_at(route.length - 1e-9)
    assert math.hypot(x1 - x0, y1 - y0) < 1e-6 and abs(wrap_angle_np(h1 - h0)) < 1e-6


def test_closure_gap_is_reported():
    with pytest.raises(ValueError, match=r"does not close: its end is 116\.6\d* m from the start"):
        Route([Straight(100.0), *bend(30.0, math.pi, LEFT)], "u-turn", closed=True)


def test_small_closure_gap_is_spread():
    # A square with corners of radius 10 whose last side is 0.3 m short still closes.
    side = [Straight(80.0), Arc(10.0 * math.pi / 2, 10.0, LEFT)]
    segs = side * 3 + [Straight(79.7), side[1]]
    route = Route(segs, "square", closed=True)
    ra = route.arrays
    assert (ra.x[-1], ra.y[-1]) == (ra.x[0], ra.y[0])
    assert np.abs(np.diff(ra.x)).max() <= ra.ds * (1 + 1e-3)


def test_radius_must_exceed_half_width():
    with pytest.raises(ValueError, match=r"segments\[1\] has radius 2 m.*half_width = 3"):
        Route([Straight(10.0), Clothoid(5.0, 0.0, -0.5)], "tight")


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"half_width": -1.0}, r"half_width must be > 0, got -1"),
        ({"speed_limit": float("inf")}, r"speed_limit must be finite, got inf"),
        ({"friction": 2.0}, r"friction must be in \(0, 1.5\], got 2"),
        ({"sample_spacing": 0.0}, r"sample_spacing must be > 0, got 0"),
    ],
)
def test_route_arguments_validated(kwargs, match):
    with pytest.raises(ValueError, match=match):
        Route([Straight(10.0)], "bad", **kwargs)


def test_route_rejects_non_segments_and_empty():
    with pytest.raises(TypeError, match=r"segments\[1\] must be a Straight, Arc or Clothoid"):
        Route([Straight(10.0), 5.0])
    with pytest.raises(ValueError, match="must not be empty"):
        Route([])


def test_defaults_apply_where_segments_give_none():
    route = Route(
        [Straight(50.0), Straight(50.0, speed_limit=10.0, friction=0.6)],
        speed_limit=20.0,
        friction=0.9,
    )
    assert route.speed_limit_at(np.array([10.0, 60.0])) == pytest.approx([20.0, 10.0])
    assert route.friction_at(np.array([10.0, 60.0])) == pytest.approx([0.9, 0.6])


def test_wrap_and_clamp():
    loop, line = get_route("oval"), get_route("straight")
    s = np.array([[-10.0, 5.0], [3 * loop.length + 5.0, loop.length + 1.0]])
    x, y, h = loop.pose_at(s)
    assert x.shape == s.shape
    xr, yr, hr = loop.pose_at(np.mod(s, loop.length))
    np.testing.assert_allclose(x, xr, atol=1e-9)
    np.testing.assert_allclose(y, yr, atol=1e-9)
    assert line.pose_at(-50.0) == line.pose_at(0.0)
    assert line.pose_at(line.length + 50.0) == line.pose_at(line.length)
    assert isinstance(line.curvature_at(3.0), float)


def test_non_finite_s_rejected():
    with pytest.raises(ValueError, match="s must be finite, got nan"):
        get_route("city").pose_at(np.array([1.0, np.nan]))


def test_immutable_and_read_only_arrays():
    route = get_route("city")
    with pytest.raises(AttributeError, match="immutable"):
        route.name = "x"
    with pytest.raises(ValueError):
        route.arrays.x[0] = 1.0


def test_pickle_round_trip():
    route = get_route("mountain")
    clone = pickle.loads(pickle.dumps(route))
    assert clone == route and hash(clone) == hash(route)
    for a, b in zip(clone.arrays, route.arrays, strict=True):
        np.testing.assert_array_equal(a, b)


def test_equality_is_by_definition():
    a = Route([Straight(10.0)], "a")
    assert a == Route([Straight(10.0)], "a")
    assert a != Route([Straight(10.0)], "b")
    assert a != Route([Straight(10.0)], "a", half_width=2.0)
    assert "a" in repr(a) and "10.0 m" in repr(a)


def test_right_turns_have_negative_curvature():
    route = Route([Straight(10.0), Arc(20.0, 30.0, RIGHT)])
    assert route.curvature_at(20.0) == pytest.approx(-1.0 / 30.0)
