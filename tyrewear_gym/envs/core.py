"""The batched simulation behind both environments: cars, routes, reward, observation.

:class:`CarBatch` holds ``n`` cars in numpy arrays with a leading car axis and advances all of
them in one compiled call per step (:func:`env_step_kernel`: vehicle substeps, projection onto
the route, reward, episode end and observation), so the single environment (a batch of one)
and the vector environment run the same code.
"""

from __future__ import annotations

import collections
import math
from typing import NamedTuple

import numpy as np

from .._jit import kernel, kernel_inline, kernel_nogil
from .._packed import PackedRecords
from ..physics.constants import M_PER_KM, MM3_PER_M3
from ..physics.params import TyreParams
from ..physics.wear import tread_depth_kernel, volume_to_limit_kernel
from ..road.projection import project_point, sample_profile, wrap_angle
from ..road.route import SAMPLED_FIELDS, Route, RouteArrays
from ..vehicle import SLIP_MODE, TORQUE_MODE, VehicleOutputs, VehicleParams, initial_state
from ..vehicle import state as vs
from ..vehicle.dynamics import N_SCRATCH, advance_car, load_transfer_gain
from ..vehicle.params import N_WHEELS
from . import observation as ob
from .config import ActionMode, EnvConfig, RewardWeights, RulesConsts
from .shaping import lane_drift, speed_outside_band
from .steering import lane_keeping_angle_kernel, road_angle_kernel, steering_gain_kernel
from .threads import batch_threads, run_parts

#: Names of the reward's terms, in the order of :attr:`CarBatch.terms` columns.
REWARD_TERMS: tuple[str, ...] = ("progress", "time", "wear", "temperature", "speeding",
                                 "verge", "off_road", "stall", "success", "lane", "braking")
(_T_PROGRESS, _T_TIME, _T_WEAR, _T_TEMPERATURE, _T_SPEEDING, _T_VERGE, _T_OFF_ROAD, _T_STALL,
 _T_SUCCESS, _T_LANE, _T_BRAKING) = range(len(REWARD_TERMS))

#: Observations are clipped to +-this (slip ratios of a spinning wheel reach hundreds).
OBS_CLIP: float = 10.0
#: Speed below which a step's distance is taken as this speed's, m/s, for wear *per km*: a
#: car standing on spinning wheels wears without moving, and its rate must stay finite.
WEAR_RATE_MIN_SPEED: float = 1.0
#: Least distance the episode's wear per km is taken over, m: over the first metres from rest
#: the rate of a car that has barely moved means nothing, and it must stay finite.
EPISODE_WEAR_RATE_MIN_DISTANCE: float = 100.0
#: Distance short of the finish that counts as finished, m (the projection's resolution).
FINISH_TOLERANCE: float = 0.5

_OBS_OFFSET, _OBS_SCALE = ob.LAYOUT.scales()


def _preview_slots() -> tuple[np.ndarray, np.ndarray]:
    """The observation's preview stations, each once (the three previews share most of their
    14 look-ahead distances: 8 stations in all), and for each station the observation entries
    of the curvature, speed limit and grade read there (-1 where that preview has none)."""
    previews = (ob.CURVATURE_PREVIEW_M, ob.SPEED_LIMIT_PREVIEW_M, ob.GRADE_PREVIEW_M)
    starts = (ob.I_CURVATURE, ob.I_SPEED_LIMIT, ob.I_GRADE)
    stations = sorted(set().union(*previews))
    slots = [[start + preview.index(d) if d in preview else -1
              for preview, start in zip(previews, starts)] for d in stations]
    return np.array(stations, dtype=np.float64), np.array(slots, dtype=np.int64)


#: Look-ahead distances sampled for the observation, m, and per station its entries of
#: curvature, speed limit and grade (the columns below; -1: not read there).
_PREVIEW_AHEAD, _PREVIEW_SLOTS = _preview_slots()
_SLOT_CURVATURE, _SLOT_SPEED_LIMIT, _SLOT_GRADE = range(3)


class Cars(NamedTuple):
    """Per-car quantities of the environment beyond the vehicle's state, (n,) each; the rows
    of one ``(fields, n)`` buffer, so the compiled step takes one array for all of them (and
    indexes it by the ``C_`` rows, as it does the vehicle's buffers).

    time: s since the start. progress: m along the route, unwrapped over laps. s_local: m
    along the route, in [0, length). offset: m left of the centreline. heading_error: rad.
    mass: kg. t_air: K. road_factor: this car's randomised road-friction factor. surface:
    friction factor under the car (route x road_factor). grade: the road's grade under the
    car, rise over run. odometer: m driven since the start (the speed integrated, at least
    :data:`WEAR_RATE_MIN_SPEED`), for wear per km. reward: last step's. u0, u1: last step's
    physical controls. curvature: the road's under the car, 1/m (the steering's feed-forward,
    :attr:`~tyrewear_gym.envs.config.EnvConfig.steering_follows_road`). outside_band: m/s
    outside the braking shaping's speed band, its state
    (:func:`~tyrewear_gym.envs.shaping.speed_outside_band`; 0 while that shaping is off). still: s
    the car has been slower than the stall speed without a break
    (:attr:`~tyrewear_gym.envs.config.EnvConfig.stall_time`). lane_target: m left of the
    centreline, the offset the lane keeping steers to
    (:attr:`~tyrewear_gym.envs.config.EnvConfig.lane_change_speed`; 0 while that is off).
    """

    time: np.ndarray
    progress: np.ndarray
    s_local: np.ndarray
    offset: np.ndarray
    heading_error: np.ndarray
    mass: np.ndarray
    t_air: np.ndarray
    road_factor: np.ndarray
    surface: np.ndarray
    grade: np.ndarray
    odometer: np.ndarray
    reward: np.ndarray
    u0: np.ndarray
    u1: np.ndarray
    curvature: np.ndarray
    outside_band: np.ndarray
    still: np.ndarray
    lane_target: np.ndarray


class StepBuffers(NamedTuple):
    """The arrays :func:`env_step_kernel` takes after the actions, in its order: what
    :attr:`CarBatch.buffers` holds (the compiled step writes all of them but the last two).

    scalars, wheels: the vehicle's state (:attr:`~tyrewear_gym.vehicle.VehicleState.buffers`).
    outputs: its last substep's outputs (:attr:`~tyrewear_gym.vehicle.VehicleOutputs.buffer`).
    cars: :class:`Cars`' rows. flags: terminated, truncated and success, (3, n) bool.
    tyre_rows: the wear rate over the last step and the wear before it, (2, n, 4). hint: each
    car's last route sample, for the projection's local search, (n,) int64. obs: the
    observations, (n, OBS_SIZE) float32. terms: the reward terms, columns
    :data:`REWARD_TERMS`. consts: the step's constants, packed (:data:`STEP_RECORDS`).
    route_bank: the route tables of the batch's route slots, flat (:class:`RouteBank`; the
    step reads it only). route_slots: each slot's place in the bank, its route's scalars and
    its episode's finish and time limit, (slots, :data:`SLOT_FIELDS`) float64: one slot that
    every car shares on a fixed route, one a car on a route family.
    """

    scalars: np.ndarray
    wheels: np.ndarray
    outputs: np.ndarray
    cars: np.ndarray
    flags: np.ndarray
    tyre_rows: np.ndarray
    hint: np.ndarray
    obs: np.ndarray
    terms: np.ndarray
    consts: np.ndarray
    route_bank: np.ndarray
    route_slots: np.ndarray

    def per_car(self) -> tuple[np.ndarray, ...]:
        """The buffers with a car axis: all but :data:`SHARED_BUFFERS`."""
        return tuple(getattr(self, name) for name in self._fields if name not in SHARED_BUFFERS)


#: The fields of :class:`StepBuffers` that every car of a batch on a fixed route shares (no
#: car axis; on a route family the route's buffers hold a slot per car).
SHARED_BUFFERS: tuple[str, ...] = ("consts", "route_bank", "route_slots")

#: The columns of :attr:`StepBuffers.route_slots`, one row per route slot: where the slot's
#: table starts in the bank (``offset``) and its ``samples``, the route's scalars beside its
#: table (those of :class:`~tyrewear_gym.road.route.RouteArrays`; ``closed`` as 0.0 or 1.0),
#: the episode's ``finish`` distance (m) and ``time_limit`` (s). float64 all (the integers are
#: exact), so that one array carries them.
SLOT_FIELDS: tuple[str, ...] = ("offset", "samples", "length", "ds", "closed", "half_width",
                                "max_chord", "finish", "time_limit")
(K_OFFSET, K_SAMPLES, K_LENGTH, K_DS, K_CLOSED, K_HALF_WIDTH, K_MAX_CHORD, K_FINISH,
 K_TIME_LIMIT) = range(len(SLOT_FIELDS))
#: Rows of a route's table (:data:`~tyrewear_gym.road.route.SAMPLED_FIELDS`).
_N_ROUTE_ROWS = len(SAMPLED_FIELDS)


(C_TIME, C_PROGRESS, C_S_LOCAL, C_OFFSET, C_HEADING_ERROR, C_MASS, C_T_AIR, C_ROAD_FACTOR,
 C_SURFACE, C_GRADE, C_ODOMETER, C_REWARD, C_U0, C_U1, C_CURVATURE, C_OUTSIDE_BAND,
 C_STILL, C_LANE_TARGET) = range(len(Cars._fields))
# Rows of the (3, n) flags buffer and of the (2, n, 4) per-tyre buffer: the wear rate over the
# last step and the wear before it (from which, and the state, the tyre life is projected when
# it is asked for: :func:`tyre_life_kernel`).
_F_TERMINATED, _F_TRUNCATED, _F_SUCCESS = range(3)
_R_WEAR_RATE, _R_WEAR_BEFORE = range(2)
_N_TYRE_ROWS = 2


@kernel_inline
def _put(obs, i, j, value):
    """Entry ``j`` of car ``i``'s observation: ``value`` scaled by :data:`.LAYOUT`, clipped.

    The value is rounded to float32 before it is scaled, as the observation always has been:
    changing the rounding would change every trained agent's inputs in the last bit.
    """
    raw = np.float32(value)
    obs[i, j] = min(max((raw - _OBS_OFFSET[j]) / _OBS_SCALE[j], -OBS_CLIP), OBS_CLIP)


@kernel_inline
def _write_observation(i, scalars, wheels, outputs, cars, tyre_rows, ra, obs, time_limit,
                       finish):
    """Row ``i`` of the observation, from the car's state after a step or a reset."""
    _put(obs, i, ob.I_SPEED, scalars[vs.S_VX, i])
    _put(obs, i, ob.I_LATERAL_VELOCITY, scalars[vs.S_VY, i])
    _put(obs, i, ob.I_YAW_RATE, scalars[vs.S_YAW_RATE, i])
    _put(obs, i, ob.I_OFFSET, cars[C_OFFSET, i])
    _put(obs, i, ob.I_HEADING, cars[C_HEADING_ERROR, i])
    s = cars[C_S_LOCAL, i]
    for k in range(_PREVIEW_AHEAD.shape[0]):
        # One sample per station serves every preview that reads there.
        road = sample_profile(ra, s + _PREVIEW_AHEAD[k])
        curvature = _PREVIEW_SLOTS[k, _SLOT_CURVATURE]
        speed_limit = _PREVIEW_SLOTS[k, _SLOT_SPEED_LIMIT]
        grade = _PREVIEW_SLOTS[k, _SLOT_GRADE]
        if curvature >= 0:
            _put(obs, i, curvature, road.curvature)
        if speed_limit >= 0:
            _put(obs, i, speed_limit, road.speed_limit)
        if grade >= 0:
            _put(obs, i, grade, road.grade)
    total = 0.0
    for w in range(N_WHEELS):
        _put(obs, i, ob.I_TEMPERATURE + w, wheels[vs.W_TEMPERATURE, i, w])
        _put(obs, i, ob.I_PRESSURE + w, wheels[vs.W_PRESSURE, i, w])
        _put(obs, i, ob.I_SLIP_RATIO + w, outputs[vs.O_KAPPA, i, w])
        _put(obs, i, ob.I_SLIP_ANGLE + w, outputs[vs.O_ALPHA, i, w])
        _put(obs, i, ob.I_LOAD + w, outputs[vs.O_FZ, i, w])
        _put(obs, i, ob.I_WEAR_RATE + w, tyre_rows[_R_WEAR_RATE, i, w])
        total += wheels[vs.W_WEAR, i, w] * MM3_PER_M3
    _put(obs, i, ob.I_EPISODE_WEAR_RATE,
         total * M_PER_KM / max(cars[C_ODOMETER, i], EPISODE_WEAR_RATE_MIN_DISTANCE))
    _put(obs, i, ob.I_PROGRESS, cars[C_PROGRESS, i] / finish)
    _put(obs, i, ob.I_TIME_LEFT, 1.0 - cars[C_TIME, i] / time_limit)
    _put(obs, i, ob.I_AIR, cars[C_T_AIR, i])


#: The step's own constants (one batch's, for all its cars): ``mode`` (``TORQUE_MODE`` or
#: ``SLIP_MODE``), the actions' scales to physical controls, the substep ``dt`` (s) and
#: ``n_substeps``, ``control_period`` (s) and the steering's meaning: its full-range speed,
#: m/s (0: the raw angle), and whether it is relative to the road (:mod:`.steering`). The
#: route's scalars, finish and time limit are each route slot's (:data:`SLOT_FIELDS`).
StepConsts = collections.namedtuple(  # noqa: PYI024 - numba types namedtuples natively
    "StepConsts",
    ["mode", "action_scale_0", "action_scale_1", "dt", "n_substeps", "control_period",
     "steering_full_range_speed", "steering_follows_road", "steering_keeps_lane",
     "lane_change_step"],
    module=__name__)

#: Everything constant that :func:`env_step_kernel` takes, packed into one float64 array (one
#: pointer to unbox per call instead of some 80 numbers in nested tuples): the step's, the
#: vehicle's, the tyre's and the reward's constants. The examples fix each field's kind (the
#: vehicle's slip targets given, so that making it does not search the tyre's force peak).
STEP_RECORDS = PackedRecords(
    "StepRecords",
    step=StepConsts(TORQUE_MODE, 1.0, 1.0, 0.02, 5, 0.1, 0.0, False, False, 0.0),
    vehicle=VehicleParams(abs_slip=-0.1, tc_slip=0.1).consts(),
    tyre=TyreParams().consts(),
    reward=RewardWeights().consts(),
    rules=RulesConsts(1.0, 1.0, 1.0, 1.0),
)
unpack_step_records = STEP_RECORDS.unpack


@kernel_inline
def steering_target(angle, vx, curvature, st, wheelbase):
    """The torque mode's road-wheel angle target, rad, from the raw ``angle`` (the action times
    ``max_steer``) at forward speed ``vx`` (m/s) on a road of ``curvature`` (1/m): scaled by
    the steering gain and offset by the road's kinematic angle as the step's constants ``st``
    ask (:mod:`tyrewear_gym.envs.steering`; docs/MODEL.md section 13.3)."""
    if st.steering_full_range_speed > 0.0:
        angle *= steering_gain_kernel(vx, st.steering_full_range_speed)
    if st.steering_follows_road:
        angle += road_angle_kernel(curvature, wheelbase)
    return angle


@kernel_inline
def car_slot(i, route_slots):
    """Car ``i``'s route slot: its own on a route family (a slot per car), else the one all
    share."""
    return i if route_slots.shape[0] > 1 else 0


@kernel_inline
def slot_route(route_bank, route_slots, k):
    """Slot ``k``'s :class:`~tyrewear_gym.road.route.RouteArrays`: a view of its table in the
    bank (a contiguous slice reshaped, so every slot's table has the one numba type of a
    C-contiguous 2-d array) and its scalars."""
    offset = int(route_slots[k, K_OFFSET])
    samples = int(route_slots[k, K_SAMPLES])
    table = route_bank[offset:offset + _N_ROUTE_ROWS * samples].reshape(
        (_N_ROUTE_ROWS, samples))
    return RouteArrays(table, route_slots[k, K_LENGTH], route_slots[k, K_DS],
                       route_slots[k, K_CLOSED] != 0.0, route_slots[k, K_HALF_WIDTH],
                       route_slots[k, K_MAX_CHORD])


@kernel
def observe_kernel(scalars, wheels, outputs, cars, tyre_rows, route_bank, route_slots, index,
                   obs):
    """Fill the observation rows of the cars in ``index`` from their current state, each on
    its route slot's road."""
    for k in range(index.shape[0]):
        i = index[k]
        slot = car_slot(i, route_slots)
        ra = slot_route(route_bank, route_slots, slot)
        _write_observation(i, scalars, wheels, outputs, cars, tyre_rows, ra, obs,
                           route_slots[slot, K_TIME_LIMIT], route_slots[slot, K_FINISH])


@kernel
def outside_band_kernel(scalars, cars, route_bank, route_slots, index, deceleration, floor):
    """The outside_band row of the cars in ``index``
    (:func:`~tyrewear_gym.envs.shaping.speed_outside_band` at braking ``deceleration``, m/s^2,
    and ``floor``), each on its route slot's road."""
    for k in range(index.shape[0]):
        i = index[k]
        ra = slot_route(route_bank, route_slots, car_slot(i, route_slots))
        cars[C_OUTSIDE_BAND, i] = speed_outside_band(ra, cars[C_S_LOCAL, i], scalars[vs.S_VX, i],
                                         deceleration, floor)


@kernel_inline
def _drive_car(i, actions, scalars, wheels, outputs, cars, tyre_rows, records, lag, w_scr,
               half_width):
    """Car ``i``'s drive over the step (:func:`env_step_kernel`), before anything of its
    road but its ``half_width`` (m) is read: the actions scaled, then the vehicle's
    substeps."""
    st, c, tc = records.step, records.vehicle, records.tyre
    cars[C_U0, i] = min(max(actions[i, 0], -1.0), 1.0) * st.action_scale_0
    steer = min(max(actions[i, 1], -1.0), 1.0)
    if st.mode == TORQUE_MODE and st.steering_keeps_lane:
        # The action is the offset to keep, a share of the half width, which moves toward it
        # by at most a lane change's step (off: at once); the law's angle.
        target = steer * half_width
        if st.lane_change_step > 0.0:
            kept = cars[C_LANE_TARGET, i]
            target = min(max(target, kept - st.lane_change_step), kept + st.lane_change_step)
            cars[C_LANE_TARGET, i] = target
        cars[C_U1, i] = lane_keeping_angle_kernel(
            target, cars[C_OFFSET, i], cars[C_HEADING_ERROR, i],
            scalars[vs.S_VX, i], cars[C_CURVATURE, i], c.wheelbase, c.lf)
    elif st.mode == TORQUE_MODE:
        cars[C_U1, i] = steering_target(steer * st.action_scale_1, scalars[vs.S_VX, i],
                                        cars[C_CURVATURE, i], st, c.wheelbase)
    else:
        cars[C_U1, i] = steer * st.action_scale_1
    for w in range(N_WHEELS):
        tyre_rows[_R_WEAR_BEFORE, i, w] = wheels[vs.W_WEAR, i, w]
    advance_car(scalars, wheels, outputs, i, st.mode, cars[C_U0, i], cars[C_U1, i],
                cars[C_MASS, i], cars[C_T_AIR, i], cars[C_SURFACE, i], cars[C_GRADE, i],
                c, tc, st.dt, lag, st.n_substeps, w_scr)


@kernel_inline
def _place_car(i, scalars, wheels, outputs, cars, flags, tyre_rows, hint, obs, terms, records,
               ra, finish, time_limit):
    """Car ``i`` after its drive, on the road ``ra``, to ``finish`` (m) within ``time_limit``
    (s): located on it, its reward, its episode's end and its observation."""
    rw, control_period = records.reward, records.step.control_period
    offset_before = cars[C_OFFSET, i]
    place = _follow_route(i, scalars, cars, hint, ra, control_period)
    tyres = _tyre_toll(i, scalars, wheels, cars, tyre_rows, rw.temperature_threshold,
                       control_period)
    # The road under the car now: its limit prices this step, its friction and grade are
    # what the next step drives on.
    road = sample_profile(ra, place.s)
    cars[C_SURFACE, i] = cars[C_ROAD_FACTOR, i] * road.friction
    cars[C_GRADE, i] = road.grade
    cars[C_CURVATURE, i] = road.curvature
    vx = scalars[vs.S_VX, i]
    cars[C_STILL, i] = cars[C_STILL, i] + control_period if vx < records.rules.stall_speed \
        else 0.0
    end = _episode_end(vx, cars[C_PROGRESS, i], cars[C_TIME, i], cars[C_STILL, i],
                       place.offset, ra.half_width, finish, time_limit, records.rules)
    # The potential of a terminal state is 0 (Ng et al. 1999): an episode's shaping then sums
    # to 0 however it ends, so stopping is never a way out of a shaping's cost that leaving
    # the road is not.
    outside_before = cars[C_OUTSIDE_BAND, i]
    cars[C_OUTSIDE_BAND, i] = 0.0
    if rw.braking > 0.0 and not end.terminated:
        cars[C_OUTSIDE_BAND, i] = speed_outside_band(ra, place.s, vx, rw.braking_deceleration,
                                                     rw.braking_floor)
    _write_reward(i, terms, cars, place.ds, tyres, scalars[vs.S_VX, i] - road.speed_limit,
                  lane_drift(offset_before, 0.0 if end.terminated else place.offset,
                             ra.half_width),
                  cars[C_OUTSIDE_BAND, i] - outside_before, end, rw, control_period)
    flags[_F_SUCCESS, i], flags[_F_TERMINATED, i] = end.success, end.terminated
    flags[_F_TRUNCATED, i] = end.truncated
    _write_observation(i, scalars, wheels, outputs, cars, tyre_rows, ra, obs, time_limit,
                       finish)


@kernel_nogil
def env_step_kernel(lo, hi, actions, scalars, wheels, outputs, cars, flags, tyre_rows, hint,
                    obs, terms, consts, route_bank, route_slots):
    """One environment step of cars ``lo`` to ``hi - 1``: drive, locate on the route, reward,
    end, observe.

    ``actions`` (n, 2) are clipped to [-1, 1] and scaled to the physical controls here. If one
    is not finite nothing is stepped and the flat index of the first such value is returned
    (else -1), for the caller to raise on. Takes buffers (:attr:`VehicleState.buffers`,
    :class:`Cars`, flags, per-tyre rows), indexed by row, the constants packed in one array
    (``consts``, :data:`STEP_RECORDS`) and the route bank and slots (:class:`RouteBank`): few
    arguments keep a single car's call cheap, and no tuples of arrays keep numba's reference
    counting out of the per-car loop. On a fixed route the one slot's road is built once a call;
    on a route family each car's from its own slot (a view of the bank: no copy).

    Each car's whole step is one iteration that reads and writes only that car's columns (the
    routes and the constants are read only), and the kernel releases the GIL: threads
    stepping disjoint ranges of one batch at once give bit-identical results to one thread
    stepping all of it. Every call checks all the actions, so that none steps if one is bad.
    """
    for k in range(actions.size):
        if not math.isfinite(actions.flat[k]):
            return k
    records = unpack_step_records(consts)
    lag = load_transfer_gain(records.step.dt, records.vehicle)
    # The substeps' scratch, one per call: threads must not share it.
    w_scr = np.empty((N_SCRATCH, N_WHEELS))
    per_car_routes = route_slots.shape[0] > 1
    # One road for all, built once, never reassigned: the loop reads it as it read the one
    # route before route families (a road reassigned in the loop cost 5 % of the step).
    ra = slot_route(route_bank, route_slots, 0)
    finish, time_limit = route_slots[0, K_FINISH], route_slots[0, K_TIME_LIMIT]
    for i in range(lo, hi):
        _drive_car(i, actions, scalars, wheels, outputs, cars, tyre_rows, records, lag, w_scr,
                   route_slots[car_slot(i, route_slots), K_HALF_WIDTH])
        if per_car_routes:  # a route family: each car on its own slot's road
            _place_car(i, scalars, wheels, outputs, cars, flags, tyre_rows, hint, obs, terms,
                       records, slot_route(route_bank, route_slots, i),
                       route_slots[i, K_FINISH], route_slots[i, K_TIME_LIMIT])
        else:
            _place_car(i, scalars, wheels, outputs, cars, flags, tyre_rows, hint, obs, terms,
                       records, ra, finish, time_limit)
    return -1


#: Where a step left a car on the route: ``s``, m along it (in [0, length], [0, length) on a
#: loop), ``offset``, m left of the centreline, and ``ds``, the progress over the step, m.
RoutePlace = collections.namedtuple(  # noqa: PYI024 - numba types namedtuples natively
    "RoutePlace", ["s", "offset", "ds"], module=__name__)

#: What a step cost a car's tyres: ``worn``, m^3 of tread (all four), and ``over``, the sum of
#: their temperatures above the reward's threshold, K.
TyreToll = collections.namedtuple(  # noqa: PYI024
    "TyreToll", ["worn", "over"], module=__name__)

#: How a step ends a car's episode (docs/MODEL.md section 11): ``beyond_edge``, m past the
#: road's edge; ``left_road`` (past the verge), ``stalled``, ``success`` (finished on the
#: road), ``terminated`` and ``truncated`` (out of time).
EpisodeEnd = collections.namedtuple(  # noqa: PYI024
    "EpisodeEnd", ["beyond_edge", "left_road", "stalled", "success", "terminated", "truncated"],
    module=__name__)


@kernel_inline
def _follow_route(i, scalars, cars, hint, ra, control_period):
    """Car ``i`` located on the route after its drive (the projection's local search from its
    last sample): its place, heading error, progress and time updated."""
    s, off, road_heading, idx = project_point(ra, scalars[vs.S_X, i], scalars[vs.S_Y, i],
                                              hint[i])
    ds = s - cars[C_S_LOCAL, i]
    if ra.closed:
        # The short way round: a step never covers half a loop.
        ds -= ra.length * math.floor(ds / ra.length + 0.5)
    cars[C_S_LOCAL, i], cars[C_OFFSET, i], hint[i] = s, off, idx
    cars[C_HEADING_ERROR, i] = wrap_angle(scalars[vs.S_YAW, i] - road_heading)
    cars[C_PROGRESS, i] += ds
    cars[C_TIME, i] += control_period
    return RoutePlace(s, off, ds)


@kernel_inline
def _tyre_toll(i, scalars, wheels, cars, tyre_rows, threshold, control_period):
    """Car ``i``'s tyres over the step: each one's wear rate per km (into ``tyre_rows``), the
    odometer advanced, and the step's wear and heat above ``threshold`` (K) for the reward."""
    step_distance = _step_distance(scalars[vs.S_VX, i], control_period)
    cars[C_ODOMETER, i] += step_distance
    worn = 0.0
    over = 0.0
    for w in range(N_WHEELS):
        dq = wheels[vs.W_WEAR, i, w] - tyre_rows[_R_WEAR_BEFORE, i, w]
        worn += dq
        tyre_rows[_R_WEAR_RATE, i, w] = dq * MM3_PER_M3 * M_PER_KM / step_distance
        over += max(wheels[vs.W_TEMPERATURE, i, w] - threshold, 0.0)
    return TyreToll(worn, over)


@kernel_inline
def _episode_end(vx, progress, time, still, offset, half_width, finish, time_limit, ru):
    """Whether a car at ``progress`` (m), ``time`` (s), ``offset`` (m) and speed ``vx`` (m/s),
    ``still`` s slower than the stall speed, has finished, left the road, stalled or run out of
    time (the rules ``ru``)."""
    beyond_edge = max(abs(offset) - half_width, 0.0)
    left_road = beyond_edge > ru.verge_width
    done = progress >= finish - FINISH_TOLERANCE
    stalled = (not done and ru.stall_speed > 0.0 and vx < ru.stall_speed
               and time >= ru.stall_grace - 1e-9 and still >= ru.stall_time - 1e-9)
    terminated = done or left_road or stalled
    truncated = (not terminated) and time >= time_limit - 1e-9
    return EpisodeEnd(beyond_edge, left_road, stalled, done and not left_road, terminated,
                      truncated)


@kernel_inline
def _write_reward(i, terms, cars, ds, tyres, speed_over_limit, drift, outside_rise, end, rw,
                  control_period):
    """Car ``i``'s reward terms (:data:`REWARD_TERMS`, docs/MODEL.md section 11) and their sum
    for the step: progress ``ds`` (m), the tyres' toll, the speed over the limit (m/s), the
    lane ``drift`` (:func:`~tyrewear_gym.envs.shaping.lane_drift`), the rise of the speed outside
    above the braking envelope (m/s) and how the episode ends."""
    terms[i, _T_PROGRESS] = rw.progress * ds
    terms[i, _T_TIME] = -rw.time * control_period
    terms[i, _T_WEAR] = -rw.wear * tyres.worn * MM3_PER_M3
    terms[i, _T_TEMPERATURE] = -rw.temperature * tyres.over * control_period
    terms[i, _T_SPEEDING] = -rw.speeding * max(speed_over_limit, 0.0) * control_period
    terms[i, _T_VERGE] = -rw.verge * end.beyond_edge * control_period
    terms[i, _T_OFF_ROAD] = -rw.off_road if end.left_road else 0.0
    terms[i, _T_STALL] = -rw.stall if end.stalled else 0.0
    terms[i, _T_SUCCESS] = rw.success if end.success else 0.0
    terms[i, _T_LANE] = -rw.lane * drift
    terms[i, _T_BRAKING] = -rw.braking * outside_rise
    total = 0.0
    for j in range(terms.shape[1]):
        total += terms[i, j]
    cars[C_REWARD, i] = total


@kernel_inline
def _step_distance(vx, control_period):
    """The distance a step's wear per km is taken over, m: the speed at its end (at least
    :data:`WEAR_RATE_MIN_SPEED`) times the control period."""
    return max(abs(vx), WEAR_RATE_MIN_SPEED) * control_period


@kernel_inline
def _life_km(volume_left, rate):
    """Projected distance to the tread limit, km, of ``volume_left`` m^3 above it at ``rate``
    m^3 per m (inf if not wearing)."""
    if rate > 0.0:
        return volume_left / rate / M_PER_KM
    return np.inf


#: The tyre life one wheel's wear projects, km: ``km`` at this episode's wear per km so far,
#: ``now_km`` at the last step's; inf where the tyre has not worn (a fresh episode).
TyreLife = collections.namedtuple(  # noqa: PYI024 - numba types namedtuples natively
    "TyreLife", ["km", "now_km"], module=__name__)


@kernel_inline
def wheel_life(i, w, scalars, wheels, cars, tyre_rows, tc, control_period):
    """Car ``i``'s wheel ``w``'s :data:`TyreLife` after its last step or reset, from the state
    the step left (the wear, the wear before the step, the odometer and the speed): derived
    where it is asked for rather than in every step, which only the info reads it from."""
    wear = wheels[vs.W_WEAR, i, w]
    dq = wear - tyre_rows[_R_WEAR_BEFORE, i, w]
    step_distance = _step_distance(scalars[vs.S_VX, i], control_period)
    # Both lives are of the same tread left; only the rates differ.
    volume_left = volume_to_limit_kernel(tread_depth_kernel(wear, tc), tc)
    return TyreLife(_life_km(volume_left, wear / cars[C_ODOMETER, i]),
                    _life_km(volume_left, dq / step_distance))


#: Fewest cars whose tyre life (:meth:`CarBatch.tyre_life`) is derived on the batch's threads
#: rather than on the calling one: it costs a few tens of nanoseconds a car, so below this the
#: threads' hand-over costs more than the second core saves (``python
#: benchmarks/thread_scaling.py`` prints its scaling at 4096 and 16384 cars).
LIFE_PARALLEL_MIN_CARS: int = 8192


@kernel_nogil
def tyre_life_kernel(lo, hi, scalars, wheels, cars, tyre_rows, consts, km, now_km):
    """Cars ``lo`` to ``hi - 1``'s :data:`TyreLife` into ``km`` and ``now_km`` (n, 4); returns
    -1, as every kernel :func:`run_parts` runs does when all went well."""
    records = unpack_step_records(consts)
    tc, control_period = records.tyre, records.step.control_period
    for i in range(lo, hi):
        for w in range(N_WHEELS):
            life = wheel_life(i, w, scalars, wheels, cars, tyre_rows, tc, control_period)
            km[i, w], now_km[i, w] = life.km, life.now_km
    return -1


#: Where the cars of each route slot start, arrays over the slots: the route's pose at
#: ``s = 0`` (``x``, ``y`` in m, ``heading`` in rad), and its ``friction`` factor, ``grade``
#: and ``curvature`` (1/m) there.
RouteStart = collections.namedtuple(  # noqa: PYI024
    "RouteStart", ["x", "y", "heading", "friction", "grade", "curvature"], module=__name__)


class RouteBank:
    """The roads of a batch's cars, as the compiled step reads them (:class:`StepBuffers`'
    ``route_bank`` and ``route_slots``).

    On a fixed route one slot, which every car shares; on a route family
    (:mod:`tyrewear_gym.road.family`) one slot a car, refilled with the road the car draws at
    each of its resets (:meth:`draw`). ``bank`` holds each slot's route table flat, in rooms of
    ``room`` floats (the longest table drawn so far: a longer road grows every room), so that
    one car's road is a contiguous view of it; ``slots`` (slots, :data:`SLOT_FIELDS`) its place
    and scalars, ``starts`` the :class:`RouteStart` rows and ``keys`` each slot's family key.
    A family's bank costs a table a car: 144 bytes a sample, about 430 KB for a 3 km road at
    the default 0.5 m spacing (440 MB for 1024 cars); a fixed route's, one table. Roads of
    their own cost 1024 cars 11 to 15 % of their step against one shared road (``python
    benchmarks/route_bank.py``): most of it memory traffic, each car reading its own table
    where cars on one road share the cache lines they read, the rest the view of each car's
    slot.
    """

    def __init__(self, n: int, config: EnvConfig) -> None:
        self.config = config
        count = 1 if config.family is None else n
        self.keys = np.zeros(count, dtype=np.int64)
        first = self._road(0)  # a family's cars are on key 0's road until they reset
        self.room = first.arrays.table.size
        self.bank = np.empty(count * self.room)
        self.slots = np.zeros((count, len(SLOT_FIELDS)))
        self.starts = np.zeros((len(RouteStart._fields), count))
        for k in range(count):
            self._fill(k, first)

    def _road(self, key: int) -> Route:
        family = self.config.family
        return self.config.route if family is None else family.route(int(key))

    def route(self, k: int) -> Route:
        """Slot ``k``'s route."""
        return self._road(self.keys[k])

    @property
    def start(self) -> RouteStart:
        """Each slot's :class:`RouteStart` (views)."""
        return RouteStart(*self.starts)

    def draw(self, k: int, rng: np.random.Generator) -> None:
        """Slot ``k`` (a family's) on the next road of its family, one integer draw of
        ``rng``."""
        key = self.config.family.key(rng)
        self.keys[k] = key
        self._fill(k, self._road(key))

    def _fill(self, k: int, route: Route) -> None:
        """Slot ``k`` holding ``route``: its table into the slot's room, its scalars, its
        finish and time limit, and its start."""
        ra = route.arrays
        size = ra.table.size
        if size > self.room:
            self._grow(size)
        offset = k * self.room
        self.bank[offset:offset + size] = ra.table.ravel()
        cfg = self.config
        self.slots[k] = (offset, ra.table.shape[1], ra.length, ra.ds, float(ra.closed),
                         ra.half_width, ra.max_chord, cfg.finish_on(route),
                         cfg.time_limit_on(route))
        x, y, heading = route.pose_at(0.0)
        self.starts[:, k] = (x, y, heading, route.friction_at(0.0), route.grade_at(0.0),
                             route.curvature_at(0.0))

    def _grow(self, room: int) -> None:
        """Every slot's room ``room`` floats, the tables moved along."""
        bank = np.empty(len(self.slots) * room)
        for k, slot in enumerate(self.slots):
            old, size = int(slot[K_OFFSET]), _N_ROUTE_ROWS * int(slot[K_SAMPLES])
            bank[k * room:k * room + size] = self.bank[old:old + size]
            slot[K_OFFSET] = k * room
        self.bank, self.room = bank, room

    def __getstate__(self) -> dict:
        # A fixed route's table comes back from the config's route; a family's drawn roads are
        # pickled as they are (building them again costs ~5 ms a car).
        if self.config.family is None:
            return {k: v for k, v in self.__dict__.items() if k != "bank"}
        return self.__dict__

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        if "bank" not in state:
            self.bank = np.empty(self.room)
            self._fill(0, self.config.route)

#: Where a reset's random draws go, for one configuration: ``count`` doubles from each car's
#: generator, in order the air temperature, then each randomised quantity that is on (its
#: column, 0 when off: ``payload``, ``tyre_temperature``, ``road_friction``,
#: ``initial_speed``), then, with standing starts, the draw that decides one; ``low`` and
#: ``span`` scale the ranges' draws (``low + span * u``, as ``Generator.uniform`` does).
ResetDraws = collections.namedtuple(  # noqa: PYI024
    "ResetDraws", ["count", "low", "span", "payload", "tyre_temperature", "road_friction",
                   "initial_speed"], module=__name__)


def _reset_draws(cfg: EnvConfig) -> ResetDraws:
    """The :data:`ResetDraws` of ``cfg``'s randomisation."""
    rnd = cfg.randomisation
    ranges = [cfg.air_temperature]
    columns = []
    for r in (rnd.payload, rnd.initial_tyre_temperature, rnd.road_friction, rnd.initial_speed):
        columns.append(len(ranges) if r else 0)
        if r:
            ranges.append(r)
    count = len(ranges) + (1 if rnd.initial_speed and rnd.standing_starts else 0)
    low = np.array([float(r[0]) for r in ranges])
    span = np.array([float(r[1]) - float(r[0]) for r in ranges])
    return ResetDraws(count, low, span, *columns)


class CarBatch:
    """``n`` cars on one route, or each on its own road of a route family (drawn at each of its
    resets from its own generator, :class:`RouteBank`); every per-car quantity is an array
    with a leading car axis.

    Attributes (views of the buffers the compiled step takes): ``state`` (a
    :class:`~tyrewear_gym.vehicle.VehicleState`), ``outputs``, the fields of :class:`Cars`
    (``time``, ``progress``, ``mass``, ``t_air``, ...), ``terminated``, ``truncated``,
    ``success``, ``wear_rate`` (mm^3/km over the last step, (n, 4)), ``tyre_life_km`` (the
    distance to the tread limit projected from this episode's wear per km so far, km, inf
    before any wear, (n, 4)), ``tyre_life_now_km`` (the same at the last step's rate; both
    derived on demand, :meth:`tyre_life`),
    ``obs`` and ``terms`` (reward terms, columns :data:`REWARD_TERMS`), and ``buffers``, every
    array the compiled step takes, by name (:class:`StepBuffers`). :meth:`route` is a car's
    road; ``finish_distance`` and ``time_limit`` each car's episode's, (n,).
    """

    def __init__(self, n: int, config: EnvConfig) -> None:
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
            raise ValueError(f"n={n!r}: expected an integer >= 1")
        self.n = n = int(n)
        self.config = config
        self.state = initial_state(n, config.vehicle)
        self.outputs = VehicleOutputs.empty(n)
        self._cars = np.zeros((len(Cars._fields), n))
        self._flags = np.zeros((3, n), dtype=bool)
        self._tyre_rows = np.zeros((_N_TYRE_ROWS, n, N_WHEELS))
        self.hint = np.full(n, -1, dtype=np.int64)
        self.obs = np.zeros((n, ob.OBS_SIZE), dtype=np.float32)
        self.terms = np.zeros((n, len(REWARD_TERMS)))
        self._routes = RouteBank(n, config)
        mode = SLIP_MODE if config.action_mode is ActionMode.SLIP else TORQUE_MODE
        if mode == SLIP_MODE:
            scale = (config.slip_ratio_range, config.slip_angle_range)
        else:
            scale = (1.0, config.vehicle.max_steer)
        step = StepConsts(
            mode=mode, action_scale_0=float(scale[0]), action_scale_1=float(scale[1]),
            dt=config.control_period / config.n_substeps, n_substeps=int(config.n_substeps),
            control_period=float(config.control_period),
            steering_full_range_speed=float(config.steering_full_range_speed or 0.0),
            steering_follows_road=bool(config.steering_follows_road),
            steering_keeps_lane=bool(config.steering_keeps_lane),
            lane_change_step=float(config.lane_change_speed * config.control_period))
        # The step's constants as STEP_RECORDS packs them (writable like every buffer: a
        # read-only array is another type to numba, and a pickle would not keep the flag).
        self._consts = STEP_RECORDS.pack(step=step, vehicle=config.vehicle.consts(),
                                         tyre=config.tyre.consts(),
                                         reward=config.reward.consts(),
                                         rules=config.rules())
        self.threads = batch_threads(n, config.threads)
        self._draws = _reset_draws(config)
        self._make_views()
        self.cars.mass[:] = config.vehicle.mass
        self.cars.t_air[:] = config.air_temperature[0]
        self.cars.road_factor[:] = 1.0

    def _make_views(self) -> None:
        """Named views of the buffers the compiled step writes, and its arguments after the
        actions (:attr:`buffers`), gathered once (a single car's step would spend a fifth of
        its time gathering them)."""
        self.cars = Cars(*self._cars)
        scalars, wheels = self.state.buffers
        self.buffers = StepBuffers(scalars, wheels, self.outputs.buffer, self._cars, self._flags,
                                   self._tyre_rows, self.hint, self.obs, self.terms,
                                   self._consts, self._routes.bank, self._routes.slots)
        self.terminated, self.truncated, self.success = self._flags
        self.wear_rate = self._tyre_rows[_R_WEAR_RATE]

    _VIEWS = ("cars", "terminated", "truncated", "success", "wear_rate", "buffers")

    def route(self, i: int = 0) -> Route:
        """Car ``i``'s road this episode (on a fixed route, the config's)."""
        return self._routes.route(int(i) if len(self._routes.slots) > 1 else 0)

    def _slots_of(self, index: np.ndarray) -> np.ndarray:
        """The route slots of the cars in ``index`` (:func:`car_slot`)."""
        return index if len(self._routes.slots) > 1 else np.zeros_like(index)

    def _per_car(self, column: int) -> np.ndarray:
        """Column ``column`` of every car's route slot, (n,) (a fresh array)."""
        return self._routes.slots[self._slots_of(np.arange(self.n)), column]

    @property
    def finish_distance(self) -> np.ndarray:
        """Each car's distance to finish this episode, m, (n,)."""
        return self._per_car(K_FINISH)

    @property
    def time_limit(self) -> np.ndarray:
        """Each car's seconds before truncation this episode, (n,)."""
        return self._per_car(K_TIME_LIMIT)

    def tyre_life(self, threads: int | None = None) -> TyreLife:
        """Every car's projected tyre life, km, (n, 4) arrays (fresh copies): ``km`` at this
        episode's wear per km so far, ``now_km`` at the last step's (:data:`TyreLife`).

        ``threads``: how many threads derive it; ``None`` (default): the batch's own from
        :data:`LIFE_PARALLEL_MIN_CARS` cars, the calling thread below. Any count gives the same
        values, bit for bit.
        """
        if threads is None:
            threads = self.threads if self.n >= LIFE_PARALLEL_MIN_CARS else 1
        elif isinstance(threads, bool) or not isinstance(threads, (int, np.integer)) \
                or threads < 1:
            raise ValueError(f"threads={threads!r}: expected an int >= 1 or None")
        km, now_km = np.empty((self.n, N_WHEELS)), np.empty((self.n, N_WHEELS))
        b = self.buffers
        run_parts(tyre_life_kernel, self.n, int(threads),
                  (b.scalars, b.wheels, b.cars, b.tyre_rows, b.consts, km, now_km))
        return TyreLife(km, now_km)

    @property
    def tyre_life_km(self) -> np.ndarray:
        """:attr:`TyreLife.km` of :meth:`tyre_life`, (n, 4)."""
        return self.tyre_life().km

    @property
    def tyre_life_now_km(self) -> np.ndarray:
        """:attr:`TyreLife.now_km` of :meth:`tyre_life`, (n, 4)."""
        return self.tyre_life().now_km

    def __getstate__(self) -> dict:
        # Pickle the buffers only: pickled views would come back as unlinked copies. Every
        # buffer is a writable array, so its copy is the same numba type: a forked or spawned
        # worker takes the compiled kernels from the parent or the cache rather than compiling
        # them again (100 s on 2 cores).
        return {k: v for k, v in self.__dict__.items() if k not in self._VIEWS}

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._make_views()

    def __getattr__(self, name: str) -> np.ndarray:
        # The per-car fields of Cars read as attributes: batch.time, batch.progress, ...
        if name in Cars._fields and "cars" in self.__dict__:
            return getattr(self.__dict__["cars"], name)
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

    def reset(self, index: np.ndarray, rngs: list[np.random.Generator]) -> None:
        """Start the cars at ``index`` afresh, each drawing its randomisation from its own
        generator ``rngs[i]`` (so car ``i`` of a batch matches a single env seeded alike)."""
        cfg, rnd, cars = self.config, self.config.randomisation, self.cars
        vp = cfg.vehicle
        idx = np.asarray(index, dtype=np.int64)
        scalars, wheels = self.state.buffers
        count = len(idx)
        draws = self._draws
        routes = self._routes
        if cfg.family is not None:
            # The road first, one integer draw a car, then the randomisation: car i of a batch
            # draws as a single env seeded alike does.
            for i in idx:
                routes.draw(int(i), rngs[i])
            if self.buffers.route_bank is not routes.bank:
                self._make_views()  # a longer road grew the bank
        start = RouteStart(*routes.starts[:, self._slots_of(idx)])
        # Every car draws its quantities in a fixed order, randomised or not, from its own
        # generator, all in one call: Generator.uniform(low, high) is low + (high - low) times
        # the stream's next double, so this is the same draw, bit for bit, as one call per
        # quantity, at a third of the cost a car.
        u = np.empty((count, draws.count))
        for k, i in enumerate(idx):
            u[k] = rngs[i].random(draws.count)
        values = draws.low + draws.span * u[:, :len(draws.low)]
        t_air = values[:, 0]
        payload = values[:, draws.payload] if draws.payload else np.zeros(count)
        t_tyre = (values[:, draws.tyre_temperature] if draws.tyre_temperature
                  else np.full(count, vp.tyre.t_cold))
        friction = values[:, draws.road_friction] if draws.road_friction else np.ones(count)
        speed = np.full(count, float(cfg.initial_speed))
        if draws.initial_speed:
            rolling = values[:, draws.initial_speed]
            if rnd.standing_starts:
                standing = u[:, -1] < rnd.standing_starts
                speed = np.where(standing, speed, rolling)
            else:
                speed = rolling
        if count:
            # One fresh state for all of them (a state per car cost most of a reset).
            fresh_s, fresh_w = initial_state(count, vp, speed=speed, x=start.x, y=start.y,
                                             yaw=start.heading, tyre_temperature=t_tyre).buffers
            scalars[:, idx] = fresh_s
            wheels[:, idx] = fresh_w
        cars.mass[idx] = vp.mass + payload
        cars.t_air[idx] = t_air
        cars.road_factor[idx] = friction
        for name in ("time", "progress", "s_local", "offset", "heading_error", "odometer",
                     "reward", "u0", "u1", "outside_band", "still", "lane_target"):
            getattr(cars, name)[idx] = 0.0
        self.hint[idx] = 0  # the start of the route: a local search finds the car
        self._tyre_rows[:, idx] = 0.0
        self.terms[idx] = 0.0
        self._flags[:, idx] = False
        self.outputs.buffer[:, idx] = 0.0
        self.outputs.fz[idx] = vp.static_wheel_loads * (cars.mass[idx] / vp.mass)[:, None]
        cars.surface[idx] = cars.road_factor[idx] * start.friction
        cars.grade[idx] = start.grade
        cars.curvature[idx] = start.curvature
        if cfg.reward.braking > 0.0:
            outside_band_kernel(scalars, self._cars, routes.bank, routes.slots, idx,
                             cfg.reward.braking_deceleration, cfg.reward.braking_floor)
        observe_kernel(scalars, wheels, self.outputs.buffer, self._cars, self._tyre_rows,
                       routes.bank, routes.slots, idx, self.obs)

    def step(self, actions: np.ndarray) -> None:
        """Advance every car by one control period under ``actions`` (n, 2) in [-1, 1]
        (clipped); a NaN or inf action raises ValueError and steps nothing."""
        a = actions if isinstance(actions, np.ndarray) and actions.dtype == np.float64 \
            else np.asarray(actions, dtype=np.float64)
        if a.shape != (self.n, 2):
            # Never reshaped: a transposed (2, n) array has the right size and would pair
            # one car's pedal with another's steering.
            raise ValueError(f"actions of shape {np.shape(actions)}: expected ({self.n}, 2), "
                             "one (pedal, steering) row per car")
        bad = run_parts(env_step_kernel, self.n, self.threads, (a, *self.buffers))
        if bad >= 0:
            raise bad_action_error(a, bad)


def bad_action_error(actions: np.ndarray, bad: int) -> ValueError:
    """The error for the non-finite action at flat index ``bad`` of ``actions`` (n, 2)."""
    return ValueError(f"actions must be finite, got {float(actions.flat[bad])!r} for car "
                      f"{bad // 2}, action {bad % 2}")
