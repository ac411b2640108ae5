"""Seeded episodes of one single environment, recorded step by step (:func:`evaluate_agents`)."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import numpy as np

import tyrewear_gym
from tyrewear_gym.physics import projected_life, tread_depth
from tyrewear_gym.physics.constants import M_PER_KM, MM3_PER_M3
from tyrewear_gym.road import Route, random_route

from ..optimum import rate_distance_m, wear_per_km
from ..routes import RANDOM_ROUTE
from .models import Agent


@dataclasses.dataclass
class Episode:
    """One episode, step by step (arrays over steps), and its totals.

    distance: m. speed: m/s. temperature: K (steps, 4). wear_mm3: cumulative (steps, 4).
    ret: return. success: finished. time: s. energy_J: drive energy. life_km: projected
    life of each tyre at this episode's mean wear rate, km (4). seed: the reset's seed.
    route: the route's name. payload_kg: kg over the car's own mass. air_temperature_K: K.
    wear_gap_to_optimum: % over the optimum as driven at this episode's trip time (NaN where
    not measured, ``gap_note`` says why; :mod:`agents.optimum`). finish_distance_m: the
    episode's finish distance, m (inf: unknown), which bounds the floor of its wear rate's
    distance (:func:`agents.optimum.wear_per_km`).
    """

    distance: np.ndarray
    speed: np.ndarray
    temperature: np.ndarray
    wear_mm3: np.ndarray
    ret: float
    success: bool
    time: float
    energy_J: float
    frames: list[np.ndarray] = dataclasses.field(default_factory=list)
    seed: int = 0
    route: str = ""
    payload_kg: float = 0.0
    air_temperature_K: float = math.nan
    wear_gap_to_optimum: float = math.nan
    gap_note: str = ""
    finish_distance_m: float = math.inf

    @property
    def km(self) -> float:
        """The distance a wear rate divides by, km: the distance driven, with a floor that
        keeps a stalled car's rate finite and never bites on a finished trip
        (:func:`agents.optimum.rate_distance_m`, as the front's points)."""
        return rate_distance_m(float(self.distance[-1]), self.finish_distance_m) / M_PER_KM

    @property
    def wear_per_km(self) -> np.ndarray:
        """mm^3 per km of each tyre (4) (:func:`agents.optimum.wear_per_km`)."""
        return wear_per_km(self.wear_mm3[-1], float(self.distance[-1]), self.finish_distance_m)

    @property
    def life_km(self) -> np.ndarray:
        """Distance to the tread limit of each tyre at this episode's mean wear rate, km."""
        rate = self.wear_mm3[-1] / MM3_PER_M3 / (self.km * M_PER_KM)  # m^3 per m
        depth = tread_depth(self.wear_mm3[-1] / MM3_PER_M3)
        with np.errstate(divide="ignore"):
            life = np.where(rate > 0, projected_life(depth, np.maximum(rate, 1e-30)), np.inf)
        return np.asarray(life) / M_PER_KM


def episode_options(route: str | Route, seed: int) -> dict[str, Any] | None:
    """``reset`` options of the episode of ``seed``: a random route of that seed when
    ``route`` is :data:`RANDOM_ROUTE` (every episode a road no training saw), else None."""
    return {"route": random_route(seed)} if route == RANDOM_ROUTE else None


def make_env(route: str | Route, env_kwargs: Mapping[str, Any] | None = None,
             video: bool = False, seed: int = 0) -> gym.Env:
    """The evaluation's environment (:data:`RANDOM_ROUTE` starts on ``seed``'s route)."""
    first = random_route(seed) if route == RANDOM_ROUTE else route
    return gym.make(tyrewear_gym.ENV_ID, route=first, **dict(env_kwargs or {}),
                    render_mode="rgb_array" if video else None)


def run_episode(agent: Agent, env: gym.Env, seed: int, record_frames: bool = False,
                options: Mapping[str, Any] | None = None) -> Episode:
    """One deterministic episode of ``agent`` from ``env.reset(seed=seed, options=options)``."""
    obs, info = env.reset(seed=seed, options=dict(options) if options else None)
    start_episode = getattr(agent, "start_episode", None)
    if start_episode is not None:
        start_episode(env)
    base = env.unwrapped
    payload = float(base.batch.cars.mass[0]) - base.config.vehicle.mass
    # The episode's own road (on a route family, the one this reset drew).
    conditions = {"seed": seed, "route": base.batch.route(0).name, "payload_kg": payload,
                  "air_temperature_K": float(info["air_temperature"]),
                  "finish_distance_m": float(base.batch.finish_distance[0])}
    rows: list[tuple[float, float, np.ndarray, np.ndarray]] = []
    frames = []
    ret, state, start = 0.0, None, np.ones(1, dtype=bool)
    while True:
        action, state = agent.predict(obs, state=state, episode_start=start, deterministic=True)
        start = np.zeros(1, dtype=bool)
        obs, reward, terminated, truncated, info = env.step(action)
        ret += float(reward)
        rows.append((info["distance"], info["speed"], info["temperature"], info["wear_mm3"]))
        if record_frames:
            frames.append(env.render())
        if terminated or truncated:
            break
    d, v, t, w = zip(*rows)
    return Episode(np.array(d), np.array(v), np.array(t), np.array(w), ret,
                   bool(info["is_success"]), float(info["time"]), float(info["energy_J"]),
                   frames, **conditions)
