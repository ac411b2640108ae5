"""The batched SB3 adapter against DummyVecEnv over single environments, step by step."""

from __future__ import annotations

import numpy as np
import pytest

from agents.vec_env import BatchedVecEnv, EpisodeMetrics, make_vec_env

# Randomised cars and air, so that the seeds matter; a short time limit and random steering so
# that episodes end both ways (off the road, time limit) within the test; no verge, so that
# leaving the road ends the episode at once.
ENV_KWARGS = {"route": "straight", "time_limit": 3.0, "air_temperature": (280.0, 310.0),
              "verge_width": 0.0,
              "randomisation": {"payload": (0.0, 300.0), "road_friction": (0.8, 1.0)}}
N_ENVS, SEED, STEPS = 4, 7, 120


def _actions(rng: np.random.Generator) -> np.ndarray:
    a = rng.uniform(-1.0, 1.0, size=(N_ENVS, 2))
    a[:, 0] = np.abs(a[:, 0])  # mostly driving, so some cars go fast enough to leave the road
    return a.astype(np.float32)


def test_batched_matches_dummy_vec_env():
    batched = make_vec_env(N_ENVS, ENV_KWARGS, kind="batched", seed=SEED)
    dummy = make_vec_env(N_ENVS, ENV_KWARGS, kind="dummy", seed=SEED)
    np.testing.assert_array_equal(batched.reset(), dummy.reset())
    rng = np.random.default_rng(0)
    ends = {"terminated": 0, "truncated": 0}
    for _ in range(STEPS):
        a = _actions(rng)
        ob, rb, db, ib = batched.step(a)
        od, rd, dd, id_ = dummy.step(a)
        np.testing.assert_array_equal(ob, od)
        np.testing.assert_allclose(rb, rd, rtol=1e-6)
        np.testing.assert_array_equal(db, dd)
        for i in np.flatnonzero(dd):
            np.testing.assert_array_equal(ib[i]["terminal_observation"],
                                          id_[i]["terminal_observation"])
            assert ib[i]["TimeLimit.truncated"] == id_[i]["TimeLimit.truncated"]
            assert ib[i]["episode"]["l"] == id_[i]["episode"]["l"]
            assert ib[i]["episode"]["r"] == pytest.approx(id_[i]["episode"]["r"], rel=1e-5)
            mb, md = ib[i]["tyre_metrics"], id_[i]["tyre_metrics"]
            assert isinstance(mb, EpisodeMetrics)
            assert mb.wear_mm3_per_km == pytest.approx(md.wear_mm3_per_km, rel=1e-9)
            assert mb.max_temperature == pytest.approx(md.max_temperature, rel=1e-9)
            ends["truncated" if id_[i]["TimeLimit.truncated"] else "terminated"] += 1
    assert ends["terminated"] > 0 and ends["truncated"] > 0, ends
    batched.close()
    dummy.close()


def test_seeds_give_different_cars():
    env = BatchedVecEnv(2, **ENV_KWARGS)
    env.seed(3)
    env.reset()
    masses = env.batch.cars.mass.copy()
    assert masses[0] != masses[1]


def test_unknown_kind_is_refused():
    with pytest.raises(ValueError, match="vec_env"):
        make_vec_env(1, {}, kind="threads")
