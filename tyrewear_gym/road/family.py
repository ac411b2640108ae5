"""Route families: a road drawn for every episode.

A family stands where a route does (``route=`` of the environments): each car draws its
episode's :class:`~.route.Route` from the family at every reset, with one integer draw from
that car's own generator (:meth:`RouteFamily.key`), so a seeded car drives the same roads in
the same order wherever it runs (a single env, or car ``i`` of a vector env).

* :class:`RandomRoads` - seeded random roads (:func:`~.random_route.random_route`); the
  built-in name ``"random"`` is its default (:data:`~.library.ROUTE_FAMILIES`).
* :class:`RouteList` - a list of routes, each episode one of them, drawn uniformly; a list or
  tuple of routes (names, :class:`~.route.Route` objects or JSON paths) passed as ``route=``
  gives one (:func:`~.library.resolve_roads` resolves its items).

Families are frozen, validated dataclasses (:mod:`tyrewear_gym.checks`): equal families draw
equal roads, and a family pickles as its parameters.
"""

from __future__ import annotations

import dataclasses
import functools
import os
from collections.abc import Sequence

import numpy as np

from ..checks import check_fields, field, integer, number
from ..physics.constants import kmh
from .random_route import (
    DEFAULT_LATERAL_ACCELERATION,
    DEFAULT_LENGTH,
    DEFAULT_MAX_GRADE,
    random_route,
)
from .route import DEFAULT_HALF_WIDTH, DEFAULT_SAMPLE_SPACING, MIN_ROUTE_LENGTH, Route
from .vertical import MAX_GRADE

#: Seeds a :class:`RandomRoads` family draws from by default, 2^32: ``seed_offset + key`` for
#: a key in ``[0, seeds)``, as many roads as a 32-bit seed names.
DEFAULT_ROAD_SEEDS: int = 2**32
#: Longest road of a :class:`RandomRoads` family, m. Every car of a batch holds its own road's
#: table, 9 float64 rows a sample (:attr:`~.route.RouteArrays.table`): 144 bytes a sample, at
#: the default 0.5 m spacing 430 KB for a 3 km road and 29 MB at this length, a bound that
#: keeps a thousand cars within memory.
MAX_FAMILY_LENGTH: float = 100_000.0
#: Highest lateral acceleration a family's bends are limited to, m/s^2: the tyres' grip on dry
#: asphalt (friction about 1, 9.8 m/s^2); a limit above it sets speeds no car can corner at.
MAX_LATERAL_ACCELERATION: float = 10.0
#: Highest speed limit of a random road, m/s (70 m/s, the fastest start the env accepts).
MAX_ROAD_SPEED_LIMIT: float = 70.0
#: Roads a :class:`RandomRoads` family keeps built (:meth:`RandomRoads.route`): a batch asks
#: again for the roads it just drew (a reset's start, a renderer), and each costs about 5 ms
#: to build; a few dozen keep that cheap without holding a road for every car (~1 MB each).
ROAD_CACHE_SIZE: int = 32


class RouteFamily:
    """What every family offers: a key drawn from a generator, and the route a key names.

    ``closed``: whether every route of the family is a loop (laps need it).
    """

    name: str
    closed: bool = False

    def key(self, rng: np.random.Generator) -> int:
        """The next episode's route key, one integer draw from ``rng``."""
        raise NotImplementedError

    def route(self, key: int) -> Route:
        """The route of ``key`` (a key :meth:`key` draws)."""
        raise NotImplementedError

    def draw(self, rng: np.random.Generator) -> Route:
        """The next episode's route, from one integer draw of ``rng``."""
        return self.route(self.key(rng))


def _generator(rng: object) -> np.random.Generator:
    if not isinstance(rng, np.random.Generator):
        raise TypeError(f"rng={rng!r}: expected a numpy.random.Generator")
    return rng


@dataclasses.dataclass(frozen=True)
class RandomRoads(RouteFamily):
    """Seeded random roads (:func:`~.random_route.random_route`), a new one every episode.

    Key ``k`` (drawn uniformly from ``[0, seeds)``) names the road of seed
    ``seed_offset + k``: two families with disjoint seed ranges never share a road (training's
    starts at 2^32, above every evaluation seed: ``agents.routes``).

    length: each road's length, m. lateral_acceleration: the comfort limit that sets its bends'
    speed limits, m/s^2. max_grade: its steepest grade, rise over run, - (0: level roads).
    speed_limit: the road's own limit, m/s. min_radius, max_radius: its bends' radii, m
    (``min_radius`` above ``half_width``). half_width: the drivable half width, m.
    sample_spacing: the largest sample spacing, m. seed_offset: the first seed. seeds: how many
    seeds the family draws from.
    """

    length: float = field(DEFAULT_LENGTH, check=number, ge=MIN_ROUTE_LENGTH,
                          le=MAX_FAMILY_LENGTH)
    lateral_acceleration: float = field(DEFAULT_LATERAL_ACCELERATION, check=number, gt=0.0,
                                        le=MAX_LATERAL_ACCELERATION)
    max_grade: float = field(DEFAULT_MAX_GRADE, check=number, ge=0.0, le=MAX_GRADE)
    speed_limit: float = field(kmh(90.0), check=number, gt=0.0, le=MAX_ROAD_SPEED_LIMIT)
    min_radius: float = field(30.0, check=number, gt=0.0)
    max_radius: float = field(500.0, check=number, gt=0.0)
    half_width: float = field(DEFAULT_HALF_WIDTH, check=number, gt=0.0)
    sample_spacing: float = field(DEFAULT_SAMPLE_SPACING, check=number, gt=0.0)
    seed_offset: int = field(0, check=integer, ge=0)
    seeds: int = field(DEFAULT_ROAD_SEEDS, check=integer, ge=1)

    def __post_init__(self) -> None:
        check_fields(self)
        if self.min_radius <= self.half_width:
            raise ValueError(f"RandomRoads.min_radius={self.min_radius!r}: expected > "
                             f"half_width={self.half_width!r} m (a bend tighter than the road "
                             "is wide has no inner edge)")
        if self.max_radius < self.min_radius:
            raise ValueError(f"RandomRoads.max_radius={self.max_radius!r}: expected >= "
                             f"min_radius={self.min_radius!r} m")

    @property
    def name(self) -> str:
        return f"random[{self.seed_offset}, {self.seed_offset + self.seeds})"

    def key(self, rng: np.random.Generator) -> int:
        return int(_generator(rng).integers(self.seeds))

    def route(self, key: int) -> Route:
        key = integer("RandomRoads.route key", key, ge=0, le=self.seeds - 1)
        return _random_road(self, self.seed_offset + key)


@functools.lru_cache(maxsize=ROAD_CACHE_SIZE)
def _random_road(family: RandomRoads, seed: int) -> Route:
    """The road of ``seed`` in ``family``'s shape (built once while it stays in the cache)."""
    return random_route(seed, family.length, speed_limit=family.speed_limit,
                        lateral_acceleration=family.lateral_acceleration,
                        min_radius=family.min_radius, max_radius=family.max_radius,
                        half_width=family.half_width, sample_spacing=family.sample_spacing,
                        max_grade=family.max_grade)


def _routes(name: str, value: object) -> tuple[Route, ...]:
    """``value``, a non-empty list or tuple of :class:`~.route.Route` objects, as a tuple;
    errors name ``name`` and the bad item."""
    if isinstance(value, (str, bytes, os.PathLike)) or not isinstance(value, Sequence):
        raise TypeError(f"{name}={value!r}: expected a list or tuple of Route objects")
    if not value:
        raise ValueError(f"{name}=[]: expected at least one route")
    for i, item in enumerate(value):
        if not isinstance(item, Route):
            raise TypeError(f"{name}[{i}]={item!r}: expected a Route (resolve_roads takes "
                            "route names and .json paths too)")
    return tuple(value)


@dataclasses.dataclass(frozen=True)
class RouteList(RouteFamily):
    """A list of routes; every episode drives one of them, drawn uniformly.

    routes: the :class:`~.route.Route` objects, at least one (``route=`` of the environments,
    through :func:`~.library.resolve_roads`, takes a list of route names, Routes and ``.json``
    paths). Key ``k`` is ``routes[k]``.
    """

    routes: tuple[Route, ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "routes", _routes("RouteList.routes", self.routes))

    @property
    def name(self) -> str:
        return "[" + ", ".join(r.name for r in self.routes) + "]"

    @property
    def closed(self) -> bool:  # type: ignore[override]
        return all(r.closed for r in self.routes)

    def key(self, rng: np.random.Generator) -> int:
        return int(_generator(rng).integers(len(self.routes)))

    def route(self, key: int) -> Route:
        return self.routes[integer("RouteList.route key", key, ge=0, le=len(self.routes) - 1)]


__all__ = ["RandomRoads", "RouteFamily", "RouteList"]
