"""The threads a batched step runs on: how many (:func:`batch_threads`) and the runner that
shares a batch out among them part by part (:func:`run_parts`).

A kernel that releases the GIL and whose work on each car reads and writes only that car's
columns gives bit-identical results on any number of threads: the cars are independent, and
each part of the batch is stepped by one call on one thread.
"""

from __future__ import annotations

import collections
import os
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor

from .config import PARALLEL_MIN_CARS


def available_cores() -> int:
    """Cores this process may run on (its CPU affinity where the system reports it)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def batch_threads(n: int, threads: int | None) -> int:
    """Threads the step of a batch of ``n`` cars runs on: ``threads``, or for ``None`` one
    below :data:`~.config.PARALLEL_MIN_CARS` cars and every core from there; never more than
    there are cars."""
    if threads is None:
        threads = 1 if n < PARALLEL_MIN_CARS else available_cores()
    return max(min(threads, n), 1)


class _WorkerPool:
    """The worker threads of :func:`run_parts` (the calling thread runs parts itself), made on
    first use and shared by every batch of the process."""

    def __init__(self) -> None:
        self._executor: ThreadPoolExecutor | None = None
        self._workers = 0
        # The process that made the threads: a forked child (AsyncVectorEnv's workers)
        # inherits the executor but not its threads, and would wait on it for ever.
        self._pid = -1

    def executor(self, workers: int) -> ThreadPoolExecutor:
        """An executor of at least ``workers`` threads in this process."""
        pid = os.getpid()
        if self._executor is None or self._pid != pid or self._workers < workers:
            if self._executor is not None and self._pid == pid:
                self._executor.shutdown(wait=False)  # outgrown: its threads end when idle
            self._executor = ThreadPoolExecutor(max_workers=workers,
                                                thread_name_prefix="tyrewear-step")
            self._workers, self._pid = workers, pid
        return self._executor


_POOL = _WorkerPool()
#: Parts per thread that :func:`run_parts` cuts a batch into. The threads take the parts in
#: turn as each finishes one, so a thread whose cars happen to cost more (sliding, limiters
#: acting), or whose core is busier, does not keep the others waiting; a part costs one call
#: of the kernel, a few microseconds against the milliseconds of a part of a large batch.
PARTS_PER_THREAD: int = 4


def _take_parts(kernel: Callable[..., int], parts: collections.deque, args: tuple) -> int:
    """``kernel`` over the ``(lo, hi)`` parts this thread takes from ``parts`` (a deque's
    ``popleft`` is atomic: no part runs twice); the largest value it returned (-1 if this
    thread took none)."""
    result = -1
    while True:
        try:
            lo, hi = parts.popleft()
        except IndexError:
            return result
        result = max(result, kernel(lo, hi, *args))


def run_parts(kernel: Callable[..., int], n: int, threads: int, args: tuple) -> int:
    """``kernel(lo, hi, *args)`` over cars ``0`` to ``n - 1`` on ``threads`` threads, in
    contiguous parts; the largest value it returned (-1 where all went well).

    ``kernel`` must release the GIL, and each car's work must read and write only that car's
    columns: then any number of threads gives bit-identical results to one.
    """
    if threads == 1:
        return kernel(0, n, *args)
    executor = _POOL.executor(threads - 1)
    count = min(threads * PARTS_PER_THREAD, n)
    bounds = [n * k // count for k in range(count + 1)]
    parts = collections.deque(zip(bounds[:-1], bounds[1:]))
    helpers = [executor.submit(_take_parts, kernel, parts, args) for _ in range(threads - 1)]
    result = _take_parts(kernel, parts, args)
    for helper in helpers:
        result = max(result, helper.result())
    return result
