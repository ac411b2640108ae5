"""Timing shared by the benchmark scripts: one run's seconds, and runs timed in turns.

On a shared machine whose speed drifts by tens of percent within a minute, two measurements
compare only when they are taken at the same moments: every script here times what it compares
in turns, round by round (:func:`in_turns`), rather than all of one and then all of the other.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping

import numpy as np


def seconds(run: Callable[..., object], *args: object) -> float:
    """Seconds ``run(*args)`` takes."""
    start = time.perf_counter()
    run(*args)
    return time.perf_counter() - start


def in_turns(runs: Mapping[str, Callable[[], float]], rounds: int) -> dict[str, np.ndarray]:
    """What each of ``runs`` returns (a time or a rate) in each of ``rounds`` rounds; a round
    calls every run once, in turn, in the mapping's order."""
    values = {name: np.empty(rounds) for name in runs}
    for k in range(rounds):
        for name, run in runs.items():
            values[name][k] = run()
    return values
