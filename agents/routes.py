"""Random roads: ``route="random"`` in training and in evaluation.

Evaluation drives episode ``k`` of ``--seed s`` on ``random_route(s + k)``
(:mod:`agents.evaluation`). Training on ``"random"`` gives every episode a road of its own:
the environments drive :data:`TRAINING_ROADS`, a route family
(:class:`~tyrewear_gym.road.RandomRoads`) whose seeds start at
:data:`TRAINING_ROUTE_SEED_OFFSET`, each car drawing its road at every reset from its own
generator (the batched vector env's cars too). Evaluation seeds are the command line's
``--seed`` plus an episode index, far below it, so no road a policy trained on is one it is
evaluated on.
"""

from __future__ import annotations

from typing import Any

from tyrewear_gym.road import RandomRoads, Route

#: The route name that gives every episode its own random route.
RANDOM_ROUTE = "random"
#: The first seed of the training roads, 2^32: evaluation's seeds stay below it.
TRAINING_ROUTE_SEED_OFFSET = 2**32
#: Training road seeds are drawn from ``[offset, offset + TRAINING_ROUTE_SEEDS)``.
TRAINING_ROUTE_SEEDS = 2**32
#: The training roads: random roads of the default shape on seeds disjoint from evaluation's.
TRAINING_ROADS = RandomRoads(seed_offset=TRAINING_ROUTE_SEED_OFFSET, seeds=TRAINING_ROUTE_SEEDS)


def training_route(draw: int) -> Route:
    """The training road of draw ``draw`` (in ``[0, TRAINING_ROUTE_SEEDS)``)."""
    return TRAINING_ROADS.route(draw)


def training_roads(route: Any) -> Any:
    """``route`` itself, or for :data:`RANDOM_ROUTE` the training family
    (:data:`TRAINING_ROADS`): what the training's environments are made on."""
    return TRAINING_ROADS if route == RANDOM_ROUTE else route


def concrete_route(route: str | Route) -> str | Route:
    """``route`` itself, or for :data:`RANDOM_ROUTE` the first training road (one road of the
    family, for what needs one: a configuration's validation, a plan)."""
    return training_route(0) if route == RANDOM_ROUTE else route
