"""The quasi-steady model's records: the default friction safety, a transition's outcome
(:class:`Status`) and what each tyre does over it (:data:`WheelStep`, and the rows it fills)."""

from __future__ import annotations

import collections
from enum import IntEnum

#: Default usable fraction of each tyre's adhesion limit ``mu_s Fz``: a transition that asks any
#: tyre for more is infeasible. The margin keeps the optimum off the force peak, where a real
#: driver (or the environment's controller) cannot hold the car.
DEFAULT_FRICTION_SAFETY: float = 0.95


class Status(IntEnum):
    """Outcome of a transition: feasible, or the first constraint it violates."""

    FEASIBLE = 0
    NO_PROGRESS = 1  #: zero mean speed: the step is never covered
    WHEEL_LIFT = 2  #: a wheel's normal load would be <= 0
    DRIVE_TORQUE = 3  #: drive torque above ``max_drive_torque``
    BRAKE_TORQUE = 4  #: brake torque above ``max_brake_torque``
    FRICTION = 5  #: a tyre asked for more than ``safety mu_s Fz``, or more than its peak
    POWER = 6  #: drive power at the wheels above ``max_power``


_FEASIBLE = int(Status.FEASIBLE)
_NO_PROGRESS = int(Status.NO_PROGRESS)
_WHEEL_LIFT = int(Status.WHEEL_LIFT)
_DRIVE_TORQUE = int(Status.DRIVE_TORQUE)
_BRAKE_TORQUE = int(Status.BRAKE_TORQUE)
_FRICTION = int(Status.FRICTION)
_POWER = int(Status.POWER)

#: What one tyre does over one transition (a numba-typed named tuple, and the rows of the
#: per-wheel output of :func:`transition_kernel`): ``wear``, the volume worn, m^3;
#: ``temperature``, ``carcass_temperature``, the tread's and the carcass' after the step, K
#: (equal under the lumped model); ``fx``, ``fy``, the tyre force in the wheel frame, N;
#: ``fz``, the normal load, N; ``f_roll``, the rolling-resistance force whose moment the wheel
#: carries, N; ``sigma_x``, ``sigma_y``, the theoretical slip; ``p_slide``, the sliding region's
#: friction power, W; ``p_friction``, the contact's whole frictional power ``|F . V_slip|``, W;
#: ``p_roll``, the hysteresis power, W.
WheelStep = collections.namedtuple(  # noqa: PYI024 - numba types namedtuples natively
    "WheelStep",
    ["wear", "temperature", "carcass_temperature", "fx", "fy", "fz", "f_roll", "sigma_x",
     "sigma_y", "p_slide", "p_friction", "p_roll"],
)
#: Rows of the per-wheel output array, one per field of :data:`WheelStep`.
N_FIELDS: int = len(WheelStep._fields)
_ROW = {name: row for row, name in enumerate(WheelStep._fields)}
# Row constants for compiled code (numba freezes module-level integers), from the declaration.
_WEAR, _TEMPERATURE, _CARCASS = _ROW["wear"], _ROW["temperature"], _ROW["carcass_temperature"]
_FX, _FY, _FZ, _F_ROLL = _ROW["fx"], _ROW["fy"], _ROW["fz"], _ROW["f_roll"]
_SIGMA_X, _SIGMA_Y = _ROW["sigma_x"], _ROW["sigma_y"]
