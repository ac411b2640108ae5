"""Roads for tyrewear-gym: routes as segment centrelines, sampled by arc length.

* :mod:`.segments` - :class:`Straight`, :class:`Arc`, :class:`Clothoid` (SI units, signed
  curvature positive to the left).
* :mod:`.vertical` - :class:`VerticalProfile`, the elevation: grades joined by parabolic
  vertical curves (level by default).
* :mod:`.route` - :class:`Route`, immutable and sampled; :class:`RouteArrays` for numba.
* :mod:`.projection` - allocation-free numba kernels: projection, sampling (a
  :class:`~.projection.RouteSample` of curvature, speed limit, friction and grade), look-ahead.
* :mod:`.library` - built-in routes (:func:`list_routes`, :func:`get_route`).
* :mod:`.random_route` - seeded random routes; :mod:`.io` - JSON files.
* :mod:`.family` - route families, a road drawn for every episode: :class:`RandomRoads`
  (``"random"``), :class:`RouteList` (a list of routes); :func:`resolve_roads`.
"""

from .family import RandomRoads, RouteFamily, RouteList
from .io import load_route, save_route
from .library import (
    ROUTE_FAMILIES,
    get_route,
    list_route_families,
    list_routes,
    resolve_roads,
    resolve_route,
)
from .random_route import random_route
from .route import Route, RouteArrays
from .segments import Arc, Clothoid, Straight
from .vertical import VerticalProfile

__all__ = [
    "ROUTE_FAMILIES",
    "Arc",
    "Clothoid",
    "RandomRoads",
    "Route",
    "RouteArrays",
    "RouteFamily",
    "RouteList",
    "Straight",
    "VerticalProfile",
    "get_route",
    "list_route_families",
    "list_routes",
    "load_route",
    "random_route",
    "resolve_roads",
    "resolve_route",
    "save_route",
]
