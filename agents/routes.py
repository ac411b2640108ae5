"""Random roads: ``route="random"`` in training and in evaluation.

Evaluation drives episode ``k`` of ``--seed s`` on ``random_route(s + k)``
(:mod:`agents.evaluation`). Training on ``"random"`` gives every episode a road of its own
(:class:`RandomRoutes`), drawn from seeds at and above :data:`TRAINING_ROUTE_SEED_OFFSET`.
Evaluation seeds are the command line's ``--seed`` plus an episode index, far below it, so
no road a policy trained on is one it is evaluated on.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from tyrewear_gym.road import Route, random_route

#: The route name that gives every episode its own random route.
RANDOM_ROUTE = "random"
#: The first seed of the training roads, 2^32: evaluation's seeds stay below it.
TRAINING_ROUTE_SEED_OFFSET = 2**32
#: Training road seeds are drawn from ``[offset, offset + TRAINING_ROUTE_SEEDS)``.
TRAINING_ROUTE_SEEDS = 2**32


def training_route(draw: int) -> Route:
    """The training road of draw ``draw`` (in ``[0, TRAINING_ROUTE_SEEDS)``)."""
    return random_route(TRAINING_ROUTE_SEED_OFFSET + draw)


def concrete_route(route: str | Route) -> str | Route:
    """``route`` itself, or for :data:`RANDOM_ROUTE` the first training road (what an env is
    made on before its first reset draws one; also what a configuration is validated on)."""
    return training_route(0) if route == RANDOM_ROUTE else route


def check_random_roads(route: str | Route | None, vec_env: str) -> None:
    """ValueError for :data:`RANDOM_ROUTE` on the batched vector env, whose cars share one
    road."""
    if route == RANDOM_ROUTE and vec_env == "batched":
        raise ValueError(f"route={RANDOM_ROUTE!r} with vec_env='batched': every episode drives "
                         "a road of its own, and a batch's cars share one; expected "
                         "vec_env='dummy' or 'subproc'")


class RandomRoutes(gym.Wrapper):
    """Every episode of ``env`` (``TyreWear-v0``) on a new random road.

    The road's seed is drawn at each ``reset`` from this wrapper's generator, which
    ``reset(seed=s)`` reseeds with ``s`` (as the environment's own is), so a seeded run gives
    the same roads in the same order. ``seed`` seeds it until then: give each environment of a
    vector env its own.
    """

    def __init__(self, env: gym.Env, seed: int = 0) -> None:
        super().__init__(env)
        self._rng = np.random.default_rng(seed)

    def reset(self, *, seed: int | None = None,
              options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        if options and "route" in options:
            raise ValueError(f"RandomRoutes: reset options name a route ({options['route']!r});"
                             " this wrapper draws every episode's road itself")
        if seed is not None:
            self._rng = np.random.default_rng(seed)
        road = training_route(int(self._rng.integers(TRAINING_ROUTE_SEEDS)))
        return self.env.reset(seed=seed, options={**(options or {}), "route": road})
