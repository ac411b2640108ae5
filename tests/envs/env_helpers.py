"""Shared by the environment tests: a vector env driven beside single envs, step by step."""

from __future__ import annotations

from collections.abc import Callable, Sequence

import gymnasium as gym
import numpy as np

from tyrewear_gym.envs import REWARD_TERMS

#: The per-tyre info entries compared car by car.
PER_TYRE: tuple[str, ...] = ("temperature", "pressure", "slip_ratio", "slip_angle", "fx", "fy",
                             "fz", "wear_mm3", "wear_rate_mm3_per_km", "tyre_life_km")
#: The per-car info entries compared car by car.
PER_CAR: tuple[str, ...] = ("distance", "speed", "time", "air_temperature", "grade",
                            "is_success")


def drive_alongside(venv: gym.vector.VectorEnv, singles: Sequence[gym.Env],
                    actions: np.ndarray, seed: int,
                    check: Callable[[int, int, gym.Env], None] | None = None) -> int:
    """Drive ``venv`` (next-step autoreset) and ``singles`` (car ``i`` seeded ``seed + i``)
    under ``actions`` (steps, n, 2), asserting that every step's observation, reward, flags
    and info of car ``i`` are its single env's, bit for bit; ``check(k, i, single)`` runs
    after each car's step. Returns the single envs' resets after the first."""
    n = len(singles)
    vobs, _ = venv.reset(seed=seed)
    np.testing.assert_array_equal(
        vobs, np.stack([e.reset(seed=seed + i)[0] for i, e in enumerate(singles)]))
    pending = [False] * n
    resets = 0
    for k in range(len(actions)):
        vobs, vrew, vterm, vtrunc, vinfo = venv.step(actions[k])
        for i, e in enumerate(singles):
            if pending[i]:
                obs, info = e.reset()  # the autoreset draws from the running generator
                rew, term, trunc = 0.0, False, False
                pending[i] = False
                resets += 1
            else:
                obs, rew, term, trunc, info = e.step(actions[k, i])
                pending[i] = term or trunc
            np.testing.assert_array_equal(vobs[i], obs, err_msg=f"step {k} car {i}")
            assert vrew[i] == rew and vterm[i] == term and vtrunc[i] == trunc, (k, i)
            for key in PER_TYRE:
                np.testing.assert_array_equal(vinfo[key][i], info[key], err_msg=key)
            for key in PER_CAR:
                assert vinfo[key][i] == info[key], (k, i, key)
            for name in REWARD_TERMS:
                assert vinfo["reward_terms"][name][i] == info["reward_terms"][name]
            if check is not None:
                check(k, i, e)
    return resets


#: Two cars' actions: car 0 steers off the road, car 1 drives gently along it.
OFF_ROAD_AND_ON = np.array([[0.5, 0.35], [0.2, 0.0]], np.float32)


def drive_car_0_off_road(venv: gym.vector.VectorEnv, steps: int = 200) -> dict:
    """Step a two-car ``venv`` under :data:`OFF_ROAD_AND_ON` until car 0's episode ends (it
    leaves the road), asserting that it ends and car 1's does not; that step's info."""
    for _ in range(steps):
        _, _, term, _, info = venv.step(OFF_ROAD_AND_ON)
        if term[0]:
            break
    assert term[0] and not term[1]
    return info
