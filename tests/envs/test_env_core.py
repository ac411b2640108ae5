"""The batch's per-car rows and the row indices its compiled step uses must agree; the step
reads each reward weight by its name; any number of threads steps a batch bit-identically."""

from __future__ import annotations

import dataclasses
import multiprocessing
import os
import pickle

import numpy as np
import pytest

from tyrewear_gym.envs import (
    EnvConfig,
    RewardWeights,
    TyreWearVectorEnv,
    core,
    make_config,
)
from tyrewear_gym.envs.config import Randomisation


def test_car_row_constants_name_the_rows_of_the_buffer():
    batch = core.CarBatch(3, EnvConfig())
    for row, name in enumerate(core.Cars._fields):
        assert getattr(core, "C_" + name.upper()) == row
        assert np.shares_memory(getattr(batch.cars, name), batch._cars[row])


def test_step_buffers_are_the_compiled_steps_arguments_by_name():
    # The record is splatted into the kernels: its field order must be their parameters'.
    import inspect

    from tyrewear_gym.envs import info

    step = list(inspect.signature(core.env_step_kernel.py_func).parameters)
    single = list(inspect.signature(info.single_step_kernel.py_func).parameters)
    assert step[:3] == ["lo", "hi", "actions"]
    assert list(core.StepBuffers._fields) == step[3:] == single[1:-1]


def test_step_buffers_are_the_batchs_own_arrays():
    batch = core.CarBatch(3, EnvConfig())
    b = batch.buffers
    scalars, wheels = batch.state.buffers
    for name, array in (("scalars", scalars), ("wheels", wheels),
                        ("outputs", batch.outputs.buffer), ("cars", batch.cars.time),
                        ("flags", batch.terminated), ("tyre_rows", batch.wear_rate),
                        ("hint", batch.hint), ("obs", batch.obs), ("terms", batch.terms)):
        assert np.shares_memory(getattr(b, name), array), name
    ra = core.slot_route.py_func(b.route_bank, b.route_slots, 0)
    np.testing.assert_array_equal(ra.table, batch.config.route.arrays.table)


def test_per_car_buffers_are_those_with_a_car_axis():
    small, large = core.CarBatch(3, EnvConfig()).buffers, core.CarBatch(6, EnvConfig()).buffers
    names = [n for n in core.StepBuffers._fields if n not in core.SHARED_BUFFERS]
    assert len(small.per_car()) == len(names) == len(core.StepBuffers._fields) - 3
    for name, a, b in zip(names, small.per_car(), large.per_car()):
        assert b.nbytes == 2 * a.nbytes, name
    for name in core.SHARED_BUFFERS:
        assert getattr(large, name).nbytes == getattr(small, name).nbytes, name


def _terms(reward: RewardWeights, steps: int = 60) -> np.ndarray:
    """The reward terms of every step of four cars on the straight, from 108 km/h (over its
    100 km/h limit), under full throttle and random steering, with ``reward``'s weights."""
    batch = core.CarBatch(4, make_config("straight", reward=reward, initial_speed=30.0))
    batch.reset(np.arange(4), [np.random.default_rng(i) for i in range(4)])
    rng = np.random.default_rng(0)
    out = []
    for _ in range(steps):
        batch.step(np.column_stack([np.ones(4), rng.uniform(-0.3, 0.3, 4)]))
        out.append(batch.terms.copy())
    return np.array(out)


#: A base whose temperature term is non-zero from the first step (the threshold below the air).
_BASE = RewardWeights(temperature_threshold=250.0)


@pytest.mark.parametrize("name", list(core.REWARD_TERMS))
def test_each_weight_scales_its_own_term_only(name):
    # The compiled step reads the weights by field name: doubling one doubles its own term
    # (the success and off-road terms may be zero on these steps) and leaves every other term.
    base = _terms(_BASE)
    doubled = _terms(dataclasses.replace(_BASE, **{name: 2 * getattr(_BASE, name)}))
    j = core.REWARD_TERMS.index(name)
    np.testing.assert_array_equal(doubled[..., j], 2 * base[..., j])
    others = [k for k in range(len(core.REWARD_TERMS)) if k != j]
    np.testing.assert_array_equal(doubled[..., others], base[..., others])


def test_the_terms_it_checks_are_not_all_zero():
    # The test above must be able to fail: on its steps every term but success and off-road
    # is non-zero somewhere.
    base = _terms(_BASE)
    live = {n for j, n in enumerate(core.REWARD_TERMS) if np.any(base[..., j] != 0.0)}
    assert live >= {"progress", "time", "wear", "temperature", "speeding"}, live


def test_threshold_is_read_as_the_threshold():
    hot = _terms(RewardWeights(temperature_threshold=250.0))
    cold = _terms(RewardWeights(temperature_threshold=1000.0))
    j = core.REWARD_TERMS.index("temperature")
    assert np.all(cold[..., j] == 0.0) and np.all(hot[..., j] < 0.0)


def test_reward_consts_are_the_weights_by_name():
    w = RewardWeights(progress=0.2, success=7.0)
    c = w.consts()
    assert c._fields == tuple(f.name for f in dataclasses.fields(RewardWeights))
    assert c.progress == 0.2 and c.success == 7.0 and c.temperature_threshold == 343.0


def _drive(n, threads, steps, seed=0):
    """Every output of ``steps`` random steps of ``n`` cars (resets included) at ``threads``."""
    env = TyreWearVectorEnv(num_envs=n, threads=threads, route="oval", time_limit=8.0)
    assert env.batch.threads == threads
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    out = [obs.copy()]
    for _ in range(steps):
        obs, reward, term, trunc, info = env.step(rng.uniform(-1, 1, size=(n, 2)))
        b = env.batch
        out += [obs.copy(), reward.copy(), term.copy(), trunc.copy(), info["tyre_life_km"],
                b.state.buffers[0].copy(), b.state.buffers[1].copy(), b.outputs.buffer.copy(),
                b._cars.copy(), b.terms.copy()]
    return out


def _identical(a, b):
    return len(a) == len(b) and all(x.dtype == y.dtype and x.tobytes() == y.tobytes()
                                    for x, y in zip(a, b))


def test_one_thread_and_two_give_bit_identical_steps():
    one, two = _drive(256, 1, 300), _drive(256, 2, 300)
    assert _identical(one, two)
    # The comparison sees the cars: another seed's run differs from it.
    assert not _identical(one, _drive(256, 1, 300, seed=1))


@pytest.mark.parametrize("n, threads", [(5, 3), (7, 4), (45, 2)])
def test_uneven_parts_are_bit_identical_too(n, threads):
    # Fewer cars than parts (one car a part), and 45 cars in 8 parts of 5 or 6.
    assert _identical(_drive(n, 1, 40), _drive(n, threads, 40))


def test_tyre_life_on_threads_is_bit_identical():
    lives = []
    for threads in (1, 2):
        env = TyreWearVectorEnv(num_envs=45, threads=threads, route="oval")
        env.reset(seed=3)
        for a in np.random.default_rng(0).uniform(-1, 1, size=(20, 45, 2)):
            env.step(a)
        lives.append(env.batch.tyre_life())
    assert all(np.isfinite(life.km).all() for life in lives)
    assert lives[0].km.tobytes() == lives[1].km.tobytes()
    assert lives[0].now_km.tobytes() == lives[1].now_km.tobytes()


def test_a_bad_action_steps_no_car_with_threads():
    env = TyreWearVectorEnv(num_envs=6, threads=3, route="straight")
    env.reset(seed=0)
    before = env.batch.state.buffers[0].copy()
    actions = np.zeros((6, 2))
    actions[5, 1] = np.nan  # in the last thread's part
    with pytest.raises(ValueError, match="car 5, action 1"):
        env.step(actions)
    assert env.batch.state.buffers[0].tobytes() == before.tobytes()


@pytest.mark.skipif(not hasattr(os, "fork"), reason="needs os.fork")
def test_a_forked_child_steps_on_threads_of_its_own():
    env = TyreWearVectorEnv(num_envs=4, threads=2, route="straight")
    env.reset(seed=0)
    env.step(np.zeros((4, 2)))  # the parent's pool exists before the fork
    with multiprocessing.get_context("fork").Pool(1) as pool:
        # The child inherits the pool object without its threads: a step there must not hang.
        child = pool.apply_async(_step_and_hash, (env,)).get(timeout=60)
    assert child == _step_and_hash(env)


def test_a_pickled_batch_gives_the_kernels_the_types_it_had():
    # A writable copy of the read-only route table is another numba type: every worker of an
    # AsyncVectorEnv (or the child above) would compile the step again, ~100 s on 2 cores
    # with a cold cache, and the child above timed out.
    import numba

    env = TyreWearVectorEnv(num_envs=2, route="straight")
    env.reset(seed=0)
    copy = pickle.loads(pickle.dumps(env))
    for name, a, b in zip(env.batch.buffers._fields, env.batch.buffers, copy.batch.buffers,
                          strict=True):
        assert numba.typeof(a) == numba.typeof(b), name


def _step_and_hash(env):
    env.step(np.full((4, 2), 0.5))
    return env.batch.obs.tobytes()


def _state(batch: core.CarBatch) -> list[np.ndarray]:
    """Every buffer of the batch, copied."""
    return [b.copy() for b in (*batch.state.buffers, batch.outputs.buffer, batch._cars,
                               batch._tyre_rows, batch.obs, batch.terms)]


def test_resetting_cars_together_is_resetting_them_one_by_one():
    # Every randomised quantity on (rolling starts too): a reset of several cars at once draws
    # from each car's generator as a reset of that car alone does, and gives the same state.
    cfg = make_config("country", air_temperature=(270.0, 310.0), randomisation=Randomisation(
        payload=(0.0, 300.0), initial_tyre_temperature=(280.0, 300.0), road_friction=(0.7, 1.0),
        initial_speed=(5.0, 25.0), standing_starts=0.3))
    together, alone = core.CarBatch(5, cfg), core.CarBatch(5, cfg)
    for batch in (together, alone):
        batch.step(np.tile([0.5, 0.01], (5, 1)))
    rngs = [np.random.default_rng(i) for i in range(5)]
    together.reset(np.array([4, 1, 2]), rngs)
    rngs = [np.random.default_rng(i) for i in range(5)]
    for i in (4, 1, 2):
        alone.reset(np.array([i]), rngs)
    for a, b in zip(_state(together), _state(alone), strict=True):
        np.testing.assert_array_equal(a, b)
    assert len({float(t) for t in together.t_air[[1, 2, 4]]}) == 3  # each drew its own


@pytest.mark.parametrize("randomisation", [
    Randomisation(),
    Randomisation(payload=(0.0, 300.0)),
    Randomisation(initial_speed=(5.0, 25.0)),
    Randomisation(payload=(0.0, 300.0), initial_tyre_temperature=(280.0, 300.0),
                  road_friction=(0.7, 1.0), initial_speed=(5.0, 25.0), standing_starts=0.3),
])
def test_a_reset_draws_each_quantity_as_its_own_uniform_draw(randomisation):
    """A reset takes each car's draws in one call of its generator; they are, bit for bit, the
    draws of one ``Generator.uniform`` call per quantity in the documented order (air, payload,
    tyre temperature, road friction, initial speed, then the standing start's), so that seeds
    keep their episodes."""
    cfg = make_config("country", air_temperature=(270.0, 310.0), randomisation=randomisation)
    batch = core.CarBatch(6, cfg)
    batch.reset(np.arange(6), [np.random.default_rng(10 + i) for i in range(6)])
    rnd = randomisation
    for i in range(6):
        rng = np.random.default_rng(10 + i)
        assert batch.t_air[i] == rng.uniform(270.0, 310.0)
        payload = rng.uniform(*rnd.payload) if rnd.payload else 0.0
        assert batch.mass[i] == cfg.vehicle.mass + payload
        tyre = (rng.uniform(*rnd.initial_tyre_temperature) if rnd.initial_tyre_temperature
                else cfg.vehicle.tyre.t_cold)
        assert np.all(batch.state.temperature[i] == tyre)
        friction = rng.uniform(*rnd.road_friction) if rnd.road_friction else 1.0
        assert batch.road_factor[i] == friction
        speed = cfg.initial_speed
        if rnd.initial_speed:
            rolling = rng.uniform(*rnd.initial_speed)
            if not (rnd.standing_starts and rng.uniform() < rnd.standing_starts):
                speed = rolling
        assert batch.state.vx[i] == speed


def test_tyre_life_is_inf_after_a_reset_and_finite_once_worn():
    batch = core.CarBatch(2, make_config("country"))
    batch.reset(np.arange(2), [np.random.default_rng(i) for i in range(2)])
    assert np.isinf(batch.tyre_life_km).all() and np.isinf(batch.tyre_life_now_km).all()
    for _ in range(30):
        batch.step(np.tile([0.6, 0.0], (2, 1)))
    life = batch.tyre_life()
    assert np.isfinite(life.km).all() and np.isfinite(life.now_km).all()
    batch.reset(np.array([1]), [np.random.default_rng(i) for i in range(2)])
    assert np.isfinite(batch.tyre_life_km[0]).all() and np.isinf(batch.tyre_life_km[1]).all()


def test_tyre_life_is_the_same_on_any_threads_and_refuses_a_bad_count():
    batch = core.CarBatch(16, make_config("country"))
    batch.reset(np.arange(16), [np.random.default_rng(i) for i in range(16)])
    for a in np.random.default_rng(0).uniform(-1.0, 1.0, size=(20, 16, 2)):
        batch.step(a)
    default, one, three = batch.tyre_life(), batch.tyre_life(threads=1), batch.tyre_life(3)
    for life in (one, three):
        assert life.km.tobytes() == default.km.tobytes()
        assert life.now_km.tobytes() == default.now_km.tobytes()
    assert np.isfinite(default.km).all()
    for bad in (0, -1, 1.5, True, "2"):
        with pytest.raises(ValueError, match=f"threads={bad!r}: expected an int >= 1 or None"):
            batch.tyre_life(threads=bad)


def test_each_preview_entry_is_read_once_at_its_own_station():
    from tyrewear_gym.envs import observation as ob
    ahead, slots = core._PREVIEW_AHEAD, core._PREVIEW_SLOTS
    assert len(set(ahead.tolist())) == len(ahead) == 8  # the 14 distances share 8 stations
    read = {}
    for station, row in zip(ahead, slots):
        for entry in row[row >= 0]:
            assert entry not in read
            read[int(entry)] = float(station)
    expected = {}
    for start, preview in ((ob.I_CURVATURE, ob.CURVATURE_PREVIEW_M),
                           (ob.I_SPEED_LIMIT, ob.SPEED_LIMIT_PREVIEW_M),
                           (ob.I_GRADE, ob.GRADE_PREVIEW_M)):
        expected.update({start + j: d for j, d in enumerate(preview)})
    assert read == expected
