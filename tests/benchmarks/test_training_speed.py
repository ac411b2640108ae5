"""benchmarks/training_speed.py: a row trains the steps it reports, splits its time between
collecting and updating, and runs on the newest ID's env on a road per car."""

from __future__ import annotations

import pytest

from tyrewear_gym.road import RandomRoads


@pytest.fixture(scope="module")
def bench(load_script):
    return load_script("training_speed")


def test_a_row_trains_whole_rollouts_and_splits_its_time(bench):
    row = bench.Row("ppo", 4, {"n_steps": 16, "batch_size": 64, "n_epochs": 1}, 64)
    out = bench.training_rate(row, budget_s=0.0)
    assert out.rate > 0.0 and out.collect_s > 0.0 and out.update_s > 0.0


def test_the_env_rate_is_of_the_newest_ids_batch_on_random_roads(bench, monkeypatch):
    seen = {}

    class Recording(bench.BatchedVecEnv):
        def __init__(self, n, **kwargs):
            seen.update(kwargs)
            super().__init__(n, **kwargs)

    monkeypatch.setattr(bench, "BatchedVecEnv", Recording)
    monkeypatch.setattr(bench, "ENV_CAR_STEPS", 40)
    assert bench.env_rate(2) > 0.0
    assert seen["steering_keeps_lane"] is True and seen["reward"]["braking"] == 20.0
    assert isinstance(seen["route"], RandomRoads)


def test_every_row_names_an_algorithm_the_script_builds(bench):
    assert {row.algo for row in bench.ROWS.values()} <= {"ppo", "sac"}
    assert all(row.chunk % row.cars == 0 for row in bench.ROWS.values())
