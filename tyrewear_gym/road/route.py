"""A route: a road centreline chained from segments, sampled uniformly by arc length.

The route starts at the origin heading along +x. Its samples sit at ``s_i = i * ds`` with
``ds = length / ceil(length / sample_spacing) <= sample_spacing``, so the last sample lands exactly
on the end and any ``s`` maps to its sample interval in O(1) (no search).

Between samples, queries interpolate linearly in ``s`` (heading, curvature, limits) and, for the
position, take the chord plus the circle's second-order bulge ``kappa ds^2 t (1 - t) / 2`` away
from the centre of curvature: this keeps positions within micrometres of the true curve on the
tightest bends.

Conventions: s in m along the centreline in plan (the station of road design); x, y in m;
heading in rad, counter-clockwise from +x; curvature signed in 1/m (positive = left); lateral
offsets positive to the LEFT of travel; elevation z in m and grade dz/ds (rise over run, -) from
the route's :class:`~.vertical.VerticalProfile` (level by default). The sampled ``heading``
array is continuous (unwrapped); headings returned by queries are wrapped to (-pi, pi].

Sampling is bounded by the geometry, so that the interpolation stays true to the road: the
spacing may not exceed the length over which the chord of the tightest bend strays
:data:`MAX_SAMPLE_SAGITTA` from the arc, nor the shortest stretch of one speed limit and
friction (a coarser grid would blur or skip it). A route is at least :data:`MIN_ROUTE_LENGTH`
long and holds at most :data:`MAX_SAMPLES` samples. The build costs O(samples + segments).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from ..physics.constants import kmh
from .segments import Arc, Clothoid, Segment, Straight, check_friction, real, shown
from .vertical import FLAT, VerticalProfile

#: Default half width of the drivable surface, m: a 3.5 m lane's 1.75 m plus a 1.25 m shoulder.
#: A car whose centre is farther than this from the centreline has left the road.
DEFAULT_HALF_WIDTH: float = 3.0
#: Default route speed limit, m/s (90 km/h, a common rural limit).
DEFAULT_SPEED_LIMIT: float = kmh(90.0)
#: Road friction factor of dry asphalt, the default, -.
DRY_FRICTION: float = 1.0
#: Default sample spacing, m: fine enough that the chord sagitta on a 12 m radius is 2.6 mm.
DEFAULT_SAMPLE_SPACING: float = 0.5
#: Default largest end-to-start position gap accepted on a closed route, m. Generous enough
#: for hand-written JSON with rounded lengths; the gap is then spread along the route.
DEFAULT_CLOSURE_TOLERANCE: float = 0.5
#: Largest end-to-start heading gap accepted on a closed route, rad (about 0.6 degrees).
CLOSURE_HEADING_TOLERANCE: float = 0.01
#: Largest sagitta of one sample interval's chord on the route's tightest bend, m: it bounds
#: the sample spacing at ``sqrt(8 MAX_SAMPLE_SAGITTA R)`` (0.98 m on a 12 m radius). Within a
#: bend the bulge term corrects the chord to micrometres; where the curvature jumps (a bend
#: without a transition curve) about this much remains.
MAX_SAMPLE_SAGITTA: float = 0.01
#: Shortest route, m: a few car lengths (a compact car is about 4.3 m long), so that no route
#: is finished by the first step of a car standing at its start.
MIN_ROUTE_LENGTH: float = 10.0
#: Most samples a route may hold (2**22, 2,097 km at the default spacing; its table then takes
#: 300 MB): a bound on memory that refuses absurd lengths instead of running out of it.
MAX_SAMPLES: int = 2**22

FloatOrArray = float | np.ndarray
_SEGMENT_TYPES = (Straight, Arc, Clothoid)
# The constructor's arguments: they define a route (equality, hashing, pickling).
_DEFINITION = (
    "segments", "name", "closed", "half_width", "speed_limit", "friction",
    "sample_spacing", "closure_tolerance", "elevation",
)  # fmt: skip


#: Rows of :attr:`RouteArrays.table`, the quantities sampled along the route, and one derived
#: from them: ``limit_run_end``, the index of the last sample of the run of equal speed limits
#: each sample is in (what lets the braking envelope skip the rest of a run).
#: New rows go at the end, so the existing row constants keep their values.
SAMPLED_FIELDS: tuple[str, ...] = ("s", "x", "y", "heading", "curvature", "speed_limit",
                                   "friction", "z", "grade", "limit_run_end")
# Compiled code indexes ``ra.table[R_X, i]``: numba reference-counts every array of a tuple
# each time the tuple is passed on, so a route of one table is cheap to pass to the projection.
(R_S, R_X, R_Y, R_HEADING, R_CURVATURE, R_SPEED_LIMIT, R_FRICTION, R_Z,
 R_GRADE, R_LIMIT_RUN_END) = range(len(SAMPLED_FIELDS))


def _row(index: int, doc: str) -> property:
    """A read-only attribute that is row ``index`` of :attr:`RouteArrays.table`."""
    return property(lambda self: self.table[index], doc=doc)


class RouteArrays(NamedTuple):
    """A route's samples and scalars, plain enough for numba kernels.

    ``table`` is a read-only float64 array ``(10, n_samples)`` sampled at ``s = i * ds``, its
    rows :data:`SAMPLED_FIELDS`; in Python each row also reads as an attribute (``ra.x``).
    """

    table: np.ndarray  #: rows s (m), x (m), y (m), heading (continuous, rad), curvature (1/m,
    #: positive = left), speed limit (m/s), road friction factor (-), elevation z (m), grade
    #: dz/ds (rise over run, -), the last sample of each sample's run of equal limits (-)
    length: float  #: total length, m
    ds: float  #: sample spacing, m
    closed: bool  #: whether ``s`` wraps modulo ``length``
    half_width: float  #: half width of the drivable surface, m
    #: longest straight line between neighbouring samples, m (at most ``ds``, the arc between
    #: them, up to round-off and a loop's closing correction): it bounds how far apart samples
    #: ``k`` indices apart can be, which lets the projection skip far blocks of samples.
    max_chord: float

    s = _row(R_S, "Arc length of the samples, m.")
    x = _row(R_X, "Centreline x, m.")
    y = _row(R_Y, "Centreline y, m.")
    heading = _row(R_HEADING, "Continuous (unwrapped) heading, rad.")
    curvature = _row(R_CURVATURE, "Signed curvature, 1/m (positive = left).")
    speed_limit = _row(R_SPEED_LIMIT, "Posted speed limit, m/s.")
    friction = _row(R_FRICTION, "Road friction factor, -.")
    z = _row(R_Z, "Elevation of the centreline, m.")
    grade = _row(R_GRADE, "Grade dz/ds, rise over run, - (positive uphill).")
    limit_run_end = _row(R_LIMIT_RUN_END, "Index of the last sample of the run of equal speed "
                         "limits each sample is in (a float, as the table's).")


def wrap_angle_np(angle: np.ndarray) -> np.ndarray:
    """Wrap angles (rad) to (-pi, pi]; NumPy twin of :func:`projection.wrap_angle`."""
    r = np.pi - np.mod(np.pi - angle, 2.0 * np.pi)
    # mod can round up to exactly 2 pi for tiny negative arguments, which would give -pi.
    return np.where(r <= -np.pi, r + 2.0 * np.pi, r)


class Route:
    """An immutable road: segments chained from the origin and sampled by arc length.

    Args:
        segments: the segments, in driving order (at least one).
        name: a label, used in messages and the route registry.
        closed: whether the route is a loop. The end pose must then meet the start within
            ``closure_tolerance`` (m) and :data:`CLOSURE_HEADING_TOLERANCE` (rad, modulo 2 pi);
            the small residual is spread linearly along ``s`` so the samples close exactly.
        half_width: half width of the drivable surface, m; every bend's radius must exceed it
            (otherwise the inner road edge would fold over itself).
        speed_limit: default speed limit, m/s, where a segment gives ``None``.
        friction: default road friction factor, - (``0 < friction <= 1.5``), likewise.
        sample_spacing: largest spacing between samples, m; at most the geometry's bound
            (:data:`MAX_SAMPLE_SAGITTA` on the tightest bend; the shortest stretch of one speed
            limit and friction), and coarse enough for :data:`MAX_SAMPLES`.
        closure_tolerance: see ``closed``, m; on a loop it also bounds the elevation gap
            between end and start, spread along ``s`` like the position gap.
        elevation: the vertical alignment, a :class:`~.vertical.VerticalProfile` (default
            level). Its last vertical curve must end within the route; a loop's profile must
            end on its starting grade.

    Attributes:
        The arguments above, validated (``segments`` as a tuple), plus
        arrays: the samples, a :class:`RouteArrays` of read-only arrays.
        segment_starts: arc length at which each segment starts, m.
    """

    __slots__ = (*_DEFINITION, "arrays", "segment_starts")

    def __init__(
        self,
        segments: Sequence[Segment],
        name: str = "custom",
        *,
        closed: bool = False,
        half_width: float = DEFAULT_HALF_WIDTH,
        speed_limit: float = DEFAULT_SPEED_LIMIT,
        friction: float = DRY_FRICTION,
        sample_spacing: float = DEFAULT_SAMPLE_SPACING,
        closure_tolerance: float = DEFAULT_CLOSURE_TOLERANCE,
        elevation: VerticalProfile = FLAT,
    ) -> None:
        if not isinstance(name, str) or not name:
            raise ValueError(f"Route.name must be a non-empty string, got {shown(name)}")
        owner = f"Route {name!r}"
        segments = tuple(segments)
        if not segments:
            raise ValueError(f"{owner}: segments must not be empty")
        for j, seg in enumerate(segments):
            if not isinstance(seg, _SEGMENT_TYPES):
                raise TypeError(
                    f"{owner}: segments[{j}] must be a Straight, Arc or Clothoid, got {shown(seg)}"
                )
        if not isinstance(closed, (bool, np.bool_)):
            raise TypeError(f"{owner}.closed must be a bool, got {shown(closed)}")
        half_width = real(owner, "half_width", half_width, positive=True)
        for j, seg in enumerate(segments):
            k_max = max(abs(seg.curvature_start), abs(seg.curvature_end))
            if k_max * half_width >= 1.0:
                raise ValueError(
                    f"{owner}: segments[{j}] has radius {1.0 / k_max:.6g} m, which must exceed "
                    f"half_width = {half_width} m (the inner road edge would fold)"
                )
        values = {
            "segments": segments,
            "name": name,
            "closed": bool(closed),
            "half_width": half_width,
            "speed_limit": real(owner, "speed_limit", speed_limit, positive=True),
            "friction": check_friction(owner, friction),
            "sample_spacing": real(owner, "sample_spacing", sample_spacing, positive=True),
            "closure_tolerance": real(owner, "closure_tolerance", closure_tolerance, positive=True),
            "elevation": elevation,
        }
        for key, value in values.items():
            object.__setattr__(self, key, value)
        bounds = np.concatenate(([0.0], np.cumsum([seg.length for seg in segments])))
        self._check_extent(float(bounds[-1]))
        starts, arrays = self._sample(bounds)
        object.__setattr__(self, "segment_starts", starts)
        object.__setattr__(self, "arrays", arrays)

    def _check_extent(self, length: float) -> None:
        """Refuse a route too short, too large to sample, too coarsely sampled for its
        geometry, or whose profile does not fit it."""
        owner = f"Route {self.name!r}"
        if length < MIN_ROUTE_LENGTH:
            raise ValueError(
                f"{owner} is {length!r} m long; a route must be at least MIN_ROUTE_LENGTH = "
                f"{MIN_ROUTE_LENGTH} m"
            )
        n_samples = math.ceil(length / self.sample_spacing) + 1
        if n_samples > MAX_SAMPLES:
            raise ValueError(
                f"{owner}: {length:.6g} m at sample_spacing = {self.sample_spacing!r} m needs "
                f"{n_samples:.6g} samples, more than MAX_SAMPLES = {MAX_SAMPLES}; use a shorter "
                "route"
            )
        bound, reason = _spacing_bound(self.segments, self.speed_limit, self.friction)
        if self.sample_spacing > bound:
            raise ValueError(
                f"{owner}: sample_spacing = {self.sample_spacing!r} m is too coarse for its "
                f"geometry: it must be <= {bound:.6g} m, since {reason}"
            )
        profile = self.elevation
        if not isinstance(profile, VerticalProfile):
            raise TypeError(f"{owner}.elevation must be a VerticalProfile, got {shown(profile)}")
        if profile.end_of_curves > length:
            raise ValueError(
                f"{owner}: the last vertical curve of its elevation ends at "
                f"{profile.end_of_curves:.6g} m, beyond the route's end at {length:.6g} m"
            )
        if self.closed and profile.grades[-1] != profile.grades[0]:
            raise ValueError(
                f"closed {owner}: its elevation must end on the grade it starts with, "
                f"{profile.grades[0]!r}, got {profile.grades[-1]!r}"
            )

    def _sample(self, bounds: np.ndarray) -> tuple[tuple[float, ...], RouteArrays]:
        """Chain the segments and sample them; returns segment start s values and the arrays.

        ``bounds`` are the stations where the segments start, then the route's end, m.
        """
        segs = self.segments
        length = float(bounds[-1])
        n_intervals = max(1, math.ceil(length / self.sample_spacing))
        # The rows are filled in place: a long route's table is hundreds of megabytes.
        table = np.empty((len(SAMPLED_FIELDS), n_intervals + 1))
        s, x, y, heading, curvature, limit, mu, z, grade, run_end = table
        s[:] = np.linspace(0.0, length, n_intervals + 1)
        # Sample i belongs to the segment whose [start, end) holds it; the end to the last one.
        # The samples are sorted, so segment j's are the slice first[j]:first[j + 1]: the cost
        # is one pass over the samples, not one per segment.
        owner = np.searchsorted(bounds[1:-1], s, side="right")
        first = np.searchsorted(owner, np.arange(len(segs) + 1), side="left")
        px = py = ph = 0.0  # start pose of the current segment
        for j, seg in enumerate(segs):
            part = slice(first[j], first[j + 1])
            u = np.clip(s[part] - bounds[j], 0.0, seg.length)
            lx, ly, lh = seg.local_pose(np.append(u, seg.length))  # last entry: segment end
            c, sn = math.cos(ph), math.sin(ph)
            gx, gy = px + c * lx - sn * ly, py + sn * lx + c * ly
            x[part], y[part], heading[part] = gx[:-1], gy[:-1], ph + lh[:-1]
            curvature[part] = seg.curvature_at(u)
            limit[part] = self.speed_limit if seg.speed_limit is None else seg.speed_limit
            mu[part] = self.friction if seg.friction is None else seg.friction
            px, py, ph = float(gx[-1]), float(gy[-1]), ph + float(lh[-1])
        # Each sample's run of equal limits ends at the first sample before a change, or last.
        ends = np.append(np.flatnonzero(limit[1:] != limit[:-1]), n_intervals)
        run_end[:] = ends[np.searchsorted(ends, np.arange(n_intervals + 1), side="left")]
        z[:], grade[:] = self.elevation.elevation(s), self.elevation.grade(s)
        if self.closed:
            self._close(s, x, y, heading, length, (px, py, ph))
            self._close_elevation(s, z, grade, length)
        table.flags.writeable = False
        max_chord = float(np.hypot(np.diff(x), np.diff(y)).max())
        arrays = RouteArrays(table, length, length / n_intervals, self.closed, self.half_width,
                             max_chord)
        return tuple(float(b) for b in bounds[:-1]), arrays

    def _close_elevation(
        self, s: np.ndarray, z: np.ndarray, grade: np.ndarray, length: float
    ) -> None:
        """Check that a loop's elevation returns to its start; spread the residual along ``s``.

        The grade takes the same constant correction, so it stays the derivative of ``z``.
        """
        gap = float(z[-1] - z[0])
        if abs(gap) > self.closure_tolerance:
            raise ValueError(
                f"closed Route {self.name!r} does not close in height: its end is {gap:.6g} m "
                f"above its start (tolerance {self.closure_tolerance} m)"
            )
        z -= gap * (s / length)
        grade -= gap / length
        z[-1] = z[0]

    def _close(
        self,
        s: np.ndarray,
        x: np.ndarray,
        y: np.ndarray,
        heading: np.ndarray,
        length: float,
        end: tuple[float, float, float],
    ) -> None:
        """Check that a loop closes and spread the residual gap linearly along ``s``."""
        ex, ey, eh = end
        gap = math.hypot(ex - x[0], ey - y[0])
        turns = round((eh - heading[0]) / (2.0 * math.pi))
        heading_gap = eh - heading[0] - 2.0 * math.pi * turns
        if gap > self.closure_tolerance or abs(heading_gap) > CLOSURE_HEADING_TOLERANCE:
            raise ValueError(
                f"closed Route {self.name!r} does not close: its end is {gap:.6g} m from the start "
                f"(tolerance {self.closure_tolerance} m) with heading off by {heading_gap:.6g} rad "
                f"(tolerance {CLOSURE_HEADING_TOLERANCE} rad)"
            )
        frac = s / length
        x -= (ex - x[0]) * frac
        y -= (ey - y[0]) * frac
        heading -= heading_gap * frac
        # Exact seam: the last sample is the first, one whole number of turns on.
        x[-1], y[-1] = x[0], y[0]
        heading[-1] = heading[0] + 2.0 * math.pi * turns

    # ----------------------------------------------------------------------------- queries

    @property
    def length(self) -> float:
        """Total centreline length, m."""
        return self.arrays.length

    @property
    def n_samples(self) -> int:
        """Number of samples (intervals + 1; on a loop the last repeats the first)."""
        return int(self.arrays.s.shape[0])

    @property
    def ds(self) -> float:
        """Actual sample spacing, m (at most ``sample_spacing``)."""
        return self.arrays.ds

    def _locate(self, s: FloatOrArray) -> tuple[np.ndarray, np.ndarray, bool]:
        """Sample interval ``i`` and fraction ``t`` in [0, 1] of each ``s`` (wrapped/clamped)."""
        s = np.asarray(s, dtype=np.float64)
        if not np.all(np.isfinite(s)):
            bad = float(s[~np.isfinite(s)].flat[0])
            raise ValueError(f"Route {self.name!r}: s must be finite, got {bad!r}")
        ra = self.arrays
        s = np.mod(s, ra.length) if ra.closed else np.clip(s, 0.0, ra.length)
        u = s / ra.ds
        i = np.minimum(u.astype(np.int64), self.n_samples - 2)  # floor: u >= 0
        return i, np.clip(u - i, 0.0, 1.0), s.ndim == 0

    @staticmethod
    def _lerp(a: np.ndarray, i: np.ndarray, t: np.ndarray) -> np.ndarray:
        return a[i] + t * (a[i + 1] - a[i])

    @staticmethod
    def _out(a: np.ndarray, scalar: bool) -> FloatOrArray:
        return float(a) if scalar else a

    def pose_at(self, s: FloatOrArray) -> tuple[FloatOrArray, FloatOrArray, FloatOrArray]:
        """Centreline ``(x, y, heading)`` at ``s`` (m, any shape), m, m, rad in (-pi, pi].

        Closed routes wrap ``s`` modulo ``length``; open routes clamp it to [0, length].
        """
        ra = self.arrays
        i, t, scalar = self._locate(s)
        h = self._lerp(ra.heading, i, t)
        bulge = 0.5 * self._lerp(ra.curvature, i, t) * ra.ds**2 * t * (1.0 - t)
        x = self._lerp(ra.x, i, t) + np.sin(h) * bulge
        y = self._lerp(ra.y, i, t) - np.cos(h) * bulge
        return self._out(x, scalar), self._out(y, scalar), self._out(wrap_angle_np(h), scalar)

    def curvature_at(self, s: FloatOrArray) -> FloatOrArray:
        """Signed curvature at ``s`` (m), 1/m; wraps or clamps like :meth:`pose_at`."""
        i, t, scalar = self._locate(s)
        return self._out(self._lerp(self.arrays.curvature, i, t), scalar)

    def speed_limit_at(self, s: FloatOrArray) -> FloatOrArray:
        """Speed limit at ``s`` (m), m/s; wraps or clamps like :meth:`pose_at`."""
        i, t, scalar = self._locate(s)
        return self._out(self._lerp(self.arrays.speed_limit, i, t), scalar)

    def friction_at(self, s: FloatOrArray) -> FloatOrArray:
        """Road friction factor at ``s`` (m), -; wraps or clamps like :meth:`pose_at`."""
        i, t, scalar = self._locate(s)
        return self._out(self._lerp(self.arrays.friction, i, t), scalar)

    def elevation_at(self, s: FloatOrArray) -> FloatOrArray:
        """Elevation of the centreline at ``s`` (m), m; wraps or clamps like :meth:`pose_at`.

        Interpolated between samples, as the kernels do; :meth:`VerticalProfile.elevation`
        of :attr:`elevation` gives the exact value.
        """
        i, t, scalar = self._locate(s)
        return self._out(self._lerp(self.arrays.z, i, t), scalar)

    def grade_at(self, s: FloatOrArray) -> FloatOrArray:
        """Grade ``dz/ds`` at ``s`` (m), rise over run, - (positive uphill in the direction of
        travel); wraps or clamps like :meth:`pose_at`."""
        i, t, scalar = self._locate(s)
        return self._out(self._lerp(self.arrays.grade, i, t), scalar)

    # ------------------------------------------------------------------------ value semantics

    def _spec(self) -> tuple:
        return tuple(getattr(self, k) for k in _DEFINITION)

    def __setattr__(self, key: str, value: object) -> None:
        raise AttributeError(f"Route is immutable; cannot set {key!r}")

    def __delattr__(self, key: str) -> None:
        raise AttributeError(f"Route is immutable; cannot delete {key!r}")

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Route) and self._spec() == other._spec()

    def __hash__(self) -> int:
        return hash(self._spec())

    def __reduce__(self) -> tuple:
        # Rebuild from the definition (milliseconds) rather than pickling the arrays.
        kwargs = {k: getattr(self, k) for k in _DEFINITION[2:]}
        return (_rebuild, (self.segments, self.name, kwargs))

    def __repr__(self) -> str:
        kind = "closed" if self.closed else "open"
        return (
            f"Route({self.name!r}, {kind}, length={self.length:.1f} m, "
            f"{len(self.segments)} segments)"
        )


def _spacing_bound(
    segments: Sequence[Segment], speed_limit: float, friction: float
) -> tuple[float, str]:
    """The largest sample spacing the segments allow, m, and the reason, for messages.

    Two bounds: the chord of one sample interval on the tightest bend strays at most
    :data:`MAX_SAMPLE_SAGITTA` from the arc (``kappa ds^2 / 8``); and every stretch of one speed
    limit and friction is at least one spacing long, so it holds a sample and is not blurred
    into its neighbours.
    """
    bound, reason = math.inf, "the route is one straight"
    k_max = max(max(abs(seg.curvature_start), abs(seg.curvature_end)) for seg in segments)
    if k_max > 0.0:
        bound = math.sqrt(8.0 * MAX_SAMPLE_SAGITTA / k_max)
        reason = (f"on its tightest bend (radius {1.0 / k_max:.6g} m) a chord must stray at "
                  f"most MAX_SAMPLE_SAGITTA = {MAX_SAMPLE_SAGITTA} m from the arc")
    start, run, key = 0, 0.0, None
    for j, seg in enumerate((*segments, None)):
        this = None if seg is None else (
            speed_limit if seg.speed_limit is None else seg.speed_limit,
            friction if seg.friction is None else seg.friction,
        )
        if j > 0 and (seg is None or this != key):
            if run < bound:
                bound = run
                reason = (f"segments[{start}:{j}] keep one speed limit and friction over only "
                          f"{run:.6g} m")
            start, run = j, 0.0
        if seg is not None:
            key, run = this, run + seg.length
    return bound, reason


def _rebuild(segments: tuple, name: str, kwargs: dict) -> Route:
    """Unpickling helper (module level so pickle can find it)."""
    return Route(segments, name, **kwargs)
