"""Read and write routes as JSON.

Schema (SI units; keys other than those listed are rejected, to catch typos)::

    {
      "name": "hill-climb",          # required, non-empty string
      "closed": false,               # optional bool, default false (a loop must close)
      "half_width": 3.0,             # optional, m, default 3.0
      "speed_limit": 25.0,           # optional, m/s, default limit where a segment has none
      "friction": 1.0,               # optional, road friction factor, default 1.0 (dry)
      "sample_spacing": 0.5,         # optional, m, default 0.5
      "closure_tolerance": 0.5,      # optional, m, default 0.5 (loops only)
      "segments": [                  # required, non-empty, in driving order
        {"type": "straight", "length": 100.0},
        {"type": "arc", "length": 47.1, "radius": 30.0, "direction": "left"},
        {"type": "clothoid", "length": 20.0, "curvature_start": 0.0, "curvature_end": 0.0333}
      ]
    }

Every segment also takes optional ``"speed_limit"`` (m/s) and ``"friction"`` (-); curvatures
are signed, 1/m, positive to the left. Arc directions are ``"left"`` or ``"right"``. Any problem
raises ValueError naming the file, and where relevant the segment index and key.
"""

from __future__ import annotations

import dataclasses
import json
import os
from pathlib import Path
from typing import Any

from .route import Route
from .segments import LEFT, RIGHT, Arc, Clothoid, Straight

_TYPES = {"straight": Straight, "arc": Arc, "clothoid": Clothoid}
_TYPE_NAMES = {cls: name for name, cls in _TYPES.items()}
_DIRECTIONS = {"left": LEFT, "right": RIGHT}
_DIRECTION_NAMES = {value: name for name, value in _DIRECTIONS.items()}
_ROUTE_KEYS = {"name", "segments"}
_ROUTE_OPTIONAL = (
    "closed", "half_width", "speed_limit", "friction", "sample_spacing", "closure_tolerance",
)  # fmt: skip


def _reject_constant(token: str) -> Any:
    # json accepts NaN and Infinity by default; the model never wants them.
    raise ValueError(f"non-finite number {token} is not allowed")


def _check_keys(where: str, data: dict, required: set[str], optional: set[str]) -> None:
    missing = sorted(required - data.keys())
    if missing:
        raise ValueError(f"{where}: missing key {missing[0]!r}")
    unknown = sorted(data.keys() - required - optional)
    if unknown:
        allowed = ", ".join(repr(k) for k in sorted(required | optional))
        raise ValueError(f"{where}: unknown key {unknown[0]!r} (allowed: {allowed})")


def _segment_from_dict(where: str, data: object):
    if not isinstance(data, dict):
        raise ValueError(f"{where}: must be an object, got {data!r}")
    if "type" not in data:
        raise ValueError(f"{where}: missing key 'type'")
    kind = data["type"]
    if not isinstance(kind, str) or kind not in _TYPES:
        raise ValueError(
            f"{where}: unknown segment type {kind!r} (expected one of {', '.join(_TYPES)})"
        )
    cls = _TYPES[kind]
    names = {f.name for f in dataclasses.fields(cls)}
    _check_keys(where, data, {"type"} | names - {"speed_limit", "friction"}, names)
    kwargs = {k: v for k, v in data.items() if k != "type"}
    if cls is Arc:
        if not isinstance(kwargs["direction"], str) or kwargs["direction"] not in _DIRECTIONS:
            raise ValueError(
                f"{where}: key 'direction' must be 'left' or 'right', got {kwargs['direction']!r}"
            )
        kwargs["direction"] = _DIRECTIONS[kwargs["direction"]]
    try:
        return cls(**kwargs)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{where}: {exc}") from None


def route_from_dict(data: object, source: str = "<dict>") -> Route:
    """Build a :class:`Route` from the JSON schema above; ``source`` prefixes error messages."""
    if not isinstance(data, dict):
        raise ValueError(f"{source}: top level must be an object, got {type(data).__name__}")
    _check_keys(source, data, _ROUTE_KEYS, set(_ROUTE_OPTIONAL))
    segments = data["segments"]
    if not isinstance(segments, list) or not segments:
        raise ValueError(f"{source}: key 'segments' must be a non-empty list, got {segments!r}")
    segs = [_segment_from_dict(f"{source}: segments[{j}]", d) for j, d in enumerate(segments)]
    kwargs = {k: data[k] for k in _ROUTE_OPTIONAL if k in data}
    try:
        return Route(segs, data["name"], **kwargs)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{source}: {exc}") from None


def route_to_dict(route: Route) -> dict:
    """The JSON-ready dict of ``route`` (inverse of :func:`route_from_dict`)."""
    segments = []
    for seg in route.segments:
        entry: dict[str, Any] = {"type": _TYPE_NAMES[type(seg)]}
        for f in dataclasses.fields(seg):
            value = getattr(seg, f.name)
            if value is not None:
                entry[f.name] = _DIRECTION_NAMES[value] if f.name == "direction" else value
        segments.append(entry)
    out: dict[str, Any] = {"name": route.name}
    out.update({k: getattr(route, k) for k in _ROUTE_OPTIONAL})
    out["segments"] = segments
    return out


def load_route(path: str | os.PathLike) -> Route:
    """Read a route from a JSON file (schema in the module docstring)."""
    path = Path(path)
    try:
        data = json.loads(path.read_text(encoding="utf-8"), parse_constant=_reject_constant)
    except ValueError as exc:  # JSONDecodeError and UnicodeDecodeError are ValueErrors
        raise ValueError(f"{path}: not valid route JSON: {exc}") from None
    return route_from_dict(data, str(path))


def save_route(route: Route, path: str | os.PathLike) -> None:
    """Write ``route`` as JSON; floats are written exactly, so loading gives an equal route."""
    if not isinstance(route, Route):
        raise TypeError(f"save_route needs a Route, got {route!r}")
    Path(path).write_text(json.dumps(route_to_dict(route), indent=2) + "\n", encoding="utf-8")
