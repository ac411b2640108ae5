"""benchmarks/version_episodes.py: the driver steers as each version asks, and the table
counts what finished."""

from __future__ import annotations

import pytest

from tyrewear_gym.drivers import LaneTarget, PathFollower


@pytest.fixture(scope="module")
def bench(load_script):
    return load_script("version_episodes")


@pytest.mark.parametrize("env_id", ["TyreWear-v1", "TyreWear-v2"])
def test_cruise_finishes_an_episode_of_each_version_and_the_table_says_so(
        bench, monkeypatch, capsys, env_id):
    monkeypatch.setattr(bench, "SEEDS", (10_000,))
    bench.main(["--env-id", env_id])
    out = capsys.readouterr().out
    assert "finished 1 of 1" in out and " True " in out


def test_each_version_gets_the_steering_it_asks_for(bench):
    assert bench.version_steering("TyreWear-v0") == PathFollower()
    assert bench.version_steering("TyreWear-v1") == PathFollower(full_range_speed=6.0)
    assert bench.version_steering("TyreWear-v2") == LaneTarget()


def test_a_zoo_folder_without_a_model_is_refused(bench, tmp_path):
    with pytest.raises(FileNotFoundError):
        bench.zoo_policy(tmp_path, "TyreWear-v2")
