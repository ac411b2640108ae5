"""Every agent on the same seeded episodes, with each episode's gap to the optimum when asked
(:func:`evaluate_agents`)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from tyrewear_gym.road import Route

from ..optimum import OptimumFronts
from .episodes import Episode, episode_options, make_env, run_episode
from .gaps import measure_gaps
from .models import Agent
from .settings import evaluation_env_kwargs


def evaluate_agents(agents: Mapping[str, Agent], route: str | Route = "country",
                    episodes: int = 10, seed: int = 0,
                    env_kwargs: Mapping[str, Any] | None = None, video: bool = False,
                    fronts: OptimumFronts | None = None,
                    optimum_at: str | float | None = None) -> dict[str, list[Episode]]:
    """Each agent on episodes ``seed, seed + 1, ...``: the same cars, air and roads for all
    (``route=RANDOM_ROUTE``: episode ``k`` on ``random_route(seed + k)``).

    With ``fronts``, every episode's gap to the optimum is measured (:func:`measure_gaps`);
    ``optimum_at`` (an agent's label or a trip time in s) adds the optimum's own row.

    The env is the trained models' own, with ``env_kwargs`` over it
    (:func:`~.settings.evaluation_env_kwargs`, which refuses settings that conflict with a
    model's, and models trained under different settings side by side).
    """
    env_kwargs = evaluation_env_kwargs(agents, env_kwargs, route)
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
