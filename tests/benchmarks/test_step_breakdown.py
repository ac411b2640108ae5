"""benchmarks/step_breakdown.py: the parts are timed in turns, round by round."""

from __future__ import annotations

import numpy as np
import pytest


@pytest.fixture(scope="module")
def bench(load_script):
    return load_script("step_breakdown")


def test_each_round_times_every_run_once_in_turn(bench):
    calls = []

    def run(name):
        def timed():
            calls.append(name)
            return float(len(calls))
        return timed

    seconds = bench.timed_in_turns({"a": run("a"), "b": run("b")}, repeats=3)
    assert calls == ["a", "b"] * 3
    np.testing.assert_array_equal(seconds["a"], [1.0, 3.0, 5.0])
    np.testing.assert_array_equal(seconds["b"], [2.0, 4.0, 6.0])


def test_a_run_on_a_copy_leaves_the_kept_state_alone(bench):
    runs = bench._Runs(8, "straight")
    kept = [b.copy() for b in runs.kept.buffers.per_car()]
    seconds = runs.on_a_copy(runs.env_steps)()
    assert seconds > 0.0
    for before, after in zip(kept, runs.kept.buffers.per_car()):
        np.testing.assert_array_equal(before, after)
