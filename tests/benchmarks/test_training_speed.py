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
    # The env's time is part of collecting, and its rate above the training's.
    assert 0.0 < out.env_s < out.collect_s < out.seconds
    assert out.env_rate > out.rate


def test_the_rows_train_on_the_newest_ids_batch_on_random_roads(bench, monkeypatch):
    seen = {}

    class Recording(bench.BatchedVecEnv):
        def __init__(self, n, **kwargs):
            seen.update(kwargs)
            super().__init__(n, **kwargs)

    monkeypatch.setattr(bench, "BatchedVecEnv", Recording)
    bench.training_rate(bench.Row("ppo", 2, {"n_steps": 8, "batch_size": 16, "n_epochs": 1},
                                  16), budget_s=0.0)
    assert seen["steering_keeps_lane"] is True and seen["reward"]["braking"] == 20.0
    assert seen["lane_change_speed"] > 0.0 and isinstance(seen["route"], RandomRoads)


def test_every_row_names_an_algorithm_the_script_builds(bench):
    assert {row.algo for row in bench.ROWS.values()} <= {"ppo", "sac"}
    assert all(row.chunk % row.cars == 0 for row in bench.ROWS.values())
