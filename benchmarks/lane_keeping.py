"""What a zero, and a jumping, steering action do in each registered ID: docs/MODEL.md
sections 13.5 and 13.6.

    python benchmarks/lane_keeping.py [--env-ids ID ...] [--steering zero noise]

On the default route (country, seed 10000), the pedal holds the car at 90 % of the braking
envelope (:func:`tyrewear_gym.envs.shaping.braking_envelope` at 1.5 m/s^2), slow enough for
every bend. The steering action stays 0 (``zero``), or is white noise, uniform on [-1, 1] and
new every step (``noise``: what an untrained policy's exploration sends). In ``TyreWear-v1`` a
zero action follows the road's bend under the car and nothing more; in ``TyreWear-v2`` it is
the centreline, which the env's lane-keeping law steers to, and noise is an offset that jumps
across the road every step; in ``TyreWear-v3`` the kept offset moves at 0.56 m/s at most. Prints
where each drive ended, its wear per km and its largest offset from the centreline, per 500 m.
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np

import tyrewear_gym  # noqa: F401 - registers the IDs
from tyrewear_gym.envs.shaping import braking_envelope

#: The episode's seed.
SEED = 10_000
#: Share of the braking envelope the pedal holds, and the envelope's deceleration, m/s^2.
ENVELOPE_SHARE, DECELERATION = 0.9, 1.5
#: Proportional gain of the pedal on the speed error, 1/(m/s).
PEDAL_GAIN = 0.5
#: Length of the stretches the largest offset is reported over, m.
STRETCH = 500.0
#: Seed of the white-noise steering.
NOISE_SEED = 0


def zero_steering_drive(env_id: str) -> dict:
    """One episode of ``env_id`` with the steering action 0 (:func:`steering_drive`)."""
    return steering_drive(env_id, "zero")


def steering_drive(env_id: str, steering: str) -> dict:
    """One episode of ``env_id`` with the steering action 0 (``"zero"``) or uniform white
    noise on [-1, 1] (``"noise"``); its end, wear per km and offsets."""
    noise = np.random.default_rng(NOISE_SEED)
    env = gym.make(env_id)
    obs, _ = env.reset(seed=SEED)
    batch = env.unwrapped.batch
    road = batch.route(0).arrays
    speed, done, at, offsets = 0.0, False, [], []
    while not done:
        target = ENVELOPE_SHARE * braking_envelope(road, float(batch.cars.s_local[0]),
                                                   DECELERATION)
        pedal = float(np.clip(PEDAL_GAIN * (target - speed), -1.0, 1.0))
        steer = noise.uniform(-1.0, 1.0) if steering == "noise" else 0.0
        obs, _, terminated, truncated, info = env.step(np.array([pedal, steer], np.float32))
        speed, done = info["speed"], terminated or truncated
        at.append(info["distance"])
        offsets.append(abs(info["lateral_offset"]))
    at, offsets = np.array(at), np.array(offsets)
    stretches = [float(offsets[(at >= lo) & (at < lo + STRETCH)].max())
                 for lo in np.arange(0.0, at.max(), STRETCH)]
    return {"finished": bool(info["is_success"]), "distance": info["distance"],
            "time": info["time"], "stretches": stretches,
            "wear_mm3_per_km": float(np.sum(info["wear_mm3"])) / info["distance"] * 1000.0}


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--env-ids", nargs="+",
                        default=["TyreWear-v1", "TyreWear-v2", "TyreWear-v3"])
    parser.add_argument("--steering", nargs="+", choices=["zero", "noise"],
                        default=["zero", "noise"])
    args = parser.parse_args(argv)
    for steering in args.steering:
        for env_id in args.env_ids:
            d = steering_drive(env_id, steering)
            print(f"{env_id}, {steering} steering: finished {d['finished']}, "
                  f"{d['distance']:,.0f} m in {d['time']:.1f} s, "
                  f"{d['wear_mm3_per_km']:,.0f} mm^3/km; largest offset per {STRETCH:g} m: "
                  + " ".join(f"{x:.2f}" for x in d["stretches"]))


if __name__ == "__main__":
    main()
