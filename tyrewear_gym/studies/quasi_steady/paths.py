"""Many transitions at once: the lattice's stage costs (:func:`wear_tensor_kernel`), one stage's
wear (:func:`stage_wear_kernel`) and a whole profile with its temperatures
(:func:`path_kernel`)."""

from __future__ import annotations

import math

import numpy as np

from tyrewear_gym._jit import kernel, kernel_inline
from tyrewear_gym.physics.constants import MM3_PER_M3
from tyrewear_gym.vehicle import N_WHEELS

from .records import _CARCASS, _FEASIBLE, _NO_PROGRESS, _TEMPERATURE, _WEAR, _WHEEL_LIFT, N_FIELDS
from .slip import static_friction
from .stages import transition_kernel


@kernel_inline
def _total_wear_mm3(out) -> float:
    total = 0.0
    for w in range(N_WHEELS):
        total += out[_WEAR, w]
    return total * MM3_PER_M3


@kernel
def wear_tensor_kernel(node_speeds, node_counts, ds, curvature, grade, surface, temperatures,
                       carcass, t_air, mass, safety, vc, tc, out):
    """Stage costs of the dynamic programme: ``out[j, i, k]`` is the wear, mm^3 (all four
    tyres), of the move from speed ``node_speeds[j, i]`` to ``node_speeds[j + 1, k]`` over step
    ``j``, and ``inf`` where that move is infeasible (or ``i``, ``k`` pad the node's speeds).

    ``temperatures[j]``, ``carcass[j]`` (K, 4 each) are the tyres' tread and carcass
    temperatures at the start of step ``j``, taken from the previous profile (the temperature
    iteration of the optimiser).
    """
    scratch = np.empty((N_FIELDS, N_WHEELS))
    out[:] = math.inf
    for j in range(ds.shape[0]):
        mu_s = static_friction(surface[j], tc)
        # The step's rows, taken once: a view made per move would cost as much as its checks.
        tread_j, carcass_j = temperatures[j], carcass[j]
        for i in range(node_counts[j]):
            for k in range(node_counts[j + 1]):
                status, _dt = transition_kernel(
                    node_speeds[j, i], node_speeds[j + 1, k], ds[j], curvature[j], grade[j],
                    surface[j], mu_s, tread_j, carcass_j, t_air, mass, safety, False, vc, tc,
                    scratch)
                if status == _FEASIBLE:
                    out[j, i, k] = _total_wear_mm3(scratch)


@kernel
def stage_wear_kernel(v1, v2, ds, curvature, grade, surface, temperatures, carcass, t_air,
                      mass, safety, vc, tc, out):
    """``out[j]``: wear, mm^3 (all four tyres), of the move ``v1[j] -> v2[j]`` over step ``j``
    with the tyres at ``temperatures[j]``, ``carcass[j]``; ``inf`` where it is infeasible. The
    stage cost the continuous refinement of the optimiser differentiates."""
    scratch = np.empty((N_FIELDS, N_WHEELS))
    for j in range(ds.shape[0]):
        status, _dt = transition_kernel(v1[j], v2[j], ds[j], curvature[j], grade[j], surface[j],
                                        static_friction(surface[j], tc), temperatures[j],
                                        carcass[j], t_air, mass, safety, False, vc, tc, scratch)
        out[j] = _total_wear_mm3(scratch) if status == _FEASIBLE else math.inf


@kernel
def path_kernel(speeds, ds, curvature, grade, surface, temperature0, carcass0, t_air, mass,
                safety, vc, tc, status, dt, rows, temperatures, carcass):
    """A whole profile, step by step, with the tyres' tread and carcass temperatures carried
    along (the thermal model of docs/MODEL.md section 5 through ``tyre_step_kernel``): pressure
    from the carcass temperature at the start of each step, as in the environment.

    Writes ``status[k]`` and ``dt[k]`` of each step, each wheel's :data:`WheelStep` of each
    step into ``rows[k]`` (``N_FIELDS`` x 4) and the tread and carcass temperatures at each
    node into ``temperatures`` and ``carcass`` ((n + 1) x 4 each). A tyre that cannot produce
    its force keeps its temperatures.
    """
    scratch = np.empty((N_FIELDS, N_WHEELS))
    for w in range(N_WHEELS):
        temperatures[0, w], carcass[0, w] = temperature0[w], carcass0[w]
    for k in range(ds.shape[0]):
        status[k], dt[k] = transition_kernel(
            speeds[k], speeds[k + 1], ds[k], curvature[k], grade[k], surface[k],
            static_friction(surface[k], tc), temperatures[k], carcass[k], t_air, mass, safety,
            True, vc, tc, scratch)
        priced = status[k] != _NO_PROGRESS and status[k] != _WHEEL_LIFT
        for w in range(N_WHEELS):
            for row in range(N_FIELDS):
                rows[k, row, w] = scratch[row, w]
            after, after_carcass = scratch[_TEMPERATURE, w], scratch[_CARCASS, w]
            if priced and after == after:
                temperatures[k + 1, w], carcass[k + 1, w] = after, after_carcass
            else:
                temperatures[k + 1, w], carcass[k + 1, w] = temperatures[k, w], carcass[k, w]
