"""Numba kernels: project points onto a route and sample it, for the environment's step.

Every kernel takes a :class:`~tyrewear_gym.road.route.RouteArrays` and allocates nothing, so it
can run inside the environment's own ``@njit`` step (no boxing at all) or be called from Python.
Interpolation matches :class:`~tyrewear_gym.road.route.Route`'s methods exactly: linear in ``s``,
plus the circle's second-order bulge on positions. Closed routes wrap ``s`` modulo ``length``;
open routes clamp it to [0, length]. Returned headings are wrapped to (-pi, pi].

What the road asks of a car at a station is one record, :class:`RouteSample` (curvature, speed
limit, friction, grade), read by field name in compiled code and in Python alike. numba passes
it as a plain struct of four floats (no allocation); reading one field of it left the batched
step as fast as the positional tuple it replaced (``benchmarks/env_throughput.py``).

Projection finds the nearest chord (sample interval) via the nearest sample, first in a window
of :data:`LOCAL_WINDOW` m either side of a hint, and over the whole route when there is no hint
or the local answer is implausibly far (after a reset or teleport). On that chord it solves for
the point whose *normal* passes through the query, blending the two sample normals: unlike the
chord's foot of perpendicular, this keeps ``s`` continuous across samples on the outside of a
bend, and it inverts :meth:`Route.pose_at` plus a lateral offset to micrometres.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .._jit import kernel
from .route import (
    R_CURVATURE,
    R_FRICTION,
    R_GRADE,
    R_HEADING,
    R_S,
    R_SPEED_LIMIT,
    R_X,
    R_Y,
    R_Z,
)

#: Half width of the local search window around the hint, m: far more than a car travels in
#: one step, small enough (tens of metres) to keep the search a few hundred chords.
LOCAL_WINDOW: float = 25.0
#: A local result farther from the road than this many half widths triggers a global search.
GLOBAL_SEARCH_FACTOR: float = 2.0
#: Hint meaning "no idea where the car is": search globally.
NO_HINT: int = -1
#: Samples per block of the nearest-sample scan (:func:`_nearest_chord`): a block that cannot
#: hold the nearest sample costs one distance instead of one per sample.
SCAN_BLOCK: int = 8
#: Margin of the test that passes a block over, m: a micrometre, far above the round-off of a
#: distance on any route (about 1e-10 m at a thousand kilometres from the origin).
SCAN_MARGIN: float = 1e-6

_TWO_PI = 2.0 * math.pi


class RouteSample(NamedTuple):
    """What the road asks of a car at one station, from :func:`sample_profile`."""

    curvature: float  #: signed curvature of the centreline, 1/m (positive = left)
    speed_limit: float  #: posted limit, m/s
    friction: float  #: road friction factor, - (dry asphalt 1.0)
    grade: float  #: dz/ds, rise over run, - (positive uphill in the direction of travel)


class RoutePoint(NamedTuple):
    """The route at one station, from :func:`sample_scalar`: its pose and its sample."""

    x: float  #: centreline x, m
    y: float  #: centreline y, m
    z: float  #: centreline elevation, m
    heading: float  #: road heading, rad in (-pi, pi]
    sample: RouteSample  #: curvature, speed limit, friction and grade there

# Every denominator here is positive by construction (``ds``, ``length``, a chord's length,
# the norm of two blended unit normals less than pi apart), as ``kernel`` requires.


@kernel
def wrap_angle(angle: float) -> float:
    """Wrap an angle (rad) to (-pi, pi]."""
    r = math.pi - (math.pi - angle) % _TWO_PI
    # % can round up to exactly 2 pi for tiny negative arguments, which would give -pi.
    if r <= -math.pi:
        r += _TWO_PI
    return r


@kernel
def _locate(ra, s):
    """Sample interval and fraction in [0, 1] of ``s`` (m), wrapped or clamped.

    A ``s`` that is not finite gives interval 0 and a NaN fraction, so that what is sampled
    there is NaN too. It does not raise: a raise inside this kernel made every sample of the
    environment's step five times slower. The Python methods of
    :class:`~tyrewear_gym.road.route.Route` refuse such an ``s``.
    """
    if ra.closed:
        s = s % ra.length
    else:
        s = min(max(s, 0.0), ra.length)
    u = s / ra.ds
    if not u >= 0.0:  # NaN: int() of it is undefined
        return 0, math.nan
    i = min(int(u), ra.table.shape[1] - 2)
    return i, min(max(u - i, 0.0), 1.0)


@kernel
def _lerp(table, row, i, t):
    """Row ``row`` of the route's table, interpolated at fraction ``t`` of interval ``i``."""
    return table[row, i] + t * (table[row, i + 1] - table[row, i])


@kernel
def _profile(ra, i, t):
    """The :class:`RouteSample` at fraction ``t`` of sample interval ``i``."""
    return RouteSample(_lerp(ra.table, R_CURVATURE, i, t), _lerp(ra.table, R_SPEED_LIMIT, i, t),
                       _lerp(ra.table, R_FRICTION, i, t), _lerp(ra.table, R_GRADE, i, t))


@kernel
def sample_profile(ra, s):
    """What the road asks of a car at ``s`` (m): a :class:`RouteSample` (curvature 1/m,
    speed_limit m/s, friction -, grade -); :func:`sample_scalar` without the geometry."""
    i, t = _locate(ra, s)
    return _profile(ra, i, t)


@kernel
def locate(ra, s):
    """The sample interval ``i`` and the fraction ``t`` of it at which every sampler reads the
    route at ``s`` (m): closed routes wrap, open ones clamp (a ``s`` that is not finite gives
    0 and NaN)."""
    return _locate(ra, s)


@kernel
def row_at(ra, row, i, t):
    """Row ``row`` of the route's table at fraction ``t`` of interval ``i`` (:func:`locate`),
    interpolated as every sampler interpolates it."""
    return _lerp(ra.table, row, i, t)


@kernel
def sample_scalar(ra, s):
    """The route at ``s`` (m): a :class:`RoutePoint` (x, y, z in m, heading in rad in
    (-pi, pi], and the :class:`RouteSample` there)."""
    i, t = _locate(ra, s)
    h = _lerp(ra.table, R_HEADING, i, t)
    sample = _profile(ra, i, t)
    bulge = 0.5 * sample.curvature * ra.ds * ra.ds * t * (1.0 - t)
    # The centreline bulges off the chord away from the centre of curvature (right of a left bend).
    x = _lerp(ra.table, R_X, i, t) + math.sin(h) * bulge
    y = _lerp(ra.table, R_Y, i, t) - math.cos(h) * bulge
    return RoutePoint(x, y, _lerp(ra.table, R_Z, i, t), wrap_angle(h), sample)


@kernel
def _chord_distance2(ra, i, px, py):
    """Squared distance from the point to chord ``i`` (samples ``i`` to ``i + 1``), m^2."""
    x0 = ra.table[R_X, i]
    y0 = ra.table[R_Y, i]
    dx = ra.table[R_X, i + 1] - x0
    dy = ra.table[R_Y, i + 1] - y0
    t = ((px - x0) * dx + (py - y0) * dy) / (dx * dx + dy * dy)
    t = min(max(t, 0.0), 1.0)
    ex = x0 + t * dx - px
    ey = y0 + t * dy - py
    return ex * ex + ey * ey


@kernel
def _window_sample(first, k, n_chords):
    """Sample index of entry ``k`` of a scan from sample ``first``, wrapped past the last
    chord: on a loop, where the last sample is the first; on an open route only the window's
    last entry can wrap, to sample 0 in place of the route's last sample, whose chord the scan
    finds through the sample before it."""
    j = first + k
    if j >= n_chords:
        j -= n_chords
    return j


@kernel
def _sample_distance2(ra, j, px, py):
    """Squared distance from the point to sample ``j``, m^2."""
    ex = ra.table[R_X, j] - px
    ey = ra.table[R_Y, j] - py
    return ex * ex + ey * ey


@kernel
def _skip_limit2(ra, nearest2):
    """The squared distance beyond which a block's middle sample shows that no sample of the
    block is nearer than ``nearest2`` (m^2): every sample of a block lies within
    ``SCAN_BLOCK // 2`` chords of its middle one, so within ``SCAN_BLOCK // 2 * max_chord`` of
    it (triangle inequality), and the margin keeps the test clear of round-off."""
    limit = (SCAN_BLOCK // 2) * ra.max_chord + SCAN_MARGIN + math.sqrt(nearest2)
    return limit * limit


@kernel
def _nearest_chord(ra, px, py, first, count):
    """Nearest chord to the point among those touching ``count`` samples from ``first`` on.

    Finds the nearest sample (the first of the nearest, in scan order), then compares the two
    chords that meet at it: within the road, where the centreline is locally a gentle curve,
    the nearest chord always ends at the nearest sample. Indices wrap past the last chord
    (only reached on loops). Returns the chord index and its squared distance, m^2.

    The scan goes block by block (:data:`SCAN_BLOCK` samples). A block whose middle sample is
    so far away that none of its samples can be nearer than the nearest known (the window's
    middle sample, where a local search's hint is, or the nearest scanned) is passed over
    after that one distance; the others are scanned sample by sample, in order. A sample
    passed over is farther than one that is scanned, so the nearest sample, and the first of
    them on a tie, is what a scan of every sample finds, bit for bit.
    """
    n_chords = ra.table.shape[1] - 1
    best_j = first
    best_d2 = np.inf
    nearest2 = _sample_distance2(ra, _window_sample(first, count // 2, n_chords), px, py)
    limit2 = _skip_limit2(ra, nearest2)
    k = 0
    while k < count:
        end = min(k + SCAN_BLOCK, count)
        # A block's samples are neighbours along the road unless an open route's scan wraps
        # in it; such a block, and the last, short one, are always scanned.
        whole = end - k == SCAN_BLOCK and (ra.closed or first + end <= n_chords)
        if whole:
            mid = _window_sample(first, k + SCAN_BLOCK // 2, n_chords)
            if _sample_distance2(ra, mid, px, py) > limit2:
                k = end
                continue
        for kk in range(k, end):
            j = _window_sample(first, kk, n_chords)
            d2 = _sample_distance2(ra, j, px, py)
            if d2 < best_d2:
                best_d2 = d2
                best_j = j
        if best_d2 < nearest2:
            nearest2 = best_d2
            limit2 = _skip_limit2(ra, nearest2)
        k = end
    after = best_j if best_j < n_chords else n_chords - 1
    before = best_j - 1 if best_j > 0 else (n_chords - 1 if ra.closed else 0)
    d_after = _chord_distance2(ra, after, px, py)
    d_before = _chord_distance2(ra, before, px, py)
    if d_before < d_after:
        return before, d_before
    return after, d_after


@kernel
def _normal_fraction(ra, i, px, py):
    """Fraction ``t`` along chord ``i`` whose blended normal passes through the point.

    With chord point ``P(t) = P0 + t D`` and normal ``n(t) = n0 + t (n1 - n0)``, the condition
    ``cross(p - P(t), n(t)) = 0`` is a quadratic ``a t^2 + b t + c = 0``; ``a`` is tiny (second
    order in the heading change), so the root near ``-c / b`` is taken in the cancellation-free
    form ``2c / (-b + sqrt(b^2 - 4ac))``. The result may lie outside [0, 1] (neighbouring chord).
    """
    x0 = ra.table[R_X, i]
    y0 = ra.table[R_Y, i]
    dx = ra.table[R_X, i + 1] - x0
    dy = ra.table[R_Y, i + 1] - y0
    n0x = -math.sin(ra.table[R_HEADING, i])
    n0y = math.cos(ra.table[R_HEADING, i])
    mx = -math.sin(ra.table[R_HEADING, i + 1]) - n0x
    my = math.cos(ra.table[R_HEADING, i + 1]) - n0y
    qx = px - x0
    qy = py - y0
    a = -(dx * my - dy * mx)
    b = (qx * my - qy * mx) - (dx * n0y - dy * n0x)
    c = qx * n0y - qy * n0x
    disc = b * b - 4.0 * a * c
    if b < 0.0 and disc >= 0.0:
        return 2.0 * c / (-b + math.sqrt(disc))
    # Only beyond the centre of curvature (never within the road): fall back to the foot.
    return (qx * dx + qy * dy) / (dx * dx + dy * dy)


@kernel
def project_point(ra, x, y, hint):
    """Project the point ``(x, y)`` (m) onto the route.

    Args:
        ra: the route's :class:`RouteArrays`.
        x, y: the point, m.
        hint: chord index from the previous call (the returned ``index``), or :data:`NO_HINT`
            (any out-of-range value) to search the whole route.

    Returns:
        ``(s, lateral_offset, heading, index)``: arc length of the projection, m (in
        [0, length) on a loop, [0, length] on an open route); signed distance from the
        centreline, m, positive to the LEFT of travel; road heading there, rad in (-pi, pi];
        chord index, to pass back as the next ``hint``. Beyond either end of an open route
        ``s`` clamps to the end and the offset is the lateral component relative to it.
    """
    if not (math.isfinite(x) and math.isfinite(y)):
        raise ValueError("project_point: x and y must be finite")
    n_chords = ra.table.shape[1] - 1
    w = int(LOCAL_WINDOW / ra.ds) + 1
    far2 = (GLOBAL_SEARCH_FACTOR * ra.half_width) ** 2
    best_d2 = np.inf
    best_i = 0
    if 0 <= hint < n_chords and 2 * w + 1 < n_chords:
        if ra.closed:
            first = hint - w if hint >= w else hint - w + n_chords
            best_i, best_d2 = _nearest_chord(ra, x, y, first, 2 * w + 2)
        else:
            first = max(hint - w, 0)
            best_i, best_d2 = _nearest_chord(ra, x, y, first, min(hint + w, n_chords) - first + 1)
    if best_d2 > far2:
        # All samples; on a loop the last one repeats the first.
        best_i, best_d2 = _nearest_chord(ra, x, y, 0, n_chords + (0 if ra.closed else 1))

    # Refine on the nearest chord; near a sample the normal may cross the neighbouring chord.
    i = best_i
    t = _normal_fraction(ra, i, x, y)
    if t < 0.0 and (i > 0 or ra.closed):
        i = i - 1 if i > 0 else n_chords - 1
        t = _normal_fraction(ra, i, x, y)
    elif t > 1.0 and (i < n_chords - 1 or ra.closed):
        i = i + 1 if i < n_chords - 1 else 0
        t = _normal_fraction(ra, i, x, y)
    t = min(max(t, 0.0), 1.0)

    # Offset along the blended normal, measured from the centreline, which bulges off the chord.
    h0 = ra.table[R_HEADING, i]
    h1 = ra.table[R_HEADING, i + 1]
    nx = -((1.0 - t) * math.sin(h0) + t * math.sin(h1))
    ny = (1.0 - t) * math.cos(h0) + t * math.cos(h1)
    rx = x - _lerp(ra.table, R_X, i, t)
    ry = y - _lerp(ra.table, R_Y, i, t)
    bulge = 0.5 * _lerp(ra.table, R_CURVATURE, i, t) * ra.ds * ra.ds * t * (1.0 - t)
    offset = (rx * nx + ry * ny) / math.sqrt(nx * nx + ny * ny) + bulge

    s = ra.table[R_S, i] + t * ra.ds
    if ra.closed and s >= ra.length:
        s -= ra.length
    elif s > ra.length:
        s = ra.length
    return s, offset, wrap_angle(h0 + t * (h1 - h0)), i


@kernel
def project_batch(ra, x, y, hint, out_s, out_offset, out_heading, out_index):
    """:func:`project_point` for each car; 1-D inputs, results written into the ``out_`` arrays.

    ``hint`` and ``out_index`` are integer arrays and may be the same array (updated in place).
    """
    n = x.shape[0]
    if not (
        y.shape[0] == n and hint.shape[0] == n and out_s.shape[0] == n
        and out_offset.shape[0] == n and out_heading.shape[0] == n and out_index.shape[0] == n
    ):  # fmt: skip
        raise ValueError("project_batch: x, y, hint and every out_ array must have one length")
    for k in range(n):
        s, offset, heading, index = project_point(ra, x[k], y[k], hint[k])
        out_s[k] = s
        out_offset[k] = offset
        out_heading[k] = heading
        out_index[k] = index


@kernel
def preview(ra, s, distances, out_curvature, out_speed_limit):
    """Look ahead: curvature (1/m) and speed limit (m/s) at ``s[car] + distances[j]``.

    ``s`` is 1-D (one per car, m), ``distances`` 1-D (m); results fill ``out_curvature`` and
    ``out_speed_limit`` of shape ``(len(s), len(distances))``. Closed routes wrap; open routes
    clamp at the end (a car near the finish sees the last sample repeated).
    """
    n_cars = s.shape[0]
    n_d = distances.shape[0]
    if not (
        out_curvature.shape[0] == n_cars and out_curvature.shape[1] == n_d
        and out_speed_limit.shape[0] == n_cars and out_speed_limit.shape[1] == n_d
    ):  # fmt: skip
        raise ValueError("preview: out arrays must have shape (len(s), len(distances))")
    for c in range(n_cars):
        for j in range(n_d):
            sample = sample_profile(ra, s[c] + distances[j])
            out_curvature[c, j] = sample.curvature
            out_speed_limit[c, j] = sample.speed_limit
