"""The reward's terms for the default cruise: how wear weighs against progress at the defaults.

    python benchmarks/reward_balance.py [--route country] [--agent cruise] [--seed 0]

Drives one episode of ``TyreWear-v0`` with a hand-written controller (``CruiseController`` by
default, ``eco`` for the careful driver) and prints each reward term per kilometre, the wear
per km of the four tyres, the ratio of the wear term to the progress term, and the return.
This is the source of the figures quoted in the environment's docstring and the README.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))  # run from a checkout

import numpy as np  # noqa: E402

from agents.evaluation import make_agent  # noqa: E402
from tyrewear_gym.envs import REWARD_TERMS, TyreWearEnv  # noqa: E402


def episode_terms(route: str, agent: str, seed: int) -> dict[str, float]:
    """Reward terms per km, wear per km (mm^3, four tyres), return, and whether it finished."""
    env = TyreWearEnv(route=route)
    driver = make_agent(agent)
    obs, info = env.reset(seed=seed)
    totals = dict.fromkeys(REWARD_TERMS, 0.0)
    done = False
    while not done:
        action, _ = driver.predict(obs)
        obs, _, terminated, truncated, info = env.step(action)
        for k, v in info["reward_terms"].items():
            totals[k] += v
        done = terminated or truncated
    km = info["distance"] / 1000.0
    out = {k: v / km for k, v in totals.items()}
    out["wear_mm3_per_km"] = float(np.sum(info["wear_mm3"])) / km
    out["return"] = sum(totals.values())
    out["finished"] = float(info["is_success"])
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--route", default="country")
    parser.add_argument("--agent", default="cruise", choices=["cruise", "eco"])
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    t = episode_terms(args.route, args.agent, args.seed)
    print(f"{args.agent} on {args.route!r}, reward terms per km:")
    for k in REWARD_TERMS:
        print(f"  {k:<12} {t[k]:+10.3f}")
    print(f"  finished the route: {bool(t['finished'])}; return {t['return']:+.1f}")
    print(f"  wear of the four tyres: {t['wear_mm3_per_km']:.1f} mm^3/km")
    print(f"  wear term / progress term: {-t['wear'] / t['progress']:.3f}")


if __name__ == "__main__":
    main()
