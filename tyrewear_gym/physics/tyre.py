"""One tyre advanced in time: slip, friction, brush forces, heat, pressure and wear together.

The order within a step is the thesis' (docs/MODEL.md section 8, thesis Figure 6.1.1): friction
from the current pressure, brush forces, friction work and wear, then temperature, then
pressure. The compiled :func:`tyre_step_kernel` returns a :data:`TyreStep`; :func:`step_tyre` is
the same kernel over arrays of any shape. :func:`tyre_step_held_kernel` is the same step with
the friction's pressure factor given, which the vehicle holds over a control step
(docs/MODEL.md section 10.1). It is two stages, the forces (:func:`tyre_force_held_kernel`) and
what follows from them (:func:`tyre_step_from_forces`); the vehicle's substeps run each stage
as a loop of its own over a car's four wheels.
"""

from __future__ import annotations

import collections
import dataclasses

import numpy as np
from numpy.typing import ArrayLike

from .._jit import kernel, kernel_inline
from ._arrays import broadcast_inputs, require_positive, shaped
from .brush import brush_kernel
from .friction import friction_law_kernel, pressure_factor_kernel
from .params import ThermalModel, TyreParams, WearLaw
from .pressure import gauge_pressure, gauge_pressure_kernel
from .slip import slip_speed_kernel, theoretical_slip_velocity_kernel
from .thermal import rolling_resistance_kernel, temperature_kernel, two_node_kernel
from .wear import archard_kernel, frictional_energy_wear_kernel, tread_depth_kernel

_LUMPED = float(ThermalModel.LUMPED)
_ARCHARD = float(WearLaw.ARCHARD)

#: What one tyre step gives (a numba-typed named tuple: compiled code reads it by name). The
#: state after the step: ``temperature`` (the tread's; the lumped model's one temperature), K;
#: ``carcass_temperature`` (the inflation air's; equal to ``temperature`` when lumped), K;
#: ``pressure``, Pa gauge; ``wear_volume``, m^3; ``friction_work``, the cumulative work the wear
#: law charges, J. Over the step, at the state it began with: ``fx``, ``fy``, N (wheel frame);
#: ``f_roll``, the rolling-resistance force magnitude, N; ``mu_k``; ``psi``, the normalised slip;
#: ``p_slide``, the sliding region's friction power, W; ``p_friction``, the whole contact's
#: frictional power ``|F . V_slip|``, W; ``p_roll``, the hysteresis power, W; ``fz_slide``, the
#: load on the sliding region, N; ``slip_speed``, m/s.
TyreStep = collections.namedtuple(  # noqa: PYI024 - numba types namedtuples natively
    "TyreStep",
    ["temperature", "carcass_temperature", "pressure", "wear_volume", "friction_work", "fx",
     "fy", "f_roll", "mu_k", "psi", "p_slide", "p_friction", "p_roll", "fz_slide",
     "slip_speed"],
)

#: What :func:`tyre_force_kernel` gives: ``fx``, ``fy``, N; ``mu_k``; ``psi``; ``fz_slide``, N;
#: ``slip_speed``, m/s.
TyreForces = collections.namedtuple(  # noqa: PYI024
    "TyreForces", ["fx", "fy", "mu_k", "psi", "fz_slide", "slip_speed"])


@kernel
def tyre_force_law_kernel(law: int, vx: float, vy: float, vc: float, fz: float,
                          pressure_factor: float, surface: float, c) -> TyreForces:
    """:func:`tyre_force_held_kernel` under the friction law ``law``
    (:func:`~tyrewear_gym.physics.friction.friction_law_kernel`), for a caller that passes it
    as a constant."""
    sigma_x, sigma_y = theoretical_slip_velocity_kernel(vx, vy, vc)
    vs = slip_speed_kernel(vx, vy, vc)
    mu_s, mu_k = friction_law_kernel(law, pressure_factor, vs, surface, c)
    b = brush_kernel(sigma_x, sigma_y, fz, mu_s, mu_k, c.a0, c.fz0, c.cx, c.cy)
    return TyreForces(b.fx, b.fy, mu_k, b.psi, b.fz_slide, vs)


@kernel
def tyre_force_held_kernel(vx: float, vy: float, vc: float, fz: float, pressure_factor: float,
                           surface: float, c) -> TyreForces:
    """Tyre forces from the wheel's velocities, with the friction's pressure factor given
    (:func:`~tyrewear_gym.physics.friction.pressure_factor_kernel`): slip, friction, brush
    (docs/MODEL.md 1-3)."""
    return tyre_force_law_kernel(int(c.friction_law), vx, vy, vc, fz, pressure_factor,
                                 surface, c)


@kernel
def tyre_force_kernel(vx: float, vy: float, vc: float, fz: float, pressure: float,
                      surface: float, c) -> TyreForces:
    """Tyre forces from the wheel's velocities at the gauge pressure ``pressure`` (Pa): slip,
    friction, brush (docs/MODEL.md 1-3)."""
    return tyre_force_held_kernel(vx, vy, vc, fz, pressure_factor_kernel(pressure, c), surface,
                                  c)


@kernel_inline
def tyre_step_held_kernel(temperature: float, carcass_temperature: float, wear_volume: float,
                          friction_work: float, vx: float, vy: float, vc: float, fz: float,
                          t_air: float, surface: float, dt: float, pressure_factor: float,
                          c) -> TyreStep:
    """Advance one tyre by ``dt`` seconds, with the friction's pressure factor given
    (:func:`~tyrewear_gym.physics.friction.pressure_factor_kernel`): what the vehicle's
    substeps run, holding the factor over a control step (docs/MODEL.md section 10.1).

    Inlined into its callers: as a call it would take its forty-odd constants as arguments
    each time, which cost an eighth of the batched step (``benchmarks/revision_speed.py``
    against the commit before it).

    Args:
        temperature, carcass_temperature, wear_volume, friction_work: the state, K, K, m^3, J
            (the lumped model keeps the two temperatures equal).
        vx, vy: wheel-centre velocity in the wheel frame, m/s; vc: circumferential speed, m/s.
        fz: normal load, N. t_air: air temperature, K. surface: road friction factor.
        pressure_factor: the factor the pressure gives the sliding friction, -.
        c: :class:`~tyrewear_gym.physics.params.TyreConsts`.
    """
    f = tyre_force_held_kernel(vx, vy, vc, fz, pressure_factor, surface, c)
    return tyre_step_from_forces(c.thermal_model, c.wear_law, temperature, carcass_temperature,
                                 wear_volume, friction_work, vx, vy, vc, fz, t_air, dt, f, c)


@kernel_inline
def tyre_step_from_forces(thermal_model: float, wear_law: float, temperature: float,
                          carcass_temperature: float, wear_volume: float, friction_work: float,
                          vx: float, vy: float, vc: float, fz: float, t_air: float, dt: float,
                          f: TyreForces, c) -> TyreStep:
    """The rest of a tyre's step once its forces ``f`` (:data:`TyreForces`) are known: the
    friction's work and wear, then the temperatures, then the pressure (docs/MODEL.md section
    8). ``thermal_model`` and ``wear_law`` are ``c``'s choices
    (:class:`~tyrewear_gym.physics.params.ThermalModel`,
    :class:`~tyrewear_gym.physics.params.WearLaw`), given apart for
    a caller that passes them as constants; the other arguments as
    :func:`tyre_step_held_kernel`'s."""
    p_slide = f.mu_k * f.fz_slide * f.slip_speed  # thesis 5-4: |F_slide| Vs
    # The contact's whole frictional power, force times slip velocity (vc - vx, -vy); the brush
    # force lies along the slip, so this is >= 0 up to round-off.
    p_friction = max(f.fx * (vc - vx) - f.fy * vy, 0.0)
    f_roll = rolling_resistance_kernel(vx, fz, c.rr_coeff, c.rr_speed_ref)
    p_roll = f_roll * abs(vx)  # thesis 5-3
    if thermal_model == _LUMPED:
        new_temperature = temperature_kernel(temperature, p_roll + p_slide, t_air, vx, dt, c)
        new_carcass = new_temperature
    else:
        new_temperature, new_carcass = two_node_kernel(temperature, carcass_temperature,
                                                       p_friction, p_roll, t_air, vx, dt, c)
    if wear_law == _ARCHARD:
        work = p_slide * dt
        worn = archard_kernel(work, c.archard_k, c.hardness)
    else:
        work = p_friction * dt
        worn = frictional_energy_wear_kernel(work, c.abradability)
    return TyreStep(
        new_temperature, new_carcass, gauge_pressure_kernel(new_carcass, c.p_cold, c.t_cold),
        wear_volume + worn, friction_work + work, f.fx, f.fy, f_roll, f.mu_k, f.psi, p_slide,
        p_friction, p_roll, f.fz_slide, f.slip_speed,
    )


@kernel_inline
def tyre_step_kernel(temperature: float, carcass_temperature: float, wear_volume: float,
                     friction_work: float, vx: float, vy: float, vc: float, fz: float,
                     t_air: float, surface: float, dt: float, c) -> TyreStep:
    """Advance one tyre by ``dt`` seconds, its friction at the pressure the step begins with
    (the thesis' order, docs/MODEL.md section 8): :func:`tyre_step_held_kernel` with the
    pressure factor of the tyre's own carcass temperature. Arguments as there."""
    pressure = gauge_pressure_kernel(carcass_temperature, c.p_cold, c.t_cold)
    return tyre_step_held_kernel(temperature, carcass_temperature, wear_volume, friction_work,
                                 vx, vy, vc, fz, t_air, surface, dt,
                                 pressure_factor_kernel(pressure, c), c)


@kernel
def _tyre_step_loop(temp, carcass, wear, work, vx, vy, vc, fz, t_air, surface, dt, c, out):
    for i in range(temp.size):
        r = tyre_step_kernel(temp[i], carcass[i], wear[i], work[i], vx[i], vy[i], vc[i], fz[i],
                             t_air[i], surface[i], dt[i], c)
        for j in range(len(r)):
            out[j, i] = r[j]
        out[len(r), i] = tread_depth_kernel(r.wear_volume, c)


@dataclasses.dataclass(frozen=True)
class TyreState:
    """State of one or many tyres; every field an array of the same shape (or a scalar).

    temperature: the tread's temperature (the lumped model's one temperature), K.
    carcass_temperature: the carcass and inflation air's, K (equal to ``temperature`` when
    lumped). pressure: gauge inflation pressure, Pa. wear_volume: cumulative worn volume, m^3.
    friction_work: cumulative friction work the wear law charges, J (the sliding region's for
    Archard, the whole contact's for the frictional-energy law). tread_depth: tread left, m.
    """

    temperature: np.ndarray
    carcass_temperature: np.ndarray
    pressure: np.ndarray
    wear_volume: np.ndarray
    friction_work: np.ndarray
    tread_depth: np.ndarray

    @classmethod
    def new(cls, shape: tuple[int, ...] = (), temperature: ArrayLike | None = None,
            params: TyreParams | None = None) -> TyreState:
        """New tyres at ``temperature``, tread and carcass alike (default: the cold-inflation
        temperature ``t_cold``)."""
        p = params if params is not None else TyreParams()
        t = np.broadcast_to(np.asarray(p.t_cold if temperature is None else temperature,
                                       dtype=np.float64), shape).copy()

        def out(a: np.ndarray) -> np.ndarray:
            return a if shape else a[()]

        return cls(
            temperature=out(t), carcass_temperature=out(t.copy()),
            pressure=gauge_pressure(t, p), wear_volume=out(np.zeros(shape)),
            friction_work=out(np.zeros(shape)), tread_depth=out(np.full(shape, p.tread_new)),
        )


#: The fields of :class:`TyreStepOutputs`: the per-step quantities of :data:`TyreStep`.
_STEP_OUTPUTS = TyreStep._fields[TyreStep._fields.index("fx"):]


@dataclasses.dataclass(frozen=True)
class TyreStepOutputs:
    """What a tyre produced over one step, each with the broadcast shape of the inputs.

    fx, fy: tyre forces in the wheel frame, N. f_roll: rolling-resistance force magnitude, N.
    mu_k: sliding friction. psi: brush model's normalised slip. p_slide: sliding-region friction
    power, W. p_friction: the whole contact's frictional power, W. p_roll: hysteresis power, W.
    fz_slide: load carried by the sliding region, N. slip_speed: m/s.
    """

    fx: np.ndarray
    fy: np.ndarray
    f_roll: np.ndarray
    mu_k: np.ndarray
    psi: np.ndarray
    p_slide: np.ndarray
    p_friction: np.ndarray
    p_roll: np.ndarray
    fz_slide: np.ndarray
    slip_speed: np.ndarray


def step_tyre(state: TyreState, vx: ArrayLike, vy: ArrayLike, vc: ArrayLike, fz: ArrayLike,
              t_air: ArrayLike, dt: ArrayLike, params: TyreParams = TyreParams(),
              surface: ArrayLike = 1.0) -> tuple[TyreState, TyreStepOutputs]:
    """Advance tyres by ``dt`` seconds from their kinematics and load.

    Args:
        state: the tyres now.
        vx, vy: wheel-centre velocity in the wheel frame (forward, left), m/s.
        vc: circumferential speed ``omega * Re``, m/s. Use :func:`kinematics_from_slip` to
            drive the tyre at a given slip ratio and slip angle instead.
        fz: normal load, N (<= 0: off the ground, no force, no wear).
        t_air: air temperature, K (> 0). dt: time step, s (> 0).
        params: the tyre. surface: road friction factor (> 0; dry 1.0).
    """
    shape, flat = broadcast_inputs(
        temperature=state.temperature, carcass_temperature=state.carcass_temperature,
        wear_volume=state.wear_volume, friction_work=state.friction_work, vx=vx, vy=vy, vc=vc,
        fz=fz, t_air=t_air, surface=surface, dt=dt,
    )
    names = ("temperature", "carcass_temperature", "t_air", "surface", "dt")
    for name, arr in zip(names, flat[0:2] + flat[8:]):
        require_positive(name, arr)
    out = np.empty((len(TyreStep._fields) + 1, flat[0].size))
    _tyre_step_loop(*flat, params.consts(), out)
    rows = dict(zip(TyreStep._fields, (shaped(shape, row) for row in out)))
    new_state = TyreState(
        rows["temperature"], rows["carcass_temperature"], rows["pressure"],
        rows["wear_volume"], rows["friction_work"], shaped(shape, out[-1]),
    )
    return new_state, TyreStepOutputs(**{k: rows[k] for k in _STEP_OUTPUTS})


def kinematics_from_slip(vx: ArrayLike, kappa: ArrayLike,
                         alpha: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Wheel velocities ``(vy, vc)``, m/s, that give slip ratio ``kappa`` and slip angle ``alpha``
    (rad) at forward speed ``vx`` > 0: ``vc = vx (1 + kappa)``, ``vy = -vx tan(alpha)``."""
    shape, (x, k, a) = broadcast_inputs(vx=vx, kappa=kappa, alpha=alpha)
    require_positive("vx", x)
    return shaped(shape, -x * np.tan(a)), shaped(shape, x * (1.0 + k))
