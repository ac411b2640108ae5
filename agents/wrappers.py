"""How a policy's action reaches the env: residual control, and the plain policy's steering gain.

**Residual control**: the policy corrects a hand-written controller instead of driving alone.

``action = clip(controller(obs) + scale * policy_action, -1, 1)`` (residual policy learning:
Silver et al., arXiv:1812.06298; Johannink et al., ICRA 2019). A policy whose output is zero
drives exactly like the controller, so training starts from a car that already stays on the
road and finishes, and spends its samples on what the controller does badly (here: how hard to
accelerate and brake for the tyres' sake) rather than on rediscovering lane keeping.

The same correction exists as a Gymnasium wrapper (single envs; rl-baselines3-zoo's
``env_wrapper`` hyperparameter can name it), as an SB3 VecEnv wrapper (for the batched env) and
as :func:`residual_action` (used by evaluation to drive a trained model).

**Steering gain** (:class:`SteeringGain`): a policy that drives alone asks, with its steering
action, for a share of the steering the car can use at its speed rather than of the wheels'
full lock. The env's steering action is the road-wheel angle as a fraction of
``VehicleParams.max_steer`` (0.6 rad), a range that parking needs and that at speed is mostly
beyond the tyres' grip; the gain ``v0^2 / (v^2 + v0^2)`` keeps the full range at rest and
narrows it as ``1 / v^2`` above ``v0``, so a full action asks for about the same lateral
acceleration at every speed (docs/MODEL.md section 13.3). Like the residual, it exists as a
Gymnasium wrapper, an SB3 VecEnv wrapper and a function (:func:`steering_gain_action`).
"""

from __future__ import annotations

import dataclasses
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper

from tyrewear_gym.checks import check_fields, field, number
from tyrewear_gym.drivers import CruiseController, EcoController
from tyrewear_gym.envs.observation import LAYOUT
from tyrewear_gym.envs.steering import steering_gain

from .optimum import Planner

#: Base controllers a residual policy may correct, by name. ``planner`` drives the road's
#: optimum at the reward's price of a second (:class:`~agents.optimum.Planner`): in training
#: (a batch, or single envs) it plans each road once, for the middle of the randomised
#: payload and air; evaluation plans each episode's own car (``TrainedAgent.start_episode``).
RESIDUAL_BASES = {"cruise": CruiseController, "eco": EcoController, "planner": Planner}
#: Largest residual authority accepted, as a fraction of the action's range: at 2 a policy
#: can turn the controller's full request into its opposite, and no further.
MAX_RESIDUAL_SCALE: float = 2.0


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
    pedal_scale: float = field(0.5, check=number, ge=0.0, le=MAX_RESIDUAL_SCALE)
    steer_scale: float = field(0.1, check=number, ge=0.0, le=MAX_RESIDUAL_SCALE)

    def __post_init__(self) -> None:
        if self.controller not in RESIDUAL_BASES:
            raise ValueError(f"residual controller {self.controller!r}: expected one of "
                             f"{list(RESIDUAL_BASES)}")
        check_fields(self)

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


class _ObservingWrapper(gym.Wrapper):
    """A single-env wrapper whose env action is a function of the policy's action and of the
    last raw observation (:meth:`env_action`)."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self._obs: np.ndarray | None = None

    def env_action(self, obs: np.ndarray, action: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def reset(self, **kwargs: Any) -> tuple[np.ndarray, dict[str, Any]]:
        self._obs, info = self.env.reset(**kwargs)
        return self._obs, info

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if self._obs is None:
            raise RuntimeError(f"{type(self).__name__}.step before reset")
        out = self.env.step(self.env_action(self._obs, action))
        self._obs = out[0]
        return out


class _ObservingVecEnv(VecEnvWrapper):
    """The VecEnv form of :class:`_ObservingWrapper`; it wraps the raw env (inside
    VecNormalize: what it reads are physical observations)."""

    def __init__(self, venv: VecEnv) -> None:
        super().__init__(venv)
        self._obs: np.ndarray | None = None

    def env_action(self, obs: np.ndarray, actions: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def reset(self) -> np.ndarray:
        self._obs = self.venv.reset()
        return self._obs

    def step_async(self, actions: np.ndarray) -> None:
        if self._obs is None:
            raise RuntimeError(f"{type(self).__name__}.step_async before reset")
        self.venv.step_async(self.env_action(self._obs, actions))

    def step_wait(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict[str, Any]]]:
        obs, rewards, dones, infos = self.venv.step_wait()
        self._obs = obs  # after autoreset: the first observation of a new episode
        return obs, rewards, dones, infos


class ResidualWrapper(_ObservingWrapper):
    """Single-env residual control (keyword arguments of :class:`ResidualConfig`)."""

    def __init__(self, env: gym.Env, **kwargs: Any) -> None:
        super().__init__(env)
        self.residual = ResidualConfig(**kwargs)
        self._base = self.residual.base()

    def reset(self, **kwargs: Any) -> tuple[np.ndarray, dict[str, Any]]:
        out = super().reset(**kwargs)
        plan_batch = getattr(self._base, "plan_batch", None)
        if plan_batch is not None:
            # As a batch does: the road's typical episode, solved once per road (a solve per
            # episode, for each one's own payload and air, would cost seconds every episode).
            plan_batch(self.env.unwrapped.config)
        return out

    def env_action(self, obs: np.ndarray, action: np.ndarray) -> np.ndarray:
        return residual_action(self._base, self.residual.scale, obs, action)


class ResidualVecEnv(_ObservingVecEnv):
    """VecEnv residual control (the controller reads physical observations)."""

    def __init__(self, venv: VecEnv, residual: ResidualConfig) -> None:
        super().__init__(venv)
        self.residual = residual
        self._base = residual.base()

    def reset(self) -> np.ndarray:
        obs = super().reset()
        plan_batch = getattr(self._base, "plan_batch", None)
        if plan_batch is not None:
            config = getattr(self.venv, "config", None)
            if config is None:
                raise ValueError(f"residual controller {self.residual.controller!r}: it plans "
                                 f"one road for all cars, and {type(self.venv).__name__} has no "
                                 "one road; expected the batched env (vec_env='batched'), or "
                                 "single envs wrapped in ResidualWrapper")
            plan_batch(config)
        return obs

    def env_action(self, obs: np.ndarray, actions: np.ndarray) -> np.ndarray:
        return residual_action(self._base, self.residual.scale, obs, actions)


@dataclasses.dataclass(frozen=True)
class SteeringGain:
    """The plain policy's steering gain: ``steer = a[1] v0^2 / (v^2 + v0^2)``.

    full_range_speed: ``v0``, m/s, the speed up to which the steering action keeps most of its
        range (6: at speed a full action then asks, kinematically, for ``max_steer v0^2 / L``
        = 0.6 x 36 / 2.64 = 8.2 m/s^2 of lateral acceleration on the default car, about what
        its tyres give on a dry road, where the env's full lock asks for 91 m/s^2 at 20 m/s).
    """

    full_range_speed: float = field(6.0, check=number, gt=0.0)

    def __post_init__(self) -> None:
        check_fields(self)

    def gain(self, obs: np.ndarray) -> np.ndarray:
        """The steering gain at each observation's speed, ``(...)`` of ``obs`` ``(..., n)``."""
        return steering_gain(LAYOUT.physical(obs, "speed"), self.full_range_speed)


def steering_gain_action(gain: SteeringGain, obs: np.ndarray,
                         policy_action: np.ndarray) -> np.ndarray:
    """The env's action for a plain policy's: its steering times the gain at ``obs``'s speed
    (``obs`` raw, unnormalised); the pedal as it is."""
    a = np.clip(np.asarray(policy_action, dtype=np.float64), -1.0, 1.0)
    a[..., 1] *= gain.gain(obs)
    return a.astype(np.float32)


def steering_gain_inverse(gain: SteeringGain, obs: np.ndarray,
                          env_action: np.ndarray) -> np.ndarray:
    """The policy action :func:`steering_gain_action` turns into ``env_action`` (clipped to
    [-1, 1] where the gain cannot reach it): a teacher's env actions as the policy's."""
    a = np.array(env_action, dtype=np.float64)
    a[..., 1] = np.clip(a[..., 1] / gain.gain(obs), -1.0, 1.0)
    return a.astype(np.float32)


class SteeringGainWrapper(_ObservingWrapper):
    """Single-env steering gain (keyword arguments of :class:`SteeringGain`)."""

    def __init__(self, env: gym.Env, **kwargs: Any) -> None:
        super().__init__(env)
        self.steering = SteeringGain(**kwargs)

    def env_action(self, obs: np.ndarray, action: np.ndarray) -> np.ndarray:
        return steering_gain_action(self.steering, obs, action)


class SteeringGainVecEnv(_ObservingVecEnv):
    """VecEnv steering gain (it reads the physical speed)."""

    def __init__(self, venv: VecEnv, steering: SteeringGain) -> None:
        super().__init__(venv)
        self.steering = steering

    def env_action(self, obs: np.ndarray, actions: np.ndarray) -> np.ndarray:
        return steering_gain_action(self.steering, obs, actions)
