"""Residual control: the policy corrects a hand-written controller instead of driving alone.

``action = clip(controller(obs) + scale * policy_action, -1, 1)`` (residual policy learning:
Silver et al., arXiv:1812.06298; Johannink et al., ICRA 2019). A policy whose output is zero
drives exactly like the controller, so training starts from a car that already stays on the
road and finishes, and spends its samples on what the controller does badly (here: how hard to
accelerate and brake for the tyres' sake) rather than on rediscovering lane keeping.

The same correction exists as a Gymnasium wrapper (single envs; rl-baselines3-zoo's
``env_wrapper`` hyperparameter can name it), as an SB3 VecEnv wrapper (for the batched env) and
as :func:`residual_action` (used by evaluation to drive a trained model).
"""

from __future__ import annotations

import dataclasses
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper

from tyrewear_gym.drivers import CruiseController, EcoController

from .optimum import Planner

#: Base controllers a residual policy may correct, by name. ``planner`` drives the road's
#: optimum at the reward's price of a second (:class:`~agents.optimum.Planner`): in training
#: (a batch, or single envs) it plans each road once, for the middle of the randomised
#: payload and air; evaluation plans each episode's own car (``TrainedAgent.start_episode``).
RESIDUAL_BASES = {"cruise": CruiseController, "eco": EcoController, "planner": Planner}


@dataclasses.dataclass(frozen=True)
class ResidualConfig:
    """A residual policy's base controller and authority.

    controller: name in :data:`RESIDUAL_BASES` ("cruise", "eco", "planner").
    pedal_scale: largest correction of the drive/brake fraction, - (0.5: the policy may
        halve a full-throttle request or turn a gentle brake into coasting).
    steer_scale: largest correction of the steering fraction, - (0.1 = 0.06 rad: enough to
        trim a line, too little to leave the road at speed; 0: the controller steers alone
        and the policy's steering output is ignored, as SAC's default has it, since its
        steering correction wore the tyres: docs/MODEL.md section 13.2).
    """

    controller: str = "cruise"
    pedal_scale: float = 0.5
    steer_scale: float = 0.1

    def __post_init__(self) -> None:
        if self.controller not in RESIDUAL_BASES:
            raise ValueError(f"residual controller {self.controller!r}: expected one of "
                             f"{list(RESIDUAL_BASES)}")
        for name in ("pedal_scale", "steer_scale"):
            if not 0.0 <= getattr(self, name) <= 2.0:
                raise ValueError(f"ResidualConfig.{name}={getattr(self, name)!r}: "
                                 "expected 0 <= scale <= 2")

    def base(self) -> CruiseController | EcoController | Planner:
        return RESIDUAL_BASES[self.controller]()

    @property
    def scale(self) -> np.ndarray:
        return np.array([self.pedal_scale, self.steer_scale])


def residual_action(base: Any, scale: np.ndarray, obs: np.ndarray,
                    policy_action: np.ndarray) -> np.ndarray:
    """``clip(base(obs) + scale * clip(policy_action), -1, 1)``; obs raw (unnormalised)."""
    base_action, _ = base.predict(obs)
    a = np.clip(np.asarray(policy_action, dtype=np.float64), -1.0, 1.0)
    return np.clip(base_action + scale * a, -1.0, 1.0).astype(np.float32)


class ResidualWrapper(gym.Wrapper):
    """Single-env residual control (keyword arguments of :class:`ResidualConfig`)."""

    def __init__(self, env: gym.Env, **kwargs: Any) -> None:
        super().__init__(env)
        self.residual = ResidualConfig(**kwargs)
        self._base = self.residual.base()
        self._obs: np.ndarray | None = None

    def reset(self, **kwargs: Any) -> tuple[np.ndarray, dict[str, Any]]:
        self._obs, info = self.env.reset(**kwargs)
        plan_batch = getattr(self._base, "plan_batch", None)
        if plan_batch is not None:
            # As a batch does: the road's typical episode, solved once per road (a solve per
            # episode, for each one's own payload and air, would cost seconds every episode).
            plan_batch(self.env.unwrapped.config)
        return self._obs, info

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if self._obs is None:
            raise RuntimeError("ResidualWrapper.step before reset")
        out = self.env.step(residual_action(self._base, self.residual.scale, self._obs, action))
        self._obs = out[0]
        return out


class ResidualVecEnv(VecEnvWrapper):
    """VecEnv residual control; wraps the raw env (inside VecNormalize: the controller reads
    physical observations)."""

    def __init__(self, venv: VecEnv, residual: ResidualConfig) -> None:
        super().__init__(venv)
        self.residual = residual
        self._base = residual.base()
        self._obs: np.ndarray | None = None
        self._actions: np.ndarray | None = None

    def reset(self) -> np.ndarray:
        self._obs = self.venv.reset()
        plan_batch = getattr(self._base, "plan_batch", None)
        if plan_batch is not None:
            config = getattr(self.venv, "config", None)
            if config is None:
                raise ValueError(f"residual controller {self.residual.controller!r}: it plans "
                                 f"one road for all cars, and {type(self.venv).__name__} has no "
                                 "one road; expected the batched env (vec_env='batched'), or "
                                 "single envs wrapped in ResidualWrapper")
            plan_batch(config)
        return self._obs

    def step_async(self, actions: np.ndarray) -> None:
        if self._obs is None:
            raise RuntimeError("ResidualVecEnv.step_async before reset")
        self.venv.step_async(residual_action(self._base, self.residual.scale, self._obs,
                                             actions))

    def step_wait(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict[str, Any]]]:
        obs, rewards, dones, infos = self.venv.step_wait()
        self._obs = obs  # after autoreset: the first observation of a new episode
        return obs, rewards, dones, infos
