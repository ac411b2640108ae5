"""Training on random roads: every episode its own road, seeded, none of evaluation's."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import tyrewear_gym
from agents.config import ConfigError, TrainConfig
from agents.routes import (
    RANDOM_ROUTE,
    TRAINING_ROADS,
    TRAINING_ROUTE_SEED_OFFSET,
    concrete_route,
    training_roads,
    training_route,
)
from agents.vec_env import make_vec_env


def _roads(env: gym.Env, resets: int, seed: int | None = None) -> list[str]:
    names = []
    for k in range(resets):
        env.reset(seed=seed if k == 0 else None)
        names.append(env.unwrapped.batch.route(0).name)
    return names


def test_every_episode_drives_a_new_road_and_a_seed_repeats_them():
    env = gym.make(tyrewear_gym.ENV_ID, route=TRAINING_ROADS)
    first = _roads(env, 4, seed=7)
    assert len(set(first)) == 4
    assert _roads(env, 4, seed=7) == first
    assert _roads(env, 4, seed=8) != first


def test_training_roads_are_none_of_evaluations():
    # Evaluation drives random_route(seed + k) for command-line seeds; training draws its
    # seeds from 2^32 up.
    env = gym.make(tyrewear_gym.ENV_ID, route=training_roads(RANDOM_ROUTE))
    for name in _roads(env, 20, seed=0):
        assert int(name.removeprefix("random-")) >= TRAINING_ROUTE_SEED_OFFSET


def test_a_reset_that_names_a_route_drives_it_from_then_on():
    env = gym.make(tyrewear_gym.ENV_ID, route=TRAINING_ROADS)
    env.reset(seed=0, options={"route": "country"})
    assert _roads(env, 2) == ["country", "country"]


@pytest.mark.parametrize("kind", ["dummy", "batched"])
def test_the_cars_of_a_vector_env_drive_different_training_roads(kind):
    venv = make_vec_env(3, {"route": RANDOM_ROUTE}, kind=kind, seed=0)
    venv.reset()
    batches = ([e.unwrapped.batch for e in venv.envs] if kind == "dummy" else
               [venv.venv.batch] * 3)
    names = [b.route(i if kind == "batched" else 0).name for i, b in enumerate(batches)]
    assert len(set(names)) == 3
    assert all(int(n.removeprefix("random-")) >= TRAINING_ROUTE_SEED_OFFSET for n in names)


def test_random_roads_train_on_every_vec_env():
    for kind in ("batched", "dummy", "subproc"):
        assert TrainConfig(route=RANDOM_ROUTE, vec_env=kind).route == RANDOM_ROUTE


def test_a_teacher_is_refused_on_random_roads():
    with pytest.raises(ConfigError, match="one road"):
        TrainConfig(route=RANDOM_ROUTE, vec_env="dummy", residual=False, teacher="cruise")


def test_concrete_route_keeps_named_routes():
    assert concrete_route("country") == "country"
    assert training_roads("country") == "country"
    assert concrete_route(RANDOM_ROUTE).name == training_route(0).name
    assert np.isfinite(concrete_route(RANDOM_ROUTE).length)
