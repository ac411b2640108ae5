"""TyreWearVectorEnv: many cars stepped as one batched state (no per-car Python loop).

| | Per step, for ``N = num_envs`` cars |
|---|---|
| Action Space | ``Box(-1, 1, (N, 2), float32)``: each row as :class:`TyreWearEnv`'s action |
| Observation Space | ``Box(-10, 10, (N, 47), float32)``: each row as :class:`TyreWearEnv`'s |
| Reward | ``(N,)``: each car's reward, as :class:`TyreWearEnv`'s |
| Termination | ``(N,)`` flags per car: finished the route or left the road |
| Truncation | ``(N,)`` flags per car: its time limit |
| Info | each :class:`TyreWearEnv` key as an array over cars (per tyre ``(N, 4)``), plus ``_key`` masks |

Car ``i`` of ``reset(seed=s)`` is seeded exactly as a :class:`TyreWearEnv` reset with seed
``s + i`` (as Gymnasium's ``SyncVectorEnv`` does), so batched and single environments with the
same seeds and actions produce the same trajectories. Each car keeps its own generator: a
``reset()`` without a seed, and every autoreset, continue it, as a single env's ``reset()``
continues its ``np_random``, and a pickled copy continues from the same point.

``autoreset_mode`` is one of Gymnasium 1.x's three (an ``AutoresetMode``, its value
``"SameStep"`` or its name ``"same_step"``):

* ``"next_step"`` (default): a finished car is reset on the next step, which returns the first
  observation of the new episode with zero reward and ignores that car's action.
* ``"same_step"``: a finished car is reset within the step that ended it; the step returns the
  new episode's first observation, and ``info["final_obs"]`` (an object array, ``None`` for
  the cars that did not finish) and ``info["final_info"]`` (the finished cars' last info, with
  ``_key`` masks true for them) the last ones. SB3's adapter (``agents.vec_env``) uses this.
* ``"disabled"``: nothing is reset by itself; ``reset(options={"reset_mask": mask})`` resets
  the cars in ``mask`` and leaves the others running, and stepping a finished car raises.

Stepping before the first ``reset()`` raises :class:`gymnasium.error.ResetNeeded`.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.error import ResetNeeded
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv

from ..checks import ArgumentTypeError, integer
from .config import make_config
from .core import CarBatch
from .info import vector_info
from .tyre_wear_env import action_space, apply_reset_options, observation_space

#: The option of ``reset`` that resets some cars only (Gymnasium's name).
RESET_MASK = "reset_mask"


def _autoreset_mode(value: object) -> AutoresetMode:
    """An :class:`AutoresetMode` from itself, its value ("SameStep") or its name ("same_step")."""
    if isinstance(value, str) and value.upper() in AutoresetMode.__members__:
        return AutoresetMode[value.upper()]
    try:
        return AutoresetMode(value)
    except ValueError:
        raise ValueError(f"autoreset_mode={value!r}: expected an AutoresetMode, one of "
                         f"{[m.value for m in AutoresetMode]} or "
                         f"{[m.name.lower() for m in AutoresetMode]}") from None


def _with_mask(info: dict[str, Any], mask: np.ndarray) -> dict[str, Any]:
    """``info`` with every ``_key`` mask (nested ones too) replaced by ``mask``."""
    return {k: (mask if k.startswith("_") else _with_mask(v, mask) if isinstance(v, dict) else v)
            for k, v in info.items()}


class TyreWearVectorEnv(VectorEnv):
    """``num_envs`` cars of :class:`TyreWearEnv` in one batched simulation, on one route, or
    on a route family (``route="random"``, a list of routes, a
    :class:`~tyrewear_gym.road.RouteFamily`) each car on its own road, drawn at each of its
    resets (autoresets included) from its own generator, as a single env seeded alike draws it.

    Takes the keyword arguments of :class:`TyreWearEnv` (rendering excepted: render single
    environments), ``autoreset_mode`` (see the module's docstring) and ``with_info``: False
    makes ``step()`` return an empty info, but for ``final_obs`` and ``final_info`` (which are
    built only on steps where a car finishes), for adapters that read the rest from
    :attr:`batch`: building the full info costs about as much as the step at a few cars.
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(self, num_envs: int = 1, route: Any = "country",
                 autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
                 with_info: bool = True, **kwargs: Any) -> None:
        if kwargs.pop("render_mode", None) is not None:
            raise ValueError("TyreWearVectorEnv does not render; render a single TyreWearEnv")
        self.num_envs = integer("num_envs", num_envs, ge=1)
        self.autoreset_mode = _autoreset_mode(autoreset_mode)
        if not isinstance(with_info, (bool, np.bool_)):
            raise ArgumentTypeError(f"with_info={with_info!r}: expected a bool")
        self.with_info = bool(with_info)
        self.metadata = {**self.metadata, "autoreset_mode": self.autoreset_mode}
        self.config = make_config(route=route, **kwargs)
        self.single_observation_space = observation_space()
        self.single_action_space = action_space()
        self.observation_space = gym.vector.utils.batch_space(self.single_observation_space,
                                                              self.num_envs)
        self.action_space = gym.vector.utils.batch_space(self.single_action_space,
                                                         self.num_envs)
        self.render_mode = None
        self.spec = None
        self._batch = CarBatch(self.num_envs, self.config)
        self._rngs = [seeding.np_random(None)[0] for _ in range(self.num_envs)]
        self._autoreset = np.zeros(self.num_envs, dtype=bool)
        self._all = np.arange(self.num_envs, dtype=np.int64)
        self._started = False

    @property
    def batch(self) -> CarBatch:
        """The batched simulation, for analysis."""
        return self._batch

    def _seeds(self, seed: object) -> list[int | None]:
        """One seed (or None: continue the car's generator) per car; bad seeds name ``seed``."""
        if seed is None:
            return [None] * self.num_envs
        if isinstance(seed, (int, np.integer)) and not isinstance(seed, (bool, np.bool_)):
            first = integer("seed", seed, ge=0)
            return [first + i for i in range(self.num_envs)]
        if not isinstance(seed, (list, tuple)):
            raise ArgumentTypeError(f"seed={seed!r}: expected None, an integer >= 0 or a list "
                                    f"of {self.num_envs} integers (or None)")
        if len(seed) != self.num_envs:
            raise ValueError(f"seed: {len(seed)} seeds for {self.num_envs} environments")
        return [None if s is None else integer(f"seed[{i}]", s, ge=0)
                for i, s in enumerate(seed)]

    def reset(self, *, seed: int | list[int | None] | None = None,
              options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        seeds = self._seeds(seed)
        options = dict(options or {})
        mask = options.pop(RESET_MASK, None)
        index = self._all if mask is None else self._reset_index(mask)
        for i in index:
            if seeds[i] is not None:
                self._rngs[i] = seeding.np_random(seeds[i])[0]
        new = apply_reset_options(self.config, options)
        if new is not self.config:
            if mask is not None:
                raise ValueError(f"reset options {sorted(options)} change every car: they "
                                 f"cannot go with {RESET_MASK!r}")
            self.config = new
            self._batch = CarBatch(self.num_envs, new)
        self._batch.reset(index, self._rngs)
        self._autoreset[index] = False
        self._started = True
        info = vector_info(self._batch)
        if mask is not None:
            info = _with_mask(info, np.asarray(mask).copy())
        return self._batch.obs.copy(), info

    def _reset_index(self, mask: object) -> np.ndarray:
        if not (isinstance(mask, np.ndarray) and mask.dtype == np.bool_
                and mask.shape == (self.num_envs,)):
            raise ValueError(f"options[{RESET_MASK!r}]={mask!r}: expected a bool array of "
                             f"shape ({self.num_envs},)")
        if not self._started and not mask.all():
            raise ResetNeeded(f"reset with {RESET_MASK!r} before the first full reset()")
        return np.flatnonzero(mask)

    def step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray,
                                                  np.ndarray, dict[str, Any]]:
        if not self._started:
            raise ResetNeeded("TyreWearVectorEnv.step() called before reset()")
        b = self._batch
        mode = self.autoreset_mode
        if mode is AutoresetMode.DISABLED and self._autoreset.any():
            raise ResetNeeded(f"cars {np.flatnonzero(self._autoreset).tolist()} finished their "
                              f"episodes: reset them (options={{{RESET_MASK!r}: mask}}) before "
                              "stepping (autoreset_mode='disabled')")
        b.step(actions)
        if mode is AutoresetMode.NEXT_STEP and self._autoreset.any():
            b.reset(np.flatnonzero(self._autoreset), self._rngs)
        done = b.terminated | b.truncated
        self._autoreset = done.copy()
        if mode is not AutoresetMode.SAME_STEP or not done.any():
            return (b.obs.copy(), b.reward.copy(), b.terminated.copy(), b.truncated.copy(),
                    vector_info(b) if self.with_info else {})
        final_obs = np.full(self.num_envs, None, dtype=object)
        index = np.flatnonzero(done)
        for i in index:
            final_obs[i] = b.obs[i].copy()
        final_info = _with_mask(vector_info(b), done.copy())
        rewards, terminated, truncated = b.reward.copy(), b.terminated.copy(), b.truncated.copy()
        b.reset(index, self._rngs)
        self._autoreset[:] = False
        info = vector_info(b) if self.with_info else {}
        info.update(final_obs=final_obs, _final_obs=done.copy(), final_info=final_info,
                    _final_info=done.copy())
        return b.obs.copy(), rewards, terminated, truncated, info


# Keep the single environment's documentation one click away.
TyreWearVectorEnv.__doc__ += "\n\nSee :class:`TyreWearEnv` for the spaces, reward and arguments."
