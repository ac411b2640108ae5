"""Bad input and edge cases of the environments (issue 11): each test failed before its fix.

Categories kept as property tests: env arguments, and determinism across processes and
pickling.
"""

from __future__ import annotations

import math
import pickle
import subprocess
import sys

import numpy as np
import pytest
from gymnasium.error import ResetNeeded
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tyrewear_gym.checks import ArgumentTypeError
from tyrewear_gym.envs import MAX_SUBSTEP, EnvConfig, TyreWearEnv, TyreWearVectorEnv, make_config
from tyrewear_gym.envs.config import MAX_CONTROL_PERIOD

RANDOMISED = dict(air_temperature=(265.0, 310.0),
                  randomisation={"payload": (0.0, 300.0), "road_friction": (0.7, 1.0)})


# --- 1. control_period and substeps ---------------------------------------------------------
def test_long_substeps_are_refused_naming_both_values():
    with pytest.raises(ValueError, match="control_period=1.0 with n_substeps=1") as e:
        TyreWearEnv(route="straight", control_period=1.0, n_substeps=1)
    assert str(MAX_SUBSTEP) in str(e.value) and "n_substeps >= 20" in str(e.value)
    with pytest.raises(ValueError, match="n_substeps=5"):
        EnvConfig(route="straight", control_period=1.0, n_substeps=5)


def test_substeps_chosen_when_not_given():
    assert EnvConfig(route="straight").n_substeps == 5  # the default: 0.1 s / 0.02 s
    assert EnvConfig(route="straight", control_period=0.05).n_substeps == 3
    assert EnvConfig(route="straight", control_period=1.0).n_substeps == 50
    assert EnvConfig(route="straight", control_period=0.2, n_substeps=4).n_substeps == 4


@pytest.mark.parametrize("period", [1.5, 20.0, 100.0])
def test_a_control_period_past_its_bound_is_refused(period):
    """Issue 29, item 16: one 100 s step drove on past the finish (58 m/s at the end, where
    0.1 s steps finish at 47 m/s); periods beyond MAX_CONTROL_PERIOD are refused, naming it."""
    with pytest.raises(ValueError, match=rf"control_period={period!r}.*{MAX_CONTROL_PERIOD}"):
        TyreWearEnv(route="straight", control_period=period)


def test_the_longest_control_period_gives_physical_motion():
    """One step of the longest period from rest stays physical (once: 291,248 m/s)."""
    env = TyreWearEnv(route="straight", control_period=MAX_CONTROL_PERIOD)
    env.reset(seed=0)
    env.step(np.array([1.0, 0.0]))
    assert 0 < env.batch.state.vx[0] < 10.0  # full throttle for 1 s from rest
    assert np.all(env.batch.state.temperature[0] < 400.0)


# --- 2. vector reset without a seed -----------------------------------------------------------
def _air(venv):
    return venv.batch.cars.t_air.copy()


def test_vector_reset_without_seed_continues_each_cars_generator():
    venv = TyreWearVectorEnv(3, route="straight", **RANDOMISED)
    venv.reset(seed=11)
    venv.reset()
    second = _air(venv)
    singles = []
    for i in range(3):
        env = TyreWearEnv(route="straight", **RANDOMISED)
        env.reset(seed=11 + i)
        env.reset()
        singles.append(env.batch.cars.t_air[0])
    np.testing.assert_array_equal(second, singles)
    again = TyreWearVectorEnv(3, route="straight", **RANDOMISED)
    again.reset(seed=11)
    again.reset()
    np.testing.assert_array_equal(_air(again), second)


def test_pickled_vector_env_resets_as_the_original():
    venv = TyreWearVectorEnv(2, route="straight", **RANDOMISED)
    venv.reset(seed=3)
    clone = pickle.loads(pickle.dumps(venv))
    o1, i1 = venv.reset()
    o2, i2 = clone.reset()
    np.testing.assert_array_equal(o1, o2)
    np.testing.assert_array_equal(i1["air_temperature"], i2["air_temperature"])


_CHILD = """
import numpy as np
from tyrewear_gym.envs import TyreWearVectorEnv
v = TyreWearVectorEnv(3, route="straight", air_temperature=(265.0, 310.0))
v.reset(seed={seed})
v.reset()
print(repr(v.batch.cars.t_air.tolist()))
"""


@settings(max_examples=3, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 2**31))
def test_vector_reset_is_the_same_in_another_process(seed):
    here = TyreWearVectorEnv(3, route="straight", air_temperature=(265.0, 310.0))
    here.reset(seed=seed)
    here.reset()
    out = subprocess.run([sys.executable, "-c", _CHILD.format(seed=seed)], capture_output=True,
                         text=True, check=True).stdout
    assert out.strip() == repr(here.batch.cars.t_air.tolist())


@settings(max_examples=10, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(0, 6))
def test_pickle_at_any_point_continues_identically(seed, steps):
    venv = TyreWearVectorEnv(2, route="straight", time_limit=0.3, **RANDOMISED)
    venv.reset(seed=seed)
    a = np.tile([0.5, 0.0], (2, 1))
    for _ in range(steps):
        venv.step(a)
    clone = pickle.loads(pickle.dumps(venv))
    for _ in range(6):  # through an autoreset
        o1, r1, *_ = venv.step(a)
        o2, r2, *_ = clone.step(a)
        np.testing.assert_array_equal(o1, o2)
        np.testing.assert_array_equal(r1, r2)
    np.testing.assert_array_equal(venv.reset()[0], clone.reset()[0])


# --- 4. a cold, under-inflated tyre -----------------------------------------------------------
def test_cold_underinflated_tyre_is_refused_naming_the_values():
    with pytest.raises(ValueError, match="p_cold=30000") as e:
        TyreWearEnv(route="straight", tyre={"p_cold": 30000}, air_temperature=200,
                    randomisation={"initial_tyre_temperature": (200, 200)})
    assert "200.0 K" in str(e.value) and "227.6 K" in str(e.value)
    with pytest.raises(ValueError, match="gauge pressure"):  # the air alone can be too cold
        TyreWearEnv(route="straight", tyre={"p_cold": 30000}, air_temperature=(200, 300))
    TyreWearEnv(route="straight", tyre={"p_cold": 30000}, air_temperature=260)  # warm enough


# --- 5. action shapes -------------------------------------------------------------------------
@pytest.mark.parametrize("shape", [(2, 3), (6,), (3, 2, 1), (1, 6)])
def test_vector_env_refuses_every_shape_but_n_by_2(shape):
    venv = TyreWearVectorEnv(3, route="straight")
    venv.reset(seed=0)
    with pytest.raises(ValueError, match=rf"shape \({shape[0]},.*expected \(3, 2\)"):
        venv.step(np.zeros(shape))


@pytest.mark.parametrize("shape", [(1, 2), (2, 1), ()])
def test_single_env_refuses_every_shape_but_2(shape):
    env = TyreWearEnv(route="straight")
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"expected \(2,\)"):
        env.step(np.zeros(shape))


# --- 7. stepping before reset and past the end ------------------------------------------------
def test_single_env_step_before_reset_and_after_the_end_raise():
    env = TyreWearEnv(route="straight", initial_speed=27.0)
    with pytest.raises(ResetNeeded, match="before reset"):
        env.step(np.zeros(2))
    env.reset(seed=0)
    while True:
        *_, term, trunc, info = env.step(np.array([1.0, 0.0]))
        if term or trunc:
            break
    assert info["is_success"]
    with pytest.raises(ResetNeeded, match="episode ended"):
        env.step(np.zeros(2))  # it paid the success bonus again and again
    env.reset()
    env.step(np.zeros(2))


def test_vector_env_step_before_reset_raises():
    with pytest.raises(ResetNeeded, match="before reset"):
        TyreWearVectorEnv(2, route="straight").step(np.zeros((2, 2)))


def test_same_step_autoreset_reports_final_obs_and_info():
    kw = dict(route="straight", time_limit=0.5, **RANDOMISED)
    same = TyreWearVectorEnv(2, autoreset_mode="same_step", **kw)
    nxt = TyreWearVectorEnv(2, **kw)
    same.reset(seed=4)
    nxt.reset(seed=4)
    a = np.tile([0.5, 0.0], (2, 1))
    for _ in range(4):
        same.step(a)
        nxt.step(a)
    o_same, r_same, te, tr, info = same.step(a)
    o_next, r_next, *_, info_next = nxt.step(a)
    assert tr.all() and info["_final_obs"].all()
    np.testing.assert_array_equal(np.stack(info["final_obs"]), o_next)
    np.testing.assert_array_equal(r_same, r_next)
    assert info["final_info"]["_time"].all()
    np.testing.assert_array_equal(info["final_info"]["time"], info_next["time"])
    np.testing.assert_array_equal(info["time"], 0.0)  # the new episodes' first info
    o_reset, *_ = nxt.step(a)  # NEXT_STEP resets now, from the same generators
    np.testing.assert_array_equal(o_same, o_reset)


def test_disabled_autoreset_resets_by_mask_only():
    venv = TyreWearVectorEnv(2, route="straight", time_limit=0.2, autoreset_mode="disabled")
    venv.reset(seed=0)
    a = np.zeros((2, 2))
    venv.step(a)
    *_, trunc, _ = venv.step(a)
    assert trunc.all()
    with pytest.raises(ResetNeeded, match=r"cars \[0, 1\]"):
        venv.step(a)
    obs, info = venv.reset(options={"reset_mask": np.array([True, False])})
    assert info["_time"].tolist() == [True, False]
    with pytest.raises(ResetNeeded, match=r"cars \[1\]"):
        venv.step(a)
    venv.reset(options={"reset_mask": np.array([False, True])})
    venv.step(a)


# --- 11. numpy scalars and errors that name the argument ---------------------------------------
def test_numpy_scalars_are_accepted():
    env = TyreWearEnv(route="straight", control_period=np.float32(0.1), n_substeps=np.int64(5),
                      reward={"wear": np.float32(0.01)}, air_temperature=np.float32(295),
                      initial_speed=np.float64(3), time_limit=np.int64(20))
    cfg = env.config
    assert cfg.n_substeps == 5 and type(cfg.n_substeps) is int
    assert cfg.air_temperature == (295.0, 295.0) and cfg.time_limit == 20.0
    env.reset(seed=np.int64(3))


@pytest.mark.parametrize(("name", "value"), [("time_limit", "10"), ("initial_speed", "10"),
                                             ("time_limit", True), ("laps", True),
                                             ("control_period", None), ("n_substeps", 2.0)])
def test_wrong_types_name_the_argument(name, value):
    with pytest.raises(ArgumentTypeError, match=rf"{name}={value!r}"):
        make_config(route="oval", **{name: value})


@pytest.mark.parametrize("seed", [1.5, "3", True, -1, [1, 2], (1.0, 2, 3)])
def test_vector_reset_refuses_bad_seeds_by_name(seed):
    venv = TyreWearVectorEnv(3, route="straight")
    with pytest.raises(ValueError, match="seed"):
        venv.reset(seed=seed)


def test_vector_reset_seed_list_with_none_continues_that_car():
    venv = TyreWearVectorEnv(2, route="straight", **RANDOMISED)
    venv.reset(seed=5)
    venv.reset(seed=[np.int64(5), None])
    single = TyreWearEnv(route="straight", **RANDOMISED)
    single.reset(seed=6)
    single.reset()
    assert venv.batch.cars.t_air[1] == single.batch.cars.t_air[0]


# --- property: env arguments ------------------------------------------------------------------
_VALUES = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=64), st.integers(-10, 10**6),
    st.booleans(), st.none(), st.text(max_size=4),
    st.floats(-1e3, 1e3).map(np.float32), st.integers(-5, 50).map(np.int64),
    st.tuples(st.floats(150, 400), st.floats(150, 400)),
)
_NAMES = ("control_period", "n_substeps", "time_limit", "min_average_speed", "time_margin",
          "laps", "air_temperature", "initial_speed", "slip_ratio_range", "slip_angle_range")


@settings(max_examples=300, deadline=None)
@given(st.sampled_from(_NAMES), _VALUES)
def test_any_argument_is_accepted_or_refused_by_name(name, value):
    try:
        cfg = make_config(route="oval", **{name: value})
    except (TypeError, ValueError) as exc:
        assert name in str(exc) and "expected" in str(exc), str(exc)
        return
    got = getattr(cfg, name)
    assert not isinstance(value, bool)
    assert cfg.control_period / cfg.n_substeps <= MAX_SUBSTEP
    assert got is None or isinstance(got, (int, float, tuple))
    if isinstance(got, float):
        assert math.isfinite(got)
