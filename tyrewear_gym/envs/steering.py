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


#: :func:`steering_gain` and :func:`road_angle` inside the compiled step.
steering_gain_kernel = kernel_inline(steering_gain)
road_angle_kernel = kernel_inline(road_angle)

__all__ = ["road_angle", "road_angle_kernel", "steering_gain", "steering_gain_kernel"]
