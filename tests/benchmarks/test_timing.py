"""benchmarks/_timing.py: runs timed in turns, round by round, and one run's seconds."""

from __future__ import annotations

import numpy as np
import pytest


@pytest.fixture(scope="module")
def timing(load_script):
    return load_script("_timing")


def test_each_round_times_every_run_once_in_turn(timing):
    calls = []

    def run(name):
        def timed():
            calls.append(name)
            return float(len(calls))
        return timed

    values = timing.in_turns({"a": run("a"), "b": run("b")}, rounds=3)
    assert calls == ["a", "b"] * 3
    np.testing.assert_array_equal(values["a"], [1.0, 3.0, 5.0])
    np.testing.assert_array_equal(values["b"], [2.0, 4.0, 6.0])


def test_seconds_times_the_call_with_its_arguments(timing):
    got = []
    assert timing.seconds(got.append, 7) >= 0.0
    assert got == [7]
