"""Vectorised ``TyreWear-v0`` for stable-baselines3.

:class:`BatchedVecEnv` gives SB3 the batched simulation as an SB3
:class:`~stable_baselines3.common.vec_env.VecEnv`. It is a thin translation of
:class:`~tyrewear_gym.envs.TyreWearVectorEnv`, the one vector env of the package, in its
``autoreset_mode="same_step"``: SB3 expects a finished car reset within the step that ended it,
with the last observation in ``info["terminal_observation"]`` and
``info["TimeLimit.truncated"]``, which is what
:class:`~stable_baselines3.common.vec_env.DummyVecEnv` over single environments does. The
vector env keeps the cars' generators, their seeding and the autoreset; the adapter only
renames Gymnasium's ``final_obs`` and ``final_info`` into SB3's per-car info dicts.

Car ``i`` draws its randomisation from its own generator, seeded ``seed + i`` at
:meth:`BatchedVecEnv.seed`, as DummyVecEnv seeds its ``i``-th environment, so the two give
the same trajectories under the same actions (``tests/agents/test_agents_vec_env.py``); a
``reset()`` without a new seed continues every car's generator, as DummyVecEnv's does.

Both kinds put the episode's tyre metrics (:class:`EpisodeMetrics`) into the info of its last
step under ``"tyre_metrics"``, and Monitor's ``"episode"`` entry, for the logging callback.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecEnv

import tyrewear_gym
from tyrewear_gym.checks import integer
from tyrewear_gym.envs import CarBatch, EnvConfig, TyreWearVectorEnv
from tyrewear_gym.physics.constants import M_PER_KM

from .routes import training_roads

#: Vector-environment kinds of :func:`make_vec_env`.
VEC_ENV_KINDS: tuple[str, ...] = ("batched", "dummy", "subproc")
#: Distance below which an episode's wear per km is not reported (a car that barely moved), m.
MIN_DISTANCE_FOR_RATE = 1.0


@dataclasses.dataclass(frozen=True)
class EpisodeMetrics:
    """What one finished episode did to its tyres.

    wear_mm3_per_km: wear of all four tyres per km driven, mm^3/km. mean_speed: distance over
    time, m/s. max_temperature: hottest tyre at any control step, K. distance: m. time: s.
    success: finished the route.
    """

    wear_mm3_per_km: float
    mean_speed: float
    max_temperature: float
    distance: float
    time: float
    success: bool


def _metrics(distance: float, time_s: float, wear_mm3: float, max_temperature: float,
             success: bool) -> EpisodeMetrics:
    rate = (wear_mm3 / (distance / M_PER_KM) if distance > MIN_DISTANCE_FOR_RATE
            else float("nan"))
    return EpisodeMetrics(wear_mm3_per_km=rate, mean_speed=distance / max(time_s, 1e-9),
                          max_temperature=max_temperature, distance=distance, time=time_s,
                          success=success)


class EpisodeMetricsWrapper(gym.Wrapper):
    """Adds ``info["tyre_metrics"]`` (:class:`EpisodeMetrics`) at a single env's episode end."""

    def reset(self, **kwargs: Any) -> tuple[np.ndarray, dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        self._max_t = float(np.max(info["temperature"]))
        return obs, info

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        self._max_t = max(self._max_t, float(np.max(info["temperature"])))
        if terminated or truncated:
            info["tyre_metrics"] = _metrics(info["distance"], info["time"],
                                            float(np.sum(info["wear_mm3"])), self._max_t,
                                            bool(info["is_success"]))
        return obs, reward, terminated, truncated, info


class BatchedVecEnv(VecEnv):
    """``n_envs`` cars of ``TyreWear-v0`` in one :class:`~tyrewear_gym.envs.TyreWearVectorEnv`
    (``autoreset_mode="same_step"``), with SB3's conventions.

    env_kwargs: keyword arguments of :class:`~tyrewear_gym.envs.TyreWearEnv` (route, reward,
    initial_speed, ...; rendering excepted).
    """

    def __init__(self, n_envs: int, **env_kwargs: Any) -> None:
        n_envs = integer("n_envs", n_envs, ge=1)
        if env_kwargs.get("render_mode") is not None:
            raise ValueError("BatchedVecEnv does not render; use vec_env='dummy' to render")
        env_kwargs.pop("render_mode", None)
        # Without the per-step info: the adapter reads the temperatures from the batch.
        self.venv = TyreWearVectorEnv(n_envs, autoreset_mode=AutoresetMode.SAME_STEP,
                                      with_info=False, **env_kwargs)
        self.render_mode = None  # SB3 reads it at construction; the batch does not render
        super().__init__(n_envs, self.venv.single_observation_space,
                         self.venv.single_action_space)
        self._actions = np.zeros((self.num_envs, 2))
        self._returns = np.zeros(self.num_envs)
        self._lengths = np.zeros(self.num_envs, dtype=np.int64)
        self._max_t = np.zeros(self.num_envs)
        self._t_start = time.time()

    @property
    def config(self) -> EnvConfig:
        return self.venv.config

    @property
    def batch(self) -> CarBatch:
        """The batched simulation, for analysis."""
        return self.venv.batch

    # -- VecEnv API ------------------------------------------------------------------------
    def reset(self) -> np.ndarray:
        seeds = self._seeds
        options = self._options
        self._reset_seeds()
        self._reset_options()
        if any(options) and any(o != options[0] for o in options):
            raise ValueError(f"BatchedVecEnv: reset options differ between cars ({options}); "
                             "its cars share one route and air")
        # SB3 keeps one seed per car (None: not reseeded): the vector env takes the list.
        seed = None if all(s is None for s in seeds) else list(seeds)
        obs, info = self.venv.reset(seed=seed, options=dict(options[0]) or None)
        self._returns[:] = 0.0
        self._lengths[:] = 0
        self._max_t[:] = self.venv.batch.state.temperature.max(axis=1)
        self.reset_infos = [{} for _ in range(self.num_envs)]
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        # The vector env refuses any shape but (n_envs, 2), by name.
        self._actions = actions

    def step_wait(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict[str, Any]]]:
        obs, reward, terminated, truncated, info = self.venv.step(self._actions)
        dones = terminated | truncated
        self._returns += reward
        self._lengths += 1
        infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        hottest = self.venv.batch.state.temperature.max(axis=1)
        if not dones.any():
            np.maximum(self._max_t, hottest, out=self._max_t)
            return obs, reward.astype(np.float32), dones, infos
        final = info["final_info"]
        # The finished cars are reset already: their last temperatures are in final_info.
        last = np.where(dones, final["temperature"].max(axis=1), hottest)
        np.maximum(self._max_t, last, out=self._max_t)
        now = time.time()
        for i in np.flatnonzero(dones):
            infos[i] = {
                "terminal_observation": info["final_obs"][i],
                "TimeLimit.truncated": bool(truncated[i] and not terminated[i]),
                "is_success": bool(final["is_success"][i]),
                "episode": {"r": float(self._returns[i]), "l": int(self._lengths[i]),
                            "t": round(now - self._t_start, 6)},
                "tyre_metrics": _metrics(float(final["distance"][i]), float(final["time"][i]),
                                         float(final["wear_mm3"][i].sum()),
                                         float(self._max_t[i]), bool(final["is_success"][i])),
            }
        self._returns[dones] = 0.0
        self._lengths[dones] = 0
        self._max_t[dones] = hottest[dones]
        return obs, reward.astype(np.float32), dones, infos

    def close(self) -> None:
        pass

    def get_attr(self, attr_name: str, indices: Any = None) -> list[Any]:
        return [getattr(self, attr_name) for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
        setattr(self, attr_name, value)

    def env_method(self, method_name: str, *method_args: Any, indices: Any = None,
                   **method_kwargs: Any) -> list[Any]:
        return [getattr(self, method_name)(*method_args, **method_kwargs)
                for _ in self._get_indices(indices)]

    def env_is_wrapped(self, wrapper_class: type, indices: Any = None) -> list[bool]:
        # Episode statistics come from the adapter itself, as Monitor's would.
        return [wrapper_class is Monitor for _ in self._get_indices(indices)]

    def get_images(self) -> Sequence[np.ndarray | None]:
        return [None] * self.num_envs


def single_env_factory(env_kwargs: dict[str, Any],
                       render_mode: str | None = None) -> Callable[[], gym.Env]:
    """A picklable factory of one monitored ``TyreWear-v0`` (for Dummy/SubprocVecEnv).

    ``route="random"`` (:data:`~agents.routes.RANDOM_ROUTE`) gives every episode a road of its
    own (the training roads, :data:`~agents.routes.TRAINING_ROADS`, drawn from the env's own
    generator: seed the env for the same roads).
    """
    return _SingleEnvFactory(dict(env_kwargs), render_mode)


@dataclasses.dataclass
class _SingleEnvFactory:
    env_kwargs: dict[str, Any]
    render_mode: str | None = None

    def __call__(self) -> gym.Env:
        kwargs = dict(self.env_kwargs)
        if "route" in kwargs:
            kwargs["route"] = training_roads(kwargs["route"])
        env: gym.Env = gym.make(tyrewear_gym.ENV_ID, render_mode=self.render_mode, **kwargs)
        return Monitor(EpisodeMetricsWrapper(env), info_keywords=("is_success",))


def make_vec_env(n_envs: int, env_kwargs: dict[str, Any] | None = None, kind: str = "batched",
                 seed: int | None = None) -> VecEnv:
    """``n_envs`` environments as an SB3 VecEnv: ``"batched"`` (:class:`BatchedVecEnv`, the
    fastest), ``"dummy"`` (DummyVecEnv of single envs) or ``"subproc"`` (one process each).

    ``route="random"`` gives every car's every episode a road of its own (the training roads,
    :data:`~agents.routes.TRAINING_ROADS`), on every kind.
    """
    env_kwargs = dict(env_kwargs or {})
    if "route" in env_kwargs:
        env_kwargs["route"] = training_roads(env_kwargs["route"])
    if kind == "batched":
        venv: VecEnv = BatchedVecEnv(n_envs, **env_kwargs)
    elif kind in ("dummy", "subproc"):
        fns = [single_env_factory(env_kwargs) for _ in range(n_envs)]
        venv = DummyVecEnv(fns) if kind == "dummy" else SubprocVecEnv(fns)
    else:
        raise ValueError(f"vec_env={kind!r}: expected one of {list(VEC_ENV_KINDS)}")
    if seed is not None:
        venv.seed(seed)
    return venv


__all__ = ["VEC_ENV_KINDS", "BatchedVecEnv", "EpisodeMetrics", "EpisodeMetricsWrapper",
           "make_vec_env", "single_env_factory"]
