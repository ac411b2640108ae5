"""The threads a batched step runs on (envs/threads.py): every part shared out once, the default
count by batch size, and one pool of workers that grows when more threads are asked."""

from __future__ import annotations

from tyrewear_gym.envs import TyreWearEnv, threads
from tyrewear_gym.envs.config import PARALLEL_MIN_CARS


def test_the_threads_share_out_every_part_once():
    calls = []

    def record(lo, hi, *args):
        calls.append((lo, hi, args))
        return 7 if lo == 11 else -1

    assert threads.run_parts(record, 45, 2, ("x",)) == 7  # the largest value returned
    assert sorted(calls) == [(0, 5, ("x",)), (5, 11, ("x",)), (11, 16, ("x",)),
                             (16, 22, ("x",)), (22, 28, ("x",)), (28, 33, ("x",)),
                             (33, 39, ("x",)), (39, 45, ("x",))]
    calls.clear()
    assert threads.run_parts(record, 3, 2, ()) == -1  # never an empty part
    assert sorted(calls) == [(0, 1, ()), (1, 2, ()), (2, 3, ())]
    calls.clear()
    threads.run_parts(record, 45, 1, ())  # one thread: one call over every car
    assert calls == [(0, 45, ())]


def test_threads_default_by_batch_size():
    assert threads.batch_threads(1, None) == 1
    assert threads.batch_threads(PARALLEL_MIN_CARS - 1, None) == 1
    assert threads.batch_threads(PARALLEL_MIN_CARS, None) == threads.available_cores()
    assert threads.batch_threads(3, 8) == 3  # never more threads than cars
    assert threads.batch_threads(100, 2) == 2
    # The single env is a batch of one: always the calling thread.
    assert TyreWearEnv(route="straight", threads=4)._batch.threads == 1


def test_the_worker_pool_is_reused_and_grows_when_more_threads_are_asked():
    pool = threads._WorkerPool()
    one = pool.executor(1)
    assert pool.executor(1) is one
    three = pool.executor(3)
    assert three is not one
    assert pool.executor(2) is three  # enough workers already
    three.shutdown()
