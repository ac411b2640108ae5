"""A teacher's start for a policy that drives alone: behaviour cloning before RL (``--teacher``).

An RL policy that starts from random weights has to find out, by exploring, that the car must
be driven off from rest and steered round the first bend before anything pays; with SB3's
Gaussian policies it can also lose that knowledge for good, once its mean at some state lies
so far beyond the action's bounds that every sample is clipped to the same action (measured: a
seed of ``train.py --no-residual`` whose mean torque at rest was -1.9 with std 0.26 stalled in
every held-out episode). A teacher avoids both. When training starts:

1. the teacher drives demonstration episodes from rest in the run's training env (its
   payloads and air randomised as in training; the rolling starts left out, since the
   optimum is solved from rest), each executed action perturbed by Gaussian noise of std
   ``noise`` while the teacher's own action is recorded, so that the demonstrations cover the
   states a noisy policy reaches and show the way back from them (Laskey et al., "DART: Noise
   Injection for Robust Imitation Learning", CoRL 2017);
2. the policy's mean action (PPO's and A2C's Gaussian policies) is fitted to the recorded
   actions by least squares (behaviour cloning). The critic is left to RL: fitted to the
   demonstrations' discounted returns as well (tried), it made the evaluation returns of
   the first 300k steps worse in both seeds tried;
3. a Gaussian policy's state-independent action std is set to ``std``: the cloned policy then
   explores around the teacher rather than with SB3's initial std of 1, which clips a third
   of its torque samples to full brake or full drive.

During RL, :class:`TeacherRehearsal` fits the mean to the demonstrations again after every
rollout (``TeacherConfig.rehearsal`` minibatches): without it PPO forgot the clone in part
(held out on country, the three seeds finished 19, 15 and 2 of 20; with it, 20 of 20 each;
docs/MODEL.md section 13, runs 22 and 25). :class:`TeacherCallback` does all of it inside any
SB3 training loop (``train.py --teacher``, or rl-baselines3-zoo's ``callback:`` list).

The teachers are the hand-written controllers (:mod:`tyrewear_gym.drivers`) and ``optimum``:
:class:`~tyrewear_gym.drivers.ProfileController` on the route's wear-optimal speed profile at
the reward's own price of time (``RewardWeights.time / RewardWeights.wear`` mm^3 per second):
:class:`~agents.optimum.Planner`'s plan for the run's route and its typical episode (the mean
payload, the air's mean temperature, from the configured start).

The demonstration steps are counted apart from the RL budget (``TeacherResult.steps``) and the
cloning's wall time is part of the run's.
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
import torch
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.policies import ActorCriticPolicy
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper, VecNormalize

from tyrewear_gym.checks import check_fields, field, integer, number
from tyrewear_gym.drivers import CruiseController, EcoController, steering_for
from tyrewear_gym.envs import EnvConfig

from .optimum import FrontUnavailable, Planner, reward_time_weight, unplannable
from .vec_env import BatchedVecEnv
from .wrappers import (
    SteeringGain,
    SteeringGainVecEnv,
    SteeringGainWrapper,
    steering_gain_inverse,
)

#: The teachers ``--teacher`` accepts.
TEACHERS = ("optimum", "cruise", "eco")


class TeacherError(ValueError):
    """A teacher that cannot teach this run (its action mode, its route)."""


@dataclasses.dataclass(frozen=True)
class ActionSpread:
    """A standard deviation per action, in the action's [-1, 1] units: torque (``a[0]``) and
    steering (``a[1]``)."""

    torque: float = field(0.3, check=number, ge=0.0)
    steer: float = field(0.05, check=number, ge=0.0)

    def __post_init__(self) -> None:
        check_fields(self)

    def as_array(self) -> np.ndarray:
        """``(2,)`` in the action's order."""
        return np.array([self.torque, self.steer])


@dataclasses.dataclass(frozen=True)
class TeacherConfig:
    """How a policy is cloned from a teacher before RL.

    teacher: one of :data:`TEACHERS`. steps: demonstration env steps, all cars together
    (40,000: about 16 episodes on country). cars: cars driven at once (4).
    noise: std of the Gaussian noise on each executed action (DART): 0.3 on the torque, 0.05
    on the steering. The steering is the sensitive one: with 0.1 on it (3.4 degrees of
    road-wheel angle), CruiseController, whose loop corrects it, finished none of 18 episodes
    on country (12,000 steps of four cars, :func:`demonstrations`), while with 0.05 it
    finished all four it drove. epochs: passes over the demonstrations (20). batch_size: samples
    per gradient step (256). learning_rate: Adam's (1e-3). std: a Gaussian policy's action std
    after cloning (the noise the demonstrations were driven with). rehearsal: minibatches of
    the demonstrations the policy's mean is fitted to again after every rollout of RL
    (:class:`TeacherRehearsal`; 0: cloned at the start only). 32 against PPO's 320 of its own
    per rollout (SB3's defaults: 2048 steps, 10 epochs of batches of 64).
    """

    teacher: str = "optimum"
    steps: int = field(40_000, check=integer, ge=1)
    cars: int = field(4, check=integer, ge=1)
    noise: ActionSpread = dataclasses.field(default_factory=ActionSpread)
    epochs: int = field(20, check=integer, ge=1)
    batch_size: int = field(256, check=integer, ge=1)
    learning_rate: float = field(1e-3, check=number, gt=0.0)
    std: ActionSpread = dataclasses.field(default_factory=ActionSpread)
    rehearsal: int = field(32, check=integer, ge=0)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> TeacherConfig:
        """The config :func:`dataclasses.asdict` wrote (``teacher.json``)."""
        spreads = {k: ActionSpread(**data[k]) for k in ("noise", "std") if k in data}
        return cls(**{**data, **spreads})

    def __post_init__(self) -> None:
        if self.teacher not in TEACHERS:
            raise TeacherError(f"teacher={self.teacher!r}: expected one of {list(TEACHERS)}")
        for name in ("noise", "std"):
            if not isinstance(getattr(self, name), ActionSpread):
                raise TeacherError(f"TeacherConfig.{name}={getattr(self, name)!r}: expected "
                                   "an ActionSpread(torque, steer)")
        check_fields(self)
        if not np.all(self.std.as_array() > 0.0):
            raise TeacherError(f"TeacherConfig.std={self.std!r}: expected > 0 for both "
                               "actions (a Gaussian's log std)")


@dataclasses.dataclass(frozen=True)
class TeacherResult:
    """What cloning did: steps (demonstration env steps), episodes (demonstrations that ended),
    finished (of those, the share that reached the finish), loss (the fit's mean squared
    error over the last epoch, action units squared), seconds (wall time, demonstrations and
    fit)."""

    steps: int
    episodes: int
    finished: float
    loss: float
    seconds: float


Policy = Callable[[np.ndarray], np.ndarray]


def optimum_speed_time_weight(config: EnvConfig) -> float:
    """The reward's price of a second of trip time in tread, mm^3/s: what the optimum the
    ``optimum`` teacher drives is solved for."""
    try:
        return reward_time_weight(config.reward)
    except FrontUnavailable as exc:
        raise TeacherError(f"the optimum teacher: {exc}") from None


def check_teacher(name: str, config: EnvConfig) -> None:
    """Raise :class:`TeacherError` unless the teacher ``name`` can drive the env ``config``:
    every teacher drives torque actions, and the optimum needs wear priced and one lap to
    plan. Cheap (nothing is solved or driven), so runs and sweeps check it before they start."""
    if name not in TEACHERS:
        raise TeacherError(f"teacher={name!r}: expected one of {list(TEACHERS)}")
    if config.action_mode.value != "torque":
        raise TeacherError(f"teacher={name!r} with action_mode={config.action_mode.value!r}: "
                           "the teachers drive torque actions only; expected "
                           "action_mode='torque'")
    if name == "optimum":
        optimum_speed_time_weight(config)  # wear must be priced
        problem = unplannable(config.action_mode.value, config.laps)
        if problem is not None:
            raise TeacherError(f"the optimum teacher: {problem}; expected laps=1")


def make_teacher(name: str, config: EnvConfig) -> Policy:
    """The teacher ``name`` as a function from unscaled-to-the-env observations ``(n, OBS_SIZE)``
    to actions ``(n, 2)`` in [-1, 1], steering as the env asks
    (:func:`~tyrewear_gym.drivers.steering_for`)."""
    check_teacher(name, config)
    if name == "cruise":
        controller = CruiseController(steering=steering_for(config))
    elif name == "eco":
        controller = EcoController(steering=steering_for(config))
    elif name == "optimum":
        controller = Planner()
        try:
            controller.plan_batch(config)
        except FrontUnavailable as exc:
            raise TeacherError(f"the optimum teacher: {exc}") from None
    else:
        raise TeacherError(f"teacher={name!r}: expected one of {list(TEACHERS)}")
    return lambda obs: controller.predict(obs)[0]


@dataclasses.dataclass(frozen=True)
class Demonstrations:
    """What the teacher showed, step by step of ``cars`` cars driven at once.

    obs: ``(steps, cars, OBS_SIZE)`` what the cars observed (before any VecNormalize).
    actions: ``(steps, cars, 2)`` the teacher's actions there (not the noisy ones executed).
    rewards: ``(steps, cars)`` the env's rewards for the executed actions. dones: ``(steps,
    cars)`` whether the car's episode ended with that step. finished: of the episodes that
    ended, the share that reached the finish.
    """

    obs: np.ndarray
    actions: np.ndarray
    rewards: np.ndarray
    dones: np.ndarray
    finished: float

    @property
    def episodes(self) -> int:
        """Episodes that ended within the demonstrations."""
        return int(self.dones.sum())

    @property
    def steps(self) -> int:
        """Env steps, all cars together."""
        return int(self.dones.size)


def demonstrations(venv: VecEnv, teacher: Policy, cfg: TeacherConfig,
                   rng: np.random.Generator) -> Demonstrations:
    """``cfg.steps`` steps (all cars together) of ``venv`` driven by the teacher plus noise
    (module docstring)."""
    n = venv.num_envs
    rounds = -(-cfg.steps // n)
    obs = venv.reset()
    seen = np.empty((rounds, n, venv.observation_space.shape[0]), dtype=np.float32)
    taught = np.empty((rounds, n, 2), dtype=np.float32)
    rewards = np.empty((rounds, n))
    ended = np.empty((rounds, n), dtype=bool)
    finished = 0
    for k in range(rounds):
        action = np.clip(np.asarray(teacher(obs), dtype=np.float32), -1.0, 1.0)
        seen[k], taught[k] = obs, action
        noisy = np.clip(action + cfg.noise.as_array() * rng.standard_normal(action.shape),
                        -1.0, 1.0)
        obs, rewards[k], ended[k], infos = venv.step(noisy.astype(np.float32))
        finished += sum(bool(info.get("is_success", False))
                        for done, info in zip(ended[k], infos, strict=True) if done)
    episodes = int(ended.sum())
    return Demonstrations(seen, taught, rewards, ended,
                          finished / episodes if episodes else float("nan"))


def _fit(policy: ActorCriticPolicy, optimiser: torch.optim.Optimizer, x: torch.Tensor,
         y: torch.Tensor, batches: Sequence[torch.Tensor]) -> float:
    """Least-squares steps of the policy's mean towards ``y`` at ``x``, one per index batch;
    the mean squared error over them."""
    policy.set_training_mode(True)
    total, count = 0.0, 0
    for batch in batches:
        mean = policy.get_distribution(x[batch]).distribution.mean
        loss = torch.mean((mean - y[batch]) ** 2)
        optimiser.zero_grad()
        loss.backward()
        optimiser.step()
        total += float(loss.detach()) * batch.numel()
        count += batch.numel()
    policy.set_training_mode(False)
    return total / max(count, 1)


def _optimiser(policy: ActorCriticPolicy, cfg: TeacherConfig) -> torch.optim.Optimizer:
    """Adam over everything but the std, which cloning sets and RL learns."""
    return torch.optim.Adam([p for name, p in policy.named_parameters() if name != "log_std"],
                            lr=cfg.learning_rate)


def _check_policy(model: BaseAlgorithm) -> ActorCriticPolicy:
    policy = model.policy
    if not isinstance(policy, ActorCriticPolicy) or not hasattr(policy, "log_std"):
        raise TeacherError(f"{type(model).__name__}: cloning fits an actor-critic with a "
                           "Gaussian policy (PPO, A2C)")
    return policy


def clone(model: BaseAlgorithm, obs: np.ndarray, actions: np.ndarray, cfg: TeacherConfig,
          seed: int) -> float:
    """Fit ``model``'s mean action to ``actions`` at ``obs`` (least squares); returns the last
    epoch's mean squared error. The policy's std is then set to ``cfg.std``.

    ``model``: an actor-critic with a Gaussian policy (PPO, A2C), whose mean is unbounded: the
    teacher's actions inside [-1, 1] are fitted as they are."""
    policy = _check_policy(model)
    generator = torch.Generator().manual_seed(seed)
    x = torch.as_tensor(obs, dtype=torch.float32)
    y = torch.as_tensor(actions, dtype=torch.float32)
    optimiser = _optimiser(policy, cfg)
    loss = float("nan")
    for _ in range(cfg.epochs):
        loss = _fit(policy, optimiser, x, y,
                    torch.randperm(x.shape[0], generator=generator).split(cfg.batch_size))
    with torch.no_grad():
        policy.log_std.copy_(torch.as_tensor(np.log(cfg.std.as_array())))
    return loss


class TeacherRehearsal:
    """Keeps the teacher's lesson during RL: each :meth:`step`, ``TeacherConfig.rehearsal``
    least-squares steps of ``policy``'s mean towards the demonstrations (minibatches drawn at
    random). :class:`TeacherCallback` takes one after every rollout, alongside the
    algorithm's own update; without them PPO fine-tuning forgot parts of the clone (module
    docstring).

    ``obs`` are what the policy sees, or, with ``normalize`` (the training VecNormalize's
    ``normalize_obs``), the raw observations that it scales at every step: its running
    statistics keep adapting during RL, and a rehearsal on observations scaled by the
    statistics of the start would pull the policy towards inputs it no longer sees."""

    def __init__(self, policy: ActorCriticPolicy, obs: np.ndarray, actions: np.ndarray,
                 cfg: TeacherConfig, seed: int,
                 normalize: Callable[[np.ndarray], np.ndarray] | None = None) -> None:
        self.policy = policy
        self.obs = np.asarray(obs, dtype=np.float32)
        self.normalize = normalize
        self.y = torch.as_tensor(actions, dtype=torch.float32)
        self.cfg = cfg
        self.generator = torch.Generator().manual_seed(seed)
        self.optimiser = _optimiser(policy, cfg)

    @property
    def x(self) -> torch.Tensor:
        """The demonstrations' observations as the policy sees them now."""
        seen = self.obs if self.normalize is None else self.normalize(self.obs)
        return torch.as_tensor(np.asarray(seen), dtype=torch.float32)

    def step(self) -> float:
        """One rehearsal; the mean squared error over its minibatches."""
        draws = torch.randint(self.obs.shape[0], (self.cfg.rehearsal, self.cfg.batch_size),
                              generator=self.generator)
        return _fit(self.policy, self.optimiser, self.x, self.y, draws)


def env_kwargs_of(config: EnvConfig) -> dict[str, Any]:
    """``TyreWear-v0`` keyword arguments that make ``config`` again."""
    return {f.name: getattr(config, f.name) for f in dataclasses.fields(config)}


def training_env_config(venv: VecEnv) -> EnvConfig:
    """The :class:`EnvConfig` of the cars a model trains on, below its VecEnv wrappers (ours,
    or the DummyVecEnv/SubprocVecEnv of ``TyreWear-v0`` that rl-baselines3-zoo builds)."""
    while isinstance(venv, VecEnvWrapper):
        venv = venv.venv
    if isinstance(venv, BatchedVecEnv):
        return venv.config
    try:
        config = venv.get_attr("config", [0])[0]
    except AttributeError:
        config = None
    if not isinstance(config, EnvConfig):
        raise TeacherError(f"{type(venv).__name__}: its first env has no TyreWear-v0 "
                           "config; the teacher drives TyreWear-v0 only")
    return config


class Lesson(NamedTuple):
    """What :func:`teach` gives: what cloning did, and the rehearsal that keeps it during RL
    (None when ``TeacherConfig.rehearsal`` is 0)."""

    result: TeacherResult
    rehearsal: TeacherRehearsal | None


def steering_gain_of(venv: VecEnv | None) -> SteeringGain | None:
    """The steering gain a training VecEnv applies to the policy's actions, if any: a
    :class:`~agents.wrappers.SteeringGainVecEnv` in its chain of VecEnv wrappers (train.py), or
    :class:`~agents.wrappers.SteeringGainWrapper` around its envs (rl-baselines3-zoo's
    ``env_wrapper``)."""
    while venv is not None:
        if isinstance(venv, SteeringGainVecEnv):
            return venv.steering
        if not isinstance(venv, VecEnvWrapper):
            break
        venv = venv.venv
    if venv is not None and venv.env_is_wrapped(SteeringGainWrapper)[0]:
        return venv.get_attr("steering", indices=[0])[0]
    return None


def vecnormalize_of(venv: VecEnv | None) -> VecNormalize | None:
    """The VecNormalize in a training VecEnv's chain of wrappers (train.py's is the outermost;
    rl-baselines3-zoo's too), or None: what scales the observations the policy sees."""
    while isinstance(venv, VecEnvWrapper):
        if isinstance(venv, VecNormalize):
            return venv
        venv = venv.venv
    return None


def teach(model: BaseAlgorithm, config: EnvConfig, cfg: TeacherConfig, seed: int,
          clone_policy: bool = True) -> Lesson:
    """Clone ``model`` from ``cfg.teacher`` (module docstring); returns the :class:`Lesson`.
    ``config``: the env the model trains on (its randomised starts are left out: the
    demonstrations start from rest). ``clone_policy=False`` only drives the demonstrations
    and makes the rehearsal (a resumed run, whose policy was cloned when it started).

    Under a training VecNormalize that normalises observations, its running statistics first
    take in the demonstrations' observations (a new run only: a resumed run's are its own),
    and the fit and the rehearsal scale them by the statistics of the moment, so the policy is
    fitted on the inputs it will see."""
    start = time.perf_counter()
    policy = _check_policy(model)
    demo_config = config.replace(randomisation=dataclasses.replace(
        config.randomisation, initial_speed=None, standing_starts=0.0))
    teacher = make_teacher(cfg.teacher, demo_config)
    venv = BatchedVecEnv(cfg.cars, **env_kwargs_of(demo_config))
    venv.seed(seed)
    try:
        demo = demonstrations(venv, teacher, cfg, np.random.default_rng(seed))
    finally:
        venv.close()
    # The policy sees what its training env gives it: VecNormalize's scaling, if any.
    obs = demo.obs.reshape(-1, demo.obs.shape[-1])
    actions = demo.actions.reshape(-1, 2)
    train_env = model.get_env()
    steering = steering_gain_of(train_env)
    if steering is not None:  # the policy's steering action, which the gain makes the env's
        actions = steering_gain_inverse(steering, obs, actions)
    normalizer = vecnormalize_of(train_env)
    normalize = None
    if normalizer is not None and normalizer.norm_obs:
        if clone_policy and normalizer.training:
            # Fitted on the initial statistics (mean 0, variance 1), the clone would be fitted
            # to inputs the policy never sees once they adapt (its torque's RMS error went
            # from 0.07 to 0.39): first let them take in the demonstrations, as they will
            # take in RL's observations of the same driving.
            normalizer.obs_rms.update(obs)
        normalize = normalizer.normalize_obs
    seen = normalize(obs) if normalize is not None else obs
    loss = clone(model, seen, actions, cfg, seed) if clone_policy else float("nan")
    rehearsal = (TeacherRehearsal(policy, obs, actions, cfg, seed, normalize=normalize)
                 if cfg.rehearsal else None)
    return Lesson(TeacherResult(demo.steps, demo.episodes, demo.finished, loss,
                                time.perf_counter() - start), rehearsal)


class TeacherCallback(BaseCallback):
    """The teacher in any stable-baselines3 training loop: when training starts, clones the
    policy (unless the model has trained already: a resumed run) and then rehearses after
    every rollout. ``train.py --teacher`` adds it; rl-baselines3-zoo takes it from a
    hyperparameter file's ``callback:`` list, with :class:`TeacherConfig`'s fields as keyword
    arguments (``noise`` and ``std`` as mappings of ``torque`` and ``steer``).

    teacher: the teacher's name (:data:`TEACHERS`) or a whole :class:`TeacherConfig`.
    seed: of the demonstrations (None: the model's seed, or 0). record: a JSON file to write
    the config and :class:`TeacherResult` to (None: none).
    """

    def __init__(self, teacher: str | TeacherConfig = "optimum", seed: int | None = None,
                 record: str | Path | None = None, **settings: Any) -> None:
        super().__init__()
        if isinstance(teacher, TeacherConfig):
            if settings:
                raise TeacherError(f"settings {sorted(settings)} given beside a TeacherConfig")
            self.config = teacher
        else:
            self.config = TeacherConfig.from_dict({"teacher": teacher, **settings})
        self.seed = None if seed is None else integer("seed", seed, ge=0)
        self.record = None if record is None else Path(record)
        self.result: TeacherResult | None = None
        self.rehearsal: TeacherRehearsal | None = None

    def _on_training_start(self) -> None:
        seed = self.seed if self.seed is not None else int(self.model.seed or 0)
        first = self.model.num_timesteps == 0
        self.result, self.rehearsal = teach(self.model, training_env_config(self.training_env),
                                            self.config, seed, clone_policy=first)
        if self.record is not None and first:
            # JSON has no NaN (no demonstration ended, so no share finished): null.
            result = {k: None if isinstance(v, float) and math.isnan(v) else v
                      for k, v in dataclasses.asdict(self.result).items()}
            self.record.write_text(json.dumps({"config": dataclasses.asdict(self.config),
                                               "result": result}, indent=2))

    def _on_step(self) -> bool:
        return True

    def _on_rollout_end(self) -> None:
        if self.rehearsal is not None:
            self.logger.record("teacher/rehearsal_loss", self.rehearsal.step())
