"""Steps per second of the environments, against CartPole-v1 in the same process.

    python benchmarks/env_throughput.py [--steps N] [--route NAME] [--repeats K] [--single-only]

Prints, for random actions on the default route: ``TyreWearEnv`` through ``gymnasium.make``
(the way users make it, with Gymnasium's checker and order wrappers; timed in turn with
CartPole, run for run, so that both see the machine's load alike), Gymnasium's
``SyncVectorEnv`` of :data:`SYNC_ENVS` such envs each wrapped in ``RecordEpisodeStatistics``
(env-steps per second: the cost of the single step and of merging its ``info``),
``TyreWearVectorEnv`` at 1, 64, 1024 and 4096 cars on one thread (car-steps per second), at
256, 1024 and 4096 cars on every core (``threads=``, the crossover of ``threads=None``'s
default), at 4096 cars with twice the vehicle substeps and with the thesis' tyre
(``TyreParams.thesis()``: lumped temperature, Archard wear, the cost of the physics before the
real-world model), Gymnasium's ``CartPole-v1`` as the baseline, each as a ratio to CartPole,
and the memory per car of the batched state.

Every row is timed in turns with CartPole (CartPole, the row, CartPole, ...; ``--repeats`` runs
of the row), and its ratio is the median over its runs of each run's rate over the CartPole
runs either side of it (:func:`paired_rates`). The table prints the best run of each too. On
a shared machine whose speed drifts by tens of percent within a minute, a ratio to one
CartPole rate measured at the start, or of two best runs taken at different moments, would
measure the drift as well.
"""

from __future__ import annotations

import argparse
import collections
import os
from collections.abc import Callable

# numpy's BLAS must not spread out; the batched step's threads are chosen row by row.
os.environ.setdefault("OMP_NUM_THREADS", "1")

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402
from _timing import seconds  # noqa: E402

import tyrewear_gym  # noqa: E402, F401  (registers TyreWear-v0)
from tyrewear_gym.envs import TyreWearVectorEnv  # noqa: E402
from tyrewear_gym.envs.threads import available_cores  # noqa: E402
from tyrewear_gym.physics import TyreParams  # noqa: E402

VECTOR_SIZES = (1, 64, 1024, 4096)
#: Batch sizes measured on every core too (around ``PARALLEL_MIN_CARS``, and the largest).
THREADED_SIZES = (256, 1024, 4096)
#: Sub-environments of the SyncVectorEnv row.
SYNC_ENVS = 8
#: Car-steps of each vector-env measurement (at least a few steps of the batch).
VECTOR_CAR_STEPS = 200_000
#: The substeps of the comparison row (the default is EnvConfig.n_substeps).
MORE_SUBSTEPS = 10


def _single_env_run(env_id: str, steps: int, seed: int = 0,
                    **kwargs: object) -> tuple[Callable[[], float], gym.Env]:
    """A timed run of ``steps`` uniformly random actions (resets included) of a fresh
    ``gymnasium.make(env_id)``, warmed up; each call returns its steps per second."""
    env = gym.make(env_id, **kwargs)
    env.reset(seed=seed)
    env.action_space.seed(seed)
    actions = [env.action_space.sample() for _ in range(steps)]

    def run(batch: list) -> None:
        for a in batch:
            _, _, term, trunc, _ = env.step(a)
            if term or trunc:
                env.reset()

    run(actions[:100])  # warm-up: compiled code loaded, caches hot
    return (lambda: steps / seconds(run, actions)), env


#: A row's rates and its ratio to CartPole (or to another baseline): ``cartpole`` and ``rate``
#: the best of their runs; ``ratio`` the median over the row's runs of each run's rate over the
#: mean of the two baseline runs either side of it, ``low`` and ``high`` the least and greatest
#: of those ratios.
PairedRates = collections.namedtuple(  # noqa: PYI024
    "PairedRates", ["cartpole", "rate", "ratio", "low", "high"])


def paired_rates(baseline: Callable[[], float], timed: Callable[[], float],
                 repeats: int) -> PairedRates:
    """``repeats`` runs of ``timed``, each between two runs of ``baseline`` (CartPole, the row,
    CartPole, the row, ..., CartPole; each call returns its rate).

    On a machine whose other load comes and goes, a run and the baseline runs either side of
    it see the same moments, so their ratio measures the environments rather than when each
    was timed; the median of those ratios lets no single disturbed run decide. The best of
    either's runs (timeit's convention) would pair moments apart.
    """
    carts = [baseline()]
    rates = []
    for _ in range(repeats):
        rates.append(timed())
        carts.append(baseline())
    ratios = [rate / (0.5 * (carts[k] + carts[k + 1])) for k, rate in enumerate(rates)]
    return PairedRates(max(carts), max(rates), float(np.median(ratios)), min(ratios),
                       max(ratios))


def sync_vector_run(route: str, steps: int, seed: int = 0) -> tuple[Callable[[], float], gym.Env]:
    """A timed run of Gymnasium's SyncVectorEnv of :data:`SYNC_ENVS` TyreWearEnvs
    (``gymnasium.make``, ``RecordEpisodeStatistics``), warmed up; each call returns its
    env-steps per second."""
    env = gym.vector.SyncVectorEnv([
        lambda: gym.wrappers.RecordEpisodeStatistics(gym.make("TyreWear-v0", route=route))
        for _ in range(SYNC_ENVS)])
    env.reset(seed=seed)
    env.action_space.seed(seed)
    actions = [env.action_space.sample() for _ in range(max(steps // SYNC_ENVS, 5))]

    def run(batch: list) -> None:
        for a in batch:
            env.step(a)  # autoreset: the next step resets the cars that ended

    run(actions[:20])  # warm-up
    return (lambda: len(actions) * SYNC_ENVS / seconds(run, actions)), env


def vector_env_run(n: int, route: str, seed: int = 0, n_substeps: int | None = None,
                   tyre: TyreParams | None = None,
                   threads: int = 1) -> tuple[Callable[[], float], TyreWearVectorEnv]:
    """A timed run of the batched env at ``n`` cars on ``threads`` threads, warmed up; each
    call returns its car-steps per second."""
    kwargs: dict[str, object] = {"threads": threads}
    if n_substeps is not None:
        kwargs["n_substeps"] = n_substeps
    if tyre is not None:
        kwargs["tyre"] = tyre
    env = TyreWearVectorEnv(num_envs=n, route=route, **kwargs)
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    steps = max(VECTOR_CAR_STEPS // n, 5)

    def run(batch: np.ndarray) -> None:
        for a in batch:
            env.step(a)

    run(rng.uniform(-1, 1, size=(2, n, 2)).astype(np.float32))  # warm-up
    actions = rng.uniform(-1, 1, size=(steps, n, 2)).astype(np.float32)
    return (lambda: steps * n / seconds(run, actions)), env


def state_bytes_per_car(env: TyreWearVectorEnv) -> float:
    """Bytes of the batched state per car."""
    return sum(x.nbytes for x in env.batch.buffers.per_car()) / env.num_envs


def _print_rows(rows: list[tuple[str, str, PairedRates]]) -> None:
    print(f"{'environment':<30} {'rate':>12}  {'unit':<12} {'CartPole beside it':>19} "
          f"{'ratio to CartPole':>18} {'runs from-to':>13}")
    for name, unit, paired in rows:
        print(f"{name:<30} {paired.rate:>12,.0f}  {unit:<12} {paired.cartpole:>19,.0f} "
              f"{paired.ratio:>18.3f} {paired.low:>6.2f}-{paired.high:<6.2f}")
    print("rates: the best run of each; ratio: the median of each run's rate over the "
          "CartPole runs either side of it; runs: the least and greatest of those ratios")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20_000, help="steps per single-env run")
    parser.add_argument("--route", default="country", help="route of TyreWearEnv")
    parser.add_argument("--repeats", type=int, default=5,
                        help="timed runs of each row, each between two CartPole runs (the rates "
                             "printed are the best runs, the ratio the median run's)")
    parser.add_argument("--single-only", action="store_true",
                        help="only the single env's row against CartPole (a quick check)")
    args = parser.parse_args()
    if args.steps < 1 or args.repeats < 1:
        parser.error(f"--steps {args.steps} and --repeats {args.repeats}: expected >= 1")
    repeats = args.repeats

    cart, cart_env = _single_env_run("CartPole-v1", args.steps)
    rows: list[tuple[str, str, PairedRates]] = []

    def row(name: str, unit: str, run: tuple[Callable[[], float], gym.Env | gym.vector.VectorEnv]
            ) -> float:
        timed, env = run
        paired = paired_rates(cart, timed, repeats)
        rows.append((name, unit, paired))
        env.close()
        return paired.rate

    row("TyreWearEnv (" + args.route + ")", "steps/s",
        _single_env_run("TyreWear-v0", args.steps, route=args.route))
    if args.single_only:
        _print_rows(rows)
        return
    row(f"SyncVectorEnv x {SYNC_ENVS} (wrapped)", "env-steps/s",
        sync_vector_run(args.route, args.steps))
    memory = {}
    for n in VECTOR_SIZES:
        timed, env = vector_env_run(n, args.route)
        memory[n] = state_bytes_per_car(env)
        row(f"TyreWearVectorEnv x {n}", "car-steps/s", (timed, env))
    cores = available_cores()
    for n in THREADED_SIZES:
        row(f"  x {n}, threads={cores}", "car-steps/s",
            vector_env_run(n, args.route, threads=cores))
    # The vehicle's substeps set the cost of a car-step; twice as many, for comparison.
    n = VECTOR_SIZES[-1]
    row(f"  x {n}, n_substeps={MORE_SUBSTEPS}", "car-steps/s",
        vector_env_run(n, args.route, n_substeps=MORE_SUBSTEPS))
    row(f"  x {n}, TyreParams.thesis()", "car-steps/s",
        vector_env_run(n, args.route, tyre=TyreParams.thesis()))
    cart_env.close()
    # The two tyres against each other, each thesis run between two default runs.
    (default, default_env), (thesis, thesis_env) = (
        vector_env_run(n, args.route), vector_env_run(n, args.route, tyre=TyreParams.thesis()))
    cost = paired_rates(default, thesis, repeats)
    default_env.close()
    thesis_env.close()
    _print_rows(rows)
    print(f"memory per car (batched state, 4096 cars): {memory[VECTOR_SIZES[-1]] / 1024:.2f} KiB")
    print(f"cost of the default tyre's physics over the thesis' at {n} cars: "
          f"{cost.ratio - 1:+.1%} per car-step (the median of {repeats} thesis runs, each "
          f"between two default runs; {cost.low - 1:+.1%} to {cost.high - 1:+.1%})")
    print("where a car-step's time goes: python benchmarks/step_breakdown.py")


if __name__ == "__main__":
    main()
