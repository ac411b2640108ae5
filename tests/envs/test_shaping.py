"""The reward's potential-based shaping (:mod:`tyrewear_gym.envs.shaping`): the braking
envelope is the fastest speed from which braking at its deceleration meets every limit ahead,
and the braking term is the change in its potential, summing to 0 over a terminated episode."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tyrewear_gym.envs import TyreWearEnv
from tyrewear_gym.envs.shaping import (
    BRAKING_LOOK_AHEAD,
    BRAKING_STATION_SPACING,
    braking_envelope,
    speed_outside_band,
)
from tyrewear_gym.road import Arc, Route, Straight, get_route, random_route
from tyrewear_gym.road.projection import sample_profile

COUNTRY = get_route("country")
STATIONS = np.arange(0.0, BRAKING_LOOK_AHEAD + 1e-9, BRAKING_STATION_SPACING)


def envelope_of_every_station(ra, s, a):
    """The braking envelope's definition, every station read (what it skips must not matter)."""
    best = math.inf
    for k in range(len(STATIONS)):
        d = k * BRAKING_STATION_SPACING
        limit = sample_profile(ra, s + d).speed_limit
        best = min(best, math.sqrt(limit * limit + 2.0 * a * d))
    return best


ROADS = {"country": COUNTRY, "city": get_route("city"), "oval": get_route("oval"),
         "random": random_route(7), "limits": Route(
             [Straight(120.0, speed_limit=25.0), Straight(3.0), Straight(35.0, speed_limit=8.0),
              Straight(50.0), Arc(60.0, 60.0, 1, speed_limit=13.0), Straight(200.0)],
             speed_limit=30.0)}


@settings(max_examples=200, deadline=None)
@given(road=st.sampled_from(sorted(ROADS)), u=st.floats(-0.1, 1.1), a=st.floats(0.0, 8.0))
def test_the_envelope_skips_only_stations_that_cannot_lower_it(road, u, a):
    """Bit for bit the least over every station, on loops (wrapping), open roads (clamped past
    the end), runs shorter than a station's spacing and limits that change mid-interval."""
    ra = ROADS[road].arrays
    s = u * ra.length
    assert braking_envelope(ra, s, a) == envelope_of_every_station(ra, s, a)


def test_each_samples_run_of_equal_limits_ends_where_the_limit_next_changes():
    for route in ROADS.values():
        limit, end = route.arrays.speed_limit, route.arrays.limit_run_end.astype(int)
        i = np.arange(len(limit))
        assert np.all(end >= i) and end[-1] == len(limit) - 1
        assert all(np.all(limit[k:end[k] + 1] == limit[k]) for k in range(0, len(limit), 7))
        inner = end[:-1][end[:-1] < len(limit) - 1]
        assert np.all(limit[inner] != limit[inner + 1])


@settings(max_examples=60, deadline=None)
@given(s=st.floats(0.0, COUNTRY.length), a=st.floats(0.5, 8.0))
def test_braking_from_the_envelope_meets_every_limit_ahead_and_one_exactly(s, a):
    v = braking_envelope(COUNTRY.arrays, s, a)
    limits = np.asarray(COUNTRY.speed_limit_at(np.minimum(s + STATIONS, COUNTRY.length)))
    # Uniform braking at a from v reaches station d at sqrt(v^2 - 2 a d).
    arrival_sq = v * v - 2.0 * a * STATIONS
    assert np.all(arrival_sq <= limits ** 2 * (1 + 1e-12) + 1e-9)
    assert np.min(limits ** 2 - arrival_sq) == pytest.approx(0.0, abs=1e-6)


def test_the_envelope_is_the_limit_on_a_road_of_one_limit():
    straight = get_route("straight")
    limit = float(straight.speed_limit_at(0.0))
    assert np.all(straight.speed_limit_at(np.linspace(0, straight.length, 50)) == limit)
    assert braking_envelope(straight.arrays, 100.0, 2.0) == pytest.approx(limit)
    assert speed_outside_band(straight.arrays, 100.0, limit + 3.0, 2.0, 0.0) == pytest.approx(3.0)
    assert speed_outside_band(straight.arrays, 100.0, limit - 3.0, 2.0, 0.0) == 0.0


def test_the_envelope_falls_towards_a_lower_limit_ahead():
    s = np.arange(0.0, COUNTRY.length, 5.0)
    drops = np.flatnonzero(np.diff(COUNTRY.speed_limit_at(s)) < 0)
    assert drops.size, "country has limits that fall"
    at = s[drops[0] + 1]  # the first point on the lower limit
    low = float(COUNTRY.speed_limit_at(at))
    before = [braking_envelope(COUNTRY.arrays, at - d, 2.0) for d in (200.0, 100.0, 50.0, 0.0)]
    assert all(x >= y for x, y in zip(before, before[1:], strict=False))
    assert before[-1] == pytest.approx(low, abs=0.2)
    # 50 m short of it the lower limit binds: it is reached at 2 m/s^2 from sqrt(low^2 + 200).
    assert float(COUNTRY.speed_limit_at(at - 50.0)) > math.sqrt(low ** 2 + 200.0)
    assert before[2] == pytest.approx(math.sqrt(low ** 2 + 2 * 2.0 * 50.0), rel=0.02)


def _braking_run(steps: int, pedal: float, braking: float = 20.0):
    env = TyreWearEnv(reward={"braking": braking}, initial_speed=20.0)
    env.reset(seed=0)
    total, info, terminated = 0.0, {}, False
    for _ in range(steps):
        *_, terminated, truncated, info = env.step(np.array([pedal, 0.0], dtype=np.float32))
        total += info["reward_terms"]["braking"]
        if terminated or truncated:
            break
    return env, total, info, terminated


def test_the_braking_term_is_the_change_in_its_potential():
    # Full throttle from 20 m/s runs over the envelope; the terms so far sum to Phi there.
    env, total, info, terminated = _braking_run(60, 1.0)
    batch = env.unwrapped._batch
    assert not terminated and batch.cars.outside_band[0] > 1.0
    expected = speed_outside_band(batch.route(0).arrays, float(batch.cars.s_local[0]),
                         float(info["speed"]), 2.0, 0.0)
    assert batch.cars.outside_band[0] == pytest.approx(expected, rel=1e-6)
    assert total == pytest.approx(-20.0 * batch.cars.outside_band[0], rel=1e-9)


def test_a_terminated_episodes_braking_terms_sum_to_zero():
    env, total, info, terminated = _braking_run(3000, 1.0)
    assert terminated and not info["is_success"]
    assert total == pytest.approx(0.0, abs=1e-9)


def test_with_the_braking_shaping_off_the_term_and_its_state_stay_zero():
    env, total, info, terminated = _braking_run(100, 1.0, braking=0.0)
    assert total == 0.0 and env.unwrapped._batch.cars.outside_band[0] == 0.0
