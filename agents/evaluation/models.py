"""The agents an evaluation drives: the built-in controllers, the planner and trained SB3
models loaded with their run's configuration (:func:`load_trained_agent`, :func:`make_agent`)."""

from __future__ import annotations

import dataclasses
import zipfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any, Protocol

import gymnasium as gym
import numpy as np
import yaml

import tyrewear_gym
from tyrewear_gym.drivers import (
    CruiseController,
    EcoController,
    ProfileController,
    RandomAgent,
    Steering,
)
from tyrewear_gym.envs import LAYOUT, OBS_SIZE, make_config
from tyrewear_gym.envs.versions import VERSIONS, version_kwargs

from ..artefact import CONFIG_ENTRY, VECNORMALIZE_ENTRY, read_embedded
from ..config import ALGORITHMS, Hyperparams, merged, parse_hyperparams
from ..optimum import FrontSettings, Planner
from ..wrappers import residual_action, steering_gain_action

#: Agent names evaluate.py understands besides model paths (``planner``: the optimum at the
#: reward's price of a second, solved for each episode, :class:`~agents.optimum.Planner`).
BUILTIN_AGENTS: tuple[str, ...] = ("cruise", "eco", "random", "planner")


class Agent(Protocol):
    """Anything with SB3's ``predict``. An agent that also has ``start_episode(env)`` is
    handed the environment after each reset, before its first action (a planner solving the
    episode's road, car and air)."""

    def predict(self, observation: np.ndarray, state: Any = None,
                episode_start: np.ndarray | None = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]: ...


class ModelLoadError(ValueError):
    """A model file that is missing, corrupt or made for another environment."""




@dataclasses.dataclass
class TrainedAgent:
    """A saved SB3 model with its observation statistics and residual controller.

    Normalises raw observations with the VecNormalize statistics saved beside the model and
    adds the policy's correction to the base controller when the run was residual (or applies
    its steering gain when it drove alone through one). ``env_kwargs``: the env settings it
    was trained with, which evaluation drives it in (:mod:`.settings`); ``env_id``: the
    registered ID whose settings lie under them.
    """

    model: Any
    obs_rms: Any = None
    clip_obs: float = 10.0
    epsilon: float = 1e-8
    hyperparams: Hyperparams | None = None
    path: Path | None = None
    env_kwargs: dict[str, Any] = dataclasses.field(default_factory=dict)
    env_id: str = tyrewear_gym.ENV_ID

    def __post_init__(self) -> None:
        residual = self.hyperparams.residual if self.hyperparams else None
        self._residual = residual
        self._base = residual.base() if residual is not None else None
        self._steering = self.hyperparams.steering if self.hyperparams else None

    def predict(self, observation: np.ndarray, state: Any = None,
                episode_start: np.ndarray | None = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        obs = np.asarray(observation, dtype=np.float32)
        x = obs
        if self.obs_rms is not None:
            x = np.clip((obs - self.obs_rms.mean) / np.sqrt(self.obs_rms.var + self.epsilon),
                        -self.clip_obs, self.clip_obs).astype(np.float32)
        action, state = self.model.predict(x, state=state, episode_start=episode_start,
                                           deterministic=deterministic)
        if self._residual is not None:
            action = residual_action(self._base, self._residual.scale, obs, action)
        if self._steering is not None:
            action = steering_gain_action(self._steering, obs, action)
        return action, state

    def start_episode(self, env: gym.Env) -> None:
        """Hand the episode to a base controller that plans it (``planner``)."""
        start_episode = getattr(self._base, "start_episode", None)
        if start_episode is not None:
            start_episode(env)


def _find_run_config(model_path: Path) -> Path | None:
    """``config.yaml`` of the run a model belongs to (beside it, or above a checkpoint)."""
    for folder in (model_path.parent, model_path.parent.parent):
        if (folder / "config.yaml").is_file():
            return folder / "config.yaml"
    return None


def _vecnormalize_path(model_path: Path) -> Path | None:
    stem = model_path.stem
    candidates = [model_path.with_name(f"{stem}_vecnormalize.pkl"),
                  model_path.with_name(stem.replace("_steps", "") + "_vecnormalize.pkl")]
    if stem.startswith("rl_model_") and stem.endswith("_steps"):
        steps = stem[len("rl_model_"):-len("_steps")]
        candidates.insert(0, model_path.with_name(f"rl_model_vecnormalize_{steps}_steps.pkl"))
    candidates.append(model_path.with_name("vecnormalize.pkl"))
    return next((p for p in candidates if p.is_file()), None)


def _run_config(model_path: Path, embedded: str | None) -> tuple[dict[str, Any], str]:
    """The run configuration of a model and where it came from: the one the model carries,
    else the run folder's ``config.yaml`` (models saved before models carried it)."""
    if embedded is not None:
        return yaml.safe_load(embedded), f"{model_path}:{CONFIG_ENTRY}"
    config_path = _find_run_config(model_path)
    if config_path is None:
        raise ModelLoadError(
            f"model {model_path} carries no run configuration ({CONFIG_ENTRY}) and no "
            "config.yaml is beside it or in the folder above: its observation normalisation "
            "and residual controller are unknown; evaluate it in its run folder")
    return yaml.safe_load(config_path.read_text()), str(config_path)


def _obs_statistics(model_path: Path, embedded: bytes | None) -> Any:
    """The VecNormalize object the model carries, else the one saved beside it, or None."""
    import pickle  # SB3 saves VecNormalize by pickle; these are the user's own files

    if embedded is not None:
        return pickle.loads(embedded)
    stats = _vecnormalize_path(model_path)
    if stats is None:
        return None
    with open(stats, "rb") as f:
        return pickle.load(f)


def _trained_env_kwargs(model_path: Path, run: Mapping[str, Any], hp: Hyperparams,
                        source: str) -> dict[str, Any]:
    """The env settings a model was trained with: its env ID's settings under its
    hyperparameters' ``env_kwargs`` under its run's own, merged key by key (as
    :func:`agents.config.run_env_kwargs` made them; a run that records no ``env_id`` trained
    on ``TyreWear-v0``)."""
    own = run["train"].get("env_kwargs") or {}
    if not isinstance(own, Mapping):
        raise ModelLoadError(f"model {model_path}: {source}: train.env_kwargs={own!r}: expected "
                             "a mapping of env arguments")
    env_id = run["train"].get("env_id", tyrewear_gym.ENV_ID)
    if env_id not in VERSIONS:
        raise ModelLoadError(f"model {model_path}: {source}: train.env_id={env_id!r}: expected "
                             f"one of {list(VERSIONS)}")
    env_kwargs = version_kwargs(env_id, merged(hp.env_kwargs, own))
    try:
        make_config(route="straight", **env_kwargs)
    except (TypeError, ValueError) as exc:
        raise ModelLoadError(f"model {model_path}: {source}: its env settings {env_kwargs!r} "
                             f"are not this environment's ({exc})") from None
    return env_kwargs


def load_trained_agent(path: str | Path) -> TrainedAgent:
    """A :class:`TrainedAgent` from ``model.zip``; every failure names the file.

    The run's configuration and observation statistics come from the model file itself
    (:mod:`agents.artefact`), so a model moved away from its run folder drives as it was
    trained; older models fall back to the files of their run folder, and a model with
    neither is refused.
    """
    model_path = Path(path)
    if not model_path.is_file():
        raise ModelLoadError(f"model file {model_path} does not exist")
    if not zipfile.is_zipfile(model_path):
        raise ModelLoadError(f"model file {model_path} is not an SB3 model (not a zip archive)")
    embedded = read_embedded(model_path)
    run, source = _run_config(model_path, embedded.config)
    names = run.get("observation", {}).get("names")
    if names is not None and names != LAYOUT.names:
        raise ModelLoadError(
            f"model {model_path} was trained on another observation layout ({source}: "
            f"{names}); this environment's is {LAYOUT.names}")
    algo = run["train"]["algo"]
    hp = parse_hyperparams(algo, run["hyperparams"], source=source)
    env_kwargs = _trained_env_kwargs(model_path, run, hp, source)
    try:
        model = ALGORITHMS[algo].load(str(model_path), device="cpu")
    except Exception as exc:  # noqa: BLE001 (SB3 raises many kinds on a damaged file)
        raise ModelLoadError(f"model file {model_path} could not be loaded as "
                             f"{ALGORITHMS[algo].__name__} ({exc})") from None
    shape = getattr(model.observation_space, "shape", None)
    if shape != (OBS_SIZE,):
        raise ModelLoadError(f"model {model_path} expects observations of shape {shape}; "
                             f"TyreWear-v0 gives ({OBS_SIZE},)")
    vn = _obs_statistics(model_path, embedded.vecnormalize)
    if vn is None and hp.normalize is not None and hp.normalize.norm_obs:
        raise ModelLoadError(f"model {model_path}: its run normalised observations but it "
                             f"carries no VecNormalize statistics ({VECNORMALIZE_ENTRY}) and "
                             "none (vecnormalize.pkl) are beside it")
    obs_rms, clip_obs, eps = None, 10.0, 1e-8
    if vn is not None and vn.norm_obs:
        obs_rms, clip_obs, eps = vn.obs_rms, vn.clip_obs, vn.epsilon
    return TrainedAgent(model, obs_rms, clip_obs, eps, hp, model_path, env_kwargs,
                        run["train"].get("env_id", tyrewear_gym.ENV_ID))


def make_agent(name: str, seed: int = 0, settings: FrontSettings | None = None,
               steering: Steering | None = None) -> Agent:
    """``cruise``, ``eco``, ``random``, ``planner`` (its optimiser's grid from ``settings``)
    or a path to a model.zip. ``steering``: how cruise and eco steer (None: their path
    follower; :func:`~tyrewear_gym.drivers.steering_for` gives an env's); the planner steers
    as each episode's env asks."""
    own = {} if steering is None else {"steering": steering}
    if name == "planner":
        return Planner(settings)
    if name == "cruise":
        return CruiseController(**own)
    if name == "eco":
        return EcoController(**own)
    if name == "random":
        return RandomAgent(seed)
    if name.endswith(".zip") or Path(name).exists():
        return load_trained_agent(name)
    raise ValueError(f"unknown agent {name!r}: expected one of {list(BUILTIN_AGENTS)} or a "
                     "path to a model.zip")


def agent_label(name: str) -> str:
    """Short label of an agent: the run folder of a model (runs/ppo/model.zip -> ppo)."""
    p = Path(name)
    if p.suffix == ".zip":
        if p.stem == "model":
            return p.parent.name
        return f"{p.parent.name}_best" if p.stem == "best_model" else p.stem
    return name


def finish_distance(route: str, env_kwargs: Mapping[str, Any] | None = None) -> float:
    """Distance to finish on ``route`` (for ProfileController), m."""
    return make_config(route=route, **dict(env_kwargs or {})).finish_distance


def profile_agent(csv_path: str | Path, route: str,
                  env_kwargs: Mapping[str, Any] | None = None) -> ProfileController:
    path = Path(csv_path)
    if not path.is_file():
        raise ValueError(f"profile file {path} does not exist")
    return ProfileController.from_csv(str(path), finish_distance(route, env_kwargs))
