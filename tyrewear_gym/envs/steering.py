"""What the steering action means: a road-wheel angle, or a share of the steering the car can
use at its speed (docs/MODEL.md section 13.3).

The raw action is the front road-wheel angle as a fraction of ``VehicleParams.max_steer``
(0.6 rad, what parking needs). At speed almost all of that range lies beyond the tyres' grip:
kinematically a full action asks for ``v^2 max_steer / L`` of lateral acceleration, 91 m/s^2 at
20 m/s on the default car, where a dry road gives about 8. With a *full-range speed* ``v0`` the
angle is the action times ``max_steer`` times :func:`steering_gain`, ``v0^2 / (v^2 + v0^2)``:
the whole range at rest, narrowing as ``1/v^2`` above ``v0``, so that a full action asks for
about ``max_steer v0^2 / L`` at any speed (8.2 m/s^2 at ``v0`` = 6 m/s on the default car).

Relative to the road, the angle is further offset by :func:`road_angle`, the angle whose path
has the road's curvature under the car: the action's zero follows the road's bends, and the
action steers the car relative to the road, as a lane-keeping assistant's feed-forward does.

Keeping the lane (``TyreWear-v2``), the action is the lateral offset to keep, as a share of
the road's half width, and the angle is what the Stanley law (:func:`stanley_angle`) asks to
reach it: the feed-forward of the bend and feedback on the heading and the offset, as a
lane-keeping assistant closes the loop (docs/MODEL.md section 13.5).
"""

from __future__ import annotations

from typing import TypeVar

import numpy as np

from .._jit import kernel_inline

Speed = TypeVar("Speed", float, np.ndarray)


def steering_gain(speed: Speed, full_range_speed: float) -> Speed:
    """The share of ``max_steer`` a full steering action gives at forward ``speed`` (m/s):
    ``v0^2 / (v^2 + v0^2)`` with ``v0 = full_range_speed`` (m/s, > 0); floats or arrays."""
    v0_sq = full_range_speed * full_range_speed
    return v0_sq / (speed * speed + v0_sq)


def road_angle(curvature: Speed, wheelbase: float) -> Speed:
    """The road-wheel angle (rad) whose kinematic path has the road's ``curvature`` (1/m), for
    a car of ``wheelbase`` (m): ``atan(L kappa)``, the bicycle model's neutral steer."""
    return np.arctan(wheelbase * curvature)


#: The lane-keeping law's cross-track gain, 1/s: Hoffmann et al.'s ``k`` (2.5).
LANE_KEEPING_GAIN: float = 2.5
#: The lane-keeping law's softening speed, m/s: Hoffmann et al.'s ``k_soft`` (1 m/s), which
#: keeps the law's cross-track term finite at rest.
LANE_KEEPING_SOFT_SPEED: float = 1.0


def stanley_angle(target_offset, offset, heading_error, speed, curvature, wheelbase,
                  axle_ahead, heading_gain, offset_gain, softening_speed):
    """The road-wheel angle (rad) of the Stanley law with the road's kinematic angle as
    feed-forward (G. M. Hoffmann, C. J. Tomlin, M. Montemerlo and S. Thrun, "Autonomous
    automobile trajectory tracking for off-road driving", *American Control Conference* 2007,
    eq. 2; docs/MODEL.md section 13.5),

        delta = atan(L kappa) - g_psi psi_e + atan(k (y_target - y_axle) / (k_soft + v)),

    steering toward ``target_offset`` (m left of the centreline). ``psi_e`` (rad) is the car's
    heading less the road's, ``y_axle = offset + axle_ahead sin(psi_e)`` the offset (m) of the
    point ``axle_ahead`` (m) ahead of the centre of mass the law tracks (the front axle in
    Stanley; 0: the centre of mass), ``v`` the forward speed (m/s, taken as at least 0),
    ``kappa`` the road's curvature (1/m), ``L`` the wheelbase (m), ``g_psi = heading_gain``,
    ``k = offset_gain`` (1/s) and ``k_soft = softening_speed`` (m/s). Floats or arrays."""
    tracked = offset + axle_ahead * np.sin(heading_error)
    cross = np.arctan(offset_gain * (target_offset - tracked)
                      / (softening_speed + np.maximum(speed, 0.0)))
    return np.arctan(wheelbase * curvature) - heading_gain * heading_error + cross


def lane_keeping_angle(target_offset: float, offset: float, heading_error: float,
                       speed: float, curvature: float, wheelbase: float, lf: float) -> float:
    """The road-wheel angle (rad) that ``TyreWear-v2``'s lane keeping asks for
    (``EnvConfig.steering_keeps_lane``): :func:`stanley_angle` at Hoffmann et al.'s gains
    (:data:`LANE_KEEPING_GAIN`, :data:`LANE_KEEPING_SOFT_SPEED`, a heading gain of 1) on the
    front axle, ``lf`` (m) ahead of the centre of mass, with the curvature under the car."""
    return stanley_angle(target_offset, offset, heading_error, speed, curvature, wheelbase,
                         lf, 1.0, LANE_KEEPING_GAIN, LANE_KEEPING_SOFT_SPEED)


#: :func:`steering_gain`, :func:`road_angle` and :func:`lane_keeping_angle` inside the
#: compiled step.
steering_gain_kernel = kernel_inline(steering_gain)
road_angle_kernel = kernel_inline(road_angle)
_stanley_angle_kernel = kernel_inline(stanley_angle)


@kernel_inline
def lane_keeping_angle_kernel(target_offset, offset, heading_error, speed, curvature,
                              wheelbase, lf):
    """:func:`lane_keeping_angle` inside the compiled step."""
    return _stanley_angle_kernel(target_offset, offset, heading_error, speed, curvature,
                                 wheelbase, lf, 1.0, LANE_KEEPING_GAIN, LANE_KEEPING_SOFT_SPEED)

__all__ = ["LANE_KEEPING_GAIN", "LANE_KEEPING_SOFT_SPEED", "lane_keeping_angle",
           "lane_keeping_angle_kernel", "road_angle", "road_angle_kernel", "stanley_angle",
           "steering_gain", "steering_gain_kernel"]
