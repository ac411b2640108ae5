"""The named stages of the environment's step (envs/core.py), each on its own: what each
promises."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from tyrewear_gym.envs import EnvConfig, RewardWeights, core
from tyrewear_gym.envs.config import RulesConsts
from tyrewear_gym.vehicle import state as vs

RULES = RulesConsts(verge_width=2.0, stall_speed=0.5, stall_grace=10.0, stall_time=2.0)
FINISH, TIME_LIMIT, HALF_WIDTH = 1000.0, 300.0, 3.5
RW = RewardWeights(lane=100.0, braking=20.0).consts()
PERIOD = 0.1


@settings(max_examples=200, deadline=None)
@given(vx=st.floats(-5.0, 60.0), progress=st.floats(-10.0, 1100.0), time=st.floats(0.0, 400.0),
       offset=st.floats(-10.0, 10.0), still=st.floats(0.0, 5.0))
def test_an_episode_ends_by_exactly_one_rule_or_runs_on(vx, progress, time, offset, still):
    end = core._episode_end(vx, progress, time, still, offset, HALF_WIDTH, FINISH, TIME_LIMIT,
                            RULES)
    finished = progress >= FINISH - core.FINISH_TOLERANCE
    assert end.beyond_edge == max(abs(offset) - HALF_WIDTH, 0.0)
    assert end.left_road == (end.beyond_edge > RULES.verge_width)
    assert end.success == (finished and not end.left_road)
    assert end.terminated == (finished or end.left_road or end.stalled)
    assert not (end.terminated and end.truncated)  # truncation only of a running episode
    assert end.truncated == (not end.terminated and time >= TIME_LIMIT - 1e-9)
    # Stalling: slow after the grace period for the stall time, and never at the finish.
    assert end.stalled == (not finished and vx < RULES.stall_speed
                           and time >= RULES.stall_grace - 1e-9
                           and still >= RULES.stall_time - 1e-9)


def test_no_stall_rule_without_a_stall_speed():
    rules = RulesConsts(verge_width=2.0, stall_speed=0.0, stall_grace=10.0, stall_time=0.0)
    end = core._episode_end(0.0, 10.0, 100.0, 50.0, 0.0, HALF_WIDTH, FINISH, TIME_LIMIT, rules)
    assert not end.stalled and not end.terminated


def _batch(n: int = 2, route: str = "straight") -> core.CarBatch:
    batch = core.CarBatch(n, EnvConfig(route=route))
    batch.reset(np.arange(n), [np.random.default_rng(i) for i in range(n)])
    return batch


def test_the_tyres_toll_is_the_wear_since_the_step_began_and_the_heat_over_the_threshold():
    b = _batch().buffers
    b.wheels[vs.W_WEAR, 1] = [4e-9, 3e-9, 2e-9, 1e-9]
    b.tyre_rows[core._R_WEAR_BEFORE, 1] = [1e-9, 1e-9, 1e-9, 1e-9]
    b.wheels[vs.W_TEMPERATURE, 1] = [350.0, 340.0, 330.0, 320.0]
    b.scalars[vs.S_VX, 1] = 20.0
    odometer = b.cars[core.C_ODOMETER, 1]
    toll = core._tyre_toll(1, b.scalars, b.wheels, b.cars, b.tyre_rows, 335.0, PERIOD)
    assert math.isclose(toll.worn, 6e-9, rel_tol=1e-12)
    assert toll.over == 15.0 + 5.0
    assert b.cars[core.C_ODOMETER, 1] == odometer + 20.0 * PERIOD
    # mm^3 per km over the 2 m the step drove.
    np.testing.assert_allclose(b.tyre_rows[core._R_WEAR_RATE, 1],
                               np.array([3.0, 2.0, 1.0, 0.0]) * 1e-9 * 1e9 * 1e3 / 2.0)


def test_a_car_standing_still_wears_per_km_over_the_least_step_distance():
    b = _batch().buffers
    b.wheels[vs.W_WEAR, 0] = 1e-9
    b.tyre_rows[core._R_WEAR_BEFORE, 0] = 0.0
    b.scalars[vs.S_VX, 0] = 0.0
    core._tyre_toll(0, b.scalars, b.wheels, b.cars, b.tyre_rows, 400.0, PERIOD)
    step = core.WEAR_RATE_MIN_SPEED * PERIOD
    np.testing.assert_allclose(b.tyre_rows[core._R_WEAR_RATE, 0], 1e-9 * 1e9 * 1e3 / step)


@settings(max_examples=100, deadline=None)
@given(ds=st.floats(-5.0, 5.0), worn=st.floats(0.0, 1e-7), over=st.floats(0.0, 50.0),
       speed_over=st.floats(-20.0, 20.0), edge=st.floats(0.0, 5.0), left=st.booleans(),
       stalled=st.booleans(), success=st.booleans(), drift=st.floats(-4.0, 4.0),
       rise=st.floats(-30.0, 30.0))
def test_the_reward_is_the_sum_of_its_terms_each_with_its_sign(ds, worn, over, speed_over, edge,
                                                               left, stalled, success, drift,
                                                               rise):
    b = _batch(1).buffers
    end = core.EpisodeEnd(edge, left, stalled, success, left or stalled or success, False)
    core._write_reward(0, b.terms, b.cars, ds, core.TyreToll(worn, over), speed_over, drift,
                       rise, end, RW, PERIOD)
    t = dict(zip(core.REWARD_TERMS, b.terms[0]))
    assert t["progress"] == RW.progress * ds
    assert t["time"] == -RW.time * PERIOD
    assert t["wear"] == -RW.wear * worn * 1e9
    assert t["temperature"] == -RW.temperature * over * PERIOD
    assert t["speeding"] == -RW.speeding * max(speed_over, 0.0) * PERIOD
    assert t["verge"] == -RW.verge * edge * PERIOD
    assert t["off_road"] == (-RW.off_road if left else 0.0)
    assert t["stall"] == (-RW.stall if stalled else 0.0)
    assert t["success"] == (RW.success if success else 0.0)
    assert t["lane"] == -RW.lane * drift
    assert t["braking"] == -RW.braking * rise
    total = 0.0
    for value in b.terms[0]:
        total += value
    assert b.cars[core.C_REWARD, 0] == total


def test_following_a_closed_route_takes_the_short_way_round_its_start():
    batch = _batch(1, route="oval")
    b, ra = batch.buffers, batch.config.route.arrays
    x, y, _ = batch.config.route.pose_at(1.0)  # 1 m past the start line
    b.scalars[vs.S_X, 0], b.scalars[vs.S_Y, 0] = x, y
    b.cars[core.C_S_LOCAL, 0] = ra.length - 2.0  # 2 m before it, on the last lap's end
    progress, time = b.cars[core.C_PROGRESS, 0], b.cars[core.C_TIME, 0]
    place = core._follow_route(0, b.scalars, b.cars, b.hint, ra, PERIOD)
    assert abs(place.ds - 3.0) < 1e-3 and abs(place.s - 1.0) < 1e-3
    assert b.cars[core.C_PROGRESS, 0] == progress + place.ds
    assert b.cars[core.C_TIME, 0] == time + PERIOD
    assert abs(place.offset) < 1e-6
