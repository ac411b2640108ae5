"""Steps per second of the environments, against CartPole-v1 in the same process.

    python benchmarks/env_throughput.py [--steps N] [--route NAME]

Prints, for random actions on the default route: ``TyreWearEnv`` through ``gymnasium.make``
(the way users make it, with Gymnasium's checker and order wrappers), ``TyreWearVectorEnv`` at
1, 64, 1024 and 4096 cars (car-steps per second, on one core), and at 4096 cars with twice
the vehicle substeps, Gymnasium's ``CartPole-v1`` as the baseline, each as a ratio to CartPole, and
the memory per car of the batched state.
"""

from __future__ import annotations

import argparse
import os
import time

# One core, as the goals are stated: numba and numpy's BLAS must not spread out.
os.environ.setdefault("NUMBA_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402

import tyrewear_gym  # noqa: E402, F401  (registers TyreWear-v0)
from tyrewear_gym.envs import TyreWearVectorEnv  # noqa: E402

VECTOR_SIZES = (1, 64, 1024, 4096)
#: Car-steps of each vector-env measurement (at least a few steps of the batch).
VECTOR_CAR_STEPS = 200_000
#: The substeps of the comparison row (the default, EnvConfig.n_substeps, is 5).
MORE_SUBSTEPS = 10


def single_env_rate(env_id: str, steps: int, seed: int = 0, **kwargs: object) -> float:
    """Steps per second of one environment under uniformly random actions (resets included)."""
    env = gym.make(env_id, **kwargs)
    env.reset(seed=seed)
    env.action_space.seed(seed)
    actions = [env.action_space.sample() for _ in range(steps)]
    for a in actions[:100]:  # warm-up: compiled code loaded, caches hot
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            env.reset()
    start = time.perf_counter()
    for a in actions:
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            env.reset()
    rate = steps / (time.perf_counter() - start)
    env.close()
    return rate


def vector_env_rate(n: int, route: str, seed: int = 0,
                    n_substeps: int | None = None) -> tuple[float, float]:
    """Car-steps per second of the batched env at ``n`` cars, and bytes of state per car."""
    kwargs = {} if n_substeps is None else {"n_substeps": n_substeps}
    env = TyreWearVectorEnv(num_envs=n, route=route, **kwargs)
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    steps = max(VECTOR_CAR_STEPS // n, 5)
    actions = rng.uniform(-1, 1, size=(steps + 2, n, 2)).astype(np.float32)
    env.step(actions[0])
    env.step(actions[1])
    start = time.perf_counter()
    for a in actions[2:]:
        env.step(a)
    rate = steps * n / (time.perf_counter() - start)
    b = env.batch
    state_bytes = (sum(x.nbytes for x in b.state.buffers) + b.outputs.buffer.nbytes
                   + b._cars.nbytes + b._flags.nbytes + b._tyre_rows.nbytes + b.hint.nbytes
                   + b.obs.nbytes + b.terms.nbytes)
    return rate, state_bytes / n


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20_000, help="steps per single-env run")
    parser.add_argument("--route", default="country", help="route of TyreWearEnv")
    args = parser.parse_args()

    cartpole = single_env_rate("CartPole-v1", args.steps)
    rows = [("CartPole-v1 (baseline)", cartpole, "steps/s")]
    rows.append((f"TyreWearEnv ({args.route})",
                 single_env_rate("TyreWear-v0", args.steps, route=args.route), "steps/s"))
    memory = {}
    for n in VECTOR_SIZES:
        rate, per_car = vector_env_rate(n, args.route)
        memory[n] = per_car
        rows.append((f"TyreWearVectorEnv x {n}", rate, "car-steps/s"))
    # The vehicle's substeps set the cost of a car-step; twice as many, for comparison.
    n = VECTOR_SIZES[-1]
    rows.append((f"  x {n}, n_substeps={MORE_SUBSTEPS}",
                 vector_env_rate(n, args.route, n_substeps=MORE_SUBSTEPS)[0], "car-steps/s"))
    print(f"{'environment':<28} {'rate':>12}  {'unit':<12} {'ratio to CartPole':>18}")
    for name, rate, unit in rows:
        print(f"{name:<28} {rate:>12,.0f}  {unit:<12} {rate / cartpole:>18.3f}")
    print(f"memory per car (batched state, 4096 cars): {memory[VECTOR_SIZES[-1]] / 1024:.2f} KiB")


if __name__ == "__main__":
    main()
