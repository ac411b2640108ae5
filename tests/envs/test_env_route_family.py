"""Route families in the environments: a road for every car, drawn at each of its resets."""

from __future__ import annotations

import pickle

import gymnasium as gym
import numba
import numpy as np
import pytest
from env_helpers import OFF_ROAD_AND_ON, drive_alongside, drive_car_0_off_road

from tyrewear_gym.envs import TyreWearEnv, TyreWearVectorEnv, core, make_config
from tyrewear_gym.road import RandomRoads, get_route, resolve_roads

N = 4
#: Short random roads and a short time limit: many episodes, each on a road of its own.
SHORT = RandomRoads(length=250.0)


def _actions(steps: int, n: int) -> np.ndarray:
    """Moderate throttle and small random steering, car 1 steering off the road."""
    rng = np.random.default_rng(1)
    a = np.stack((rng.uniform(0.2, 0.7, (steps, n)), rng.uniform(-0.1, 0.1, (steps, n))),
                 axis=-1).astype(np.float32)
    a[:, 1] = (0.6, 0.35)
    return a


def _road_key(family, seed: int) -> int:
    """The key a car seeded ``seed`` draws at its first reset (its generator's first draw)."""
    return family.key(np.random.default_rng(seed))


@pytest.mark.parametrize("env_id, kwargs", [
    ("TyreWear-v0", dict(route=SHORT, time_limit=4.0,
                         randomisation={"payload": (0.0, 300.0), "road_friction": (0.7, 1.0)})),
    ("TyreWear-v1", dict(route="random", time_limit=3.0)),
    ("TyreWear-v2", dict(route="random", time_limit=3.0)),
    ("TyreWear-v0", dict(route=["straight", "oval", "city"], time_limit=3.0,
                         action_mode="slip")),
], ids=["family", "random-v1", "random-v2", "list"])
def test_vector_env_on_a_family_equals_single_envs_including_autoreset(env_id, kwargs):
    venv = gym.make_vec(env_id, num_envs=N, vectorization_mode="vector_entry_point", **kwargs)
    singles = [gym.make(env_id, **kwargs).unwrapped for _ in range(N)]
    roads = set()

    def same_road(k: int, i: int, single: TyreWearEnv) -> None:
        assert venv.unwrapped.batch.route(i) == single.batch.route(0), (k, i)
        roads.add(single.batch.route(0).name)

    drive_alongside(venv, singles, _actions(120, N), 11, same_road)
    # Random roads: the autoresets drew roads beyond the first N; a list: all of its routes.
    assert len(roads) > N if isinstance(venv.unwrapped.config.route, RandomRoads) \
        else len(roads) == 3


def test_each_car_draws_its_own_road_from_its_own_generator():
    venv = TyreWearVectorEnv(num_envs=N, route=SHORT)
    venv.reset(seed=5)
    batch = venv.batch
    keys = [_road_key(SHORT, 5 + i) for i in range(N)]
    assert [batch.route(i) for i in range(N)] == [SHORT.route(k) for k in keys]
    assert len({batch.route(i).name for i in range(N)}) == N
    assert len(batch.buffers.route_slots) == N
    np.testing.assert_array_equal(batch.finish_distance,
                                  [batch.route(i).length for i in range(N)])
    # Each car's start is its own road's.
    for i in range(N):
        x, y, heading = batch.route(i).pose_at(0.0)
        assert (batch.state.x[i], batch.state.y[i], batch.state.yaw[i]) == (x, y, heading)


def test_a_car_on_a_family_reads_its_own_road_in_the_step():
    # Every car on its own slot's table: a car's step equals a batch of one on its road.
    venv = TyreWearVectorEnv(num_envs=N, route=SHORT, randomisation={})
    venv.reset(seed=0)
    batch = venv.batch
    for i in range(N):
        ra = core.slot_route.py_func(batch.buffers.route_bank, batch.buffers.route_slots, i)
        road = batch.route(i).arrays
        np.testing.assert_array_equal(ra.table, road.table)
        assert ra[1:] == road[1:]


def test_an_autoreset_draws_a_new_road_for_that_car_only():
    venv = TyreWearVectorEnv(num_envs=2, route=SHORT, time_limit=20.0)
    venv.reset(seed=0)
    before = [venv.batch.route(i) for i in range(2)]
    drive_car_0_off_road(venv)
    venv.step(OFF_ROAD_AND_ON)  # next-step autoreset of car 0
    assert venv.batch.route(1) == before[1]
    assert venv.batch.route(0) != before[0]
    rng = np.random.default_rng(0)
    rng.integers(SHORT.seeds)  # its first road's draw, then the first reset's randomisation
    rng.random(venv.batch._draws.count)
    assert venv.batch.route(0) == SHORT.draw(rng)


def test_a_reset_of_some_cars_redraws_their_roads_only():
    venv = TyreWearVectorEnv(num_envs=3, route=SHORT, autoreset_mode="disabled")
    venv.reset(seed=0)
    before = [venv.batch.route(i) for i in range(3)]
    venv.reset(options={"reset_mask": np.array([False, True, False])})
    after = [venv.batch.route(i) for i in range(3)]
    assert after[0] == before[0] and after[2] == before[2] and after[1] != before[1]


def test_a_single_env_on_random_roads_changes_road_every_reset():
    env = TyreWearEnv(route="random")
    names = []
    for k in range(3):
        env.reset(seed=3 if k == 0 else None)
        names.append(env.batch.route(0).name)
    assert len(set(names)) == 3
    env.reset(seed=3)
    assert env.batch.route(0).name == names[0]
    key = _road_key(RandomRoads(), 3)
    assert names[0] == f"random-{key}"


def test_reset_options_still_name_a_fixed_route():
    venv = TyreWearVectorEnv(num_envs=2, route="random")
    venv.reset(seed=0, options={"route": "straight"})
    assert venv.batch.route(0) == venv.batch.route(1) == get_route("straight")
    assert len(venv.batch.buffers.route_slots) == 1
    env = TyreWearEnv(route="country")
    env.reset(seed=0, options={"route": SHORT})
    assert env.batch.route(0).length == pytest.approx(SHORT.length)


def test_a_longer_road_grows_the_bank_and_moves_the_others():
    # The straight's table is smaller than the country road's: drawing the country road after
    # it grows every slot's room, and the cars already on their roads stay on them.
    family = resolve_roads(("straight", "country"))
    batch = core.CarBatch(3, make_config(family))
    rngs = [np.random.default_rng(s) for s in range(3)]
    batch.reset(np.arange(3), rngs)
    for _ in range(20):
        batch.reset(np.array([0]), rngs)
        b = batch.buffers
        for i in range(3):
            ra = core.slot_route.py_func(b.route_bank, b.route_slots, i)
            np.testing.assert_array_equal(ra.table, batch.route(i).arrays.table)
    assert batch._routes.room == get_route("country").arrays.table.size
    batch.step(np.tile([0.3, 0.0], (3, 1)))


def test_a_fixed_route_has_one_slot_every_car_shares():
    batch = core.CarBatch(5, make_config("oval", laps=2))
    assert batch.buffers.route_slots.shape == (1, len(core.SLOT_FIELDS))
    assert batch.buffers.route_bank.size == get_route("oval").arrays.table.size
    np.testing.assert_array_equal(batch.finish_distance, 2 * get_route("oval").length)
    assert all(batch.route(i) is get_route("oval") for i in range(5))


@pytest.mark.parametrize("route", ["straight", SHORT], ids=["fixed", "family"])
def test_a_pickled_batch_on_a_family_continues_and_keeps_its_types(route):
    env = TyreWearVectorEnv(num_envs=3, route=route, time_limit=3.0)
    env.reset(seed=2)
    a = _actions(60, 3)
    for k in range(10):
        env.step(a[k])
    copy = pickle.loads(pickle.dumps(env))
    for name, x, y in zip(env.batch.buffers._fields, env.batch.buffers, copy.batch.buffers,
                          strict=True):
        assert numba.typeof(x) == numba.typeof(y), name
    assert [copy.batch.route(i) for i in range(3)] == [env.batch.route(i) for i in range(3)]
    for k in range(10, 60):  # autoresets included: the copy's generators go on alike
        ours, theirs = env.step(a[k]), copy.step(a[k])
        np.testing.assert_array_equal(ours[0], theirs[0])
        np.testing.assert_array_equal(ours[1], theirs[1])
    assert [copy.batch.route(i) for i in range(3)] == [env.batch.route(i) for i in range(3)]


def test_bad_route_arguments_name_the_value():
    with pytest.raises(ValueError, match="expected at least one route"):
        TyreWearVectorEnv(num_envs=2, route=[])
    with pytest.raises(ValueError, match=r"route\[1\]: route 'nowhere'"):
        TyreWearEnv(route=["country", "nowhere"])
    with pytest.raises(TypeError, match="route family"):
        TyreWearEnv(route=3.5)
