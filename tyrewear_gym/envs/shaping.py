"""The reward's potential-based shaping terms (docs/MODEL.md sections 13.4 and 13.5).

Each term earns ``Phi(after) - Phi(before)`` of a potential ``Phi`` of the car's state
(Ng, Harada and Russell, ICML 1999), with ``Phi = 0`` in the state an episode terminates in:
over a terminated episode the term sums to 0, so it changes neither which trip is best nor
what leaving the road or stalling costs. What it changes is *when* a learner is told.

- **Lane** (``RewardWeights.lane``): ``Phi = -lane (offset / half_width)^2``.
- **Braking** (``RewardWeights.braking``): ``Phi = -braking * (max(v - v_brake, 0) +
  max(f v_brake - v, 0))`` (:func:`speed_outside_band`), with ``v_brake`` the braking envelope
  of the speed limits ahead (:func:`braking_envelope`): the fastest a car may be going here and
  still come down to every limit within the look-ahead at
  ``RewardWeights.braking_deceleration``, and ``f = RewardWeights.braking_floor``. The speeding
  term prices a car once it is over a limit; this one prices, from the moment it shows, the
  overspeed a car is heading into, and pays it back as the car brakes down to the envelope.
  The floor prices crawling far below what the road allows.
"""

from __future__ import annotations

import math

from .._jit import kernel, kernel_inline
from ..road.projection import locate, row_at
from ..road.route import R_LIMIT_RUN_END, R_SPEED_LIMIT

#: Spacing of the braking envelope's stations ahead of the car, m.
BRAKING_STATION_SPACING: float = 10.0
#: The braking envelope's look-ahead, m: at the default 2 m/s^2 it covers coming down from
#: 130 km/h (36.1 m/s) to 50 km/h (13.9 m/s), 278 m.
BRAKING_LOOK_AHEAD: float = 300.0
_N_BRAKING_STATIONS: int = int(round(BRAKING_LOOK_AHEAD / BRAKING_STATION_SPACING)) + 1


@kernel_inline
def lane_drift(offset_before, offset_after, half_width):
    """How much further from the centreline a step took the car, in half widths squared:
    ``(after / w)^2 - (before / w)^2``, minus the step's change in the lane shaping's potential
    per unit weight."""
    return (offset_after * offset_after - offset_before * offset_before) / (
        half_width * half_width)


@kernel
def braking_envelope(ra, s, deceleration):
    """The braking envelope at ``s`` (m) on the road ``ra``, m/s: the least over stations
    ``d`` = 0, 10, ..., 300 m ahead of ``sqrt(limit(s + d)^2 + 2 a d)``, the speed from which
    braking at ``a = deceleration`` (m/s^2) meets the limit at ``s + d`` (uniform deceleration,
    ``v^2 = v_limit^2 + 2 a d``). Past the end of an open route the last sample's limit holds.

    Limits come in runs of equal samples (``RouteArrays.limit_run_end``). A station inside a
    run reads exactly the run's limit, so every later station of the same run gives a larger
    candidate and is passed over unread: the least is that of every station read, bit for bit
    (``tests/envs/test_shaping.py``), from one or two table reads a run instead of one a
    station. On a road of its own per car each read is a cache line of that car's table
    (``benchmarks/route_bank.py``)."""
    table = ra.table
    best = math.inf
    k = 0
    while k < _N_BRAKING_STATIONS:
        d = k * BRAKING_STATION_SPACING
        i, t = locate(ra, s + d)
        limit = row_at(ra, R_SPEED_LIMIT, i, t)
        best = min(best, math.sqrt(limit * limit + 2.0 * deceleration * d))
        k += 1
        if table[R_SPEED_LIMIT, i + 1] == table[R_SPEED_LIMIT, i]:
            # Samples i to end hold one limit: a station in intervals i to end - 1 reads it.
            end = table[R_LIMIT_RUN_END, i]
            while k < _N_BRAKING_STATIONS:
                j, _ = locate(ra, s + k * BRAKING_STATION_SPACING)
                if j < i or j + 1 > end:
                    break
                k += 1
    return best



@kernel
def speed_outside_band(ra, s, vx, deceleration, floor_share):
    """How far forward speed ``vx`` (m/s) at ``s`` (m) lies outside the band from
    ``floor_share`` times the braking envelope (:func:`braking_envelope`) up to the envelope,
    m/s; 0 within it."""
    envelope = braking_envelope(ra, s, deceleration)
    return max(vx - envelope, 0.0) + max(floor_share * envelope - vx, 0.0)


__all__ = ["BRAKING_LOOK_AHEAD", "BRAKING_STATION_SPACING", "braking_envelope", "lane_drift",
           "speed_outside_band"]
