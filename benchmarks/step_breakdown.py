"""Where the batched environment's time goes: the vehicle's substeps against everything else.

    python benchmarks/step_breakdown.py [--cars N] [--route NAME] [--repeats K] [--single-steps M]

Drives ``N`` cars (default 4096) for a few steps under uniformly random actions, as
``env_throughput.py`` does, and keeps that state. From it, each measurement runs the same
actions again, on a fresh copy; the measurements are timed in turns, ``K`` rounds of each in
one after the other, and each part is the best of its ``K`` runs:

* the environment's whole step (``CarBatch.step``: vehicle, projection onto the route, reward,
  episode end, observation), at the default substeps;
* the vehicle alone (``step_cars``, the same controls and cars, the same substeps);
* the rest of the environment's step: the whole step less the vehicle's, the median over the
  rounds of each round's difference (timed in the same round, both see the machine alike; two
  bests taken at different moments could differ by more than the rest on a busy machine).

Each is printed in microseconds per car-step and as a share of the whole step (the baseline).

Then the single env's step (``gymnasium.make("TyreWear-v0")``, ``M`` steps of uniformly random
actions, resets included, the best of ``K``) against its parts: the compiled call (the car's
step and its info block, :func:`~tyrewear_gym.envs.info.single_step_kernel`), of which the call's
dispatch alone (no car stepped), the info dict made of the block, and the rest (Python: the
action's conversion and checks, the observation's copy, Gymnasium's wrappers), timed in turns
the same way.
"""

from __future__ import annotations

import argparse
import copy
import os
from collections.abc import Callable
from functools import partial

# One core: the vehicle alone runs on one, so the environment's step does too (threads=1).
os.environ.setdefault("OMP_NUM_THREADS", "1")

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402
from _timing import in_turns, seconds  # noqa: E402

import tyrewear_gym  # noqa: E402, F401  (registers TyreWear-v0)
from tyrewear_gym.envs import TyreWearVectorEnv, info  # noqa: E402
from tyrewear_gym.envs.core import CarBatch, env_step_kernel  # noqa: E402
from tyrewear_gym.vehicle import step_cars  # noqa: E402

#: Steps driven before the state is kept, and steps of each timed run.
WARMUP_STEPS = 20
TIMED_STEPS = 10


class _Runs:
    """The kept state, the actions every timed run replays, and the runs."""

    def __init__(self, n: int, route: str, seed: int = 0) -> None:
        env = TyreWearVectorEnv(num_envs=n, route=route, threads=1)
        env.reset(seed=seed)
        rng = np.random.default_rng(seed)
        for _ in range(WARMUP_STEPS):
            env.step(rng.uniform(-1, 1, size=(n, 2)))
        self.kept: CarBatch = copy.deepcopy(env.batch)
        self.actions = rng.uniform(-1, 1, size=(TIMED_STEPS, n, 2))
        # The physical controls the environment makes of the actions, step by step, for the
        # vehicle alone (this first run also loads the compiled code before any timing).
        probe = copy.deepcopy(self.kept)
        self.controls = []
        for a in self.actions:
            probe.step(a)
            self.controls.append((probe.cars.u0.copy(), probe.cars.u1.copy()))
        # The vehicle alone's compiled code too: a first round that compiled it would put the
        # compilation into that round's difference.
        self.vehicle_steps(copy.deepcopy(self.kept), probe.config.n_substeps)

    def env_steps(self, batch: CarBatch) -> None:
        """The environment's steps."""
        for a in self.actions:
            batch.step(a)

    def vehicle_steps(self, batch: CarBatch, n_substeps: int) -> None:
        """The same steps of the vehicle alone."""
        cfg, cars = batch.config, batch.cars
        for u0, u1 in self.controls:
            step_cars(batch.state, batch.outputs, cfg.vehicle, u0, u1, mass=cars.mass,
                      t_air=cars.t_air, surface=cars.surface, duration=cfg.control_period,
                      n_substeps=n_substeps)

    def on_a_copy(self, steps: Callable[[CarBatch], None]) -> Callable[[], float]:
        """A timed run of ``steps`` on a fresh copy of the kept state (the copy is not timed);
        each call returns its seconds."""
        return lambda: seconds(steps, copy.deepcopy(self.kept))


def single_env_rows(route: str, steps: int, repeats: int, seed: int = 0) -> list:
    """(part, microseconds per step) of the single env's step, the whole step first."""
    env = gym.make("TyreWear-v0", route=route)
    env.reset(seed=seed)
    env.action_space.seed(seed)
    actions = [env.action_space.sample() for _ in range(steps)]

    def whole() -> None:
        env.reset(seed=seed)
        for a in actions:
            _, _, terminated, truncated, _ = env.step(a)
            if terminated or truncated:
                env.reset()

    whole()  # warm-up: compiled code loaded
    # The parts, replaying the same actions from the same start on the env itself (resets
    # included in the compiled call's row, as in the whole step's).
    core_env = env.unwrapped
    b, block = core_env.batch, core_env._info_block
    args = b.buffers
    rows64 = [np.asarray(a, dtype=np.float64) for a in actions]
    rows2d = [a.reshape(1, 2) for a in rows64]

    def call() -> None:
        core_env.reset(seed=seed)
        for a in rows64:
            info.single_step_kernel(a, *args, block)
            if b.terminated[0] or b.truncated[0]:
                core_env.reset()

    def dispatch() -> None:
        for a in rows2d:
            env_step_kernel(0, 0, a, *args)

    def info_dict() -> None:
        for _ in rows64:
            info.info_from_block(block)

    call()
    dispatch()
    core_env.reset(seed=seed)
    runs = {"whole": whole, "call": call, "dispatch": dispatch, "info": info_dict}
    us = {name: t * 1e6 / steps for name, t in in_turns(
        {name: partial(seconds, run) for name, run in runs.items()}, repeats).items()}
    return [
        ("single env step (gymnasium.make)", float(us["whole"].min())),
        ("  compiled call: step and info block", float(us["call"].min())),
        ("    of which the call's dispatch (no car)", float(us["dispatch"].min())),
        ("  info dict from the block", float(us["info"].min())),
        ("  the rest: Python, obs copy, wrappers",
         float(np.median(us["whole"] - us["call"] - us["info"]))),
    ]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cars", type=int, default=4096, help="cars in the batch")
    parser.add_argument("--route", default="country", help="route of the cars")
    parser.add_argument("--repeats", type=int, default=5,
                        help="rounds of timed runs, each part once a round; the best counts")
    parser.add_argument("--single-steps", type=int, default=20_000,
                        help="steps of each single-env run (0: no single-env table)")
    args = parser.parse_args()
    if args.cars < 1 or args.repeats < 1 or args.single_steps < 0:
        parser.error(f"--cars {args.cars}, --repeats {args.repeats} and --single-steps "
                     f"{args.single_steps}: expected >= 1, >= 1 and >= 0")

    runs = _Runs(args.cars, args.route)
    substeps = runs.kept.config.n_substeps
    per_car_step = 1e6 / (TIMED_STEPS * args.cars)
    us = {name: t * per_car_step for name, t in in_turns(
        {"whole": runs.on_a_copy(runs.env_steps),
         "vehicle": runs.on_a_copy(partial(runs.vehicle_steps, n_substeps=substeps))},
        args.repeats).items()}
    whole, vehicle = float(us["whole"].min()), float(us["vehicle"].min())
    rows = [
        (f"environment step ({substeps} vehicle substeps)", whole),
        (f"  vehicle alone, {substeps} substeps", vehicle),
        ("    one substep, on average", vehicle / substeps),
        ("  the rest: projection, reward, observation",
         float(np.median(us["whole"] - us["vehicle"]))),
    ]
    print(f"{args.cars} cars on {args.route}, random actions, timed in turns, best of "
          f"{args.repeats} (the rest: the median round's difference)")
    print(f"{'part':<44} {'us per car-step':>16} {'share of the step':>18}")
    for name, t in rows:
        print(f"{name:<44} {t:>16.2f} {t / whole:>18.2f}")
    if args.single_steps:
        single = single_env_rows(args.route, args.single_steps, args.repeats)
        print(f"\nsingle env on {args.route}, random actions, {args.single_steps} steps, "
              f"timed in turns, best of {args.repeats} (the rest: the median round's)")
        print(f"{'part':<44} {'us per step':>16} {'share of the step':>18}")
        for name, t in single:
            print(f"{name:<44} {t:>16.2f} {t / single[0][1]:>18.2f}")


if __name__ == "__main__":
    main()
