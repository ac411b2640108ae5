"""benchmarks/step_breakdown.py: each timed run starts from a copy of the kept state."""

from __future__ import annotations

import numpy as np
import pytest


@pytest.fixture(scope="module")
def bench(load_script):
    return load_script("step_breakdown")


def test_a_run_on_a_copy_leaves_the_kept_state_alone(bench):
    runs = bench._Runs(8, "straight")
    kept = [b.copy() for b in runs.kept.buffers.per_car()]
    seconds = runs.on_a_copy(runs.env_steps)()
    assert seconds > 0.0
    for before, after in zip(kept, runs.kept.buffers.per_car()):
        np.testing.assert_array_equal(before, after)
