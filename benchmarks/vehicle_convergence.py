"""What the vehicle's substeps cost in accuracy: three manoeuvres against a converged reference.

    python benchmarks/vehicle_convergence.py

For 5 (the default), 10, 20, 40 and a reference of 160 substeps per 0.1 s control step, prints
the 0-100 km/h time at full throttle, the stopping distance from 100 km/h with ABS and with
locked wheels (ABS off), and each one's deviation from the reference.

Then what holding the friction's pressure factor over a control step costs (docs/MODEL.md
section 10.1): the same manoeuvres, and a two-minute slalom at 80 km/h, each driven as the
vehicle's step does (the factor held over the control step's substeps) and with the factor
refreshed every substep (each substep a step of its own), and the relative difference in the
tyres' worn volume, tread temperature and distance driven.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import NamedTuple

from tyrewear_gym.physics.constants import kmh
from tyrewear_gym.vehicle import (
    DEFAULT_SUBSTEPS,
    VehicleOutputs,
    VehicleParams,
    VehicleState,
    initial_state,
    step_cars,
)

CONTROL_PERIOD = 0.1
SUBSTEPS = (DEFAULT_SUBSTEPS, 10, 20, 40)
REFERENCE_SUBSTEPS = 160
KMH_100 = kmh(100.0)
#: Speed below which a braking car counts as stopped, m/s; longest manoeuvre, s.
STOPPED = 0.01
MAX_TIME = 30.0


#: The slalom: its speed, steering amplitude (rad) and period (s), its length (s) and the gain
#: of its speed-holding pedal (per m/s).
SLALOM_SPEED = kmh(80.0)
SLALOM_STEER = 0.02
SLALOM_PERIOD = 4.0
SLALOM_TIME = 120.0
SLALOM_PEDAL_GAIN = 0.5


class Drive(NamedTuple):
    """A manoeuvre's end: its time, s, and the car then."""

    time: float
    car: VehicleState


def _control_step(st: VehicleState, out: VehicleOutputs, params: VehicleParams, u0: float,
                  u1: float, n_substeps: int, refreshed: bool) -> None:
    """One control step; ``refreshed``: each substep a step of its own, so that the friction's
    pressure factor is evaluated every substep rather than held over the control step."""
    if refreshed:
        for _ in range(n_substeps):
            step_cars(st, out, params, u0, u1, duration=CONTROL_PERIOD / n_substeps,
                      n_substeps=1)
    else:
        step_cars(st, out, params, u0, u1, duration=CONTROL_PERIOD, n_substeps=n_substeps)


def _drive(params: VehicleParams, u0: float, speed: float, n_substeps: int,
           done: Callable[[VehicleState], bool], refreshed: bool = False) -> Drive:
    """The manoeuvre at the pedal ``u0`` from ``speed`` (m/s) until ``done``."""
    st = initial_state(1, params, speed=speed)
    out = VehicleOutputs.empty(1)
    t = 0.0
    while t < MAX_TIME and not done(st):
        _control_step(st, out, params, u0, 0.0, n_substeps, refreshed)
        t += CONTROL_PERIOD
    return Drive(t, st)


def _slalom(params: VehicleParams, refreshed: bool) -> Drive:
    """The slalom at :data:`SLALOM_SPEED`, its pedal holding the speed."""
    st = initial_state(1, params, speed=SLALOM_SPEED)
    out = VehicleOutputs.empty(1)
    steps = round(SLALOM_TIME / CONTROL_PERIOD)
    for k in range(steps):
        pedal = min(max(SLALOM_PEDAL_GAIN * (SLALOM_SPEED - float(st.vx[0])), -1.0), 1.0)
        steer = SLALOM_STEER * math.sin(2.0 * math.pi * k * CONTROL_PERIOD / SLALOM_PERIOD)
        _control_step(st, out, params, pedal, steer, DEFAULT_SUBSTEPS, refreshed)
    return Drive(steps * CONTROL_PERIOD, st)


def _drives(n_substeps: int, refreshed: bool = False) -> dict[str, Drive]:
    """0-100 km/h at full throttle, and stops from 100 km/h with ABS and with locked wheels."""
    p = VehicleParams()
    return {
        "0-100 km/h": _drive(p, 1.0, 0.0, n_substeps, lambda s: s.vx[0] >= KMH_100, refreshed),
        "100-0 ABS": _drive(p, -1.0, KMH_100, n_substeps, lambda s: s.vx[0] <= STOPPED,
                            refreshed),
        "100-0 locked": _drive(p.replace(abs_enabled=False), -1.0, KMH_100, n_substeps,
                               lambda s: s.vx[0] <= STOPPED, refreshed),
    }


def manoeuvres(n_substeps: int) -> dict[str, float]:
    """0-100 km/h time (s), ABS and locked-wheel stopping distances (m) from 100 km/h."""
    d = _drives(n_substeps)
    return {"0-100 km/h, s": d["0-100 km/h"].time,
            "100-0 ABS, m": float(d["100-0 ABS"].car.x[0]),
            "100-0 locked, m": float(d["100-0 locked"].car.x[0])}


def held_factor_effect() -> dict[str, dict[str, float]]:
    """Per drive, the relative difference (held over refreshed, less one) in the worn volume of
    all four tyres, the tread's mean temperature rise over the air and the distance driven."""
    held, refreshed = _drives(DEFAULT_SUBSTEPS), _drives(DEFAULT_SUBSTEPS, refreshed=True)
    held["slalom 80 km/h"] = _slalom(VehicleParams(), refreshed=False)
    refreshed["slalom 80 km/h"] = _slalom(VehicleParams(), refreshed=True)
    t_start = initial_state(1, VehicleParams()).temperature.mean()

    def figures(car: VehicleState) -> dict[str, float]:
        return {"wear": float(car.wear.sum()), "temperature rise": float(car.temperature.mean()
                                                                         - t_start),
                "distance": float(car.x[0])}

    effect = {}
    for name, drive in held.items():
        h, r = figures(drive.car), figures(refreshed[name].car)
        effect[name] = {k: h[k] / r[k] - 1.0 if r[k] != 0.0 else 0.0 for k in h}
    return effect


def main() -> None:
    reference = manoeuvres(REFERENCE_SUBSTEPS)
    names = list(reference)
    print(f"{'substeps':>9} " + " ".join(f"{n:>26}" for n in names))
    for n in (*SUBSTEPS, REFERENCE_SUBSTEPS):
        row = reference if n == REFERENCE_SUBSTEPS else manoeuvres(n)
        cells = [f"{row[k]:8.2f} ({100 * (row[k] / reference[k] - 1):+5.1f} %)" for k in names]
        print(f"{n:>9} " + " ".join(f"{c:>26}" for c in cells))
    print("(the 0-100 time resolves to the 0.1 s control step)")
    print()
    print(f"the friction's pressure factor held over a control step, against refreshed every "
          f"substep ({DEFAULT_SUBSTEPS} substeps): relative difference")
    effect = held_factor_effect()
    columns = list(next(iter(effect.values())))
    print(f"{'drive':>16} " + " ".join(f"{c:>17}" for c in columns))
    for name, row in effect.items():
        print(f"{name:>16} " + " ".join(f"{row[c]:>+17.2e}" for c in columns))


if __name__ == "__main__":
    main()
