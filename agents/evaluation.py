"""Evaluate agents (controllers and trained models) on the same seeded episodes.

:func:`evaluate_agents` runs each agent on episodes ``reset(seed=seed + k)`` of one single
environment and records every step; :func:`measure_gaps` measures each episode's wear against
the wear-optimal front of its route, car and air as driven in the environment
(:mod:`agents.optimum`); :func:`summarise` turns the episodes into the table's rows (mean and
standard deviation over episodes); :func:`write_outputs` writes the tables (CSV, Markdown) and
the figures through the studies' report layer (:mod:`tyrewear_gym.studies.report`).
``evaluate.py`` and ``benchmarks/agents.py`` both use these.
"""

from __future__ import annotations

import dataclasses
import math
import zipfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, Protocol

import gymnasium as gym
import numpy as np
import yaml

import tyrewear_gym
from tyrewear_gym.checks import number
from tyrewear_gym.drivers import CruiseController, EcoController, ProfileController, RandomAgent
from tyrewear_gym.envs import EPISODE_WEAR_RATE_MIN_DISTANCE, LAYOUT, OBS_SIZE, make_config
from tyrewear_gym.physics import projected_life, tread_depth
from tyrewear_gym.physics.constants import M_PER_KM, MM3_PER_M3
from tyrewear_gym.road import Route, random_route
from tyrewear_gym.studies import report
from tyrewear_gym.studies.report import Column, mean_std_cell
from tyrewear_gym.vehicle import WHEEL_LABELS

from .artefact import CONFIG_ENTRY, VECNORMALIZE_ENTRY, read_embedded
from .config import ALGORITHMS, Hyperparams, parse_hyperparams
from .optimum import (
    DrivenFront,
    FrontSettings,
    FrontUnavailable,
    Gap,
    OptimumFronts,
    Planner,
    profile_controller,
)
from .routes import RANDOM_ROUTE
from .wrappers import residual_action, steering_gain_action

#: Agent names evaluate.py understands besides model paths (``planner``: the optimum at the
#: reward's price of a second, solved for each episode, :class:`~agents.optimum.Planner`).
BUILTIN_AGENTS: tuple[str, ...] = ("cruise", "eco", "random", "planner")
J_PER_KJ = 1e3


class Agent(Protocol):
    """Anything with SB3's ``predict``. An agent that also has ``start_episode(env)`` is
    handed the environment after each reset, before its first action (a planner solving the
    episode's road, car and air)."""

    def predict(self, observation: np.ndarray, state: Any = None,
                episode_start: np.ndarray | None = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]: ...


class ModelLoadError(ValueError):
    """A model file that is missing, corrupt or made for another environment."""


# ---------------------------------------------------------------------------------------------
# Trained models
# ---------------------------------------------------------------------------------------------
@dataclasses.dataclass
class TrainedAgent:
    """A saved SB3 model with its observation statistics and residual controller.

    Normalises raw observations with the VecNormalize statistics saved beside the model and
    adds the policy's correction to the base controller when the run was residual (or applies
    its steering gain when it drove alone through one).
    """

    model: Any
    obs_rms: Any = None
    clip_obs: float = 10.0
    epsilon: float = 1e-8
    hyperparams: Hyperparams | None = None
    path: Path | None = None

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
    return TrainedAgent(model, obs_rms, clip_obs, eps, hp, model_path)


def make_agent(name: str, seed: int = 0, settings: FrontSettings | None = None) -> Agent:
    """``cruise``, ``eco``, ``random``, ``planner`` (its optimiser's grid from ``settings``)
    or a path to a model.zip."""
    if name == "planner":
        return Planner(settings)
    if name == "cruise":
        return CruiseController()
    if name == "eco":
        return EcoController()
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


# ---------------------------------------------------------------------------------------------
# Episodes
# ---------------------------------------------------------------------------------------------
@dataclasses.dataclass
class Episode:
    """One episode, step by step (arrays over steps), and its totals.

    distance: m. speed: m/s. temperature: K (steps, 4). wear_mm3: cumulative (steps, 4).
    ret: return. success: finished. time: s. energy_J: drive energy. life_km: projected
    life of each tyre at this episode's mean wear rate, km (4). seed: the reset's seed.
    route: the route's name. payload_kg: kg over the car's own mass. air_temperature_K: K.
    wear_gap_to_optimum: % over the optimum as driven at this episode's trip time (NaN where
    not measured, ``gap_note`` says why; :mod:`agents.optimum`).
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

    @property
    def km(self) -> float:
        """The distance driven, km, at least the env's floor for a wear rate (a car that
        stalled at the start has worn a little over no distance: its rate must stay finite and
        mean something, as the observation's ``episode_wear_rate`` does)."""
        return max(float(self.distance[-1]), EPISODE_WEAR_RATE_MIN_DISTANCE) / M_PER_KM

    @property
    def wear_per_km(self) -> np.ndarray:
        """mm^3 per km of each tyre (4), over at least 100 m."""
        return self.wear_mm3[-1] / self.km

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
    conditions = {"seed": seed, "route": base.config.route.name, "payload_kg": payload,
                  "air_temperature_K": float(info["air_temperature"])}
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


def evaluate_agents(agents: Mapping[str, Agent], route: str | Route = "country",
                    episodes: int = 10, seed: int = 0,
                    env_kwargs: Mapping[str, Any] | None = None, video: bool = False,
                    fronts: OptimumFronts | None = None,
                    optimum_at: str | float | None = None) -> dict[str, list[Episode]]:
    """Each agent on episodes ``seed, seed + 1, ...``: the same cars, air and roads for all
    (``route=RANDOM_ROUTE``: episode ``k`` on ``random_route(seed + k)``).

    With ``fronts``, every episode's gap to the optimum is measured (:func:`measure_gaps`);
    ``optimum_at`` (an agent's label or a trip time in s) adds the optimum's own row.
    """
    results: dict[str, list[Episode]] = {}
    for name, agent in agents.items():
        env = make_env(route, env_kwargs, video, seed)
        results[name] = [run_episode(agent, env, seed + k, record_frames=video and k == 0,
                                     options=episode_options(route, seed + k))
                         for k in range(episodes)]
        env.close()
    if fronts is not None:
        results = measure_gaps(results, fronts, route, env_kwargs, optimum_at)
    elif optimum_at is not None:
        raise ValueError(f"optimum_at={optimum_at!r}: the optimum's row needs fronts")
    return results


# ---------------------------------------------------------------------------------------------
# The gap to the optimum
# ---------------------------------------------------------------------------------------------
#: Label of the optimum's own row.
OPTIMUM_LABEL = "optimum"


def _target_time(results: Mapping[str, Sequence[Episode]], optimum_at: str | float,
                 k: int) -> float:
    """The trip time (s) the optimum's row drives in episode ``k``: the named agent's there
    (its mean over the episodes it finished, if it did not finish this one), or the number."""
    if not isinstance(optimum_at, str):
        return number("optimum_at", optimum_at, gt=0.0)
    if optimum_at not in results:
        raise ValueError(f"optimum_at={optimum_at!r}: expected one of the agents "
                         f"{list(results)} or a trip time in s")
    eps = results[optimum_at]
    if eps[k].success:
        return eps[k].time
    done = [e.time for e in eps if e.success]
    if not done:
        raise ValueError(f"optimum_at={optimum_at!r}: that agent finished no episode, so it "
                         "has no trip time to drive the optimum at")
    return float(np.mean(done))


def _with_gap(ep: Episode, front: DrivenFront | None, unavailable: str) -> Episode:
    if front is None:
        gap = Gap(math.nan, unavailable)
    elif not ep.success:
        gap = Gap(math.nan, "did not finish")
    else:
        gap = front.gap(ep.time, float(ep.wear_per_km.sum()))
    return dataclasses.replace(ep, wear_gap_to_optimum=gap.percent, gap_note=gap.note)


def measure_gaps(results: Mapping[str, Sequence[Episode]], fronts: OptimumFronts,
                 route: str | Route = "country", env_kwargs: Mapping[str, Any] | None = None,
                 optimum_at: str | float | None = None) -> dict[str, list[Episode]]:
    """``results`` with each episode's ``wear_gap_to_optimum`` against the front of its own
    route, car and air as driven in the env (:class:`agents.optimum.OptimumFronts`, which
    caches them), and with ``optimum_at``, a row :data:`OPTIMUM_LABEL`: the optimum at that
    agent's trip time (or that many seconds), driven by ProfileController.

    Every front is built first (from all agents' trip times of its episodes), and every gap is
    then measured on the finished front, so that no gap depends on the order of the episodes.
    """
    names = list(results)
    if OPTIMUM_LABEL in names and optimum_at is not None:
        raise ValueError(f"an agent is labelled {OPTIMUM_LABEL!r}, the optimum's own row")
    n = len(results[names[0]]) if names else 0
    env = make_env(route, env_kwargs)
    episodes = []  # (seed, options, the optimum's target or None, why there is no front)
    for k in range(n):
        seed = results[names[0]][k].seed
        options = episode_options(route, seed)
        times = [results[name][k].time for name in names if results[name][k].success]
        target = _target_time(results, optimum_at, k) if optimum_at is not None else None
        unavailable = ""
        try:
            fronts.front(env, seed, options, times + ([target] if target else []))
        except FrontUnavailable as exc:
            unavailable = f"no optimum: {exc}"
        episodes.append((seed, options, target, unavailable))
    optimum: list[Episode] = []
    for seed, options, target, unavailable in episodes:
        if target is not None and not unavailable:
            profile, note = fronts.optimum(env, seed, options, target)
            finish = fronts.front(env, seed, options, []).conditions.finish_distance_m
            ep = run_episode(profile_controller(profile, finish), env, seed, options=options)
            optimum.append(dataclasses.replace(ep, gap_note=note))
    out: dict[str, list[Episode]] = {name: [] for name in names}
    for k, (seed, options, _, unavailable) in enumerate(episodes):
        front = None if unavailable else fronts.front(env, seed, options, [])
        for name in names:
            out[name].append(_with_gap(results[name][k], front, unavailable))
    if optimum:
        measured = []
        for ep in optimum:
            options = episode_options(route, ep.seed)
            m = _with_gap(ep, fronts.front(env, ep.seed, options, []), "")
            m.gap_note = "; ".join(x for x in (m.gap_note, ep.gap_note) if x)
            measured.append(m)
        out[OPTIMUM_LABEL] = measured
    env.close()
    return out


# ---------------------------------------------------------------------------------------------
# Tables
# ---------------------------------------------------------------------------------------------
#: Columns of the table: (name, unit, value of an episode).
COLUMNS: tuple[tuple[str, str], ...] = (
    ("return", "-"), ("success_rate", "-"), ("trip_time", "s"), ("mean_speed", "m/s"),
    ("wear_per_km", "mm^3/km"),
    *((f"wear_per_km_{t}", "mm^3/km") for t in WHEEL_LABELS),
    ("wear_gap_to_optimum", "%"),
    ("tyre_life", "km"), ("max_tyre_temperature", "K"), ("energy", "kJ"),
)
#: Columns of the per-episode table (``episodes.csv``, ``episodes.md``).
EPISODE_COLUMNS: tuple[Column, ...] = (
    Column("agent", "agent"), Column("episode", "episode"), Column("seed", "seed"),
    Column("route", "route"), Column("payload_kg", "payload [kg]", ".0f"),
    Column("air_temperature_K", "air [K]", ".1f"), Column("success", "finished"),
    Column("return", "return [-]", ".1f"), Column("trip_time", "trip_time [s]", ".1f"),
    Column("wear_per_km", "wear_per_km [mm^3/km]", ".1f"),
    Column("wear_gap_to_optimum", "wear_gap_to_optimum [%]", "+.1f"),
    Column("gap_note", "gap_note"),
)


def episode_values(ep: Episode) -> dict[str, float]:
    """The table's quantities for one episode. tyre_life: the first tyre to reach the limit."""
    per_tyre = ep.wear_per_km
    values = {"return": ep.ret, "success_rate": float(ep.success), "trip_time": ep.time,
              "mean_speed": float(ep.distance[-1]) / max(ep.time, 1e-9),
              "wear_per_km": float(per_tyre.sum()),
              "wear_gap_to_optimum": ep.wear_gap_to_optimum,
              "tyre_life": float(np.min(ep.life_km)),
              "max_tyre_temperature": float(ep.temperature.max()),
              "energy": ep.energy_J / J_PER_KJ}
    values.update({f"wear_per_km_{t}": float(per_tyre[i]) for i, t in enumerate(WHEEL_LABELS)})
    return values


def episode_rows(results: Mapping[str, Sequence[Episode]]) -> list[dict[str, Any]]:
    """One row per episode of every agent, keyed by :data:`EPISODE_COLUMNS`."""
    return [{"agent": name, "episode": k, "seed": ep.seed, "route": ep.route,
             "payload_kg": ep.payload_kg, "air_temperature_K": ep.air_temperature_K,
             "success": ep.success, **episode_values(ep), "gap_note": ep.gap_note}
            for name, eps in results.items() for k, ep in enumerate(eps)]


@dataclasses.dataclass(frozen=True)
class Row:
    """One agent's line: mean and standard deviation (over episodes) of each column; the gap
    over the episodes where it was measured (``gap_notes``: why not, for the others)."""

    agent: str
    episodes: int
    mean: dict[str, float]
    std: dict[str, float]
    gap_notes: tuple[str, ...] = ()

    @property
    def gap_episodes(self) -> int:
        """Episodes whose gap to the optimum was measured."""
        return self.episodes - len(self.gap_notes)


def summarise(results: Mapping[str, Sequence[Episode]]) -> list[Row]:
    rows = []
    for name, eps in results.items():
        vals = [episode_values(e) for e in eps]
        mean, std = {}, {}
        for col, _ in COLUMNS:
            x = np.array([v[col] for v in vals])
            finite = x[np.isfinite(x)]
            # Over the finite values; none: infinite (a tyre that never wears), or NaN where
            # nothing was measured (a gap with no optimum to compare with).
            none = math.nan if np.isnan(x).all() else math.inf
            mean[col] = float(finite.mean()) if finite.size else none
            std[col] = float(finite.std()) if finite.size else 0.0
        notes = tuple(e.gap_note for e in eps if not math.isfinite(e.wear_gap_to_optimum))
        rows.append(Row(name, len(eps), mean, std, notes))
    return rows


def _cells(r: Row) -> dict[str, str]:
    return {"agent": r.agent, "episodes": str(r.episodes),
            **{c: mean_std_cell(r.mean[c], r.std[c]) for c, _ in COLUMNS}}


def markdown_table(rows: Sequence[Row]) -> str:
    columns = [Column("agent", "agent"), Column("episodes", "episodes"),
               *(Column(c, f"{c} [{u}]") for c, u in COLUMNS)]
    return report.markdown_table([_cells(r) for r in rows], columns)


def gap_notes_markdown(rows: Sequence[Row]) -> str:
    """Why a gap is missing, per agent (the first reason and how many episodes); empty if
    every gap was measured."""
    lines = [f"- {r.agent}: no gap in {len(r.gap_notes)} of {r.episodes} episode(s): "
             f"{r.gap_notes[0] or 'not measured'}" for r in rows if r.gap_notes]
    return "\n".join(["Gaps not measured (`episodes.csv` has every episode's reason):", "",
                      *lines]) if lines else ""


#: Keys of ``summary.csv``: agent, episodes, then each column's mean and standard deviation.
def _summary_keys() -> list[str]:
    return ["agent", "episodes", *(f"{c}_{stat}" for c, _ in COLUMNS
                                   for stat in ("mean", "std")), "gap_episodes"]


def write_csv(rows: Sequence[Row], path: Path) -> None:
    report.write_csv(path, [{"agent": r.agent, "episodes": r.episodes,
                             **{f"{c}_mean": r.mean[c] for c, _ in COLUMNS},
                             **{f"{c}_std": r.std[c] for c, _ in COLUMNS},
                             "gap_episodes": r.gap_episodes} for r in rows], _summary_keys())


def print_table(rows: Sequence[Row], title: str = "TyreWear-v0 evaluation") -> None:
    from rich.console import Console
    from rich.table import Table

    table = Table(title=title)
    table.add_column("agent")
    shown = ("return", "success_rate", "trip_time", "mean_speed", "wear_per_km",
             "wear_gap_to_optimum", "tyre_life", "max_tyre_temperature", "energy")
    units = dict(COLUMNS)
    for c in shown:
        table.add_column(f"{c} [{units[c]}]", justify="right")
    for r in rows:
        table.add_row(r.agent, *(mean_std_cell(r.mean[c], r.std[c]) for c in shown))
    Console(width=200).print(table)


#: Keys of ``fronts.csv``, one row per optimum driven.
FRONT_KEYS: tuple[str, ...] = (
    "front", "route", "payload_kg", "air_temperature_K", "target_trip_time_s",
    "predicted_trip_time_s", "predicted_wear_per_km", "trip_time_s", "wear_per_km", "finished",
    "on_front")


def front_rows(fronts: Sequence[DrivenFront]) -> list[dict[str, Any]]:
    """Every driven optimum of ``fronts``, keyed by :data:`FRONT_KEYS`."""
    rows = []
    for i, f in enumerate(fronts):
        on = {id(p) for p in f.front}
        c = f.conditions
        rows += [{"front": i, "route": c.route.name, "payload_kg": c.payload_kg,
                  "air_temperature_K": c.air_temperature_K,
                  "target_trip_time_s": p.target_trip_time_s,
                  "predicted_trip_time_s": p.predicted_trip_time_s,
                  "predicted_wear_per_km": p.predicted_wear_per_km,
                  "trip_time_s": p.trip_time_s, "wear_per_km": p.wear_per_km,
                  "finished": p.success, "on_front": id(p) in on} for p in f.points]
    return rows


# ---------------------------------------------------------------------------------------------
# Figures and video
# ---------------------------------------------------------------------------------------------
#: Figure sizes, inches.
TRACES_SIZE_IN: tuple[float, float] = (9.0, 9.0)
WEAR_TIME_SIZE_IN: tuple[float, float] = (6.5, 4.5)
#: Fronts drawn in ``wear_vs_time.png`` at most (random routes give one per episode).
MAX_FRONTS_DRAWN: int = 4
#: Points of a front's interpolated curve.
FRONT_CURVE_POINTS: int = 100


def _draw_front(ax, front: DrivenFront, label: str, color: str) -> None:
    pts = front.front
    if not pts:
        return
    lo, hi = front.trip_time_range_s
    t = np.linspace(lo, hi, FRONT_CURVE_POINTS)
    ax.plot(t, [front.wear_per_km_at(x) for x in t], "-", color=color, linewidth=1.2,
            label=f"optimum as driven{label}")
    ax.plot([p.trip_time_s for p in pts], [p.wear_per_km for p in pts], "o", color=color,
            markerfacecolor="none")
    predicted = sorted(front.points, key=lambda p: p.predicted_trip_time_s)
    ax.plot([p.predicted_trip_time_s for p in predicted],
            [p.predicted_wear_per_km for p in predicted], ":", color=color, linewidth=1.0,
            label=f"optimum as predicted{label}")


def write_figures(results: Mapping[str, Sequence[Episode]], rows: Sequence[Row],
                  out: Path, fronts: Sequence[DrivenFront] = ()) -> list[Path]:
    """Speed, max tyre temperature and cumulative wear against distance (first episode of
    each agent), and the agents on the wear-per-km against trip-time plane with the fronts of
    the optimum (as driven, and as the optimiser predicted)."""
    paths = []
    fig = report.new_figure(TRACES_SIZE_IN)
    axes = fig.subplots(3, 1, sharex=True)
    for name, eps in results.items():
        ep = eps[0]
        axes[0].plot(ep.distance, ep.speed, label=name)
        axes[1].plot(ep.distance, ep.temperature.max(axis=1), label=name)
        axes[2].plot(ep.distance, ep.wear_mm3.sum(axis=1), label=name)
    axes[0].set_ylabel("speed [m/s]")
    axes[1].set_ylabel("hottest tyre [K]")
    axes[2].set_ylabel("cumulative wear, 4 tyres [mm³]")
    axes[2].set_xlabel("distance [m]")
    axes[0].legend()
    for ax in axes:
        ax.grid(alpha=0.3)
    paths.append(out / "traces.png")
    fig.savefig(paths[-1])

    fig = report.new_figure(WEAR_TIME_SIZE_IN)
    ax = fig.subplots()
    drawn = [f for f in fronts if f.front][:MAX_FRONTS_DRAWN]
    for i, f in enumerate(drawn):
        label = "" if len(drawn) == 1 else f" ({i})"
        _draw_front(ax, f, label, f"C{(len(rows) + i) % 10}")
    for i, r in enumerate(rows):
        ax.errorbar(r.mean["trip_time"], r.mean["wear_per_km"], xerr=r.std["trip_time"],
                    yerr=r.std["wear_per_km"], fmt="o", capsize=3, label=r.agent,
                    color=f"C{i % 10}")
    ax.set_xlabel("trip time [s]")
    ax.set_ylabel("wear, 4 tyres [mm³/km]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small")
    paths.append(out / "wear_vs_time.png")
    fig.savefig(paths[-1])
    return paths


def write_video(name: str, frames: Sequence[np.ndarray], out: Path, fps: int = 10) -> Path:
    """An MP4 through imageio when it is installed, else numbered PNGs in a folder."""
    safe = "".join(ch if ch.isalnum() or ch in "-_" else "_" for ch in name)
    try:
        import imageio.v2 as imageio

        path = out / f"{safe}.mp4"
        imageio.mimsave(path, list(frames), fps=fps)
        return path
    except (ImportError, ValueError, RuntimeError, OSError):
        from matplotlib.image import imsave

        folder = out / f"{safe}_frames"
        folder.mkdir(parents=True, exist_ok=True)
        for i, frame in enumerate(frames):
            imsave(folder / f"{i:05d}.png", frame)
        return folder


def write_outputs(results: Mapping[str, Sequence[Episode]], out: str | Path,
                  figures: bool = True, fronts: OptimumFronts | None = None,
                  ) -> tuple[list[Row], dict[str, Path]]:
    """Tables (``summary.csv``/``.md``, ``episodes.csv``/``.md``, with ``fronts`` also
    ``fronts.csv``), figures and videos of ``results`` under ``out``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    rows = summarise(results)
    files = {"csv": out / "summary.csv", "markdown": out / "summary.md",
             "episodes": out / "episodes.csv", "episodes_markdown": out / "episodes.md"}
    write_csv(rows, files["csv"])
    notes = gap_notes_markdown(rows)
    files["markdown"].write_text(markdown_table(rows) + "\n" + (f"\n{notes}\n" if notes else ""))
    per_episode = episode_rows(results)
    report.write_csv(files["episodes"], per_episode, [c.key for c in EPISODE_COLUMNS])
    files["episodes_markdown"].write_text(
        report.markdown_table(per_episode, EPISODE_COLUMNS) + "\n")
    driven = fronts.fronts if fronts is not None else []
    if fronts is not None:
        files["fronts"] = out / "fronts.csv"
        report.write_csv(files["fronts"], front_rows(driven), FRONT_KEYS)
    if figures:
        for p in write_figures(results, rows, out, driven):
            files[p.stem] = p
    for name, eps in results.items():
        if eps and eps[0].frames:
            files[f"video_{name}"] = write_video(name, eps[0].frames, out)
    return rows, files


def finish_distance(route: str, env_kwargs: Mapping[str, Any] | None = None) -> float:
    """Distance to finish on ``route`` (for ProfileController), m."""
    return make_config(route=route, **dict(env_kwargs or {})).finish_distance


def profile_agent(csv_path: str | Path, route: str,
                  env_kwargs: Mapping[str, Any] | None = None) -> ProfileController:
    path = Path(csv_path)
    if not path.is_file():
        raise ValueError(f"profile file {path} does not exist")
    return ProfileController.from_csv(str(path), finish_distance(route, env_kwargs))
