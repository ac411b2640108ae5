"""Quasi-steady tyre wear of one distance step of a speed profile (docs/MODEL.md sections 1-10).

The speed-profile optimiser (:mod:`tyrewear_gym.studies.speed_profile`) prices every move
``v1 -> v2`` over a distance ``ds`` of road with this model; :func:`~tyrewear_gym.studies.
speed_profile.evaluate_profile` prices a whole profile with the very same kernel, so the optimum
and its check share one implementation. It follows the vehicle's step
(:mod:`tyrewear_gym.vehicle.dynamics`) equation by equation, with the transients left out, so
that the optimum is the lower bound the environment is measured against.

One transition, at constant acceleration along the road (Bellman's stage cost), in named
stages (:func:`transition_kernel`):

* kinematics (:func:`step_kinematics`): ``a = (v2^2 - v1^2) / (2 ds)``; the tyres are evaluated
  at the mean speed ``v = (v1 + v2) / 2`` over ``dt = ds / v`` (exact for constant acceleration);
* grade (:func:`grade_terms`): the road rises ``tan(theta)`` (rise over run); gravity pulls
  the body back by ``m g sin(theta)`` and the normal loads carry ``m g cos(theta)``;
* loads (:func:`wheel_loads_kernel`, the vehicle's own): quasi-static load transfer from the
  specific force along the road ``a + g sin(theta)`` (on a climb gravity shifts load to the
  rear as an acceleration would) and ``ay = v^2 kappa`` (Milliken 1995, ch. 18);
* longitudinal (:func:`longitudinal_forces`): the body needs ``sum Fx = m a + F_drag +
  m g sin(theta)``. Rolling resistance is a moment at each wheel, ``Re F_rr_i`` with ``F_rr_i
  = f_r(v) Fz_i`` (as in the vehicle), so each wheel's spin balance ``J a / Re = T_i - Re Fx_i -
  Re F_rr_i`` gives its tyre force ``Fx_i = (T_i - J a / Re) / Re - F_rr_i``; the net torque
  ``sum T_i`` is a drive torque, split by ``drive_shares``, or a brake torque, split by
  ``brake_shares`` (never both: that would only waste grip). An undriven, unbraked wheel
  still carries ``-F_rr_i - J a / Re^2``: its tyre slips against its own rolling resistance;
* lateral (:func:`lateral_forces`): ``sum Fy = m v^2 kappa``, split between the axles by the
  steady yaw-moment balance ``lf Fy_front = lr Fy_rear`` and within each axle in proportion to
  normal load;
* limits (:func:`torque_status`, :func:`friction_status`): drive and brake torque, power at the
  wheels' road speed, ``|F| <= safety mu_s Fz`` on every tyre;
* each tyre (:func:`price_wheel`): the theoretical slip that makes the brush model produce the
  required force (:func:`solve_slip_kernel`, an inversion of the physics core's force kernel),
  then exactly the environment's tyre step (:func:`~tyrewear_gym.physics.tyre.tyre_step_kernel`)
  at that slip, from the tyre's tread and carcass temperatures: friction at the carcass
  (inflation-air) pressure, the wear law the tyre's parameters name (frictional energy of the
  whole contact by default, Archard on the sliding region for :meth:`TyreParams.thesis`), and the
  thermal model they name (two-node by default, lumped for the thesis);
* power (:func:`power_status`): the drive power at the wheels' spin, slip included.

Constraints make a transition infeasible (:class:`Status`): a lifted wheel, the drive or brake
torque limit, the tyres' friction limit (``|F| > safety mu_s Fz`` on any tyre, or a force the
brush model cannot reach at that slip speed), the power limit at the wheels.

What each tyre does over a transition is one record, :data:`WheelStep`; the kernels write it
into the rows of a ``(len(WheelStep._fields), 4)`` array whose row constants are generated from
that declaration.

Approximations (all small at road speeds and stated here once): each wheel moves at the car's
speed (the yaw rate's +-``kappa y_w v`` across the track, +-1.3 % on a 60 m bend, averages out
between the two sides); the steering angle (~``L kappa``, 0.04 rad on a 60 m bend) is neglected
when the lateral force is put into the front wheels' frame; the wheels' slip is constant along a
step; the aerodynamic drag and rolling resistance are taken at the mean speed; the car's heading
follows the road, so the whole grade acts along it (as in the vehicle). References: Pacejka,
*Tire and Vehicle Dynamics*, 3rd ed. 2012, ch. 1 and 3; Svendenius, *Tire Modeling and Friction
Estimation*, Lund 2007, ch. 4.

The modules: :mod:`.records` (the default friction safety, :class:`Status`, :data:`WheelStep`),
:mod:`.slip` (the inverse brush model), :mod:`.stages` (one transition, in stages),
:mod:`.paths` (many transitions: the lattice, a stage, a profile) and :mod:`.transition` (one
transition from Python).
"""

from __future__ import annotations

from tyrewear_gym.physics.constants import MM3_PER_M3
from tyrewear_gym.vehicle import N_WHEELS

from .paths import path_kernel, stage_wear_kernel, wear_tensor_kernel
from .records import DEFAULT_FRICTION_SAFETY, N_FIELDS, Status, WheelStep
from .slip import required_slip, solve_slip_kernel, static_friction
from .stages import transition_kernel
from .transition import Transition, transition

__all__ = [
    "DEFAULT_FRICTION_SAFETY", "MM3_PER_M3", "N_FIELDS", "N_WHEELS", "Status", "Transition",
    "WheelStep", "path_kernel", "required_slip", "solve_slip_kernel", "stage_wear_kernel",
    "static_friction", "transition", "transition_kernel", "wear_tensor_kernel",
]
