"""Vehicle parameters: a compact front-wheel-drive car (the thesis' 1529 kg, 3750 N a wheel).

Every number is a field of the frozen :class:`VehicleParams`, with its unit and where it comes
from. Derived values (axle distances, per-wheel shares, the ABS target slip) are properties and
:meth:`VehicleParams.consts` packs everything, derived values included, into a plain named tuple
of floats for the compiled step.
"""

from __future__ import annotations

import collections
import dataclasses
import functools
import math
from enum import IntEnum

import numpy as np

from ..checks import number
from ..physics import TyreParams, brush_forces, savkoor_mu
from ..physics.constants import G

#: Wheel order of every per-wheel array: front-left, front-right, rear-left, rear-right.
WHEELS: tuple[str, ...] = ("front_left", "front_right", "rear_left", "rear_right")
N_WHEELS: int = len(WHEELS)
#: The wheels' short labels for tables and plots, in :data:`WHEELS` order: "FL", "FR", "RL", "RR".
WHEEL_LABELS: tuple[str, ...] = tuple("".join(part[0].upper() for part in w.split("_"))
                                      for w in WHEELS)

#: Sliding speed at which the ABS/traction-control target slip is found, m/s. A mid-range value:
#: the peak slip of the brush model moves little with speed.
PEAK_SLIP_REFERENCE_SPEED: float = 20.0
#: Largest static toe accepted, rad (1 degree: alignment settings are minutes of arc).
MAX_TOE: float = math.radians(1.0)


class Drivetrain(IntEnum):
    """Which wheels the powertrain drives."""

    FWD = 0
    RWD = 1
    AWD = 2


@dataclasses.dataclass(frozen=True)
class VehicleParams:
    """A compact passenger car (C segment, 205/55 R16 tyres), SI units.

    Body
        mass: kerb mass with driver, kg (1529, the thesis' car: 3750 N on each wheel).
        yaw_inertia: yaw moment of inertia, kg m^2 (2400; ~ m (0.5 wheelbase)^2 x 1.35, typical
            of C-segment cars, e.g. Allen et al., SAE 930897).
        wheelbase: m (2.64, a VW Golf VII). cg_front_fraction: share of the wheelbase from the
            centre of gravity to the front axle, - (0.5: equal static loads, as the thesis
            assumes). track: m (1.55). cg_height: m (0.55).
        wheel_inertia: spin inertia of one wheel and tyre, kg m^2 (1.0; 16" steel wheel with
            tyre and brake disc, 0.8-1.2).
    Aerodynamics
        drag_coefficient: - (0.30). frontal_area: m^2 (2.2): a drag area of 0.66 m^2, within the
            0.59 to 0.67 m^2 of a Golf (cd 0.27 to 0.30, heise.de 2012 and ed-info.de; 2.2 m^2).
            air_density: kg/m^3 (1.204, 20 C).
    Powertrain and brakes
        drivetrain: :class:`Drivetrain` (front-wheel drive).
        max_drive_torque: total drive torque at the wheels, N m (2800: a 250 N m engine in
            first gear, ~ the front axle's traction limit).
        max_power: at the wheels, W (90 kW, a 1.5 litre petrol engine).
        max_brake_torque: total brake torque of the four wheels, N m (7000: enough to lock
            every wheel on dry asphalt).
        brake_bias_front: front share of the brake torque, - (0.6).
        abs_enabled, traction_control: ideal slip limiters, on/off (both on: every new car
            registered in the EU since 1 November 2014 has electronic stability control,
            Regulation (EC) No 661/2009, and the ESC systems fitted, such as Bosch's ESP,
            include ABS and traction control).
        abs_slip, tc_slip: target slip ratios of the limiters; ``None`` takes the slip of peak
            longitudinal force of the tyre model (:func:`peak_slip_ratio`).
        slip_control_min_speed: below this speed (m/s) the limiters let go, as real ABS does,
            so the car can come to a stop with its wheels held.
    Wheel alignment
        toe_front, toe_rear: static toe-in of each wheel of the axle, rad (> 0: the wheel's
            front points towards the car's centreline; < 0: toe-out). Toe makes every tyre
            run at a small slip angle on a straight road, the two sides' forces cancelling:
            a cause of straight-line wear (docs/MODEL.md section 9). Defaults: 5' a front
            wheel and 10' a rear wheel, the nominal total toe of +10' front (VW Passat 2012 and
            Tiguan 2011 alignment tables) and +20' rear (Audi A3 8L, the twist-beam rear of the
            Golf platform), as given by the manufacturer's workshop data.
    Steering
        max_steer: road-wheel angle limit, rad (0.6, ~34 degrees).
        max_steer_rate: road-wheel angle rate limit, rad/s (1.0: ~ 550 deg/s at the steering
            wheel with a 15:1 ratio, a brisk human).
    Chassis response
        load_transfer_time: time constant of the load transfer, s (0.05: pitch and roll
            respond in tens of milliseconds; also keeps load transfer from feeding back
            within one substep).
    Tyres
        tyre: the four tyres' :class:`~tyrewear_gym.physics.TyreParams`.
    """

    mass: float = 1529.0
    yaw_inertia: float = 2400.0
    wheelbase: float = 2.64
    cg_front_fraction: float = 0.5
    track: float = 1.55
    cg_height: float = 0.55
    wheel_inertia: float = 1.0

    drag_coefficient: float = 0.30
    frontal_area: float = 2.2
    air_density: float = 1.204

    drivetrain: Drivetrain = Drivetrain.FWD
    max_drive_torque: float = 2800.0
    max_power: float = 90.0e3
    max_brake_torque: float = 7000.0
    brake_bias_front: float = 0.6
    abs_enabled: bool = True
    traction_control: bool = True
    abs_slip: float | None = None
    tc_slip: float | None = None
    slip_control_min_speed: float = 1.0

    toe_front: float = math.radians(5.0 / 60.0)
    toe_rear: float = math.radians(10.0 / 60.0)

    max_steer: float = 0.6
    max_steer_rate: float = 1.0

    load_transfer_time: float = 0.05

    tyre: TyreParams = dataclasses.field(default_factory=TyreParams)

    def __post_init__(self) -> None:
        positive = ("mass", "yaw_inertia", "wheelbase", "track", "cg_height", "wheel_inertia",
                    "frontal_area", "air_density", "max_drive_torque", "max_power",
                    "max_brake_torque", "max_steer", "max_steer_rate", "load_transfer_time",
                    "slip_control_min_speed")
        def checked(name: str, **bounds: float) -> None:
            # One validator (numpy scalars are numbers, bools are not), kept as a float.
            object.__setattr__(self, name, number(f"VehicleParams.{name}", getattr(self, name),
                                                  **bounds))

        for name in positive:
            checked(name, gt=0.0)
        for name in ("cg_front_fraction", "brake_bias_front"):
            checked(name, gt=0.0, lt=1.0)
        checked("drag_coefficient", ge=0.0)
        for name in ("abs_slip", "tc_slip"):
            if getattr(self, name) is not None:
                checked(name)
        for name in ("toe_front", "toe_rear"):
            # Alignment, not steering: minutes of arc.
            checked(name, ge=-MAX_TOE, le=MAX_TOE)
        if self.max_steer >= math.pi / 2:
            raise ValueError(f"VehicleParams.max_steer={self.max_steer!r}: expected < pi/2")
        try:
            object.__setattr__(self, "drivetrain", Drivetrain(self.drivetrain))
        except ValueError:
            raise ValueError(f"VehicleParams.drivetrain={self.drivetrain!r}: expected one of "
                             f"{[d.name for d in Drivetrain]}") from None
        for name, sign in (("abs_slip", -1), ("tc_slip", 1)):
            value = getattr(self, name)
            if value is not None and not (math.isfinite(value) and 0 < sign * value < 1):
                raise ValueError(f"VehicleParams.{name}={value!r}: expected "
                                 f"{'-1 < slip < 0' if sign < 0 else '0 < slip < 1'} or None")
        if not isinstance(self.tyre, TyreParams):
            raise TypeError(f"VehicleParams.tyre={self.tyre!r}: expected a TyreParams")

    def replace(self, **changes: object) -> VehicleParams:
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)

    @property
    def cg_to_front(self) -> float:
        """Distance from the centre of gravity to the front axle, m."""
        return self.cg_front_fraction * self.wheelbase

    @property
    def cg_to_rear(self) -> float:
        """Distance from the centre of gravity to the rear axle, m."""
        return self.wheelbase - self.cg_to_front

    @property
    def weight(self) -> float:
        """m g, N."""
        return self.mass * G

    @property
    def static_wheel_loads(self) -> np.ndarray:
        """Normal load of each wheel at rest, N, in :data:`WHEELS` order."""
        front = self.weight * self.cg_to_rear / self.wheelbase / 2
        rear = self.weight * self.cg_to_front / self.wheelbase / 2
        return np.array([front, front, rear, rear])

    @property
    def wheel_positions(self) -> np.ndarray:
        """Wheel-centre positions from the centre of gravity, m, shape (4, 2): (forward, left)."""
        lf, lr, half = self.cg_to_front, self.cg_to_rear, self.track / 2
        return np.array([[lf, half], [lf, -half], [-lr, half], [-lr, -half]])

    @property
    def toe_angles(self) -> np.ndarray:
        """Each wheel's static steer angle from its toe, rad, :data:`WHEELS` order (toe-in
        steers a left wheel right, a right wheel left)."""
        return np.array([-self.toe_front, self.toe_front, -self.toe_rear, self.toe_rear])

    @property
    def drive_shares(self) -> np.ndarray:
        """Share of the drive torque on each wheel (open differentials: equal per driven wheel)."""
        return {
            Drivetrain.FWD: np.array([0.5, 0.5, 0.0, 0.0]),
            Drivetrain.RWD: np.array([0.0, 0.0, 0.5, 0.5]),
            Drivetrain.AWD: np.array([0.25, 0.25, 0.25, 0.25]),
        }[self.drivetrain]

    @property
    def brake_shares(self) -> np.ndarray:
        """Share of the brake torque on each wheel."""
        f = self.brake_bias_front / 2
        r = (1 - self.brake_bias_front) / 2
        return np.array([f, f, r, r])

    @property
    def rolling_radius(self) -> float:
        """Effective rolling radius of the wheels, m (the tyre's unloaded radius)."""
        return self.tyre.r_new

    @property
    def abs_target_slip(self) -> float:
        """ABS target slip ratio (< 0)."""
        return self.abs_slip if self.abs_slip is not None else -peak_slip_ratio(self.tyre)

    @property
    def tc_target_slip(self) -> float:
        """Traction-control target slip ratio (> 0)."""
        return self.tc_slip if self.tc_slip is not None else peak_slip_ratio(self.tyre)

    def consts(self) -> VehicleConsts:
        """Everything the compiled step needs, as a named tuple of floats."""
        pos = self.wheel_positions
        return VehicleConsts(
            yaw_inertia=self.yaw_inertia, wheelbase=self.wheelbase, lf=self.cg_to_front,
            lr=self.cg_to_rear, track=self.track, cg_height=self.cg_height,
            wheel_inertia=self.wheel_inertia, rolling_radius=self.rolling_radius,
            drag_area=0.5 * self.air_density * self.drag_coefficient * self.frontal_area,
            max_drive_torque=self.max_drive_torque, max_power=self.max_power,
            max_brake_torque=self.max_brake_torque,
            abs_enabled=float(self.abs_enabled), traction_control=float(self.traction_control),
            abs_slip=self.abs_target_slip, tc_slip=self.tc_target_slip,
            slip_control_min_speed=self.slip_control_min_speed,
            max_steer=self.max_steer, max_steer_rate=self.max_steer_rate,
            load_transfer_time=self.load_transfer_time,
            wheel_x=_floats(pos[:, 0]), wheel_y=_floats(pos[:, 1]),
            drive_share=_floats(self.drive_shares), brake_share=_floats(self.brake_shares),
            toe_cos=_floats(np.cos(self.toe_angles)), toe_sin=_floats(np.sin(self.toe_angles)),
        )


#: Compiled-step view of :class:`VehicleParams` (floats and 4-tuples of floats).
VehicleConsts = collections.namedtuple(
    "VehicleConsts",
    ["yaw_inertia", "wheelbase", "lf", "lr", "track", "cg_height", "wheel_inertia",
     "rolling_radius", "drag_area", "max_drive_torque", "max_power", "max_brake_torque",
     "abs_enabled", "traction_control", "abs_slip", "tc_slip", "slip_control_min_speed",
     "max_steer", "max_steer_rate", "load_transfer_time", "wheel_x", "wheel_y", "drive_share",
     "brake_share", "toe_cos", "toe_sin"],
    module=__name__,
)


def _floats(values: np.ndarray) -> tuple[float, ...]:
    return tuple(float(v) for v in values)


@functools.lru_cache(maxsize=64)
def peak_slip_ratio(tyre: TyreParams, speed: float = PEAK_SLIP_REFERENCE_SPEED) -> float:
    """Magnitude of the slip ratio at which the brush model's braking force peaks.

    Found on a fine grid at the reference load and pressure, with the sliding friction taken at
    the slip speed ``speed * |kappa|``. The brush model's driving and braking peaks have the
    same theoretical slip, so the driving peak is at ``kappa / (1 - 2 kappa)``; the difference
    is immaterial for a limiter and the braking value is used for both. Cached: a frozen tyre
    has one peak.
    """
    kappa = -np.linspace(1e-3, 0.5, 2000)
    sigma_x = kappa / np.abs(1 + kappa)
    mu_k = savkoor_mu(tyre.p_ref, speed * np.abs(kappa), tyre)
    fx = brush_forces(sigma_x, 0.0, tyre.fz0, tyre.mu0, mu_k, tyre).fx
    return float(-kappa[np.argmax(np.abs(fx))])
