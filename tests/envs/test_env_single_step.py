"""The single env's one-call step: its packed constants, its info block and the info dict made
of it are the batch's own, bit for bit, in the same keys and order as the vector info."""

from __future__ import annotations

import numpy as np
import pytest

from tyrewear_gym.envs import EnvConfig, TyreWearEnv, core, info, make_config
from tyrewear_gym.envs.core import REWARD_TERMS, STEP_RECORDS
from tyrewear_gym.physics.constants import MM3_PER_M3
from tyrewear_gym.vehicle import state as vs


@pytest.mark.parametrize("kwargs", [{}, {"action_mode": "slip", "route": "oval", "laps": 2}])
def test_the_packed_constants_unpack_to_the_configs_own(kwargs):
    cfg = make_config(**kwargs)
    batch = core.CarBatch(2, cfg)
    rec = core.unpack_step_records(batch._consts)
    assert rec.vehicle == cfg.vehicle.consts()
    assert rec.tyre == cfg.tyre.consts()
    assert rec.reward == cfg.reward.consts()
    ra = cfg.route.arrays
    st = rec.step
    slot = dict(zip(core.SLOT_FIELDS, batch.buffers.route_slots[0], strict=True))
    assert (slot["length"], slot["ds"], bool(slot["closed"]), slot["half_width"],
            slot["max_chord"]) == (ra.length, ra.ds, ra.closed, ra.half_width, ra.max_chord)
    assert (slot["finish"], slot["time_limit"]) == (cfg.finish_distance, cfg.episode_time_limit)
    assert (st.n_substeps, st.control_period) == (cfg.n_substeps, cfg.control_period)
    assert st.mode == (core.SLIP_MODE if kwargs else core.TORQUE_MODE)
    assert st.dt == cfg.control_period / cfg.n_substeps
    assert batch._consts.size == STEP_RECORDS.size


def test_the_block_declaration_is_the_dicts():
    names = info.INFO_BLOCK
    assert len(set(names)) == len(names) == info.INFO_BLOCK_SIZE
    env = TyreWearEnv(route="straight")
    _, single = env.reset(seed=0)
    vector = info.vector_info(env.batch)
    # The single info's keys are the vector info's (without masks), in the same order.
    assert list(single) == [k for k in vector if not k.startswith("_")]
    per_tyre = [k for k, v in single.items() if isinstance(v, np.ndarray)]
    assert tuple(per_tyre) == info.PER_TYRE_KEYS
    per_car = [k for k, v in single.items() if isinstance(v, float)]
    assert tuple(per_car) == info.PER_CAR_KEYS


def _gathered(batch: core.CarBatch) -> dict:
    """Car 0's info read from the batch's buffers directly (the way single_info once did)."""
    scalars, wheels = batch.state.buffers
    out, cars = batch.outputs.buffer, batch._cars
    return {
        "distance": float(cars[core.C_PROGRESS, 0]), "speed": float(scalars[vs.S_VX, 0]),
        "time": float(cars[core.C_TIME, 0]),
        "temperature": wheels[vs.W_TEMPERATURE, 0],
        "carcass_temperature": wheels[vs.W_CARCASS_TEMPERATURE, 0],
        "pressure": wheels[vs.W_PRESSURE, 0], "slip_ratio": out[vs.O_KAPPA, 0],
        "slip_angle": out[vs.O_ALPHA, 0], "fx": out[vs.O_FX, 0], "fy": out[vs.O_FY, 0],
        "fz": out[vs.O_FZ, 0], "wear_mm3": wheels[vs.W_WEAR, 0] * MM3_PER_M3,
        "wear_rate_mm3_per_km": batch.wear_rate[0], "tyre_life_km": batch.tyre_life_km[0],
        "tyre_life_now_km": batch.tyre_life_now_km[0],
        "lateral_offset": float(cars[core.C_OFFSET, 0]), "grade": float(cars[core.C_GRADE, 0]),
        "energy_J": float(scalars[vs.S_DRIVE_ENERGY, 0]),
        "air_temperature": float(cars[core.C_T_AIR, 0]),
        "reward_terms": dict(zip(REWARD_TERMS, batch.terms[0].tolist())),
        "is_success": bool(batch.success[0]),
    }


def _assert_same(got: dict, want: dict) -> None:
    assert list(got) == list(want)
    for k, v in want.items():
        if isinstance(v, np.ndarray):
            assert got[k].dtype == v.dtype and got[k].shape == v.shape, k
            assert got[k].tobytes() == v.tobytes(), k
        else:
            assert type(got[k]) is type(v) and got[k] == v, k


@pytest.mark.parametrize("route", ["straight", "country"])
def test_every_step_returns_the_batchs_values_bit_for_bit(route):
    env = TyreWearEnv(route=route, initial_speed=20.0)
    _, first = env.reset(seed=3)
    _assert_same(first, _gathered(env.batch))
    rng = np.random.default_rng(3)
    seen_life = False
    for _ in range(60):
        obs, reward, terminated, truncated, got = env.step(rng.uniform(-1, 1, 2))
        b = env.batch
        _assert_same(got, _gathered(b))
        assert type(reward) is float and reward == b.cars.reward[0]
        assert terminated is bool(b.terminated[0]) and truncated is bool(b.truncated[0])
        assert obs.tobytes() == b.obs[0].tobytes()
        seen_life |= bool(np.isfinite(got["tyre_life_km"]).all())
        if terminated or truncated:
            break
    assert seen_life  # the per-tyre rows were really read (not left at inf)


def test_the_info_arrays_are_fresh_and_untouched_by_later_steps():
    env = TyreWearEnv(route="straight", initial_speed=15.0)
    env.reset(seed=0)
    _, _, _, _, a = env.step(np.array([0.5, 0.1]))
    kept = {k: v.copy() for k, v in a.items() if isinstance(v, np.ndarray)}
    _, _, _, _, b = env.step(np.array([0.5, 0.1]))
    for k, v in kept.items():
        assert a[k].tobytes() == v.tobytes(), k  # the next step left it alone
        assert not np.shares_memory(a[k], b[k]), k
        assert not np.shares_memory(a[k], env._info_block), k
    assert not np.array_equal(a["temperature"], b["temperature"])  # the steps did differ


@pytest.mark.parametrize("action", [
    [0.3, -0.2],  # a list
    np.array([0.3, -0.2], dtype=np.float32),  # the action space's dtype
    np.array([[0.3, 9.0], [-0.2, 9.0]])[:, 0],  # float64, not contiguous
])
def test_any_form_of_an_action_steps_as_a_float64_array_does(action):
    def run(a):
        env = TyreWearEnv(route="straight", initial_speed=10.0)
        env.reset(seed=0)
        return env.step(a)

    want = run(np.asarray(action, dtype=np.float64))
    got = run(action)
    assert got[0].tobytes() == want[0].tobytes() and got[1:4] == want[1:4]
    _assert_same(got[4], want[4])


def test_a_non_finite_action_steps_nothing_and_fills_no_info():
    env = TyreWearEnv(route="straight", initial_speed=10.0)
    env.reset(seed=0)
    env.step(np.array([0.2, 0.0]))
    before = [x.copy() for x in (*env.batch.state.buffers, env.batch._cars, env._info_block)]
    with pytest.raises(ValueError, match=r"got nan for car 0, action 1"):
        env.step(np.array([0.2, np.nan]))
    after = (*env.batch.state.buffers, env.batch._cars, env._info_block)
    for x, y in zip(before, after):
        assert x.tobytes() == y.tobytes()
    env.step(np.array([0.2, 0.0]))  # and the episode goes on


def test_single_info_of_a_batch_car_matches_the_vector_info():
    batch = core.CarBatch(3, EnvConfig())
    batch.reset(np.arange(3), [np.random.default_rng(k) for k in range(3)])
    batch.step(np.random.default_rng(0).uniform(-1, 1, (3, 2)))
    vector = info.vector_info(batch)
    for i in range(3):
        single = info.single_info(batch, i)
        for k, v in single.items():
            if k == "reward_terms":
                assert v == {t: vector[k][t][i] for t in REWARD_TERMS}
            else:
                np.testing.assert_array_equal(v, vector[k][i], err_msg=k)
