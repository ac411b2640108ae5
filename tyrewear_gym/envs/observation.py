"""The observation vector: names, order and scales, in one place.

Each entry is a physical quantity divided by a scale of its typical magnitude (minus an offset
where it has one), so every entry is of order 1. :data:`LAYOUT` maps names to indices::

    >>> from tyrewear_gym.envs.observation import LAYOUT
    >>> LAYOUT.index("speed")
    0
    >>> LAYOUT.slice("temperature")
    slice(19, 23, None)
"""

from __future__ import annotations

import dataclasses

import numpy as np

#: Look-ahead distances of the curvature preview, m.
CURVATURE_PREVIEW_M: tuple[float, ...] = (10.0, 25.0, 50.0, 75.0, 100.0, 150.0)
#: Look-ahead distances of the speed-limit preview, m (0: here).
SPEED_LIMIT_PREVIEW_M: tuple[float, ...] = (0.0, 50.0, 100.0, 150.0)
#: Look-ahead distances of the grade preview, m (0: here).
GRADE_PREVIEW_M: tuple[float, ...] = (0.0, 50.0, 100.0, 200.0)


@dataclasses.dataclass(frozen=True)
class Entry:
    """One block of the observation: ``(value - offset) / scale``, ``size`` values."""

    name: str
    size: int
    scale: float
    offset: float
    unit: str
    description: str


#: The blocks, in order. Per-tyre blocks are front-left, front-right, rear-left, rear-right.
ENTRIES: tuple[Entry, ...] = (
    Entry("speed", 1, 30.0, 0.0, "m/s", "forward speed"),
    Entry("lateral_velocity", 1, 2.0, 0.0, "m/s", "lateral speed, to the left"),
    Entry("yaw_rate", 1, 0.5, 0.0, "rad/s", "yaw rate, counter-clockwise"),
    Entry("lateral_offset", 1, 3.0, 0.0, "m", "distance left of the centreline"),
    Entry("heading_error", 1, 0.5, 0.0, "rad", "car heading minus road heading"),
    Entry("curvature_preview", len(CURVATURE_PREVIEW_M), 0.02, 0.0, "1/m",
          f"road curvature at {', '.join(f'{d:g}' for d in CURVATURE_PREVIEW_M)} m ahead"),
    Entry("speed_limit_preview", len(SPEED_LIMIT_PREVIEW_M), 30.0, 0.0, "m/s",
          f"speed limit at {', '.join(f'{d:g}' for d in SPEED_LIMIT_PREVIEW_M)} m ahead"),
    Entry("grade_preview", len(GRADE_PREVIEW_M), 0.1, 0.0, "-",
          f"road grade, rise over run, at {', '.join(f'{d:g}' for d in GRADE_PREVIEW_M)} m ahead"),
    Entry("temperature", 4, 20.0, 300.0, "K", "tread temperature"),
    Entry("pressure", 4, 2.0e4, 2.2e5, "Pa", "gauge tyre pressure"),
    Entry("slip_ratio", 4, 0.1, 0.0, "-", "tyre slip ratio"),
    Entry("slip_angle", 4, 0.1, 0.0, "rad", "tyre slip angle"),
    Entry("normal_load", 4, 3750.0, 0.0, "N", "tyre normal load"),
    Entry("wear_rate", 4, 50.0, 0.0, "mm^3/km", "tyre wear rate over the last step"),
    Entry("episode_wear_rate", 1, 200.0, 0.0, "mm^3/km",
          "wear of all four tyres this episode per km driven (over at least 100 m)"),
    Entry("progress", 1, 1.0, 0.0, "-", "fraction of the route done"),
    Entry("time_left", 1, 1.0, 0.0, "-", "fraction of the time limit left"),
    Entry("air_temperature", 1, 20.0, 295.0, "K", "air temperature"),
)


class Layout:
    """Names to indices of the flat observation."""

    def __init__(self, entries: tuple[Entry, ...]) -> None:
        self.entries = entries
        self._by_name = {e.name: e for e in entries}
        self._slices: dict[str, slice] = {}
        start = 0
        for e in entries:
            self._slices[e.name] = slice(start, start + e.size)
            start += e.size
        self.size = start

    def slice(self, name: str) -> slice:
        """Indices of block ``name``; unknown names list the known ones."""
        try:
            return self._slices[name]
        except KeyError:
            raise KeyError(f"no observation entry {name!r}; known: {list(self._slices)}") from None

    def index(self, name: str) -> int:
        """Index of a one-value block."""
        s = self.slice(name)
        if s.stop - s.start != 1:
            raise KeyError(f"observation entry {name!r} has {s.stop - s.start} values; "
                           "use slice()")
        return s.start

    @property
    def names(self) -> list[str]:
        return list(self._slices)

    def physical(self, obs: np.ndarray, name: str) -> np.ndarray:
        """The physical value of one-value entry ``name`` in observations ``obs``
        ``(..., size)``, float64: the scaling undone, ``value * scale + offset``."""
        column = np.asarray(obs, dtype=np.float64)[..., self.index(name)]
        entry = self._by_name[name]
        return column * entry.scale + entry.offset

    def scales(self) -> tuple[np.ndarray, np.ndarray]:
        """Per-index ``(offset, scale)`` arrays."""
        offset = np.concatenate([np.full(e.size, e.offset) for e in self.entries])
        scale = np.concatenate([np.full(e.size, e.scale) for e in self.entries])
        return offset, scale

    def markdown_table(self) -> str:
        """The table of the environment's docstring."""
        rows = ["| Index | Observation | Unit | Scaling |", "|---|---|---|---|"]
        for e in self.entries:
            s = self._slices[e.name]
            idx = f"{s.start}" if e.size == 1 else f"{s.start}-{s.stop - 1}"
            scaling = f"/ {e.scale:g}" if e.offset == 0 else f"(x - {e.offset:g}) / {e.scale:g}"
            rows.append(f"| {idx} | {e.name}: {e.description} | {e.unit} | {scaling} |")
        return "\n".join(rows)


LAYOUT = Layout(ENTRIES)
OBS_SIZE: int = LAYOUT.size

# Start indices for the compiled observation writer (numba reads module ints as constants).
I_SPEED = LAYOUT.index("speed")
I_LATERAL_VELOCITY = LAYOUT.index("lateral_velocity")
I_YAW_RATE = LAYOUT.index("yaw_rate")
I_OFFSET = LAYOUT.index("lateral_offset")
I_HEADING = LAYOUT.index("heading_error")
I_CURVATURE = LAYOUT.slice("curvature_preview").start
I_SPEED_LIMIT = LAYOUT.slice("speed_limit_preview").start
I_GRADE = LAYOUT.slice("grade_preview").start
I_TEMPERATURE = LAYOUT.slice("temperature").start
I_PRESSURE = LAYOUT.slice("pressure").start
I_SLIP_RATIO = LAYOUT.slice("slip_ratio").start
I_SLIP_ANGLE = LAYOUT.slice("slip_angle").start
I_LOAD = LAYOUT.slice("normal_load").start
I_WEAR_RATE = LAYOUT.slice("wear_rate").start
I_EPISODE_WEAR_RATE = LAYOUT.index("episode_wear_rate")
I_PROGRESS = LAYOUT.index("progress")
I_TIME_LEFT = LAYOUT.index("time_left")
I_AIR = LAYOUT.index("air_temperature")
