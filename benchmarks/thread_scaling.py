"""What a second thread gives the batched step, against what it gives plain compiled loops.

    python benchmarks/thread_scaling.py [--cars N] [--threads T] [--rounds K] [--route NAME]

Times, in turns within each of ``K`` rounds, one thread and ``T`` threads (default: every core)
of

* the batched step (``CarBatch.step`` of ``N`` cars, default 4096, under random actions);
* the derivation of every tyre's projected life for the info (``CarBatch.tyre_life``) at
  ``N`` cars and at four times as many: a kernel tens of times cheaper a car than the step, for
  which the threads' hand-over counts (it is why ``LIFE_PARALLEL_MIN_CARS`` lies between the
  two);
* a GIL-free compiled loop of ``exp``, ``log``, a square root and divisions over a small array
  per thread, which stays in the core's cache: the most a core's arithmetic can give;
* a GIL-free compiled loop that streams arrays far larger than the cache: what the memory
  shared by the cores gives.

and prints for each the median over the rounds of ``T`` threads' rate over one thread's (the
scaling: ``T`` at best), with its least and greatest round. A machine whose cores share their
arithmetic units (hyper-threads) or whose clock falls when both are busy limits the cache loop
as it limits the step; a step that scales less than the cache loop leaves something on the
table that the machine would give.
"""

from __future__ import annotations

import argparse
import collections
import math
import os
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402
from _timing import in_turns, seconds  # noqa: E402
from numba import njit  # noqa: E402

from tyrewear_gym.envs import TyreWearVectorEnv  # noqa: E402
from tyrewear_gym.envs.threads import available_cores  # noqa: E402

#: Elements of each thread's array of the cache loop (32 KiB), and its passes over it a run.
CACHE_ELEMENTS = 4096
CACHE_PASSES = 400
#: Elements of each thread's arrays of the streaming loop (2 x 32 MiB, beyond any cache), and
#: its passes over them a run.
STREAM_ELEMENTS = 4_000_000
STREAM_PASSES = 3
#: Steps of each timed run of the batched step.
STEPS = 10

#: One workload's scaling: the median, least and greatest over the rounds of ``threads``
#: threads' rate over one thread's.
Scaling = collections.namedtuple("Scaling", ["median", "low", "high"])  # noqa: PYI024


@njit(nogil=True, cache=True, error_model="numpy")
def cache_loop(a: np.ndarray, out: np.ndarray, passes: int) -> None:
    """Arithmetic on data in the cache: per element an ``exp``, a ``log``, a square root and
    two divisions, every element independent of the others."""
    for p in range(passes):
        shift = p * 1e-9
        for i in range(a.size):
            x = a[i] + shift
            out[i] = math.exp(0.08 * math.log(2.0 / x)) / (1.0 + 0.1 * math.sqrt(x))


@njit(nogil=True, cache=True, error_model="numpy")
def stream_loop(a: np.ndarray, out: np.ndarray, passes: int) -> None:
    """Passes over arrays far larger than the cache: little arithmetic, all memory."""
    for _ in range(passes):
        for i in range(a.size):
            out[i] = out[i] * 0.999 + a[i]


def _on_threads(work: Callable[[int], None], threads: int, pool: ThreadPoolExecutor) -> float:
    """Seconds for ``threads`` copies of ``work(k)`` at once (``k`` the copy's index)."""
    def together() -> None:
        futures = [pool.submit(work, k) for k in range(1, threads)]
        work(0)
        for f in futures:
            f.result()

    return seconds(together)


def scalings(work: dict[str, tuple[Callable[[], float], Callable[[], float]]],
             rounds: int) -> dict[str, Scaling]:
    """Each workload's :data:`Scaling` from its ``(one thread, many threads)`` timed runs (each
    call returns a rate): in each of ``rounds`` rounds every workload's two runs, in turn."""
    runs = {(name, t): run for name, pair in work.items() for t, run in zip((1, 2), pair)}
    rates = in_turns(runs, rounds)
    ratios = {name: rates[name, 2] / rates[name, 1] for name in work}
    return {name: Scaling(float(np.median(r)), float(r.min()), float(r.max()))
            for name, r in ratios.items()}


def loop_rates(threads: int, pool: ThreadPoolExecutor) -> dict[str, tuple[Callable[[], float],
                                                                       Callable[[], float]]]:
    """For each plain loop, a timed run on one thread and one on ``threads`` (each thread its
    own arrays, the same work per thread); each call returns the work done per second."""
    rng = np.random.default_rng(0)
    small = [rng.uniform(0.5, 1.5, CACHE_ELEMENTS) for _ in range(threads)]
    small_out = [np.empty(CACHE_ELEMENTS) for _ in range(threads)]
    big = [rng.uniform(0.0, 1.0, STREAM_ELEMENTS) for _ in range(threads)]
    big_out = [np.zeros(STREAM_ELEMENTS) for _ in range(threads)]
    cache_loop(small[0][:8], small_out[0][:8], 1)  # compiled (or loaded) before any timing
    for k in range(threads):
        stream_loop(big[k], big_out[k], 1)  # every page touched before any timing

    def cache(k: int) -> None:
        cache_loop(small[k], small_out[k], CACHE_PASSES)

    def stream(k: int) -> None:
        stream_loop(big[k], big_out[k], STREAM_PASSES)

    def rate(work: Callable[[int], None], t: int) -> Callable[[], float]:
        return lambda: t / _on_threads(work, t, pool)

    return {"cache loop (exp, log, sqrt, divisions)": (rate(cache, 1), rate(cache, threads)),
            "streaming loop (memory)": (rate(stream, 1), rate(stream, threads))}


def step_rates(n: int, threads: int, route: str,
               seed: int = 0) -> tuple[Callable[[], float], Callable[[], float]]:
    """A timed run of the batched step of ``n`` cars on one thread and one on ``threads``, from
    the same start under the same actions; each call returns car-steps per second."""
    rng = np.random.default_rng(seed)
    actions = rng.uniform(-1.0, 1.0, size=(STEPS, n, 2))
    envs = [TyreWearVectorEnv(num_envs=n, route=route, threads=t) for t in (1, threads)]

    def replay(env: TyreWearVectorEnv) -> None:
        for a in actions:
            env.batch.step(a)

    def run(env: TyreWearVectorEnv) -> float:
        env.reset(seed=seed)
        return STEPS * n / seconds(replay, env)

    for env in envs:
        run(env)  # warm-up: compiled code loaded, the threads started
    return (lambda: run(envs[0])), (lambda: run(envs[1]))


#: Derivations of the tyre life a timed run, at each size.
LIFE_REPEATS = 20


def life_rates(n: int, threads: int, route: str,
               seed: int = 0) -> tuple[Callable[[], float], Callable[[], float]]:
    """A timed run of the tyre life's derivation for ``n`` cars, a few steps into their drive,
    on one thread and one on ``threads``; each call returns cars per second."""
    env = TyreWearVectorEnv(num_envs=n, route=route, threads=1)
    env.reset(seed=seed)
    for a in np.random.default_rng(seed).uniform(-1.0, 1.0, size=(3, n, 2)):
        env.batch.step(a)

    def derive(t: int) -> None:
        for _ in range(LIFE_REPEATS):
            env.batch.tyre_life(threads=t)

    def run(t: int) -> float:
        return LIFE_REPEATS * n / seconds(derive, t)

    for t in (1, threads):
        run(t)  # warm-up
    return (lambda: run(1)), (lambda: run(threads))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cars", type=int, default=4096, help="cars of the batched step")
    parser.add_argument("--threads", type=int, default=None,
                        help="threads to compare with one (default: every core)")
    parser.add_argument("--rounds", type=int, default=7, help="rounds, each timing all in turn")
    parser.add_argument("--route", default="country", help="route of the cars")
    args = parser.parse_args()
    threads = available_cores() if args.threads is None else args.threads
    if args.cars < 1 or threads < 2 or args.rounds < 1:
        parser.error(f"--cars {args.cars}, --threads {threads} and --rounds {args.rounds}: "
                     "expected >= 1, >= 2 and >= 1 (one core only: there is nothing to scale)")

    with ThreadPoolExecutor(max_workers=threads - 1) as pool:
        work = {f"batched step, {args.cars} cars": step_rates(args.cars, threads, args.route)}
        for n in (args.cars, 4 * args.cars):
            work[f"tyre life (info), {n} cars"] = life_rates(n, threads, args.route)
        work.update(loop_rates(threads, pool))
        results = scalings(work, args.rounds)
    print(f"{threads} threads against one, {args.rounds} rounds, each timing every row in turn")
    print(f"{'workload':<42} {'scaling':>8} {'rounds from-to':>15}")
    for name, s in results.items():
        print(f"{name:<42} {s.median:>8.2f} {s.low:>7.2f}-{s.high:<6.2f}")
    print(f"scaling: {threads} threads' rate over one thread's, the median round; {threads} at "
          "best")


if __name__ == "__main__":
    main()
