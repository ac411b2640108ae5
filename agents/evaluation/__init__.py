"""Evaluate agents (controllers and trained models) on the same seeded episodes.

:func:`evaluate_agents` (:mod:`.suite`) runs each agent on episodes ``reset(seed=seed + k)`` of
one single environment and records every step (:mod:`.episodes`); :func:`measure_gaps`
(:mod:`.gaps`) measures each episode's wear against the wear-optimal front of its route, car and
air as driven in the environment (:mod:`agents.optimum`); :func:`summarise` (:mod:`.tables`)
turns the episodes into the table's rows (mean and standard deviation over episodes);
:func:`write_outputs` (:mod:`.outputs`) writes the tables (CSV, Markdown) and the figures
through the studies' report layer (:mod:`tyrewear_gym.studies.report`). The agents themselves,
built-in or trained, come from :mod:`.models`; the env they share is the trained models' own
(:mod:`.settings`). ``evaluate.py`` and ``benchmarks/agents.py``
both use these.
"""

from __future__ import annotations

from ..routes import RANDOM_ROUTE
from .episodes import Episode, episode_options, make_env, run_episode
from .gaps import OPTIMUM_LABEL, measure_gaps
from .models import (
    BUILTIN_AGENTS,
    Agent,
    ModelLoadError,
    TrainedAgent,
    agent_label,
    load_trained_agent,
    make_agent,
    profile_agent,
)
from .outputs import write_outputs
from .settings import EnvSettingsConflict, evaluation_env_kwargs
from .suite import evaluate_agents
from .tables import (
    COLUMNS,
    EPISODE_COLUMNS,
    Row,
    env_settings_markdown,
    episode_values,
    gap_notes_markdown,
    markdown_table,
    print_table,
    summarise,
)

__all__ = [
    "RANDOM_ROUTE",
    "BUILTIN_AGENTS",
    "Agent",
    "ModelLoadError",
    "TrainedAgent",
    "load_trained_agent",
    "make_agent",
    "agent_label",
    "profile_agent",
    "Episode",
    "episode_options",
    "make_env",
    "run_episode",
    "OPTIMUM_LABEL",
    "measure_gaps",
    "evaluate_agents",
    "COLUMNS",
    "EPISODE_COLUMNS",
    "episode_values",
    "env_settings_markdown",
    "Row",
    "summarise",
    "markdown_table",
    "gap_notes_markdown",
    "print_table",
    "write_outputs",
    "EnvSettingsConflict",
    "evaluation_env_kwargs",
]
