"""Seeded random routes: straights alternating with clothoid-eased bends.

Each step draws, from ``numpy.random.default_rng(seed)`` in a fixed order, a straight length, a
bend radius (log-uniform, so tight and open bends are equally common), a turn angle, a direction
and a transition length. A bend is limited to ``v = sqrt(lateral_acceleration * radius)``, capped
by the road's limit (e.g. 3 m/s^2 on a 60 m radius: 13.4 m/s, 48 km/h).

Self-intersection is ruled out by construction: a bend whose direction would take the net heading
beyond :data:`MAX_NET_HEADING` (80 degrees) from the start turns the other way instead. The road
then always advances along +x, so it cannot meet itself. The last straight absorbs the remainder,
so the route is exactly ``length`` m long.
"""

from __future__ import annotations

import math

import numpy as np

from .route import DEFAULT_HALF_WIDTH, DEFAULT_SAMPLE_SPACING, Route
from .segments import LEFT, RIGHT, Segment, Straight, bend, kmh, real

#: Default route length, m.
DEFAULT_LENGTH: float = 3000.0
#: Comfortable lateral acceleration that sets bend speed limits, m/s^2.
DEFAULT_LATERAL_ACCELERATION: float = 3.0
#: Straight lengths are drawn uniformly from this range, m.
STRAIGHT_RANGE: tuple[float, float] = (50.0, 400.0)
#: Bend turn angles are drawn uniformly from this range, rad (10 to 80 degrees). The upper end
#: must not exceed MAX_NET_HEADING, so that one of the two directions always stays within it.
BEND_ANGLE_RANGE: tuple[float, float] = (math.radians(10.0), math.radians(80.0))
#: Largest net heading change from the start, rad (80 degrees; below 90 keeps x increasing).
MAX_NET_HEADING: float = math.radians(80.0)
#: Each clothoid's length as a fraction of ``radius * angle`` is drawn from this range, -.
TRANSITION_FRACTION_RANGE: tuple[float, float] = (0.1, 0.4)


def random_route(
    seed: int,
    length: float = DEFAULT_LENGTH,
    *,
    name: str | None = None,
    speed_limit: float = kmh(90.0),
    lateral_acceleration: float = DEFAULT_LATERAL_ACCELERATION,
    min_radius: float = 30.0,
    max_radius: float = 500.0,
    half_width: float = DEFAULT_HALF_WIDTH,
    sample_spacing: float = DEFAULT_SAMPLE_SPACING,
) -> Route:
    """A random open route; the same arguments always give an identical route.

    Args:
        seed: non-negative integer seed for ``numpy.random.default_rng``.
        length: total length, m.
        name: route name; default ``"random-<seed>"``.
        speed_limit: the road's limit, m/s (default 90 km/h); bends may be lower.
        lateral_acceleration: comfort limit setting bend speeds, m/s^2.
        min_radius, max_radius: range of bend radii, m (``min_radius`` must exceed
            ``half_width``).
        half_width: half width of the drivable surface, m.
        sample_spacing: largest sample spacing, m.
    """
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"random_route: seed must be a non-negative integer, got {seed!r}")
    length = real("random_route", "length", length, positive=True)
    speed_limit = real("random_route", "speed_limit", speed_limit, positive=True)
    a_lat = real("random_route", "lateral_acceleration", lateral_acceleration, positive=True)
    r_min = real("random_route", "min_radius", min_radius, positive=True)
    r_max = real("random_route", "max_radius", max_radius, positive=True)
    half_width = real("random_route", "half_width", half_width, positive=True)
    if r_min <= half_width:
        raise ValueError(
            f"random_route: min_radius must exceed half_width = {half_width} m, got {r_min!r}"
        )
    if r_max < r_min:
        raise ValueError(f"random_route: max_radius must be >= min_radius = {r_min}, got {r_max!r}")

    rng = np.random.default_rng(seed)
    segments: list[Segment] = []
    heading = 0.0  # net heading change so far, rad
    remaining = length
    while True:
        run = rng.uniform(*STRAIGHT_RANGE)
        radius = math.exp(rng.uniform(math.log(r_min), math.log(r_max)))
        angle = rng.uniform(*BEND_ANGLE_RANGE)
        direction = LEFT if rng.integers(2) else RIGHT
        transition = rng.uniform(*TRANSITION_FRACTION_RANGE) * radius * angle
        if abs(heading + direction * angle) > MAX_NET_HEADING:
            direction = -direction
        bend_length = radius * angle + transition  # two clothoids plus the shortened arc
        if run + bend_length >= remaining:
            break
        corner = math.sqrt(a_lat * radius)
        limit = corner if corner < speed_limit else None  # None: the road's own limit
        segments.append(Straight(run))
        segments += bend(radius, angle, direction, transition, speed_limit=limit)
        heading += direction * angle
        remaining -= run + bend_length
    segments.append(Straight(remaining))
    return Route(
        segments,
        f"random-{seed}" if name is None else name,
        speed_limit=speed_limit,
        half_width=half_width,
        sample_spacing=sample_spacing,
    )
