"""Projection and sampling kernels: round trips, fallback, batch/scalar agreement, wrap/clamp."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from road_helpers import circular_gap, place

from tyrewear_gym.road import get_route, random_route
from tyrewear_gym.road.projection import (
    NO_HINT,
    RoutePoint,
    RouteSample,
    _chord_distance2,
    _nearest_chord,
    preview,
    project_batch,
    project_point,
    sample_profile,
    sample_scalar,
    wrap_angle,
)
from tyrewear_gym.road.route import R_X, R_Y, wrap_angle_np

ROUTES = {name: get_route(name) for name in ("straight", "oval", "city", "mountain", "country")}
ROUTES["random"] = random_route(7, 2000.0)
#: Round-trip tolerance, m: the kernels invert pose_at to micrometres; this leaves headroom.
TOL = 1e-4
#: Offsets stay this fraction of the half width inside the edge, -.
EDGE = 0.999


@settings(max_examples=300, deadline=None)
@given(
    name=st.sampled_from(sorted(ROUTES)),
    frac=st.floats(0.0, 1.0),
    side=st.floats(-EDGE, EDGE),
    drift=st.integers(-20, 20),
)
def test_point_at_known_s_and_offset_projects_back(name, frac, side, drift):
    route = ROUTES[name]
    ra = route.arrays
    s = frac * route.length
    offset = side * route.half_width
    x, y = place(route, s, offset)
    hint = int(s / ra.ds) + drift  # a slightly stale hint, as after a step
    if route.closed:
        hint %= route.n_samples - 1
    for h in (max(hint, 0), NO_HINT):
        sp, op, hp, index = project_point(ra, x, y, h)
        assert circular_gap(route, sp, s) < TOL
        assert op == pytest.approx(offset, abs=TOL)
        assert abs(wrap_angle(hp - route.pose_at(s)[2])) < TOL
        assert 0 <= index < route.n_samples - 1


def test_seam_of_the_loop():
    route = ROUTES["oval"]
    ra = route.arrays
    last = route.n_samples - 2
    for s in (route.length - 0.2, 0.0, 0.2):
        x, y = place(route, s, -1.5)
        for hint in (0, last, NO_HINT):
            sp, op, _, _ = project_point(ra, x, y, hint)
            assert circular_gap(route, sp, s) < TOL and 0.0 <= sp < route.length
            assert op == pytest.approx(-1.5, abs=TOL)


def test_global_fallback_after_a_jump():
    route = ROUTES["mountain"]
    ra = route.arrays
    x, y = place(route, 2500.0, 1.0)
    far_hint = int(100.0 / ra.ds)
    sp, op, _, index = project_point(ra, x, y, far_hint)
    assert sp == pytest.approx(2500.0, abs=TOL) and op == pytest.approx(1.0, abs=TOL)
    assert abs(index - 2500.0 / ra.ds) <= 1


def test_left_is_positive_and_s_continuous_outside_a_bend():
    route = ROUTES["city"]  # sharp corners: 12-20 m radii
    ra = route.arrays
    s = np.linspace(160.0, 190.0, 3001)
    x, y = place(route, s, 2.5)
    out = np.array([project_point(ra, xi, yi, NO_HINT)[:2] for xi, yi in zip(x, y, strict=True)])
    assert np.all(out[:, 1] > 0)
    assert np.all(np.diff(out[:, 0]) > 0) and np.abs(out[:, 0] - s).max() < TOL


def test_open_route_clamps_beyond_the_ends():
    route = ROUTES["straight"]
    sp, op, _, _ = project_point(route.arrays, -20.0, 1.0, NO_HINT)
    assert (sp, op) == (0.0, pytest.approx(1.0))
    sp, op, _, _ = project_point(route.arrays, route.length + 20.0, -1.0, 5)
    assert (sp, op) == (route.length, pytest.approx(-1.0))


def test_non_finite_point_rejected():
    with pytest.raises(ValueError, match="finite"):
        project_point(ROUTES["oval"].arrays, math.nan, 0.0, 0)


@pytest.mark.parametrize("name", ["oval", "country"])
def test_a_station_that_is_not_finite_samples_nan(name):
    """The sampling kernel does not raise (the step's samples would pay for it) and reads no
    table entry it should not: a NaN station gives NaN; an infinite one clamps to an open
    route's end and is NaN on a loop, where it has no place."""
    route = ROUTES[name]
    assert all(math.isnan(v) for v in sample_profile(route.arrays, math.nan))
    for s, end in ((math.inf, route.length), (-math.inf, 0.0)):
        sample = sample_profile(route.arrays, s)
        if route.closed:
            assert all(math.isnan(v) for v in sample)
        else:
            assert sample == sample_profile(route.arrays, end)


@pytest.mark.parametrize("name", ["oval", "city"])
def test_batch_agrees_with_scalar(name):
    route = ROUTES[name]
    ra = route.arrays
    rng = np.random.default_rng(3)
    s = rng.uniform(0.0, route.length, 64)
    x, y = place(route, s, rng.uniform(-2.0, 2.0, 64))
    hint = (s / ra.ds).astype(np.int64)
    out = [np.empty(64), np.empty(64), np.empty(64), np.empty(64, dtype=np.int64)]
    project_batch(ra, x, y, hint, *out)
    for k in range(64):
        assert tuple(o[k] for o in out) == project_point(ra, x[k], y[k], hint[k])
    project_batch(ra, x, y, hint, out[0], out[1], out[2], hint)  # hints updated in place
    np.testing.assert_array_equal(hint, out[3])
    with pytest.raises(ValueError, match="one length"):
        project_batch(ra, x, y[:3], hint, *out)


@pytest.mark.parametrize("name", ["oval", "country", "mountain"])
def test_sample_scalar_matches_route_methods(name):
    route = ROUTES[name]
    for s in np.linspace(-30.0, route.length + 30.0, 57):
        point = sample_scalar(route.arrays, s)
        assert isinstance(point, RoutePoint) and isinstance(point.sample, RouteSample)
        x, y, heading = route.pose_at(s)
        assert point.x == pytest.approx(x, abs=1e-12)
        assert point.y == pytest.approx(y, abs=1e-12)
        assert point.heading == pytest.approx(heading, abs=1e-12)
        assert point.z == pytest.approx(route.elevation_at(s), abs=1e-12)
        want = RouteSample(
            curvature=route.curvature_at(s),
            speed_limit=route.speed_limit_at(s),
            friction=route.friction_at(s),
            grade=route.grade_at(s),
        )
        sample = sample_profile(route.arrays, s)
        assert isinstance(sample, RouteSample) and sample == point.sample
        assert sample == pytest.approx(want, abs=1e-12)


def test_sample_profile_fields_name_their_rows():
    # One field per quantity, in the declared order; a swapped row would show here.
    route = ROUTES["mountain"]
    s = 700.0  # on a climbing leg: every field differs from the others
    sample = sample_profile(route.arrays, s)
    assert RouteSample._fields == ("curvature", "speed_limit", "friction", "grade")
    assert sample.grade == pytest.approx(route.elevation.grade(s), abs=1e-9) and sample.grade > 0
    assert sample.speed_limit == route.speed_limit_at(s) and sample.friction == 1.0


def test_preview_wraps_on_loops_and_clamps_on_open_routes():
    distances = np.array([0.0, 10.0, 50.0, 200.0])
    for route in (ROUTES["oval"], ROUTES["city"]):
        s = np.array([0.0, route.length - 20.0])
        curv, limit = np.empty((2, 4)), np.empty((2, 4))
        preview(route.arrays, s, distances, curv, limit)
        ahead = s[:, None] + distances[None, :]
        np.testing.assert_allclose(curv, route.curvature_at(ahead), atol=1e-12)
        np.testing.assert_allclose(limit, route.speed_limit_at(ahead), atol=1e-12)
    # Past the end of an open route the preview repeats the final sample.
    assert limit[1, 2] == limit[1, 3] == route.speed_limit_at(route.length)
    with pytest.raises(ValueError, match="shape"):
        preview(route.arrays, s, distances, np.empty((2, 3)), limit)


@settings(deadline=None)
@given(st.floats(-1e4, 1e4))
def test_wrap_angle_range(angle):
    w = wrap_angle(angle)
    assert -math.pi < w <= math.pi
    assert math.isclose(math.cos(w), math.cos(angle), abs_tol=1e-9)
    assert math.isclose(math.sin(w), math.sin(angle), abs_tol=1e-9)


def test_wrap_angle_edges():
    assert wrap_angle(math.pi) == math.pi
    assert wrap_angle(-math.pi) == math.pi
    assert wrap_angle(3 * math.pi) == pytest.approx(math.pi)
    assert abs(wrap_angle(-1e-300)) < 1e-15
    angles = np.linspace(-20.0, 20.0, 1001)
    np.testing.assert_array_equal(wrap_angle_np(angles), [wrap_angle(a) for a in angles])


def _plain_nearest(ra, px, py, first, count):
    """The nearest sample of the window, every sample scanned: what the block scan must find."""
    n_chords = ra.table.shape[1] - 1
    best_j, best_d2 = first, np.inf
    for k in range(count):
        j = first + k if first + k < n_chords else first + k - n_chords
        d2 = (ra.table[R_X, j] - px) ** 2 + (ra.table[R_Y, j] - py) ** 2
        if d2 < best_d2:
            best_j, best_d2 = j, d2
    return best_j


def _chord_ends_at(ra, chord, sample):
    n_chords = ra.table.shape[1] - 1
    before = sample - 1 if sample > 0 else (n_chords - 1 if ra.closed else 0)
    return chord in (min(sample, n_chords - 1), before)


@settings(max_examples=300, deadline=None)
@given(name=st.sampled_from(sorted(ROUTES)), frac=st.floats(0.0, 1.0),
       lateral=st.floats(-60.0, 60.0), start=st.floats(0.0, 1.0), width=st.floats(0.0, 1.0))
def test_the_block_scan_finds_the_nearest_sample_of_a_plain_scan(name, frac, lateral, start,
                                                                 width):
    """Passing blocks over never changes the nearest sample (docs: ``_nearest_chord``): for
    points on and far off the road, in windows of any start and length, the chord it returns
    is one that meets the sample a scan of every sample finds, with that chord's distance."""
    ra = ROUTES[name].arrays
    n_chords = ra.table.shape[1] - 1
    s = frac * ra.length
    p = sample_scalar(ra, s)
    px, py = p.x - math.sin(p.heading) * lateral, p.y + math.cos(p.heading) * lateral
    first = min(int(start * n_chords), n_chords - 1)
    limit = n_chords if ra.closed else n_chords + 1 - first
    count = max(1, int(width * limit))
    chord, d2 = _nearest_chord(ra, px, py, first, count)
    assert _chord_ends_at(ra, chord, _plain_nearest(ra, px, py, first, count))
    assert d2 == _chord_distance2(ra, chord, px, py)


@pytest.mark.parametrize("name", sorted(ROUTES))
def test_max_chord_is_the_longest_chord(name):
    ra = ROUTES[name].arrays
    assert ra.max_chord == float(np.hypot(np.diff(ra.x), np.diff(ra.y)).max())
    assert 0.0 < ra.max_chord <= ra.ds * (1 + 1e-6)
