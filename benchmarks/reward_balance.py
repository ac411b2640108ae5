"""The reward's terms at a steady cruise: how wear weighs against progress at the defaults.

    python benchmarks/reward_balance.py [--speed-kmh 80] [--route straight]

Drives ``TyreWear-v0`` from ``initial_speed`` at a constant speed with a plain proportional
speed loop and a lane-keeping loop, and prints each reward term per kilometre, the wear per
km of the four tyres, and the ratio of the wear term to the progress term. This is the source
of the figures quoted in the environment's docstring and the README.
"""

from __future__ import annotations

import argparse

import numpy as np

from tyrewear_gym.envs import LAYOUT, REWARD_TERMS, TyreWearEnv
from tyrewear_gym.envs.observation import ENTRIES

#: Gains of the driver: throttle per m/s of speed error, steering per m of offset and per rad
#: of heading error (fractions of the actuators' ranges).
SPEED_GAIN = 0.5
OFFSET_GAIN = 0.3
HEADING_GAIN = 1.0


def _unscale(obs: np.ndarray, name: str) -> float:
    entry = next(e for e in ENTRIES if e.name == name)
    return float(obs[LAYOUT.index(name)]) * entry.scale + entry.offset


def cruise_terms(speed: float, route: str = "straight") -> dict[str, float]:
    """Reward terms per km, wear per km (mm^3, four tyres) of a steady cruise at ``speed``
    (m/s), and whether it finished the route."""
    env = TyreWearEnv(route=route, initial_speed=speed)
    obs, info = env.reset(seed=0)
    totals = dict.fromkeys(REWARD_TERMS, 0.0)
    done = False
    while not done:
        throttle = SPEED_GAIN * (speed - _unscale(obs, "speed"))
        steer = -OFFSET_GAIN * _unscale(obs, "lateral_offset") \
            - HEADING_GAIN * _unscale(obs, "heading_error")
        obs, _, term, trunc, info = env.step(np.array([throttle, steer]))
        for k, v in info["reward_terms"].items():
            totals[k] += v
        done = term or trunc
    km = info["distance"] / 1000.0
    out = {k: v / km for k, v in totals.items()}
    out["wear_mm3_per_km"] = float(np.sum(info["wear_mm3"])) / km
    out["finished"] = float(info["is_success"])
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--speed-kmh", type=float, default=80.0)
    parser.add_argument("--route", default="straight")
    args = parser.parse_args()
    terms = cruise_terms(args.speed_kmh / 3.6, args.route)
    print(f"steady cruise at {args.speed_kmh:g} km/h on {args.route!r} (per km):")
    for k in REWARD_TERMS:
        print(f"  {k:<12} {terms[k]:+10.3f}")
    print(f"  finished the route: {bool(terms['finished'])}")
    print(f"  wear of the four tyres: {terms['wear_mm3_per_km']:.1f} mm^3/km")
    print(f"  wear term / progress term: {-terms['wear'] / terms['progress']:.3f}")
    print(f"  return per km (success bonus excluded): "
          f"{sum(terms[k] for k in REWARD_TERMS if k != 'success'):+.3f}")


if __name__ == "__main__":
    main()
