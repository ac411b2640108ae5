"""A route: a road centreline chained from segments, sampled uniformly by arc length.

The route starts at the origin heading along +x. Its samples sit at ``s_i = i * ds`` with
``ds = length / ceil(length / sample_spacing) <= sample_spacing``, so the last sample lands exactly
on the end and any ``s`` maps to its sample interval in O(1) (no search).

Between samples, queries interpolate linearly in ``s`` (heading, curvature, limits) and, for the
position, take the chord plus the circle's second-order bulge ``kappa ds^2 t (1 - t) / 2`` away
from the centre of curvature: this keeps positions within micrometres of the true curve on the
tightest bends.

Conventions: s in m along the centreline; x, y in m; heading in rad, counter-clockwise from +x;
curvature signed in 1/m (positive = left); lateral offsets positive to the LEFT of travel.
The sampled ``heading`` array is continuous (unwrapped); headings returned by queries are wrapped
to (-pi, pi].
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from .segments import Arc, Clothoid, Segment, Straight, check_friction, kmh, real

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

FloatOrArray = float | np.ndarray
_SEGMENT_TYPES = (Straight, Arc, Clothoid)
# The constructor's arguments: they define a route (equality, hashing, pickling).
_DEFINITION = (
    "segments", "name", "closed", "half_width", "speed_limit", "friction",
    "sample_spacing", "closure_tolerance",
)  # fmt: skip


#: Rows of :attr:`RouteArrays.table`, the quantities sampled along the route.
SAMPLED_FIELDS: tuple[str, ...] = ("s", "x", "y", "heading", "curvature", "speed_limit",
                                   "friction")
# Compiled code indexes ``ra.table[R_X, i]``: numba reference-counts every array of a tuple
# each time the tuple is passed on, so a route of one table is cheap to pass to the projection.
R_S, R_X, R_Y, R_HEADING, R_CURVATURE, R_SPEED_LIMIT, R_FRICTION = range(len(SAMPLED_FIELDS))


def _row(index: int, doc: str) -> property:
    """A read-only attribute that is row ``index`` of :attr:`RouteArrays.table`."""
    return property(lambda self: self.table[index], doc=doc)


class RouteArrays(NamedTuple):
    """A route's samples and scalars, plain enough for numba kernels.

    ``table`` is a read-only float64 array ``(7, n_samples)`` sampled at ``s = i * ds``, its
    rows :data:`SAMPLED_FIELDS`; in Python each row also reads as an attribute (``ra.x``).
    """

    table: np.ndarray  #: rows s (m), x (m), y (m), heading (continuous, rad), curvature (1/m,
    #: positive = left), speed limit (m/s), road friction factor (-)
    length: float  #: total length, m
    ds: float  #: sample spacing, m
    closed: bool  #: whether ``s`` wraps modulo ``length``
    half_width: float  #: half width of the drivable surface, m

    s = _row(R_S, "Arc length of the samples, m.")
    x = _row(R_X, "Centreline x, m.")
    y = _row(R_Y, "Centreline y, m.")
    heading = _row(R_HEADING, "Continuous (unwrapped) heading, rad.")
    curvature = _row(R_CURVATURE, "Signed curvature, 1/m (positive = left).")
    speed_limit = _row(R_SPEED_LIMIT, "Posted speed limit, m/s.")
    friction = _row(R_FRICTION, "Road friction factor, -.")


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
        sample_spacing: largest spacing between samples, m.
        closure_tolerance: see ``closed``, m.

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
    ) -> None:
        if not isinstance(name, str) or not name:
            raise ValueError(f"Route.name must be a non-empty string, got {name!r}")
        owner = f"Route {name!r}"
        segments = tuple(segments)
        if not segments:
            raise ValueError(f"{owner}: segments must not be empty")
        for j, seg in enumerate(segments):
            if not isinstance(seg, _SEGMENT_TYPES):
                raise TypeError(
                    f"{owner}: segments[{j}] must be a Straight, Arc or Clothoid, got {seg!r}"
                )
        if not isinstance(closed, (bool, np.bool_)):
            raise TypeError(f"{owner}.closed must be a bool, got {closed!r}")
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
        }
        for key, value in values.items():
            object.__setattr__(self, key, value)
        starts, arrays = self._sample()
        object.__setattr__(self, "segment_starts", starts)
        object.__setattr__(self, "arrays", arrays)

    def _sample(self) -> tuple[tuple[float, ...], RouteArrays]:
        """Chain the segments and sample them; returns segment start s values and the arrays."""
        segs = self.segments
        bounds = np.concatenate(([0.0], np.cumsum([seg.length for seg in segs])))
        length = float(bounds[-1])
        n_intervals = max(1, math.ceil(length / self.sample_spacing))
        s = np.linspace(0.0, length, n_intervals + 1)
        # Sample i belongs to the segment whose [start, end) holds it; the end to the last one.
        owner = np.searchsorted(bounds[1:-1], s, side="right")
        x, y, heading, curvature, limit, mu = (np.empty_like(s) for _ in range(6))
        px = py = ph = 0.0  # start pose of the current segment
        for j, seg in enumerate(segs):
            mask = owner == j
            u = np.clip(s[mask] - bounds[j], 0.0, seg.length)
            lx, ly, lh = seg.local_pose(np.append(u, seg.length))  # last entry: segment end
            c, sn = math.cos(ph), math.sin(ph)
            gx, gy = px + c * lx - sn * ly, py + sn * lx + c * ly
            x[mask], y[mask], heading[mask] = gx[:-1], gy[:-1], ph + lh[:-1]
            curvature[mask] = seg.curvature_at(u)
            limit[mask] = self.speed_limit if seg.speed_limit is None else seg.speed_limit
            mu[mask] = self.friction if seg.friction is None else seg.friction
            px, py, ph = float(gx[-1]), float(gy[-1]), ph + float(lh[-1])
        if self.closed:
            self._close(s, x, y, heading, length, (px, py, ph))
        table = np.stack((s, x, y, heading, curvature, limit, mu))
        table.flags.writeable = False
        arrays = RouteArrays(table, length, length / n_intervals, self.closed, self.half_width)
        return tuple(float(b) for b in bounds[:-1]), arrays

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


def _rebuild(segments: tuple, name: str, kwargs: dict) -> Route:
    """Unpickling helper (module level so pickle can find it)."""
    return Route(segments, name, **kwargs)
