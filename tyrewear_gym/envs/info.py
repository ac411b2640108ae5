"""The ``info`` dictionaries of the environments, built from a :class:`CarBatch`.

Per-tyre entries are arrays of 4 (front-left, front-right, rear-left, rear-right), fresh
copies that later steps do not touch.

The single environment's info comes from one flat float64 *info block* per car, laid out by
:data:`INFO_BLOCK` (the per-tyre entries, then the per-car ones, the reward terms and the
step's outcome): the compiled step fills it (:func:`single_step_kernel`, the step and the block
in one call), and the dict is one copy of it, a view per tyre entry and a list of floats, which
costs a few hundred nanoseconds where gathering from the batch's buffers cost microseconds.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .._jit import kernel, kernel_inline
from ..vehicle import state as vs
from ..vehicle.params import N_WHEELS
from .core import (
    _F_SUCCESS,
    _F_TERMINATED,
    _F_TRUNCATED,
    _R_WEAR_RATE,
    C_GRADE,
    C_OFFSET,
    C_PROGRESS,
    C_REWARD,
    C_T_AIR,
    C_TIME,
    MM3_PER_M3,
    REWARD_TERMS,
    CarBatch,
    env_step_kernel,
    unpack_step_records,
    wheel_life,
)

#: The info's per-tyre entries (arrays of 4), then its per-car entries (floats), each in its
#: order in the dict; the dict is ``distance, speed, time``, the per-tyre entries, the other
#: per-car entries, ``reward_terms`` and ``is_success``.
PER_TYRE_KEYS: tuple[str, ...] = (
    "temperature", "carcass_temperature", "pressure", "slip_ratio", "slip_angle", "fx", "fy",
    "fz", "wear_mm3", "wear_rate_mm3_per_km", "tyre_life_km", "tyre_life_now_km")
PER_CAR_KEYS: tuple[str, ...] = ("distance", "speed", "time", "lateral_offset", "grade",
                                 "energy_J", "air_temperature")
#: The entries of a car's info block after the per-tyre and per-car ones: the reward terms
#: (:data:`REWARD_TERMS`), then the step's outcome (``is_success``, and the step's ``reward``,
#: ``terminated`` and ``truncated``, for the single env's return; flags as 0.0 or 1.0).
OUTCOME_KEYS: tuple[str, ...] = ("is_success", "reward", "terminated", "truncated")
#: A car's info block: every name above, per-tyre ones N_WHEELS wide.
INFO_BLOCK: tuple[str, ...] = (
    *(f"{k}[{w}]" for k in PER_TYRE_KEYS for w in range(N_WHEELS)), *PER_CAR_KEYS,
    *(f"reward_terms.{t}" for t in REWARD_TERMS), *OUTCOME_KEYS)
INFO_BLOCK_SIZE: int = len(INFO_BLOCK)


def _tyre(key: str) -> int:
    """Offset of per-tyre entry ``key``'s first wheel in the block."""
    return INFO_BLOCK.index(f"{key}[0]")


# Offsets of the block's entries, for the kernel that fills it and the dict made of it.
(_B_TEMPERATURE, _B_CARCASS, _B_PRESSURE, _B_KAPPA, _B_ALPHA, _B_FX, _B_FY, _B_FZ, _B_WEAR,
 _B_WEAR_RATE, _B_LIFE, _B_LIFE_NOW) = (_tyre(k) for k in PER_TYRE_KEYS)
(_B_DISTANCE, _B_SPEED, _B_TIME, _B_OFFSET, _B_GRADE, _B_ENERGY,
 _B_AIR) = (INFO_BLOCK.index(k) for k in PER_CAR_KEYS)
_B_TERMS = INFO_BLOCK.index(f"reward_terms.{REWARD_TERMS[0]}")
_B_SUCCESS, _B_REWARD, _B_TERMINATED, _B_TRUNCATED = (INFO_BLOCK.index(k) for k in OUTCOME_KEYS)
#: Slices of the per-tyre entries in the block, in :data:`PER_TYRE_KEYS`' order.
(_S_TEMPERATURE, _S_CARCASS, _S_PRESSURE, _S_KAPPA, _S_ALPHA, _S_FX, _S_FY, _S_FZ, _S_WEAR,
 _S_WEAR_RATE, _S_LIFE, _S_LIFE_NOW) = (slice(_tyre(k), _tyre(k) + N_WHEELS)
                                        for k in PER_TYRE_KEYS)
#: Where the floats of the block start (the per-car entries, the terms and the outcome).
_B_FLOATS = _B_DISTANCE
# Offsets of the per-car, term and outcome entries within those floats.
_V_DISTANCE, _V_SPEED, _V_TIME, _V_OFFSET, _V_GRADE, _V_ENERGY, _V_AIR = (
    k - _B_FLOATS for k in (_B_DISTANCE, _B_SPEED, _B_TIME, _B_OFFSET, _B_GRADE, _B_ENERGY,
                            _B_AIR))
_V_TERMS = _B_TERMS - _B_FLOATS
_V_TERMS_END = _V_TERMS + len(REWARD_TERMS)
_V_SUCCESS, _V_REWARD, _V_TERMINATED, _V_TRUNCATED = (
    k - _B_FLOATS for k in (_B_SUCCESS, _B_REWARD, _B_TERMINATED, _B_TRUNCATED))


@kernel_inline
def _fill_info_block(i, scalars, wheels, outputs, cars, flags, tyre_rows, terms, consts, block):
    """Car ``i``'s info block (:data:`INFO_BLOCK`) from the batch's buffers and its step's
    constants (:data:`~.core.STEP_RECORDS`, for the tyre life)."""
    records = unpack_step_records(consts)
    tc, control_period = records.tyre, records.step.control_period
    for w in range(N_WHEELS):
        block[_B_TEMPERATURE + w] = wheels[vs.W_TEMPERATURE, i, w]
        block[_B_CARCASS + w] = wheels[vs.W_CARCASS_TEMPERATURE, i, w]
        block[_B_PRESSURE + w] = wheels[vs.W_PRESSURE, i, w]
        block[_B_KAPPA + w] = outputs[vs.O_KAPPA, i, w]
        block[_B_ALPHA + w] = outputs[vs.O_ALPHA, i, w]
        block[_B_FX + w] = outputs[vs.O_FX, i, w]
        block[_B_FY + w] = outputs[vs.O_FY, i, w]
        block[_B_FZ + w] = outputs[vs.O_FZ, i, w]
        block[_B_WEAR + w] = wheels[vs.W_WEAR, i, w] * MM3_PER_M3
        block[_B_WEAR_RATE + w] = tyre_rows[_R_WEAR_RATE, i, w]
        life = wheel_life(i, w, scalars, wheels, cars, tyre_rows, tc, control_period)
        block[_B_LIFE + w] = life.km
        block[_B_LIFE_NOW + w] = life.now_km
    block[_B_DISTANCE] = cars[C_PROGRESS, i]
    block[_B_SPEED] = scalars[vs.S_VX, i]
    block[_B_TIME] = cars[C_TIME, i]
    block[_B_OFFSET] = cars[C_OFFSET, i]
    block[_B_GRADE] = cars[C_GRADE, i]
    block[_B_ENERGY] = scalars[vs.S_DRIVE_ENERGY, i]
    block[_B_AIR] = cars[C_T_AIR, i]
    for j in range(terms.shape[1]):
        block[_B_TERMS + j] = terms[i, j]
    block[_B_SUCCESS] = 1.0 if flags[_F_SUCCESS, i] else 0.0
    block[_B_REWARD] = cars[C_REWARD, i]
    block[_B_TERMINATED] = 1.0 if flags[_F_TERMINATED, i] else 0.0
    block[_B_TRUNCATED] = 1.0 if flags[_F_TRUNCATED, i] else 0.0


@kernel
def info_block_kernel(i, scalars, wheels, outputs, cars, flags, tyre_rows, terms, consts, block):
    """Fill ``block`` with car ``i``'s info block."""
    _fill_info_block(i, scalars, wheels, outputs, cars, flags, tyre_rows, terms, consts, block)


@kernel
def single_step_kernel(action, scalars, wheels, outputs, cars, flags, tyre_rows, hint, obs,
                       terms, consts, route_bank, route_slots, block):
    """The single env's step in one call: :func:`~.core.env_step_kernel` for its one car under
    ``action`` (2,), then its info block into ``block``. Returns what the step returns (-1, or
    the index of a non-finite action; nothing is stepped or filled then)."""
    actions = np.empty((1, 2))
    actions[0, 0], actions[0, 1] = action[0], action[1]
    bad = env_step_kernel(0, 1, actions, scalars, wheels, outputs, cars, flags, tyre_rows, hint,
                          obs, terms, consts, route_bank, route_slots)
    if bad < 0:
        _fill_info_block(0, scalars, wheels, outputs, cars, flags, tyre_rows, terms, consts,
                         block)
    return bad


def info_from_block(block: np.ndarray) -> tuple[float, bool, bool, dict[str, Any]]:
    """The step's reward, terminated, truncated and info dict from a car's info block (copied:
    the per-tyre arrays are views of one fresh copy, the rest Python floats and bools)."""
    b = block.copy()
    v = b[_B_FLOATS:].tolist()
    info = {
        "distance": v[_V_DISTANCE],
        "speed": v[_V_SPEED],
        "time": v[_V_TIME],
        "temperature": b[_S_TEMPERATURE],
        "carcass_temperature": b[_S_CARCASS],
        "pressure": b[_S_PRESSURE],
        "slip_ratio": b[_S_KAPPA],
        "slip_angle": b[_S_ALPHA],
        "fx": b[_S_FX],
        "fy": b[_S_FY],
        "fz": b[_S_FZ],
        "wear_mm3": b[_S_WEAR],
        "wear_rate_mm3_per_km": b[_S_WEAR_RATE],
        "tyre_life_km": b[_S_LIFE],
        "tyre_life_now_km": b[_S_LIFE_NOW],
        "lateral_offset": v[_V_OFFSET],
        "grade": v[_V_GRADE],
        "energy_J": v[_V_ENERGY],
        "air_temperature": v[_V_AIR],
        "reward_terms": dict(zip(REWARD_TERMS, v[_V_TERMS:_V_TERMS_END])),
        "is_success": v[_V_SUCCESS] != 0.0,
    }
    return v[_V_REWARD], v[_V_TERMINATED] != 0.0, v[_V_TRUNCATED] != 0.0, info


def single_info(batch: CarBatch, i: int = 0) -> dict[str, Any]:
    """The info of car ``i``, scalars as Python floats."""
    block = np.empty(INFO_BLOCK_SIZE)
    b = batch.buffers
    info_block_kernel(i, b.scalars, b.wheels, b.outputs, b.cars, b.flags, b.tyre_rows, b.terms,
                      b.consts, block)
    _, _, _, info = info_from_block(block)
    return info


def vector_info(batch: CarBatch) -> dict[str, Any]:
    """Gymnasium's vector convention: each key an array over cars plus a ``_key`` mask.

    Each entry is a fresh copy of the one row of the batch's buffers it reads (copying whole
    buffers, most of whose rows the info does not show, cost most of its time).
    """
    b = batch.buffers
    scalars, wheels, outputs, cars = b.scalars, b.wheels, b.outputs, b.cars
    terms = b.terms.copy()
    life = batch.tyre_life()
    info = {
        "distance": cars[C_PROGRESS].copy(),
        "speed": scalars[vs.S_VX].copy(),
        "time": cars[C_TIME].copy(),
        "temperature": wheels[vs.W_TEMPERATURE].copy(),
        "carcass_temperature": wheels[vs.W_CARCASS_TEMPERATURE].copy(),
        "pressure": wheels[vs.W_PRESSURE].copy(),
        "slip_ratio": outputs[vs.O_KAPPA].copy(),
        "slip_angle": outputs[vs.O_ALPHA].copy(),
        "fx": outputs[vs.O_FX].copy(),
        "fy": outputs[vs.O_FY].copy(),
        "fz": outputs[vs.O_FZ].copy(),
        "wear_mm3": wheels[vs.W_WEAR] * MM3_PER_M3,
        "wear_rate_mm3_per_km": batch.wear_rate.copy(),
        "tyre_life_km": life.km,
        "tyre_life_now_km": life.now_km,
        "lateral_offset": cars[C_OFFSET].copy(),
        "grade": cars[C_GRADE].copy(),
        "energy_J": scalars[vs.S_DRIVE_ENERGY].copy(),
        "air_temperature": cars[C_T_AIR].copy(),
        "reward_terms": {name: terms[:, j] for j, name in enumerate(REWARD_TERMS)},
        "is_success": batch.success.copy(),
    }
    mask = np.ones(batch.n, dtype=bool)
    out: dict[str, Any] = {}
    for key, value in info.items():
        if isinstance(value, dict):
            value = {**value, **{f"_{k}": mask for k in value}}
        out[key] = value
        out[f"_{key}"] = mask
    return out
