"""Built-in routes and the route registry.

Each route is a function returning a :class:`Route`; :func:`get_route` builds it once and caches
it (routes are immutable, so sharing is safe). Speed limits are written in km/h, as posted, and
converted with :func:`~tyrewear_gym.physics.constants.kmh`. Every built-in route is dry
(friction 1.0) and keeps clear of itself: the country route never turns more than 45 degrees
from its start heading, the city route's headings stay within +-90 degrees, the mountain
route's legs climb away from one another by at least a hairpin diameter, and the motorway's
net turn stays within 30 degrees.

Heights (:class:`~.vertical.VerticalProfile`, elevation relative to the start): ``straight`` and
``oval`` are level, the flat references of the tests and studies. ``city`` has small grades
(0 to 3 %), ``country`` rolls at 2 to 5 %, ``mountain`` climbs at 6 to 10 % and ``motorway``
stays within 3.5 %. Their vertical curves use the Green Book's minimum K values at the road's
speed limit (:func:`~.vertical.design_k`), and the motorway's the RAA's larger ones. The design
figures, as read from the sources:

* AASHTO, *A Policy on Geometric Design of Highways and Streets* (Green Book), 2018, tables of
  maximum grades by design speed and terrain: rural collectors in rolling terrain 6 to 7 % at
  80 to 100 km/h, in mountainous terrain 10 % at 60 km/h; freeways 3 to 4 % in level and 4 to
  5 % in rolling terrain.
* FGSV, *Richtlinien fuer die Anlage von Autobahnen* (RAA), 2008, design class EKA 1 A
  (130 km/h): radius at least 900 m (720 m for EKA 1 B at 120 km/h), grade at most 4.0 %,
  crest radius at least 13,000 m and sag radius at least 8,800 m (K 130 and 88), clothoid
  parameter at least R / 3.
* FGSV, *Richtlinien fuer die Anlage von Landstrassen* (RAL), 2012: grades at most 4.5 to 8 %
  from design class EKL 1 to EKL 4.
"""

from __future__ import annotations

import functools
import math
import os
from collections.abc import Callable
from itertools import accumulate
from pathlib import Path

from ..physics.constants import kmh
from .family import RandomRoads, RouteFamily, RouteList
from .io import load_route
from .route import Route
from .segments import LEFT, RIGHT, Segment, Straight, bend, shown
from .vertical import VerticalProfile, design_k

_TURN_AROUND = math.pi  # a hairpin or an oval's end: 180 degrees
_QUARTER_TURN = 0.5 * math.pi  # a city corner: 90 degrees


def straight() -> Route:
    """1 km open straight, 100 km/h."""
    return Route([Straight(1000.0)], "straight", speed_limit=kmh(100.0))


def oval() -> Route:
    """About 1 km closed loop: two 190 m straights joined by 180-degree bends of radius 90 m.

    The bends are eased in and out by 30 m clothoids and limited to 60 km/h (3.1 m/s^2 of
    lateral acceleration); 90 km/h on the straights. The loop closes exactly by symmetry.
    """
    half = [Straight(190.0), *bend(90.0, _TURN_AROUND, LEFT, 30.0, speed_limit=kmh(60.0))]
    return Route(half + half, "oval", closed=True, speed_limit=kmh(90.0))


# Country road: (straight before the bend m, radius m, turn deg, direction, clothoid m, km/h).
# The cumulative heading stays within +-45 degrees, so the road always makes progress along x.
_COUNTRY = (
    (300.0, 300.0, 30.0, LEFT, 40.0, 90.0),
    (250.0, 150.0, 45.0, RIGHT, 35.0, 70.0),
    (300.0, 60.0, 60.0, LEFT, 20.0, 50.0),
    (200.0, 500.0, 20.0, RIGHT, 50.0, 90.0),
    (350.0, 120.0, 70.0, RIGHT, 35.0, 60.0),
    (150.0, 80.0, 50.0, LEFT, 25.0, 60.0),
    (300.0, 250.0, 40.0, LEFT, 40.0, 80.0),
    (300.0, 60.0, 80.0, RIGHT, 20.0, 50.0),
    (250.0, 200.0, 35.0, LEFT, 40.0, 70.0),
    (300.0, 100.0, 45.0, RIGHT, 30.0, 60.0),
    (250.0, 400.0, 25.0, LEFT, 50.0, 90.0),
)
_COUNTRY_EXIT = 200.0  # m
# Rolling hills: the grade of each tangent and the distance to its end (the next PVI), m; the
# last tangent runs on to the route's end. 2 to 5 %, within RAL 2012's 5.5 % for EKL 2 roads.
_COUNTRY_GRADES = (
    (0.025, 450.0), (-0.03, 500.0), (0.04, 500.0), (-0.02, 500.0), (0.05, 500.0),
    (-0.045, 500.0), (0.03, 500.0), (-0.025, 500.0), (0.035, 500.0), (-0.03, None),
)  # fmt: skip


def _profile(tangents: tuple, k: tuple[float, float]) -> VerticalProfile:
    """A profile from ``(grade, run to the next PVI m)`` pairs (the last run ``None``), with
    ``k = (crest K, sag K)``, m per %."""
    k_crest, k_sag = k
    grades = [grade for grade, _ in tangents]
    stations = list(accumulate(run for _, run in tangents[:-1]))
    return VerticalProfile.from_k(grades, stations, k_crest=k_crest, k_sag=k_sag)


def country() -> Route:
    """About 4.9 km open country road, 90 km/h, bends of 60-500 m radius at 50-90 km/h.

    It rolls over hills at 2 to 5 % every 500 m, gentle for a rural road (the Green Book allows
    6 to 7 % on rural collectors in rolling terrain at 80 to 100 km/h; RAL 2012 5.5 % on EKL 2).
    """
    segments: list[Segment] = []
    for run, radius, turn, direction, transition, limit in _COUNTRY:
        segments.append(Straight(run))
        segments += bend(radius, math.radians(turn), direction, transition, speed_limit=kmh(limit))
    segments.append(Straight(_COUNTRY_EXIT))
    return Route(segments, "country", speed_limit=kmh(90.0),
                 elevation=_profile(_COUNTRY_GRADES, design_k(kmh(90.0))))


# City: (block m, corner radius m, direction, corner km/h); the last block has no corner.
# Corners pair up (L R R L ...), so headings stay in {-90, 0, +90} degrees and the streets
# never cross. Street corners have no transition curves.
_CITY = (
    (150.0, 15.0, LEFT, 25.0),
    (120.0, 12.0, RIGHT, 20.0),
    (180.0, 18.0, RIGHT, 30.0),
    (100.0, 15.0, LEFT, 25.0),
    (200.0, 20.0, LEFT, 30.0),
    (140.0, 12.0, RIGHT, 20.0),
    (160.0, 16.0, RIGHT, 25.0),
    (110.0, 14.0, LEFT, 20.0),
    (190.0, 18.0, LEFT, 30.0),
)
_CITY_LAST_BLOCK = 150.0  # m
# Streets rise and fall a little: (grade, run to the next PVI m), the last run None; 0 to 3 %.
_CITY_GRADES = (
    (0.01, 200.0), (0.025, 230.0), (-0.015, 230.0), (-0.03, 230.0), (0.005, 230.0),
    (0.02, 230.0), (-0.01, None),
)  # fmt: skip


def city() -> Route:
    """About 1.7 km of city blocks (100-200 m), 50 km/h, right-angle corners at 20-30 km/h.

    The streets have small grades, 0 to 3 %, as on gently sloping town ground (the Green Book
    allows up to 15 % on local urban streets; 3 % is what a flat town reaches).
    """
    segments: list[Segment] = []
    for block, radius, direction, limit in _CITY:
        segments.append(Straight(block))
        segments += bend(radius, _QUARTER_TURN, direction, speed_limit=kmh(limit))
    segments.append(Straight(_CITY_LAST_BLOCK))
    return Route(segments, "city", speed_limit=kmh(50.0),
                 elevation=_profile(_CITY_GRADES, design_k(kmh(50.0))))


# Mountain: hairpin radii (m) in order, alternating left and right; a 10 m clothoid eases each.
_HAIRPIN_RADII = (20.0, 18.0, 25.0, 16.0, 22.0)
_HAIRPIN_TRANSITION = 10.0  # m
# Each leg: straight, S-bend (two opposite 15-degree bends of 150 m radius, 15 m clothoids)
# that shifts the road uphill, away from the previous leg, then straight; lengths in m.
_LEG_RUNS = (160.0, 70.0, 110.0)
_S_RADIUS = 150.0  # m
_S_TURN = math.radians(15.0)
_S_TRANSITION = 15.0  # m
# Heights: a level approach of this many metres, then the climb. Each leg climbs at its own
# grade, 8 to 10 % (the Green Book's 10 % for mountainous collectors at 60 km/h at most); the
# hairpins are eased to 6 %, since the inner edge of a tight bend is steeper than the centreline
# (on a 16 m radius and a 3 m half width by 16 / 13). Over the last leg's crest, at
# _SUMMIT_RUN m into it, the road drops at 7 % towards the next valley.
_APPROACH = 100.0  # m
_LEG_GRADES = (0.085, 0.09, 0.10, 0.095, 0.08, 0.08)
_HAIRPIN_GRADE = 0.06
_SUMMIT_RUN = 180.0  # m
_DESCENT_GRADE = -0.07


def _mountain_leg(uphill: int) -> list[Segment]:
    """One leg; ``uphill`` is the direction (LEFT/RIGHT) that points up the slope."""
    first, middle, last = _LEG_RUNS
    return [
        Straight(first), *bend(_S_RADIUS, _S_TURN, uphill, _S_TRANSITION),
        Straight(middle), *bend(_S_RADIUS, _S_TURN, -uphill, _S_TRANSITION), Straight(last),
    ]  # fmt: skip


def mountain() -> Route:
    """About 3 km open mountain road, 60 km/h, climbing through five hairpins at 25 km/h.

    After a 100 m level approach it climbs about 230 m at 8 to 10 % on the legs and 6 % in the
    hairpins, then crosses a crest on the last leg and descends at 7 %: a sustained climb and a
    short descent. The vertical curves use the Green Book's K values at 60 km/h.
    """
    direction = LEFT  # first hairpin turns left (up the slope); they alternate from there
    segments = _mountain_leg(direction)
    hairpins = []  # (start, end) station of each hairpin, m
    for radius in _HAIRPIN_RADII:
        start = sum(seg.length for seg in segments)
        segments += bend(
            radius, _TURN_AROUND, direction, _HAIRPIN_TRANSITION, speed_limit=kmh(25.0)
        )
        hairpins.append((start, sum(seg.length for seg in segments)))
        direction = -direction
        # After a hairpin the slope is up on the side the *next* hairpin turns towards.
        segments += _mountain_leg(direction)
    # The grade changes where a hairpin begins and ends: PVIs at its two ends.
    grades = [0.0, _LEG_GRADES[0]]
    stations = [_APPROACH]
    for (start, end), leg_grade in zip(hairpins, _LEG_GRADES[1:], strict=True):
        grades += [_HAIRPIN_GRADE, leg_grade]
        stations += [start, end]
    grades.append(_DESCENT_GRADE)
    stations.append(hairpins[-1][1] + _SUMMIT_RUN)
    k_crest, k_sag = design_k(kmh(60.0))
    profile = VerticalProfile.from_k(grades, stations, k_crest=k_crest, k_sag=k_sag)
    return Route(segments, "mountain", speed_limit=kmh(60.0), elevation=profile)


# Motorway (RAA 2008): a slip road joins the main carriageway, which runs at 120 km/h near the
# junction and 130 km/h (the German advisory speed, EKA 1 A's design speed) beyond it.
# Each main-line element: (straight m, radius m, turn deg, direction, clothoid m, km/h). The
# radii are 1000-2000 m, above EKA 1 A's 900 m, and each clothoid is at least R / 9 long
# (parameter A = sqrt(R L) >= R / 3).
_SLIP_ROAD = (120.0, 250.0, 25.0, RIGHT, 80.0, 80.0)  # on-ramp bend at 80 km/h
_MERGE = (350.0, 100.0)  # acceleration lane: m at km/h
_MOTORWAY = (
    (600.0, 1000.0, 15.0, LEFT, 150.0, 120.0),
    (900.0, 1500.0, 20.0, RIGHT, 200.0, 130.0),
    (840.0, 2000.0, 12.0, LEFT, 250.0, 130.0),
    (700.0, 1200.0, 18.0, LEFT, 150.0, 130.0),
)
_MOTORWAY_EXIT = (500.0, 130.0)  # last straight: m at km/h
_LANE_WIDTH = 3.75  # m, a motorway's right-hand lane (RAA 2008 cross-section RQ 31)
_HARD_SHOULDER = 2.5  # m, beside it
#: Half width of the motorway's drivable surface, m: half the lane the car drives in plus the
#: hard shoulder beside it.
MOTORWAY_HALF_WIDTH: float = 0.5 * _LANE_WIDTH + _HARD_SHOULDER
# Heights: the slip road climbs at 3 % to the main line; then (grade, run to the next PVI m),
# the last run None. At most 3.5 %, within EKA 1 A's 4 %.
_MOTORWAY_GRADES = (
    (0.03, 450.0), (0.01, 1000.0), (-0.02, 1100.0), (0.035, 1100.0), (-0.01, 900.0),
    (0.025, 900.0), (-0.03, 800.0), (0.0, None),
)  # fmt: skip
#: RAA 2008 minimum crest and sag radii for EKA 1 A, 13,000 m and 8,800 m, as K values
#: (m per % of grade change, K = H / 100).
MOTORWAY_K: tuple[float, float] = (130.0, 88.0)


def motorway() -> Route:
    """About 6.5 km of motorway: a slip road at 80 km/h, an acceleration lane at 100 km/h, then
    the main carriageway at 120 and 130 km/h, bends of 1000 to 2000 m radius (RAA 2008 EKA 1 A:
    at least 900 m at 130 km/h) and grades within 3.5 % (EKA 1 A: at most 4 %).

    Twice the country route and once this one make ADAC's tyre-test mix by distance, about
    60 % country roads and 40 % motorway.
    """
    run, radius, turn, direction, transition, limit = _SLIP_ROAD
    segments: list[Segment] = [Straight(run, speed_limit=kmh(limit))]
    segments += bend(radius, math.radians(turn), direction, transition, speed_limit=kmh(limit))
    merge, merge_limit = _MERGE
    segments.append(Straight(merge, speed_limit=kmh(merge_limit)))
    for run, radius, turn, direction, transition, limit in _MOTORWAY:
        segments.append(Straight(run, speed_limit=kmh(limit)))
        segments += bend(radius, math.radians(turn), direction, transition, speed_limit=kmh(limit))
    exit_run, exit_limit = _MOTORWAY_EXIT
    segments.append(Straight(exit_run, speed_limit=kmh(exit_limit)))
    return Route(segments, "motorway", speed_limit=kmh(130.0), half_width=MOTORWAY_HALF_WIDTH,
                 elevation=_profile(_MOTORWAY_GRADES, MOTORWAY_K))


_REGISTRY: dict[str, Callable[[], Route]] = {
    f.__name__: f for f in (straight, oval, country, city, mountain, motorway)
}


#: Built-in route families by name (:mod:`.family`): ``"random"``, a seeded random road every
#: episode (:class:`~.family.RandomRoads` at its defaults).
ROUTE_FAMILIES: dict[str, Callable[[], RouteFamily]] = {"random": RandomRoads}


def list_routes() -> list[str]:
    """Names of the built-in routes."""
    return list(_REGISTRY)


def list_route_families() -> list[str]:
    """Names of the built-in route families (:data:`ROUTE_FAMILIES`)."""
    return list(ROUTE_FAMILIES)


def get_route(name: str) -> Route:
    """The built-in route called ``name`` (built once, then shared; routes are immutable)."""
    if not isinstance(name, str):
        raise TypeError(
            f"get_route needs a route name, a str (one of {', '.join(_REGISTRY)}), "
            f"got {shown(name)}"
        )
    if name not in _REGISTRY:
        raise ValueError(f"unknown route {name!r}; known routes: {', '.join(_REGISTRY)}")
    return _build(name)


@functools.cache
def _build(name: str) -> Route:
    """Build a registered route once (the cache is keyed by validated names only)."""
    return _REGISTRY[name]()


def resolve_route(route: Route | str | os.PathLike) -> Route:
    """A :class:`Route` from a Route, a built-in route name, or a path to a ``.json`` file."""
    if isinstance(route, Route):
        return route
    if isinstance(route, str) and route in _REGISTRY:
        return get_route(route)
    if isinstance(route, (str, os.PathLike)):
        path = Path(route)
        if path.suffix == ".json" and path.is_file():
            return load_route(path)
        family = (f"; {str(route)!r} is a route family, a road for every episode "
                  "(resolve_roads)" if route in ROUTE_FAMILIES else "")
        raise ValueError(
            f"route {str(route)!r} is neither a known route ({', '.join(_REGISTRY)}) "
            f"nor an existing .json file{family}"
        )
    raise TypeError(
        f"route must be a Route, a route name or a path to a .json file, got {shown(route)}"
    )


def resolve_roads(route: Route | RouteFamily | str | os.PathLike | list | tuple
                  ) -> Route | RouteFamily:
    """What ``route=`` of the environments names: a :class:`Route` (from itself, a built-in
    name or a ``.json`` path, as :func:`resolve_route`), or a :class:`~.family.RouteFamily`
    (itself, a built-in family's name, :data:`ROUTE_FAMILIES`, or a list or tuple of routes,
    a :class:`~.family.RouteList`)."""
    if isinstance(route, RouteFamily):
        return route
    if isinstance(route, str) and route in ROUTE_FAMILIES:
        return _family(route)
    if isinstance(route, (list, tuple)):
        routes = []
        for i, item in enumerate(route):
            try:
                routes.append(resolve_route(item))
            except (TypeError, ValueError) as e:
                raise type(e)(f"route[{i}]: {e}") from None
        return RouteList(tuple(routes))
    try:
        return resolve_route(route)
    except TypeError:
        raise TypeError(f"route must be a Route, a route name ({', '.join(_REGISTRY)}), a "
                        f"route family ({', '.join(ROUTE_FAMILIES)}, a RouteFamily or a list "
                        f"of routes) or a path to a .json file, got {shown(route)}") from None


@functools.cache
def _family(name: str) -> RouteFamily:
    """A registered family, made once (families are frozen)."""
    return ROUTE_FAMILIES[name]()
