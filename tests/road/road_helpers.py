"""Shared helpers for the road tests (a unique module name: no clash with other test folders)."""

from __future__ import annotations

import math

import numpy as np

#: Spacing of the points used by the self-clearance check, m: a crossing still shows up as a
#: pair closer than this, far below 2 * half_width.
CLEARANCE_STEP = 2.0


def min_far_distance(route) -> float:
    """Smallest distance between centreline points more than a road-width-loop apart along s.

    Points closer along the route than ``pi * 2 * half_width`` (half a turn of a circle as wide
    as the road) are near each other trivially; beyond that, a distance under ``2 * half_width``
    means the road surface overlaps itself.
    """
    gap = math.pi * 2.0 * route.half_width
    s = np.arange(0.0, route.length, CLEARANCE_STEP)
    x, y, _ = route.pose_at(s)
    d = np.hypot(x[:, None] - x[None, :], y[:, None] - y[None, :])
    along = np.abs(s[:, None] - s[None, :])
    if route.closed:
        along = np.minimum(along, route.length - along)
    return float(d[along > gap].min())


def place(route, s, offset):
    """The point at arc length ``s`` and lateral ``offset`` (left positive), m."""
    x, y, h = route.pose_at(s)
    return x - np.sin(h) * offset, y + np.cos(h) * offset


def circular_gap(route, a, b) -> float:
    """Distance between arc lengths ``a`` and ``b`` along the route (wrapping on loops), m."""
    d = abs(a - b)
    return min(d, route.length - d) if route.closed else d
