"""Training runs: build the envs, the algorithm and the callbacks; checkpoint; resume.

A run directory holds::

    config.yaml                  everything needed to repeat or resume it (TrainConfig,
                                 hyperparameters, env kwargs, observation layout, versions)
    model.zip, vecnormalize.pkl  the final model and its observation statistics (every saved
                                 model also carries both inside it: :mod:`agents.artefact`)
    best_model.zip, best_model_vecnormalize.pkl   the best evaluation so far
    checkpoints/                 rl_model_<steps>_steps.zip (+ _vecnormalize, _replay_buffer)
    tb/                          TensorBoard logs
"""

from __future__ import annotations

import dataclasses
import json
import platform
import re
import sys
from collections.abc import Sequence
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import gymnasium
import numpy as np
import stable_baselines3
import torch
import yaml
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import (
    BaseCallback,
    CallbackList,
    CheckpointCallback,
    EvalCallback,
)
from stable_baselines3.common.vec_env import VecEnv, VecNormalize

import tyrewear_gym
from tyrewear_gym.checks import integer
from tyrewear_gym.envs import LAYOUT, OBS_SIZE, make_config
from tyrewear_gym.outputs import (
    OutputFolderError,
    check_output_folder,
    check_replaceable,
    clear_folder,
    foreign_entries,
)

from .artefact import embed, model_timesteps
from .config import (
    ALGORITHMS,
    OFF_POLICY,
    ConfigError,
    Hyperparams,
    TrainConfig,
    algo_arguments,
    check_run,
    parse_hyperparams,
    run_env_kwargs,
)
from .routes import RANDOM_ROUTE, concrete_route
from .teacher import TeacherCallback, TeacherConfig
from .vec_env import make_vec_env
from .wrappers import ResidualVecEnv, SteeringGainVecEnv

CONFIG_FILE = "config.yaml"
#: What cloning from the teacher did (``--teacher``): :class:`agents.teacher.TeacherResult`.
TEACHER_FILE = "teacher.json"
MODEL_FILE = "model.zip"
VECNORMALIZE_FILE = "vecnormalize.pkl"
BEST_MODEL_FILE = "best_model.zip"
BEST_VECNORMALIZE_FILE = "best_model_vecnormalize.pkl"
CHECKPOINT_DIR = "checkpoints"
CHECKPOINT_PREFIX = "rl_model"
#: Seed offset of the evaluation env, so it never replays a training episode's seed.
EVAL_SEED_OFFSET = 10_000
EVAL_DIR = "eval"
TENSORBOARD_DIR = "tb"
_CHECKPOINT = re.compile(rf"^{CHECKPOINT_PREFIX}_(\d+)_steps\.zip$")
#: Every entry a run writes into its folder: all that ``--force`` may remove, and only from a
#: folder that holds ``CONFIG_FILE``.
RUN_ENTRIES = (CONFIG_FILE, TEACHER_FILE, MODEL_FILE, VECNORMALIZE_FILE, BEST_MODEL_FILE,
               BEST_VECNORMALIZE_FILE, CHECKPOINT_DIR, EVAL_DIR, TENSORBOARD_DIR)


@dataclasses.dataclass(frozen=True)
class RunResult:
    """Where a finished run put its model, and how many steps it trained."""

    run_dir: Path
    model_path: Path
    timesteps: int


# ---------------------------------------------------------------------------------------------
# Environments
# ---------------------------------------------------------------------------------------------
def make_env(cfg: TrainConfig, hp: Hyperparams, n_envs: int, seed: int,
             route: str | None = None, training: bool = True) -> VecEnv:
    """The VecEnv an algorithm sees: cars, residual control or the steering gain (if any),
    then VecNormalize."""
    env_kwargs = {**run_env_kwargs(cfg, hp), "route": route or cfg.route}
    venv = make_vec_env(n_envs, env_kwargs, kind=cfg.vec_env, seed=seed)
    if hp.residual is not None:
        venv = ResidualVecEnv(venv, hp.residual)
    if hp.steering is not None:
        venv = SteeringGainVecEnv(venv, hp.steering)
    if hp.normalize is not None:
        n = hp.normalize
        gamma = float(hp.algo_kwargs.get("gamma", 0.99))
        venv = VecNormalize(venv, training=training, norm_obs=n.norm_obs,
                            norm_reward=n.norm_reward and training, clip_obs=n.clip_obs,
                            clip_reward=n.clip_reward, gamma=gamma)
    return venv


# ---------------------------------------------------------------------------------------------
# Callbacks
# ---------------------------------------------------------------------------------------------
class TyreMetricsCallback(BaseCallback):
    """Logs each finished episode's wear per km, mean speed, hottest tyre and success
    (``tyre/*`` in TensorBoard), averaged over the episodes between two log dumps."""

    def _on_step(self) -> bool:
        for info in self.locals.get("infos", []):
            m = info.get("tyre_metrics")
            if m is None:
                continue
            if np.isfinite(m.wear_mm3_per_km):
                self.logger.record_mean("tyre/wear_mm3_per_km", m.wear_mm3_per_km)
            self.logger.record_mean("tyre/mean_speed_mps", m.mean_speed)
            self.logger.record_mean("tyre/max_temperature_K", m.max_temperature)
            self.logger.record_mean("tyre/success_rate", float(m.success))
        return True


class SaveVecNormalizeCallback(BaseCallback):
    """On a new best evaluation: saves the training env's VecNormalize statistics beside
    ``best_model.zip`` (EvalCallback saves only the model) and embeds them and the run's
    config in it."""

    def __init__(self, path: Path, model_path: Path | None = None,
                 config_path: Path | None = None) -> None:
        super().__init__()
        self.path = path
        self.model_path = model_path
        self.config_path = config_path

    def _on_step(self) -> bool:
        venv = self.model.get_vec_normalize_env()
        if venv is not None:
            venv.save(str(self.path))
        if self.model_path is not None and self.config_path is not None:
            embed(self.model_path, self.config_path, self.path if venv is not None else None)
        return True


class EmbeddingCheckpointCallback(CheckpointCallback):
    """SB3's checkpoints, each carrying the run's config and its VecNormalize statistics."""

    def __init__(self, *args: Any, config_path: Path, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.config_path = config_path

    def _on_step(self) -> bool:
        result = super()._on_step()
        if self.n_calls % self.save_freq == 0:
            stats = Path(self._checkpoint_path("vecnormalize_", extension="pkl"))
            embed(self._checkpoint_path(extension="zip"), self.config_path,
                  stats if stats.is_file() else None)
        return result


# ---------------------------------------------------------------------------------------------
# Run directory
# ---------------------------------------------------------------------------------------------
def versions() -> dict[str, str]:
    return {"python": platform.python_version(), "tyrewear_gym": tyrewear_gym.__version__,
            "stable_baselines3": stable_baselines3.__version__,
            "gymnasium": gymnasium.__version__, "torch": str(torch.__version__),
            "numpy": np.__version__}


def _resolved_env(cfg: TrainConfig, hp: Hyperparams) -> dict[str, Any]:
    env = make_config(route=concrete_route(cfg.route), **run_env_kwargs(cfg, hp))
    return {"reward": dataclasses.asdict(env.reward),
            "randomisation": dataclasses.asdict(env.randomisation),
            # Derived from the route: each random road has its own.
            "episode_time_limit_s": None if cfg.route == RANDOM_ROUTE else env.episode_time_limit,
            "finish_distance_m": env.finish_distance, "control_period_s": env.control_period,
            "initial_speed_mps": env.initial_speed, "action_mode": env.action_mode.value}


def write_run_config(run_dir: Path, cfg: TrainConfig, hp: Hyperparams,
                     argv: list[str] | None) -> Path:
    """``config.yaml``: the run's full configuration, readable and reloadable."""
    data = {
        "train": cfg.to_dict(),
        "hyperparams": hp.to_yaml_dict(),
        "env_id": cfg.env_id,
        # The defaults the env kwargs left alone may change between versions: record them.
        "resolved_env": _resolved_env(cfg, hp),
        "observation": {"size": OBS_SIZE, "names": LAYOUT.names},
        "command": argv if argv is not None else sys.argv,
        "versions": versions(),
        "created": datetime.now(timezone.utc).isoformat(timespec="seconds"),
    }
    path = run_dir / CONFIG_FILE
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def read_run_config(run_dir: str | Path) -> tuple[TrainConfig, dict[str, Any]]:
    """The :class:`TrainConfig` of a run directory and the whole YAML mapping."""
    path = Path(run_dir) / CONFIG_FILE
    if not path.is_file():
        raise ConfigError(f"{path} does not exist: not a run directory")
    data = yaml.safe_load(path.read_text())
    return TrainConfig.from_dict(data["train"], source=str(path)), data


def check_run_dir(out: str | Path, force: bool) -> Path:
    """Raise ConfigError unless ``out`` can become a run folder: a path that can be written
    (:func:`tyrewear_gym.outputs.check_output_folder`), empty or absent unless ``force``, and
    with ``force`` a run folder of this project holding nothing else
    (:func:`tyrewear_gym.outputs.check_replaceable`). Changes nothing."""
    try:
        run_dir = check_output_folder(out)
        if not (run_dir.exists() and any(run_dir.iterdir())):
            return run_dir
        if force:
            return check_replaceable(run_dir, CONFIG_FILE, RUN_ENTRIES)
    except OutputFolderError as exc:
        raise ConfigError(str(exc)) from None
    if not (run_dir / CONFIG_FILE).is_file():
        raise ConfigError(f"--out {run_dir}: exists and is not a run folder of this project "
                          f"(no {CONFIG_FILE}); choose another --out")
    foreign = foreign_entries(run_dir, RUN_ENTRIES)
    if foreign:
        raise ConfigError(f"--out {run_dir}: a run folder that also holds files this project "
                          f"did not write ({', '.join(foreign[:5])}); choose another --out")
    hint = (f"pass --resume {run_dir} to continue it or --force to replace it"
            if checkpoints(run_dir) else "pass --force to replace it (it has no checkpoint "
            "to resume)")
    raise ConfigError(f"output folder {run_dir} exists; {hint}")


def prepare_run_dir(out: str | Path, force: bool) -> Path:
    """Create ``out``; an existing run folder needs ``force``, which removes the entries an
    earlier run wrote (:data:`RUN_ENTRIES`) and nothing else."""
    run_dir = check_run_dir(out, force)
    try:
        if run_dir.exists():
            clear_folder(run_dir, RUN_ENTRIES)
        run_dir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ConfigError(f"--out {run_dir}: {exc.strerror or exc}") from None
    return run_dir


def checkpoints(run_dir: str | Path) -> list[tuple[int, Path]]:
    """``(steps, model path)`` of the run's checkpoints, oldest first."""
    folder = Path(run_dir) / CHECKPOINT_DIR
    found = []
    for p in folder.glob(f"{CHECKPOINT_PREFIX}_*_steps.zip"):
        m = _CHECKPOINT.match(p.name)
        if m:
            found.append((int(m.group(1)), p))
    return sorted(found)


def _checkpoint_file(run_dir: Path, kind: str, steps: int, ext: str) -> Path:
    return run_dir / CHECKPOINT_DIR / f"{CHECKPOINT_PREFIX}_{kind}_{steps}_steps.{ext}"


# ---------------------------------------------------------------------------------------------
# Training
# ---------------------------------------------------------------------------------------------
def _callbacks(cfg: TrainConfig, hp: Hyperparams, run_dir: Path, n_envs: int,
               extra: Sequence[BaseCallback] = ()) -> tuple[CallbackList, VecEnv]:
    checkpoint = EmbeddingCheckpointCallback(
        save_freq=max(cfg.checkpoint_freq // n_envs, 1), save_path=str(run_dir / CHECKPOINT_DIR),
        name_prefix=CHECKPOINT_PREFIX, save_replay_buffer=cfg.algo in OFF_POLICY,
        save_vecnormalize=hp.normalize is not None, config_path=run_dir / CONFIG_FILE)
    eval_env = make_env(cfg, hp, cfg.eval_episodes, cfg.seed + EVAL_SEED_OFFSET,
                        route=cfg.eval_route, training=False)
    on_best = SaveVecNormalizeCallback(run_dir / BEST_VECNORMALIZE_FILE,
                                       run_dir / BEST_MODEL_FILE, run_dir / CONFIG_FILE)
    evaluation = EvalCallback(
        eval_env, n_eval_episodes=cfg.eval_episodes,
        eval_freq=max(cfg.eval_freq // n_envs, 1), best_model_save_path=str(run_dir),
        log_path=str(run_dir / EVAL_DIR), deterministic=True, callback_on_new_best=on_best,
        verbose=0)
    return CallbackList([TyreMetricsCallback(), checkpoint, evaluation, *extra]), eval_env


def _restore_best(callbacks: CallbackList, run_dir: Path) -> None:
    """A resumed EvalCallback keeps the best model unless a new evaluation beats it."""
    log = run_dir / EVAL_DIR / "evaluations.npz"
    if not log.is_file():
        return
    with np.load(log) as data:
        results = data["results"]
    for cb in callbacks.callbacks:
        if isinstance(cb, EvalCallback) and results.size:
            cb.best_mean_reward = float(results.mean(axis=1).max())


def _save_final(model: BaseAlgorithm, run_dir: Path) -> Path:
    path = run_dir / MODEL_FILE
    saved = model_timesteps(path) if path.is_file() else None
    if saved is not None and saved > model.num_timesteps:
        raise ConfigError(f"{path} holds {saved} steps, more than this model's "
                          f"{model.num_timesteps}: not overwritten")
    model.save(str(path))
    venv = model.get_vec_normalize_env()
    stats = None
    if venv is not None:
        stats = run_dir / VECNORMALIZE_FILE
        venv.save(str(stats))
    embed(path, run_dir / CONFIG_FILE, stats)
    return path


def build_model(cfg: TrainConfig, hp: Hyperparams, run_dir: Path) -> BaseAlgorithm:
    """The algorithm on its training env; every refused hyperparameter is a ConfigError
    naming it (nothing is written: SB3 creates its log folders only when learning)."""
    try:
        arguments = algo_arguments(hp)
    except (TypeError, ValueError) as exc:
        raise ConfigError(str(exc)) from None
    env = make_env(cfg, hp, hp.n_envs, cfg.seed)
    try:
        return ALGORITHMS[cfg.algo](hp.policy, env, seed=cfg.seed, device="cpu",
                                    tensorboard_log=str(run_dir / TENSORBOARD_DIR), verbose=0,
                                    **arguments)
    except (AssertionError, TypeError, ValueError) as exc:
        env.close()
        text = " ".join(str(exc).split()) or type(exc).__name__
        raise ConfigError(f"hyperparams refused by {cfg.algo.upper()}: {text}") from None


def train(cfg: TrainConfig, force: bool = False, argv: list[str] | None = None,
          callbacks: Sequence[BaseCallback] = (), teacher: TeacherConfig | None = None
          ) -> RunResult:
    """Train ``cfg.algo`` from scratch into ``cfg.out``; returns where the model is.
    ``callbacks`` run after the run's own (a sweep's reporting to Ray Tune). ``teacher``: how
    ``cfg.teacher`` teaches (default ``TeacherConfig(cfg.teacher)``); what it did and how are
    written to ``teacher.json``.

    Everything is checked, and the model built, before anything is written to the folder.
    """
    hp = check_run(cfg)  # the YAML, the residual base and the teacher, before anything is made
    check_run_dir(cfg.out, force)
    torch.set_num_threads(cfg.torch_threads)
    model = build_model(cfg, hp, Path(cfg.out))
    run_dir = prepare_run_dir(cfg.out, force)
    write_run_config(run_dir, cfg, hp, argv)
    if cfg.teacher is not None:
        how = teacher or TeacherConfig(cfg.teacher)
        if how.teacher != cfg.teacher:
            raise ConfigError(f"teacher={how.teacher!r} given for a run whose teacher is "
                              f"{cfg.teacher!r}")
        callbacks = [TeacherCallback(how, seed=cfg.seed, record=run_dir / TEACHER_FILE),
                     *callbacks]
    return _learn(model, cfg, hp, run_dir, cfg.timesteps or hp.n_timesteps, reset=True,
                  extra=callbacks)


def _learn(model: BaseAlgorithm, cfg: TrainConfig, hp: Hyperparams, run_dir: Path, total: int,
           reset: bool, extra: Sequence[BaseCallback] = ()) -> RunResult:
    callbacks, eval_env = _callbacks(cfg, hp, run_dir, hp.n_envs, extra)
    if not reset:
        _restore_best(callbacks, run_dir)
    remaining = max(total - (0 if reset else model.num_timesteps), 0)
    try:
        model.learn(total_timesteps=remaining, callback=callbacks, progress_bar=cfg.progress_bar,
                    reset_num_timesteps=reset, tb_log_name=cfg.algo)
    finally:
        eval_env.close()
    path = _save_final(model, run_dir)
    model.get_env().close()
    return RunResult(run_dir, path, int(model.num_timesteps))


def resume(run_dir: str | Path, timesteps: int | None = None,
           callbacks: Sequence[BaseCallback] = ()) -> RunResult:
    """Continue the run in ``run_dir`` from its newest loadable checkpoint, with the same
    configuration (replay buffer and VecNormalize statistics included), up to its budget
    (or ``timesteps`` in total). A finished run (its ``model.zip`` at or past that total)
    is refused: its model is never replaced by an older checkpoint."""
    run_dir = Path(run_dir)
    if timesteps is not None:
        timesteps = integer("--timesteps", timesteps, ge=1)
    cfg, data = read_run_config(run_dir)
    # The hyperparameters the run started with, not today's YAML defaults.
    hp = parse_hyperparams(cfg.algo, data["hyperparams"], source=str(run_dir / CONFIG_FILE))
    total = timesteps or cfg.timesteps or hp.n_timesteps
    final = model_timesteps(run_dir / MODEL_FILE) if (run_dir / MODEL_FILE).is_file() else None
    if final is not None and final >= total:
        raise ConfigError(f"{run_dir} is finished: {MODEL_FILE} holds {final} steps, the "
                          f"budget is {total}; pass --timesteps N with N > {final} to train "
                          "it further")
    torch.set_num_threads(cfg.torch_threads)
    found = checkpoints(run_dir)
    if not found:
        raise ConfigError(f"{run_dir}: no checkpoint in {run_dir / CHECKPOINT_DIR} to resume")
    algo_cls = ALGORITHMS[cfg.algo]
    # The newest checkpoint may be half-written if the run was killed while saving it: fall
    # back to the one before.
    errors = []
    for steps, path in reversed(found):
        env = make_env(cfg, hp, hp.n_envs, cfg.seed + steps)
        try:
            if hp.normalize is not None:
                stats = _checkpoint_file(run_dir, "vecnormalize", steps, "pkl")
                env = VecNormalize.load(str(stats), env.venv)
            model = algo_cls.load(str(path), env=env, device="cpu",
                                  tensorboard_log=str(run_dir / TENSORBOARD_DIR))
            if cfg.algo in OFF_POLICY:
                model.load_replay_buffer(
                    str(_checkpoint_file(run_dir, "replay_buffer", steps, "pkl")))
        except Exception as exc:  # noqa: BLE001 (any damage to the files: try the previous)
            errors.append(f"{path.name}: {exc}")
            env.close()
            continue
        break
    else:
        raise ConfigError(f"{run_dir}: no loadable checkpoint ({'; '.join(errors)})")
    if cfg.teacher is not None:
        # The policy was cloned when the run started; the callback rehearses the same
        # demonstrations (seeded alike) and, the model having trained, does not clone again.
        how = TeacherConfig.from_dict(json.loads((run_dir / TEACHER_FILE).read_text())["config"])
        callbacks = [TeacherCallback(how, seed=cfg.seed), *callbacks]
    return _learn(model, cfg, hp, run_dir, total, reset=False, extra=callbacks)
