"""TyreWearVectorEnv: make_vec, single-env equality, NEXT_STEP autoreset, info, randomisation."""

from __future__ import annotations

import copy
import pickle

import gymnasium as gym
import numpy as np
import pytest
from env_helpers import OFF_ROAD_AND_ON, drive_alongside, drive_car_0_off_road
from gymnasium.vector import AutoresetMode

import tyrewear_gym
from tyrewear_gym.envs import OBS_SIZE, REWARD_TERMS, TyreWearEnv, TyreWearVectorEnv

N = 4
RANDOMISED = dict(air_temperature=(265.0, 310.0),
                  randomisation={"payload": (0.0, 300.0),
                                 "initial_tyre_temperature": (280.0, 320.0),
                                 "road_friction": (0.7, 1.0)})
PER_TYRE = ("temperature", "pressure", "slip_ratio", "slip_angle", "fx", "fy", "fz", "wear_mm3",
            "wear_rate_mm3_per_km", "tyre_life_km")


def make_vec(n=N, **kw):
    return gym.make_vec(tyrewear_gym.ENV_ID, num_envs=n, vectorization_mode="vector_entry_point",
                        **kw)


def action_schedule(steps, n, seed=0):
    """Per-car actions: car 0 drives gently, car 1 steers off the road, the rest random."""
    rng = np.random.default_rng(seed)
    a = rng.uniform(-1, 1, (steps, n, 2)).astype(np.float32)
    a[:, :, 0] = np.abs(a[:, :, 0]) * 0.7
    a[:, :, 1] *= 0.15
    a[:, 0] = (0.2, 0.0)
    a[:, 1] = (0.6, 0.35)
    return a


def test_make_vec_returns_the_batched_env():
    env = make_vec(route="straight")
    assert isinstance(env, TyreWearVectorEnv)
    assert env.num_envs == N
    assert env.metadata["autoreset_mode"] is AutoresetMode.NEXT_STEP
    assert env.observation_space.shape == (N, OBS_SIZE)
    assert env.action_space.shape == (N, 2)
    assert env.single_observation_space == TyreWearEnv(route="straight").observation_space
    obs, info = env.reset(seed=0)
    assert obs.shape == (N, OBS_SIZE) and obs.dtype == np.float32
    assert env.observation_space.contains(obs)


@pytest.mark.parametrize("kwargs", [dict(route="oval", time_limit=4.0, **RANDOMISED),
                                    dict(route="straight", time_limit=3.0,
                                         action_mode="slip")], ids=["torque", "slip"])
def test_batch_equals_single_envs_including_autoreset(kwargs):
    steps, seed = 250, 40
    singles = [TyreWearEnv(**kwargs) for _ in range(N)]
    resets = drive_alongside(make_vec(**kwargs), singles, action_schedule(steps, N), seed)
    assert resets >= 2 * N  # the schedule covered several episodes per car


def test_next_step_autoreset_semantics():
    venv = make_vec(route="straight", time_limit=1.0, **RANDOMISED)
    venv.reset(seed=3)
    a = np.tile(np.array([0.3, 0.0], np.float32), (N, 1))
    for _ in range(10):
        obs, rew, term, trunc, info = venv.step(a)
    assert trunc.all() and not term.any()
    done_obs = obs.copy()
    obs, rew, term, trunc, info = venv.step(np.ones((N, 2), np.float32))  # ignored
    np.testing.assert_array_equal(rew, 0.0)
    assert not term.any() and not trunc.any()
    np.testing.assert_array_equal(info["time"], 0.0)
    np.testing.assert_array_equal(info["distance"], 0.0)
    np.testing.assert_array_equal(info["speed"], 0.0)
    assert not np.array_equal(obs, done_obs)
    for name in REWARD_TERMS:
        np.testing.assert_array_equal(info["reward_terms"][name], 0.0)
    # The new episode's randomisation is a fresh draw, not a repeat of the first episode's.
    first_air = venv.reset(seed=3)[1]["air_temperature"]
    assert not np.array_equal(info["air_temperature"], first_air)
    # And the next step moves again.
    obs, rew, term, trunc, info = venv.step(a)
    assert np.all(info["time"] == pytest.approx(0.1)) and np.all(rew != 0.0)


def test_only_finished_cars_are_reset():
    venv = make_vec(n=2, route="straight", time_limit=20.0)
    venv.reset(seed=0)
    t1 = drive_car_0_off_road(venv, 100)["time"][1]
    obs, rew, term, trunc, info = venv.step(OFF_ROAD_AND_ON)
    assert info["time"][0] == 0.0 and rew[0] == 0.0
    assert info["time"][1] == pytest.approx(t1 + 0.1) and rew[1] != 0.0


def test_vector_info_arrays_and_masks():
    venv = make_vec(route="country", time_limit=5.0)
    venv.reset(seed=0)
    obs, rew, term, trunc, info = venv.step(action_schedule(1, N)[0])
    assert rew.shape == term.shape == trunc.shape == (N,)
    assert rew.dtype == np.float64 and term.dtype == bool and trunc.dtype == bool
    for key in PER_TYRE:
        assert info[key].shape == (N, 4), key
    for key in ("distance", "speed", "time", "lateral_offset", "energy_J", "air_temperature",
                "is_success"):
        assert info[key].shape == (N,), key
    for key in list(info):
        if key.startswith("_"):
            continue
        mask = info[f"_{key}"]
        assert mask.dtype == bool and mask.shape == (N,) and mask.all(), key
    terms = info["reward_terms"]
    for name in REWARD_TERMS:
        assert terms[name].shape == (N,) and terms[f"_{name}"].all()
    total = sum(terms[name] for name in REWARD_TERMS)
    np.testing.assert_allclose(total, rew, atol=1e-9)


def test_reset_seed_list_and_reproducibility():
    venv = make_vec(route="oval", **RANDOMISED)
    o1, i1 = venv.reset(seed=[10, 11, 12, 13])
    o2, i2 = venv.reset(seed=10)
    np.testing.assert_array_equal(o1, o2)
    np.testing.assert_array_equal(i1["air_temperature"], i2["air_temperature"])
    with pytest.raises(ValueError, match="seeds"):
        venv.reset(seed=[1, 2])


def test_domain_randomisation_per_car_and_reproducible():
    kw = dict(route="oval", **RANDOMISED)
    venv = make_vec(n=8, **kw)
    venv.reset(seed=21)
    b = venv.batch
    draws = dict(mass=b.cars.mass.copy(), t_air=b.cars.t_air.copy(),
                 road=b.cars.road_factor.copy(), tyre=b.state.temperature.copy())
    base = TyreWearEnv(route="oval").config.vehicle.mass
    assert np.all((draws["mass"] >= base) & (draws["mass"] <= base + 300.0))
    assert np.all((draws["t_air"] >= 265.0) & (draws["t_air"] <= 310.0))
    assert np.all((draws["road"] >= 0.7) & (draws["road"] <= 1.0))
    assert np.all((draws["tyre"] >= 280.0) & (draws["tyre"] <= 320.0))
    for name in ("mass", "t_air", "road"):
        assert len(np.unique(draws[name])) == 8, name  # one draw per car
    # All four wheels of a car start at the same temperature, cars differ.
    np.testing.assert_array_equal(draws["tyre"], draws["tyre"][:, :1].repeat(4, axis=1))
    assert len(np.unique(draws["tyre"][:, 0])) == 8
    # The road friction reaches the physics: the surface under each car.
    venv.step(np.zeros((8, 2), np.float32))
    np.testing.assert_allclose(b.cars.surface, draws["road"] * venv.config.route.friction_at(0.0))
    # Reproducible by seed, and car i matches a single env seeded 21 + i.
    venv.reset(seed=21)
    np.testing.assert_array_equal(venv.batch.cars.mass, draws["mass"])
    np.testing.assert_array_equal(venv.batch.state.temperature, draws["tyre"])
    single = TyreWearEnv(**kw)
    for i in (0, 5):
        single.reset(seed=21 + i)
        assert single.batch.cars.mass[0] == draws["mass"][i]
        assert single.batch.cars.road_factor[0] == draws["road"][i]
        assert single.batch.cars.t_air[0] == draws["t_air"][i]
    venv.reset(seed=22)
    assert not np.array_equal(venv.batch.cars.mass, draws["mass"])


def test_payload_changes_the_dynamics():
    venv = make_vec(n=2, route="straight", randomisation={"payload": (0.0, 400.0)})
    venv.reset(seed=0)
    m = venv.batch.cars.mass.copy()
    assert m[0] != m[1]
    for _ in range(30):
        venv.step(np.tile([0.3, 0.0], (2, 1)).astype(np.float32))
    heavier = int(np.argmax(m))
    assert venv.batch.state.vx[heavier] < venv.batch.state.vx[1 - heavier]
    np.testing.assert_allclose(venv.batch.outputs.fz.sum(axis=1), m * 9.80665, rtol=1e-3)


def test_vector_reset_options():
    venv = make_vec(route="straight")
    obs, info = venv.reset(seed=0, options={"route": "oval", "air_temperature": 260.0})
    assert venv.config.route.name == "oval"
    np.testing.assert_array_equal(info["air_temperature"], 260.0)
    with pytest.raises(ValueError, match="known"):
        venv.reset(options={"laps": 3})


def test_wrong_action_shape_and_non_finite():
    venv = make_vec(route="straight")
    venv.reset(seed=0)
    with pytest.raises(ValueError, match="shape"):
        venv.step(np.zeros((N + 1, 2), np.float32))
    bad = np.zeros((N, 2), np.float32)
    bad[2, 1] = np.nan
    with pytest.raises(ValueError, match="finite"):
        venv.step(bad)


def test_sync_vector_env_of_singles_matches():
    """Gymnasium's own SyncVectorEnv over TyreWearEnv gives the batched env's trajectories."""
    kw = dict(route="straight", time_limit=2.0)
    sync = gym.make_vec(tyrewear_gym.ENV_ID, num_envs=2, vectorization_mode="sync", **kw)
    batched = make_vec(n=2, **kw)
    o1, _ = sync.reset(seed=5)
    o2, _ = batched.reset(seed=5)
    np.testing.assert_array_equal(o1, o2)
    actions = action_schedule(45, 2, seed=9)
    for a in actions:
        o1, r1, te1, tr1, _ = sync.step(a)
        o2, r2, te2, tr2, _ = batched.step(a)
        np.testing.assert_array_equal(o1, o2)
        np.testing.assert_array_equal(r1, r2)
        np.testing.assert_array_equal(te1 | tr1, te2 | tr2)
    sync.close()


def test_async_vector_env_of_singles_runs():
    """Subprocess workers (AsyncVectorEnv): environments built and stepped in other processes
    give the same trajectories as the in-process batched env."""
    kw = dict(route="straight", time_limit=1.0)
    fns = [lambda: gym.make(tyrewear_gym.ENV_ID, **kw) for _ in range(2)]
    env = gym.vector.AsyncVectorEnv(fns, context="fork")
    try:
        batched = make_vec(n=2, **kw)
        o1, _ = env.reset(seed=1)
        o2, _ = batched.reset(seed=1)
        np.testing.assert_array_equal(o1, o2)
        for a in action_schedule(15, 2, seed=3):
            o1, r1, *_ = env.step(a)
            o2, r2, *_ = batched.step(a)
            np.testing.assert_array_equal(o1, o2)
            np.testing.assert_array_equal(r1, r2)
    finally:
        env.close()


@pytest.mark.parametrize("how", ["pickle", "deepcopy"])
def test_vector_env_pickle_round_trip(how):
    venv = TyreWearVectorEnv(num_envs=2, route="oval", **RANDOMISED)
    venv.reset(seed=0)
    actions = action_schedule(20, 2)
    for a in actions[:5]:
        venv.step(a)
    clone = pickle.loads(pickle.dumps(venv)) if how == "pickle" else copy.deepcopy(venv)
    for a in actions[5:]:
        o1, r1, *_ = venv.step(a)
        o2, r2, *_ = clone.step(a)
        np.testing.assert_array_equal(o1, o2)
        np.testing.assert_array_equal(r1, r2)
