"""benchmarks/v1_episodes.py: the driver steers through v1's gain, and the table counts what
finished."""

from __future__ import annotations

import pytest


@pytest.fixture(scope="module")
def bench(load_script):
    return load_script("v1_episodes")


def test_cruise_finishes_a_v1_episode_and_the_table_says_so(bench, monkeypatch, capsys):
    monkeypatch.setattr(bench, "SEEDS", (10_000,))
    bench.main([])
    out = capsys.readouterr().out
    assert "finished 1 of 1" in out and " True " in out


def test_a_zoo_folder_without_a_model_is_refused(bench, tmp_path):
    with pytest.raises(FileNotFoundError):
        bench.zoo_policy(tmp_path)
