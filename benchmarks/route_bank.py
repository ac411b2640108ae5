"""Per-car random roads against one shared road: the route bank's cost in the batched step.

    python benchmarks/route_bank.py [--cars N] [--threads T] [--rounds K] [--steps S]
                                    [--env-ids ID ...]

On a route family every car reads its road from its own slot of the batch's route bank
(:class:`tyrewear_gym.envs.core.RouteBank`), where on a fixed route all read one table. This
script times :meth:`CarBatch.step` of ``--cars`` cars on ``route="random"`` (a road per car)
against the same cars on ``"country"`` and on one shared random road (``random_route(0)``, the
same kind of road for all), the same actions and steps, in turns (``benchmarks/_timing.py``),
and prints the best rate of each in car-steps per second and its ratio to the shared roads',
for each of ``--env-ids`` (default ``TyreWear-v0`` and the newest, ``TyreWear-v3``, whose
braking shaping reads 31 speed limits ahead of each car every step).
On 2 lightly loaded cores, 1024 cars on roads of their own ran at 0.76-0.89 of the shared
road's rate on ``TyreWear-v0`` and 0.76-0.83 on ``TyreWear-v3`` (two runs each; 0.72 on v3
before its braking envelope read the limits once a run of equal limits): memory traffic, each
car reading its own table where cars on one road share the cache lines they read (a one-route
list family, every car on a copy of the country road in its own slot, ran at 0.80 to 0.87 of
v0's rate; all slots pointed at one copy, 0.975), and in v3 the braking shaping's 31 speed
limits a step, each a line of the car's own table.
"""

from __future__ import annotations

import argparse
import sys
from functools import partial
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import numpy as np  # noqa: E402
from _timing import in_turns, seconds  # noqa: E402

import tyrewear_gym  # noqa: E402
from tyrewear_gym.envs import TyreWearVectorEnv  # noqa: E402
from tyrewear_gym.envs.versions import VERSIONS, version_kwargs  # noqa: E402
from tyrewear_gym.road import random_route  # noqa: E402

#: Pedal and steering ranges of the timed actions: moderate throttle and small steering, so
#: that the cars drive along their roads (as a policy does) rather than off them at once,
#: where the projection would time its far searches instead of its local ones.
PEDAL_RANGE: tuple[float, float] = (0.2, 0.6)
STEERING_RANGE: tuple[float, float] = (-0.02, 0.02)


def rates(routes: dict[str, object], n: int, threads: int, steps: int,
          rounds: int, env_id: str = tyrewear_gym.ENV_ID) -> dict[str, float]:
    """The best car-steps per second of ``CarBatch.step`` of ``env_id`` on each of ``routes``,
    in turns."""
    rng = np.random.default_rng(0)
    actions = np.stack((rng.uniform(*PEDAL_RANGE, (steps, n)),
                        rng.uniform(*STEERING_RANGE, (steps, n))), axis=-1)
    envs = {}
    for label, route in routes.items():
        env = TyreWearVectorEnv(num_envs=n, **version_kwargs(env_id, {"route": route}),
                                threads=threads)
        env.reset(seed=0)
        for a in actions[:2]:  # warm-up: compiled code loaded
            env.batch.step(a)
        envs[label] = env

    def replay(env: TyreWearVectorEnv) -> None:
        for a in actions:
            env.batch.step(a)

    def rate(env: TyreWearVectorEnv) -> float:
        env.reset(seed=0)  # the same roads and start every round
        return steps * n / seconds(replay, env)

    timed = in_turns({label: partial(rate, env) for label, env in envs.items()}, rounds)
    return {label: float(r.max()) for label, r in timed.items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cars", type=int, default=1024, help="cars in each batch")
    parser.add_argument("--threads", type=int, default=1, help="threads of the batched step")
    parser.add_argument("--rounds", type=int, default=7, help="timed rounds; the best counts")
    parser.add_argument("--steps", type=int, default=50, help="steps of a timed round")
    parser.add_argument("--env-ids", nargs="+", choices=list(VERSIONS),
                        default=[tyrewear_gym.ENV_ID, tyrewear_gym.LATEST_ENV_ID])
    args = parser.parse_args()
    for flag in ("cars", "threads", "rounds", "steps"):
        if getattr(args, flag) < 1:
            parser.error(f"--{flag} {getattr(args, flag)}: expected >= 1")
    routes = {"country (shared)": "country", "random-0 (shared)": random_route(0),
              "random (a road a car)": "random"}
    print(f"CarBatch.step, {args.cars} cars, {args.threads} thread(s), best of {args.rounds} "
          f"rounds of {args.steps} steps")
    print(f"{'env':>12} {'route':>24} {'car-steps/s':>14} {'ratio':>7}")
    for env_id in args.env_ids:
        best = rates(routes, args.cars, args.threads, args.steps, args.rounds, env_id)
        base = best["country (shared)"]
        for label, r in best.items():
            print(f"{env_id:>12} {label:>24} {r:>14,.0f} {r / base:>7.3f}")


if __name__ == "__main__":
    main()
