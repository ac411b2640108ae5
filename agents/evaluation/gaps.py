"""Each episode's wear against the wear-optimal front of its route, car and air as driven in the
environment (:func:`measure_gaps`, :mod:`agents.optimum`)."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from tyrewear_gym.checks import number
from tyrewear_gym.drivers import steering_for
from tyrewear_gym.road import Route

from ..optimum import DrivenFront, FrontUnavailable, Gap, OptimumFronts, profile_controller
from .episodes import Episode, episode_options, make_env, run_episode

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
            driver = profile_controller(profile, finish, steering_for(env.unwrapped.config))
            ep = run_episode(driver, env, seed, options=options)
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
