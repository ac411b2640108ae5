"""Seeded random routes: straights alternating with clothoid-eased bends.

Each step draws, from ``numpy.random.default_rng(seed)`` in a fixed order, a straight length, a
bend radius (log-uniform, so tight and open bends are equally common), a turn angle, a direction
and a transition length. A bend is limited to ``v = sqrt(lateral_acceleration * radius)``, capped
by the road's limit (e.g. 3 m/s^2 on a 60 m radius: 13.4 m/s, 48 km/h).

Self-intersection is ruled out by construction: a bend whose direction would take the net heading
beyond :data:`MAX_NET_HEADING` (80 degrees) from the start turns the other way instead. The road
then always advances along +x, so it cannot meet itself. The last straight absorbs the remainder,
so the route is exactly ``length`` m long.

Heights are on by default, with small grades: tangents of :data:`GRADE_RUN_RANGE` m at grades
drawn uniformly within ``+-max_grade`` (default :data:`DEFAULT_MAX_GRADE`, 4 %, a rolling rural
road), joined by vertical curves with the Green Book's K values at the road's speed limit
(shortened where two PVIs are closer than the curves would need). They come from a second
random stream of the same seed, so the plan (x, y, heading, curvature, limits) of a seed is
the same with and without heights; ``max_grade=0`` gives a level route.
"""

from __future__ import annotations

import math

import numpy as np

from ..physics.constants import kmh
from .route import DEFAULT_HALF_WIDTH, DEFAULT_SAMPLE_SPACING, Route
from .segments import LEFT, RIGHT, Segment, Straight, bend, real
from .vertical import FLAT, MAX_GRADE, VerticalProfile, curve_length, design_k

#: Default route length, m.
DEFAULT_LENGTH: float = 3000.0
#: Shortest last straight, m (two of the default sample spacings): the remainder after the
#: last bend is never a sliver.
MIN_LAST_STRAIGHT: float = 1.0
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
#: Default steepest grade of a random route, - (4 %: rolling country, within RAL 2012's 4.5 %
#: for the fastest rural roads).
DEFAULT_MAX_GRADE: float = 0.04
#: Tangent lengths (PVI to PVI) are drawn uniformly from this range, m.
GRADE_RUN_RANGE: tuple[float, float] = (300.0, 900.0)
#: Second word of the heights' seed: ``default_rng([seed, ELEVATION_STREAM])``, a stream apart
#: from the plan's ``default_rng(seed)``.
ELEVATION_STREAM: int = 1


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
    max_grade: float = DEFAULT_MAX_GRADE,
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
        sample_spacing: largest sample spacing, m (bounded by the geometry, see
            :class:`Route`).
        max_grade: steepest grade, rise over run, - (``0 <= max_grade <=`` the profile's
            bound); 0 gives a level route.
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
    max_grade = real("random_route", "max_grade", max_grade)
    if not 0.0 <= max_grade <= MAX_GRADE:
        raise ValueError(f"random_route: max_grade must be in [0, {MAX_GRADE}], got {max_grade!r}")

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
        # The last straight takes the remainder: never a sliver (a bend ending 0.1 m before
        # the end would leave a straight the route's samples cannot resolve).
        if run + bend_length >= remaining - MIN_LAST_STRAIGHT:
            break
        corner = math.sqrt(a_lat * radius)
        limit = corner if corner < speed_limit else None  # None: the road's own limit
        segments.append(Straight(run))
        segments += bend(radius, angle, direction, transition, speed_limit=limit)
        heading += direction * angle
        remaining -= run + bend_length
    segments.append(Straight(remaining))
    profile = FLAT
    if max_grade > 0.0:
        rng_z = np.random.default_rng([int(seed), ELEVATION_STREAM])
        profile = _random_profile(rng_z, length, max_grade, *design_k(speed_limit))
    return Route(
        segments,
        f"random-{seed}" if name is None else name,
        speed_limit=speed_limit,
        half_width=half_width,
        sample_spacing=sample_spacing,
        elevation=profile,
    )


def _random_profile(
    rng: np.random.Generator, length: float, max_grade: float, k_crest: float, k_sag: float
) -> VerticalProfile:
    """Random tangents over ``length`` m; grades within ``+-max_grade``; K values in m per %.

    Each curve is at most as long as the distance from its PVI to either neighbour (PVI, start
    or end), so neighbouring curves never overlap and the last one ends within the route.
    """
    grades = [rng.uniform(-max_grade, max_grade)]
    stations: list[float] = []
    position = 0.0
    while True:
        run = rng.uniform(*GRADE_RUN_RANGE)
        # The last tangent keeps at least the shortest run to the end.
        if position + run + GRADE_RUN_RANGE[0] > length:
            break
        position += run
        stations.append(position)
        grades.append(rng.uniform(-max_grade, max_grade))
    edges = [0.0, *stations, length]
    curves = []
    for j, station in enumerate(stations):
        room = min(station - edges[j], edges[j + 2] - station)
        curves.append(min(curve_length(grades[j], grades[j + 1], k_crest, k_sag), room))
    return VerticalProfile(tuple(grades), tuple(stations), tuple(curves))
