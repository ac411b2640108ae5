"""The batched step of this checkout against another revision's, timed in the same process.

    python benchmarks/revision_speed.py [--against REV] [--cars N] [--threads 1 2]
                                        [--rounds K] [--steps S] [--route NAME]
                                        [--env-id ID] [--env-step | --single-env]

On a shared machine whose speed drifts by tens of percent within a minute, a benchmark run
before a change and one after it mostly measure the drift. This script loads both versions of
the package at once: ``REV``'s (default ``HEAD``, the last commit) from ``git archive`` under a
name of its own, and this checkout's. It steps a batch of each in turns (``REV``, this
checkout, ``REV``, ...; ``--steps`` random-action steps a round, from the same reset) and
prints the best rate of each, in car-steps per second of :meth:`CarBatch.step` (the compiled
step: no info, no autoreset; with ``--env-step``, ``TyreWearVectorEnv.step`` with its info and
autoreset), and their ratio, for each thread count. With ``--single-env`` it times the single
``TyreWearEnv.step`` instead (its info included; ``--steps`` times 50 steps a round, resets
included), which runs on the calling thread.

It first checks that the two give bit-identical observations, rewards, info arrays and states
over a drive with resets on every action mode it times, and says so: a change meant only to be
faster must print ``identical``. ``--env-id`` makes both revisions' envs with that registered
ID's settings (this checkout's :data:`~tyrewear_gym.envs.versions.VERSIONS`; default
``TyreWear-v0``, the classes' own), so that ``REV`` must know them; ``--route random`` gives
every car a road of its own. An ID that keeps the lane has no slip mode to check.
"""

from __future__ import annotations

import argparse
import importlib
import io
import os
import re
import subprocess
import sys
import tarfile
import tempfile
import warnings
from collections.abc import Callable
from functools import partial
from pathlib import Path
from types import ModuleType

# numpy's BLAS must not spread out; the step's threads are set per batch.
os.environ.setdefault("OMP_NUM_THREADS", "1")
# Both packages compile into a cache of this run's own. In the checkout's __pycache__, a
# kernel that the two share by name and source (dynamics._power_limited) kept an overload
# typed by the other revision's records, and the checkout's next import failed with
# "No module named 'tyrewear_gym_<commit>'" until the cache was deleted.
os.environ.setdefault("NUMBA_CACHE_DIR", tempfile.mkdtemp(prefix="revision_speed_numba_"))

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402
from _timing import in_turns, seconds  # noqa: E402

import tyrewear_gym  # noqa: E402
from tyrewear_gym.envs import vector_env as current_vector_env  # noqa: E402
from tyrewear_gym.envs.versions import VERSIONS, version_kwargs  # noqa: E402

REPO = Path(__file__).resolve().parent.parent
PACKAGE = "tyrewear_gym"
#: Steps of the bit-identity drive, and its batch (resets happen within it).
CHECK_STEPS = 150
CHECK_CARS = 64
#: Single-env steps of a timed round per ``--steps``.
SINGLE_STEPS_PER_STEP = 50


def load_revision(rev: str, into: Path) -> ModuleType:
    """``rev``'s package, extracted into ``into`` under the name ``tyrewear_gym_<commit>`` (its
    own imports of ``tyrewear_gym`` renamed alike), imported; its ``envs.vector_env``."""
    commit = subprocess.run(["git", "rev-parse", "--short", rev], cwd=REPO, check=True,
                            capture_output=True, text=True).stdout.strip()
    archive = subprocess.run(["git", "archive", commit, PACKAGE], cwd=REPO, check=True,
                             capture_output=True).stdout
    with tarfile.open(fileobj=io.BytesIO(archive)) as tar:
        tar.extractall(into, filter="data")
    name = f"{PACKAGE}_{commit}"
    (into / PACKAGE).rename(into / name)
    pattern = re.compile(rf"\b{PACKAGE}\b")
    for path in (into / name).rglob("*.py"):
        path.write_text(pattern.sub(name, path.read_text()))
    # Its __init__ registers TyreWear-v0 over this checkout's: the registry is put back after.
    registered = dict(gym.envs.registry)
    sys.path.insert(0, str(into))
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return importlib.import_module(f"{name}.envs.vector_env")
    finally:
        sys.path.remove(str(into))
        gym.envs.registry.clear()
        gym.envs.registry.update(registered)


def drive(module: ModuleType, n: int, steps: int, **kwargs: object) -> list[np.ndarray]:
    """Observations, rewards, the info's arrays and the final state of ``steps`` random-action
    steps of ``n`` cars."""
    env = module.TyreWearVectorEnv(num_envs=n, **kwargs)
    env.reset(seed=0)
    actions = np.random.default_rng(1).uniform(-1, 1, size=(steps, n, 2)).astype(np.float32)
    out = []
    for a in actions:
        obs, reward, _, _, info = env.step(a)
        out += [obs, reward]
        out += [v for _, v in sorted(info.items())
                if isinstance(v, np.ndarray) and v.dtype != object]
    return out + [x.copy() for x in env.batch.state.buffers] + [env.batch.outputs.buffer.copy()]


def single_env_class(module: ModuleType) -> type:
    """The ``TyreWearEnv`` of the package whose ``envs.vector_env`` is ``module``."""
    return importlib.import_module(module.__name__.rsplit(".", 1)[0] + ".tyre_wear_env").TyreWearEnv


def single_actions(steps: int) -> np.ndarray:
    """The single env's random actions, float32 as its action space."""
    return np.random.default_rng(1).uniform(-1, 1, size=(steps, 2)).astype(np.float32)


def drive_single(module: ModuleType, steps: int, **kwargs: object) -> list[np.ndarray]:
    """Observations, rewards and the info's numbers of ``steps`` random-action steps of the
    single env, with resets."""
    env = single_env_class(module)(**kwargs)
    env.reset(seed=0)
    out = []
    for a in single_actions(steps):
        obs, reward, terminated, truncated, info = env.step(a)
        out += [obs, np.float64(reward)]
        out += [np.asarray(v, dtype=np.float64) for _, v in sorted(info.items())
                if isinstance(v, (np.ndarray, float))]
        if terminated or truncated:
            env.reset()
    return out


def single_rates(modules: dict[str, ModuleType], route: str, steps: int,
                 rounds: int) -> dict[str, float]:
    """The best steps per second of each module's single ``TyreWearEnv.step``, timed in turns."""
    actions = single_actions(steps)
    envs = {}
    for label, module in modules.items():
        env = single_env_class(module)(route=route)
        env.reset(seed=0)
        for a in actions[:100]:  # warm-up
            env.step(a)
        envs[label] = env

    def replay(env: object) -> None:
        for a in actions:
            _, _, terminated, truncated, _ = env.step(a)
            if terminated or truncated:
                env.reset()

    def rate(env: object) -> float:
        env.reset(seed=0)
        return steps / seconds(replay, env)

    rates = in_turns({label: partial(rate, env) for label, env in envs.items()}, rounds)
    return {label: float(r.max()) for label, r in rates.items()}


def identical(a: list[np.ndarray], b: list[np.ndarray]) -> bool:
    return len(a) == len(b) and all(x.tobytes() == y.tobytes() for x, y in zip(a, b))


def timed_rates(modules: dict[str, ModuleType], n: int, threads: int, route: str, steps: int,
                rounds: int, env_step: bool, **settings: object) -> dict[str, float]:
    """The best car-steps per second of each module's ``CarBatch.step`` (``env_step``: its
    ``TyreWearVectorEnv.step``) with env ``settings``, timed in turns."""
    actions = np.random.default_rng(0).uniform(-1, 1, size=(steps, n, 2))
    if env_step:
        actions = actions.astype(np.float32)  # the env's action space
    steppers = {}
    for label, module in modules.items():
        env = module.TyreWearVectorEnv(num_envs=n, route=route, threads=threads, **settings)
        env.reset(seed=0)
        step = env.step if env_step else env.batch.step
        for a in actions[:2]:  # warm-up
            step(a)
        steppers[label] = env, step

    def replay(step: Callable[[np.ndarray], object]) -> None:
        for a in actions:
            step(a)

    def rate(env: object, step: Callable[[np.ndarray], object]) -> float:
        env.reset(seed=0)
        return steps * n / seconds(replay, step)

    rates = in_turns({label: partial(rate, *stepper) for label, stepper in steppers.items()},
                     rounds)
    return {label: float(r.max()) for label, r in rates.items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--against", default="HEAD", help="the git revision to compare with")
    parser.add_argument("--cars", type=int, default=4096, help="cars in each batch")
    parser.add_argument("--threads", type=int, nargs="+", default=[1, 2],
                        help="thread counts to time")
    parser.add_argument("--rounds", type=int, default=10, help="timed rounds; the best counts")
    parser.add_argument("--steps", type=int, default=30, help="steps of a timed round")
    parser.add_argument("--route", default="country", help="route of the cars")
    parser.add_argument("--env-id", choices=list(VERSIONS), default=tyrewear_gym.ENV_ID,
                        help="the registered ID whose settings both revisions' envs take")
    which = parser.add_mutually_exclusive_group()
    which.add_argument("--env-step", action="store_true",
                       help="time TyreWearVectorEnv.step (info, autoreset), not CarBatch.step")
    which.add_argument("--single-env", action="store_true",
                       help="time the single TyreWearEnv.step (info, resets)")
    args = parser.parse_args()
    for flag in ("cars", "rounds", "steps"):
        if getattr(args, flag) < 1:
            parser.error(f"--{flag} {getattr(args, flag)}: expected >= 1")
    if min(args.threads) < 1:
        parser.error(f"--threads {args.threads}: expected counts >= 1")

    with tempfile.TemporaryDirectory(prefix="revision_speed_") as tmp:
        try:
            old = load_revision(args.against, Path(tmp))
        except (subprocess.CalledProcessError, FileNotFoundError) as error:
            detail = getattr(error, "stderr", None) or str(error)
            detail = detail.decode() if isinstance(detail, bytes) else detail
            parser.error(f"--against {args.against!r}: expected a git revision of the "
                         f"checkout at {REPO} that has the package ({detail.strip()})")
        modules = {args.against: old, "this checkout": current_vector_env}
        if args.single_env:
            steps = args.steps * SINGLE_STEPS_PER_STEP
            print(f"TyreWearEnv.step, {args.against} against this checkout "
                  f"({tyrewear_gym.__file__}), on {args.route}, best of {args.rounds} rounds of "
                  f"{steps} steps")
            same = identical(drive_single(old, 2 * CHECK_STEPS),
                             drive_single(current_vector_env, 2 * CHECK_STEPS))
            print(f"  torque actions, {2 * CHECK_STEPS} steps: "
                  f"{'identical' if same else 'DIFFERENT'}")
            rates = single_rates(modules, args.route, steps, args.rounds)
            base, new = rates[args.against], rates["this checkout"]
            print(f"{'':>7} {args.against:>16} {'this checkout':>16} {'ratio':>7}")
            print(f"{'steps/s':>7} {base:>16,.0f} {new:>16,.0f} {new / base:>7.3f}")
            return
        what = "TyreWearVectorEnv.step" if args.env_step else "CarBatch.step"
        settings = version_kwargs(args.env_id, {})
        print(f"{what} of {args.env_id}, {args.against} against this checkout "
              f"({tyrewear_gym.__file__}), {args.cars} cars on {args.route}, best of "
              f"{args.rounds} rounds of {args.steps} steps")
        modes = ("torque",) if settings.get("steering_keeps_lane") else ("torque", "slip")
        for mode in modes:
            kwargs = {**settings, "action_mode": mode, "route": args.route}
            same = identical(drive(old, CHECK_CARS, CHECK_STEPS, **kwargs),
                             drive(current_vector_env, CHECK_CARS, CHECK_STEPS, **kwargs))
            print(f"  {mode} actions, {CHECK_CARS} cars, {CHECK_STEPS} steps: "
                  f"{'identical' if same else 'DIFFERENT'}")
        print(f"{'threads':>7} {args.against:>16} {'this checkout':>16} {'ratio':>7}")
        for threads in args.threads:
            rates = timed_rates(modules, args.cars, threads, args.route, args.steps,
                                args.rounds, args.env_step, **settings)
            base, new = rates[args.against], rates["this checkout"]
            print(f"{threads:>7} {base:>16,.0f} {new:>16,.0f} {new / base:>7.3f}")


if __name__ == "__main__":
    main()
