"""Built-in routes and the route registry.

Each route is a function returning a :class:`Route`; :func:`get_route` builds it once and caches
it (routes are immutable, so sharing is safe). Speed limits are written in km/h, as posted, and
converted with :func:`~tyrewear_gym.road.segments.kmh`. Every built-in route is dry
(friction 1.0) and keeps clear of itself: the country route never turns more than 45 degrees
from its start heading, the city route's headings stay within +-90 degrees, and the mountain
route's legs climb away from one another by at least a hairpin diameter.
"""

from __future__ import annotations

import functools
import math
import os
from collections.abc import Callable
from pathlib import Path

from .io import load_route
from .route import Route
from .segments import LEFT, RIGHT, Segment, Straight, bend, kmh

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


def country() -> Route:
    """About 5 km open country road, 90 km/h, bends of 60-500 m radius at 50-90 km/h."""
    segments: list[Segment] = []
    for run, radius, turn, direction, transition, limit in _COUNTRY:
        segments.append(Straight(run))
        segments += bend(radius, math.radians(turn), direction, transition, speed_limit=kmh(limit))
    segments.append(Straight(_COUNTRY_EXIT))
    return Route(segments, "country", speed_limit=kmh(90.0))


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


def city() -> Route:
    """About 1.7 km of city blocks (100-200 m), 50 km/h, right-angle corners at 20-30 km/h."""
    segments: list[Segment] = []
    for block, radius, direction, limit in _CITY:
        segments.append(Straight(block))
        segments += bend(radius, _QUARTER_TURN, direction, speed_limit=kmh(limit))
    segments.append(Straight(_CITY_LAST_BLOCK))
    return Route(segments, "city", speed_limit=kmh(50.0))


# Mountain: hairpin radii (m) in order, alternating left and right; a 10 m clothoid eases each.
_HAIRPIN_RADII = (20.0, 18.0, 25.0, 16.0, 22.0)
_HAIRPIN_TRANSITION = 10.0  # m
# Each leg: straight, S-bend (two opposite 15-degree bends of 150 m radius, 15 m clothoids)
# that shifts the road uphill, away from the previous leg, then straight; lengths in m.
_LEG_RUNS = (160.0, 70.0, 110.0)
_S_RADIUS = 150.0  # m
_S_TURN = math.radians(15.0)
_S_TRANSITION = 15.0  # m


def _mountain_leg(uphill: int) -> list[Segment]:
    """One leg; ``uphill`` is the direction (LEFT/RIGHT) that points up the slope."""
    first, middle, last = _LEG_RUNS
    return [
        Straight(first), *bend(_S_RADIUS, _S_TURN, uphill, _S_TRANSITION),
        Straight(middle), *bend(_S_RADIUS, _S_TURN, -uphill, _S_TRANSITION), Straight(last),
    ]  # fmt: skip


def mountain() -> Route:
    """About 3 km open mountain road, 60 km/h, climbing through five hairpins at 25 km/h."""
    direction = LEFT  # first hairpin turns left (up the slope); they alternate from there
    segments = _mountain_leg(direction)
    for radius in _HAIRPIN_RADII:
        segments += bend(
            radius, _TURN_AROUND, direction, _HAIRPIN_TRANSITION, speed_limit=kmh(25.0)
        )
        direction = -direction
        # After a hairpin the slope is up on the side the *next* hairpin turns towards.
        segments += _mountain_leg(direction)
    return Route(segments, "mountain", speed_limit=kmh(60.0))


_REGISTRY: dict[str, Callable[[], Route]] = {
    f.__name__: f for f in (straight, oval, country, city, mountain)
}


def list_routes() -> list[str]:
    """Names of the built-in routes."""
    return list(_REGISTRY)


@functools.cache
def get_route(name: str) -> Route:
    """The built-in route called ``name`` (built once, then shared; routes are immutable)."""
    try:
        factory = _REGISTRY[name]
    except (KeyError, TypeError):
        raise ValueError(f"unknown route {name!r}; known routes: {', '.join(_REGISTRY)}") from None
    return factory()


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
        raise ValueError(
            f"route {str(route)!r} is neither a known route ({', '.join(_REGISTRY)}) "
            "nor an existing .json file"
        )
    raise TypeError(f"route must be a Route, a route name or a path to a .json file, got {route!r}")
