"""Hand-written drivers for ``TyreWear-v0`` with the call of a stable-baselines3 model.

They live in the package, not among the agents, because the studies drive them too (the
validation's gentle and brisk drivers, the speed profile's check in the environment);
:mod:`agents` re-exports them for evaluation.

Every controller reads the observation alone (unscaled through
:data:`~tyrewear_gym.envs.observation.LAYOUT`), takes one ``(OBS_SIZE,)`` observation or a
batch ``(n, OBS_SIZE)`` and answers ``(action, state)`` like ``model.predict``, so evaluation
code treats controllers and trained models alike::

    >>> import gymnasium as gym, tyrewear_gym
    >>> from tyrewear_gym.drivers import CruiseController
    >>> env = gym.make("TyreWear-v0", route="straight")
    >>> obs, _ = env.reset(seed=0)
    >>> action, _ = CruiseController().predict(obs)
    >>> action.shape
    (2,)

The controllers share one steering law (:class:`PathFollower`) and one speed loop
(:class:`SpeedTracker`); they differ only in where their target speed comes from and in
their gains. In an env that keeps the lane itself (``TyreWear-v2``), they steer with
:class:`LaneTarget`, the offset to keep, and the env's lane-keeping law steers to it.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import Any

import numpy as np

from tyrewear_gym.envs.config import EnvConfig
from tyrewear_gym.envs.observation import (
    CURVATURE_PREVIEW_M,
    GRADE_PREVIEW_M,
    LAYOUT,
    OBS_SIZE,
    SPEED_LIMIT_PREVIEW_M,
)
from tyrewear_gym.envs.steering import stanley_angle, steering_gain
from tyrewear_gym.vehicle import VehicleParams

_VEHICLE = VehicleParams()
_OFFSET, _SCALE = LAYOUT.scales()
#: Curvature below which the road counts as straight, 1/m (keeps sqrt(a / k) finite).
MIN_CURVATURE = 1e-9


def unscale(obs: np.ndarray) -> np.ndarray:
    """Physical quantities of an observation batch ``(n, OBS_SIZE)``: ``x = value * scale +
    offset``."""
    return obs.astype(np.float64) * _SCALE + _OFFSET


def _column(x: np.ndarray, name: str) -> np.ndarray:
    return x[:, LAYOUT.index(name)]


def _block(x: np.ndarray, name: str) -> np.ndarray:
    return x[:, LAYOUT.slice(name)]


def _grade(x: np.ndarray) -> np.ndarray:
    """The road's grade under the car, from the grade preview's first entry (0 m ahead)."""
    return _block(x, "grade_preview")[:, GRADE_PREVIEW_M.index(0.0)]


def _as_batch(obs: np.ndarray) -> tuple[np.ndarray, bool]:
    """``(n, OBS_SIZE)`` view of ``obs`` and whether it was a single observation."""
    arr = np.asarray(obs)
    if arr.shape[-1] != OBS_SIZE or arr.ndim not in (1, 2):
        raise ValueError(f"observation of shape {arr.shape}: expected ({OBS_SIZE},) or "
                         f"(n, {OBS_SIZE})")
    return arr.reshape(-1, OBS_SIZE), arr.ndim == 1


def _interpolation_weights(at: float, grid: Sequence[float]) -> np.ndarray:
    """Weights ``w`` with ``values @ w == np.interp(at, grid, values)`` for any values."""
    eye = np.eye(len(grid))
    return np.array([np.interp(at, grid, row) for row in eye])


# ---------------------------------------------------------------------------------------------
# Shared building blocks
# ---------------------------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class PathFollower:
    """Stanley-type path following with curvature feed-forward (Hoffmann et al., ACC 2007).

    ``delta = atan(wheelbase * kappa_ahead) - heading_gain * heading_error
    - atan(offset_gain * offset / (speed + softening_speed)) - yaw_damping * (yaw_rate -
    speed * kappa_here)``, the road-wheel angle in rad, divided by ``max_steer`` for the action.

    wheelbase: m (the car's, 2.64). max_steer: rad, the action's full scale (0.6).
    feedforward_preview: m ahead at which the curvature feed-forward is read (the steering is
        rate limited to 1 rad/s, so it must turn in before the bend; 10 m, the first preview).
    heading_gain: rad of steer per rad of heading error (1.0).
    offset_gain: 1/s, Stanley's cross-track gain (1.0: converges in ~1 s at any speed).
    softening_speed: m/s, keeps the cross-track term bounded at standstill (2).
    yaw_damping: rad of steer per rad/s of yaw-rate error (0.05), damps the yaw mode.
    full_range_speed: m/s, the env's ``steering_full_range_speed`` (``TyreWear-v1``: 6), whose
        steering action is the angle's share of ``max_steer`` times
        :func:`~tyrewear_gym.envs.steering.steering_gain`; ``None`` (``TyreWear-v0``): the
        share alone.
    """

    wheelbase: float = _VEHICLE.wheelbase
    max_steer: float = _VEHICLE.max_steer
    feedforward_preview: float = CURVATURE_PREVIEW_M[0]
    heading_gain: float = 1.0
    offset_gain: float = 1.0
    softening_speed: float = 2.0
    yaw_damping: float = 0.05
    full_range_speed: float | None = None

    def steer(self, x: np.ndarray) -> np.ndarray:
        """Steering action in [-1, 1] for unscaled observations ``x`` (n, OBS_SIZE)."""
        speed = np.maximum(_column(x, "speed"), 0.0)
        kappa = _block(x, "curvature_preview")
        kappa_ahead = kappa @ _interpolation_weights(self.feedforward_preview,
                                                     CURVATURE_PREVIEW_M)
        yaw_error = _column(x, "yaw_rate") - speed * kappa[:, 0]
        delta = stanley_angle(0.0, _column(x, "lateral_offset"), _column(x, "heading_error"),
                              speed, kappa_ahead, self.wheelbase, 0.0, self.heading_gain,
                              self.offset_gain, self.softening_speed) - self.yaw_damping * yaw_error
        scale = self.max_steer
        if self.full_range_speed is not None:
            # The env's gain is at the forward speed as it is, reversing included.
            scale = scale * steering_gain(_column(x, "speed"), self.full_range_speed)
        return np.clip(delta / scale, -1.0, 1.0)


@dataclasses.dataclass(frozen=True)
class LaneTarget:
    """The steering action of an env whose lane-keeping law steers
    (``EnvConfig.steering_keeps_lane``, ``TyreWear-v2``): the lateral offset to keep, as a
    share of the road's half width (-1 to 1, left positive; 0: the centreline)."""

    offset: float = 0.0

    def __post_init__(self) -> None:
        if not (isinstance(self.offset, int | float) and -1.0 <= self.offset <= 1.0):
            raise ValueError(f"LaneTarget.offset={self.offset!r}: expected a number in "
                             "[-1, 1], a share of the half width")

    def steer(self, x: np.ndarray) -> np.ndarray:
        """Steering action for unscaled observations ``x`` (n, OBS_SIZE): the offset kept."""
        return np.full(x.shape[0], float(self.offset))


#: What a controller steers with: its own law, or the env's lane keeping.
Steering = PathFollower | LaneTarget


def steering_for(config: EnvConfig) -> Steering:
    """The steering a hand-written driver needs in an env of ``config``: the centreline as
    its offset where the env keeps the lane (``TyreWear-v2``), else the path follower at the
    env's steering gain (``TyreWear-v0`` and ``-v1``)."""
    if config.steering_keeps_lane:
        return LaneTarget()
    return PathFollower(full_range_speed=config.steering_full_range_speed)


@dataclasses.dataclass(frozen=True)
class SpeedTracker:
    """Proportional speed loop with feed-forward of the driving resistance and, optionally, of
    a planned acceleration.

    ``u = (F_resist(v) + mass * (a_ff + gain * (v_target - v))) / F_max``, the acceleration
    clipped to the limits; drive and brake forces are the wheel torques over the rolling
    radius. The resistance is the car's own model: aerodynamic drag, the tyres' rolling
    resistance ``f_r0 (1 + v / V_ref) m g cos(theta)`` (Wong 2008, as ``TyreParams``) and the
    grade's ``m g sin(theta)``, so the loop holds its target without a steady error.

    gain: 1/s, the speed loop's bandwidth (1.0: a speed error of 1 m/s asks 1 m/s^2).
    max_accel: m/s^2, the largest acceleration asked (3.0). max_decel: m/s^2 (4.0).
    vehicle: the car whose mass, drag, tyres and actuators the loop assumes.
    """

    gain: float = 1.0
    max_accel: float = 3.0
    max_decel: float = 4.0
    vehicle: VehicleParams = _VEHICLE

    def resistance(self, speed: np.ndarray, grade: np.ndarray | float = 0.0) -> np.ndarray:
        """Drag, rolling resistance and the grade's pull at ``speed`` (m/s) on a road of
        ``grade`` (rise over run), N."""
        p, tyre = self.vehicle, self.vehicle.tyre
        drag = 0.5 * p.air_density * p.drag_coefficient * p.frontal_area * speed ** 2
        cos_theta = 1.0 / np.sqrt(1.0 + np.square(grade))
        rolling = tyre.rr_coeff * (1.0 + np.abs(speed) / tyre.rr_speed_ref) * p.weight
        return drag + (rolling + p.weight * np.asarray(grade)) * cos_theta

    def pedal(self, speed: np.ndarray, target: np.ndarray,
              feedforward: np.ndarray | float = 0.0,
              grade: np.ndarray | float = 0.0) -> np.ndarray:
        """Drive (> 0) / brake (< 0) action in [-1, 1]; ``feedforward`` is a planned
        acceleration, m/s^2, ``grade`` the road's here."""
        accel = np.clip(feedforward + self.gain * (target - speed), -self.max_decel,
                        self.max_accel)
        force = self.vehicle.mass * accel + self.resistance(speed, grade)
        radius = self.vehicle.rolling_radius
        drive = force / (self.vehicle.max_drive_torque / radius)
        brake = force / (self.vehicle.max_brake_torque / radius)
        return np.clip(np.where(force >= 0, drive, brake), -1.0, 1.0)


@dataclasses.dataclass(frozen=True)
class SpeedPlanner:
    """The speed to hold now: the target, capped by the speed limits and the bends ahead.

    A bend of curvature ``k`` at distance ``d`` allows ``v_c = sqrt(lateral_accel_limit /
    |k|)`` there, so now at most ``sqrt(v_c^2 + 2 * planning_decel * max(d - margin, 0))``;
    speed limits ahead are anticipated the same way.

    lateral_accel_limit: m/s^2 in bends (3.0: comfortable; tyres grip to ~9).
    planning_decel: m/s^2, the deceleration planned into bends and lower limits (1.5).
    anticipation_margin: m, the slowing is planned to end this far before the bend (10).
    limit_fraction: share of the speed limit to hold at most (0.98: keeps the P loop's
        overshoot under the limit, which is penalised).
    min_speed: m/s, floor of the planned speed (3), so a tight preview never stops the car.
    respect_bends: cap by the bends (True); False caps by the speed limits only.
    """

    lateral_accel_limit: float = 3.0
    planning_decel: float = 1.5
    anticipation_margin: float = 10.0
    limit_fraction: float = 0.98
    min_speed: float = 3.0
    respect_bends: bool = True

    def plan(self, x: np.ndarray, target: np.ndarray,
             lag_time: float = 0.0) -> np.ndarray:
        """Planned speed, m/s, (n,), for unscaled observations and target speeds (n,).

        ``lag_time`` (s) is how far the speed loop trails its target: the slowing for a bend
        or a lower limit is planned to end that much earlier (``v * lag_time`` metres), so
        the car arrives at the limit, not above it.
        """
        kappa = np.abs(_block(x, "curvature_preview"))
        corner = np.sqrt(self.lateral_accel_limit / np.maximum(kappa, MIN_CURVATURE))
        limits = _block(x, "speed_limit_preview") * self.limit_fraction
        v = np.minimum(target, limits[:, 0])
        caps = [(limits, SPEED_LIMIT_PREVIEW_M)]
        if self.respect_bends:
            caps.append((corner, CURVATURE_PREVIEW_M))
        margin = self.anticipation_margin + _column(x, "speed")[:, None] * lag_time
        for speeds, distances in caps:
            ahead = np.maximum(np.asarray(distances)[None, :] - margin, 0.0)
            reachable = np.sqrt(speeds ** 2 + 2.0 * self.planning_decel * ahead)
            v = np.minimum(v, reachable.min(axis=1))
        return np.maximum(v, self.min_speed)


class _Controller:
    """Base of the controllers: SB3's ``predict`` over :meth:`desired_speed`."""

    steering: Steering
    speed: SpeedTracker
    planner: SpeedPlanner

    def desired_speed(self, x: np.ndarray) -> np.ndarray:
        """The speed the controller wants before the planner's caps, m/s, (n,)."""
        raise NotImplementedError

    def act(self, x: np.ndarray) -> np.ndarray:
        """Actions (n, 2) for unscaled observations (n, OBS_SIZE)."""
        v = _column(x, "speed")
        target = self.planner.plan(x, self.desired_speed(x), 1.0 / self.speed.gain)
        return np.stack([self.speed.pedal(v, target, grade=_grade(x)), self.steering.steer(x)],
                        axis=1)

    def predict(self, observation: np.ndarray, state: Any = None,
                episode_start: np.ndarray | None = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        """``(action, state)`` like :meth:`stable_baselines3.common.base_class.BaseAlgorithm.
        predict`; the controllers are memoryless, so ``state`` is returned unchanged."""
        batch, single = _as_batch(observation)
        action = self.act(unscale(batch)).astype(np.float32)
        return (action[0] if single else action), state


@dataclasses.dataclass
class CruiseController(_Controller):
    """Holds ``target_speed``, capped by the speed limit and the bends ahead.

    target_speed: m/s (25: 90 km/h, the country road's limit). lateral_accel_limit: m/s^2 in
    bends (3.0). planning_decel: m/s^2 into bends (2.0). limit_fraction: share of the speed
    limit held at most (0.98, :class:`SpeedPlanner`). speed, steering: the shared loops.
    """

    target_speed: float = 25.0
    lateral_accel_limit: float = 3.0
    planning_decel: float = 2.0
    limit_fraction: float = SpeedPlanner.limit_fraction
    speed: SpeedTracker = dataclasses.field(default_factory=SpeedTracker)
    steering: Steering = dataclasses.field(default_factory=PathFollower)

    def __post_init__(self) -> None:
        self.planner = SpeedPlanner(lateral_accel_limit=self.lateral_accel_limit,
                                    planning_decel=self.planning_decel,
                                    limit_fraction=self.limit_fraction)

    def desired_speed(self, x: np.ndarray) -> np.ndarray:
        return np.full(x.shape[0], self.target_speed)


#: The careful driver's gentle speed loop: half the bandwidth, 1 m/s^2 either way.
ECO_SPEED = SpeedTracker(gain=0.5, max_accel=1.0, max_decel=1.5)


@dataclasses.dataclass
class EcoController(CruiseController):
    """The careful human driver: gentle acceleration and braking, slower and earlier into bends.

    Defaults: 22 m/s target (80 km/h), 2.0 m/s^2 in bends, 1.0 m/s^2 planned deceleration
    (so bends are anticipated from twice as far), a speed loop limited to 1 m/s^2 accelerating
    and 1.5 m/s^2 braking.
    """

    target_speed: float = 22.0
    lateral_accel_limit: float = 2.0
    planning_decel: float = 1.0
    speed: SpeedTracker = dataclasses.field(default_factory=lambda: ECO_SPEED)


@dataclasses.dataclass
class ProfileController(CruiseController):
    """Follows a speed-against-distance profile, capped by the limits and bends as the others.

    distance_m, speed_mps: the profile (distance increasing, m; speed, m/s), linearly
    interpolated. finish_distance: m, the distance at which the observation's ``progress``
    is 1 (``EnvConfig.finish_distance``; the route's length times its laps).
    respect_bends: cap the profile by the planner (True; False follows it as given, for
    profiles that already hold the friction limits, still capped by the speed limit).
    """

    distance_m: Sequence[float] = (0.0, 1.0)
    speed_mps: Sequence[float] = (20.0, 20.0)
    finish_distance: float = 1000.0
    respect_bends: bool = True
    lateral_accel_limit: float = 4.0

    def __post_init__(self) -> None:
        super().__post_init__()
        self._d = np.asarray(self.distance_m, dtype=np.float64)
        self._v = np.asarray(self.speed_mps, dtype=np.float64)
        if self._d.ndim != 1 or self._d.shape != self._v.shape or self._d.size < 2:
            raise ValueError("distance_m and speed_mps: expected 1-D sequences of the same "
                             "length >= 2")
        if np.any(np.diff(self._d) <= 0):
            raise ValueError("distance_m: expected strictly increasing distances")
        if not self.finish_distance > 0:
            raise ValueError(f"finish_distance={self.finish_distance!r}: expected > 0 m")
        self.planner = dataclasses.replace(self.planner, respect_bends=self.respect_bends)
        # The profile's own acceleration, d(v^2/2)/ds, fed forward so the speed loop does not
        # lag behind a profile that speeds up or slows down.
        self._a = np.gradient(0.5 * self._v ** 2, self._d)

    @classmethod
    def from_csv(cls, path: str, finish_distance: float, **kwargs: Any) -> ProfileController:
        """A controller from a CSV file with ``distance_m`` and ``speed_mps`` columns."""
        data = np.genfromtxt(path, delimiter=",", names=True)
        names = data.dtype.names or ()
        if "distance_m" not in names or "speed_mps" not in names:
            raise ValueError(f"{path}: expected columns distance_m, speed_mps; found {names}")
        return cls(distance_m=data["distance_m"].tolist(), speed_mps=data["speed_mps"].tolist(),
                   finish_distance=finish_distance, **kwargs)

    def desired_speed(self, x: np.ndarray) -> np.ndarray:
        s = _column(x, "progress") * self.finish_distance
        return np.interp(s, self._d, self._v)

    def act(self, x: np.ndarray) -> np.ndarray:
        """As the others, plus the profile's acceleration where the planner leaves it be."""
        v = _column(x, "speed")
        desired = self.desired_speed(x)
        target = self.planner.plan(x, desired, 1.0 / self.speed.gain)
        s = _column(x, "progress") * self.finish_distance
        feedforward = np.where(target >= desired, np.interp(s, self._d, self._a), 0.0)
        return np.stack([self.speed.pedal(v, target, feedforward, _grade(x)),
                         self.steering.steer(x)], axis=1)


@dataclasses.dataclass
class RandomAgent:
    """Uniform random actions in [-1, 1]^2 (a baseline); ``seed`` makes them repeatable."""

    seed: int | None = None

    def __post_init__(self) -> None:
        self._rng = np.random.default_rng(self.seed)

    def predict(self, observation: np.ndarray, state: Any = None,
                episode_start: np.ndarray | None = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        batch, single = _as_batch(observation)
        action = self._rng.uniform(-1.0, 1.0, size=(batch.shape[0], 2)).astype(np.float32)
        return (action[0] if single else action), state
