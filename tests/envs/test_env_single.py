"""TyreWearEnv (one car): API conformance, determinism, actions, episode end, info, obs."""

from __future__ import annotations

import copy
import pickle
import re
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import tyrewear_gym
from tyrewear_gym.envs import LAYOUT, OBS_SIZE, REWARD_TERMS, TyreWearEnv, core
from tyrewear_gym.road import list_routes

I_OFFSET = LAYOUT.index("lateral_offset")
I_HEADING = LAYOUT.index("heading_error")
I_SPEED = LAYOUT.index("speed")


def entry(name):
    return next(e for e in LAYOUT.entries if e.name == name)


OFFSET_SCALE = entry("lateral_offset").scale
HEADING_SCALE = entry("heading_error").scale
SPEED_SCALE = entry("speed").scale
PER_TYRE = ("temperature", "carcass_temperature", "pressure", "slip_ratio", "slip_angle", "fx",
            "fy", "fz", "wear_mm3", "wear_rate_mm3_per_km", "tyre_life_km", "tyre_life_now_km")
SCALARS = ("distance", "speed", "time", "lateral_offset", "energy_J", "air_temperature", "grade")
RANDOMISED = dict(air_temperature=(265.0, 310.0),
                  randomisation={"payload": (0.0, 300.0),
                                 "initial_tyre_temperature": (280.0, 320.0),
                                 "road_friction": (0.7, 1.0)})


def lane_keeper(obs, throttle=0.15, cruise=20.0):
    """Moderate throttle up to ``cruise`` m/s; steer against offset and heading error."""
    offset = obs[I_OFFSET] * OFFSET_SCALE
    heading = obs[I_HEADING] * HEADING_SCALE
    speed = obs[I_SPEED] * SPEED_SCALE
    u0 = throttle if speed < cruise else 0.03
    return np.array([u0, np.clip(-0.05 * offset - 0.8 * heading, -1, 1)], dtype=np.float32)


def random_actions(n, seed=0):
    rng = np.random.default_rng(seed)
    a = rng.uniform(-1, 1, (n, 2)).astype(np.float32)
    a[:, 0] = np.abs(a[:, 0]) * 0.6  # mostly forwards, so the car goes somewhere
    a[:, 1] *= 0.1
    return a


def rollout(env, actions, seed):
    obs, info = env.reset(seed=seed)
    traj = [(obs, 0.0, False, False, info)]
    for a in actions:
        out = env.step(a)
        traj.append(out)
        if out[2] or out[3]:
            break
    return traj


def assert_info_equal(a, b):
    assert a.keys() == b.keys()
    for k in a:
        if isinstance(a[k], dict):
            assert a[k] == b[k], k
        else:
            np.testing.assert_array_equal(a[k], b[k], err_msg=k)


def assert_traj_equal(t1, t2):
    assert len(t1) == len(t2)
    for (o1, r1, te1, tr1, i1), (o2, r2, te2, tr2, i2) in zip(t1, t2):
        np.testing.assert_array_equal(o1, o2)
        assert r1 == r2 and te1 == te2 and tr1 == tr2
        assert_info_equal(i1, i2)


# --- API conformance ------------------------------------------------------------------------------


def _make_quietly(env_id: str, **kwargs) -> gym.Env:
    """``gym.make`` without Gymnasium's notice that v0 is not the newest version."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*is out of date", category=DeprecationWarning)
        return gym.make(env_id, **kwargs)


#: Both registered interfaces (making v0 warns, as Gymnasium does for every older version).
ENV_IDS = [tyrewear_gym.ENV_ID, tyrewear_gym.LATEST_ENV_ID]


@pytest.mark.parametrize("env_id", ENV_IDS)
@pytest.mark.parametrize("route", list_routes())
def test_env_checkers_pass_without_warnings(route, env_id):
    env = _make_quietly(env_id, route=route, time_limit=3.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        gym_check_env(env.unwrapped)
        sb3_check_env(env.unwrapped)
        env.close()


@pytest.mark.parametrize("kwargs", [dict(action_mode="slip"), RANDOMISED,
                                    dict(render_mode="rgb_array")], ids=["slip", "randomised",
                                                                         "rgb_array"])
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_env_checkers_other_modes(kwargs, env_id):
    if kwargs.get("action_mode") == "slip" and env_id == tyrewear_gym.LATEST_ENV_ID:
        # The newest keeps the lane, which steers the torque mode only.
        kwargs = {**kwargs, "steering_keeps_lane": False, "lane_change_speed": 0.0}
    env = _make_quietly(env_id, route="oval", time_limit=3.0, **kwargs)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        gym_check_env(env.unwrapped)
        sb3_check_env(env.unwrapped)
        env.close()


def test_spaces():
    env = TyreWearEnv(route="straight")
    assert env.observation_space == gym.spaces.Box(-10, 10, (OBS_SIZE,), np.float32)
    assert env.action_space == gym.spaces.Box(-1, 1, (2,), np.float32)
    assert OBS_SIZE == 47


# --- determinism ----------------------------------------------------------------------------------


def test_same_seed_same_actions_bit_identical():
    actions = random_actions(120)
    t1 = rollout(TyreWearEnv(route="oval", **RANDOMISED), actions, seed=7)
    t2 = rollout(TyreWearEnv(route="oval", **RANDOMISED), actions, seed=7)
    assert len(t1) > 50
    assert_traj_equal(t1, t2)


def test_reset_with_seed_reproduces_and_seeds_differ():
    env = TyreWearEnv(route="oval", **RANDOMISED)
    actions = random_actions(40, seed=1)
    first = rollout(env, actions, seed=11)
    rollout(env, actions, seed=99)
    again = rollout(env, actions, seed=11)
    assert_traj_equal(first, again)
    other = rollout(env, actions, seed=12)
    assert other[0][4]["air_temperature"] != first[0][4]["air_temperature"]


def test_reset_options_change_route_and_air_temperature():
    env = TyreWearEnv(route="straight")
    obs, info = env.reset(seed=0, options={"route": "oval", "air_temperature": 260.0})
    assert env.config.route.name == "oval" and env.config.route.closed
    assert info["air_temperature"] == 260.0
    i_air = LAYOUT.index("air_temperature")
    e = entry("air_temperature")
    assert obs[i_air] == pytest.approx((260.0 - e.offset) / e.scale, rel=1e-6)
    _, _, _, _, info = env.step(np.array([0.3, 0.0], dtype=np.float32))
    assert info["air_temperature"] == 260.0
    # The change persists into later episodes.
    _, info = env.reset(seed=1)
    assert env.config.route.name == "oval" and info["air_temperature"] == 260.0


def test_unknown_reset_option_lists_known():
    env = TyreWearEnv(route="straight")
    with pytest.raises(ValueError, match="weather") as e:
        env.reset(seed=0, options={"weather": "rain"})
    assert "route" in str(e.value) and "air_temperature" in str(e.value)


# The state, outputs and per-car arrays are views of a few buffers the compiled step writes;
# a copy must come back with its views tied to its own buffers.


def test_pickle_round_trip_continues_identically():
    env = TyreWearEnv(route="oval", **RANDOMISED)
    env.reset(seed=5)
    actions = random_actions(30, seed=2)
    for a in actions[:10]:
        env.step(a)
    clone = pickle.loads(pickle.dumps(env))
    for a in actions[10:]:
        o1, r1, te1, tr1, i1 = env.step(a)
        o2, r2, te2, tr2, i2 = clone.step(a)
        np.testing.assert_array_equal(o1, o2)
        assert (r1, te1, tr1) == (r2, te2, tr2)
        assert_info_equal(i1, i2)
    # The generator travelled too: the next unseeded reset draws the same randomisation.
    assert_info_equal(env.reset()[1], clone.reset()[1])


@pytest.mark.parametrize("how", ["pickle", "deepcopy"])
def test_copy_of_wrapped_env_from_gym_make(how):
    env = gym.make(tyrewear_gym.ENV_ID, route="straight")
    env.reset(seed=3)
    clone = (pickle.loads(pickle.dumps(env)) if how == "pickle" else copy.deepcopy(env))
    a = np.array([0.4, 0.1], dtype=np.float32)
    np.testing.assert_array_equal(env.step(a)[0], clone.step(a)[0])


def test_pickle_after_render():
    env = TyreWearEnv(route="straight", render_mode="rgb_array")
    env.reset(seed=0)
    pickle.loads(pickle.dumps(env))  # fine before rendering
    env.render()
    clone = pickle.loads(pickle.dumps(env))
    assert clone.render_mode == "rgb_array"


# --- actions --------------------------------------------------------------------------------------


def test_actions_outside_the_box_are_clipped():
    e1, e2 = TyreWearEnv(route="straight"), TyreWearEnv(route="straight")
    e1.reset(seed=0)
    e2.reset(seed=0)
    for big, clipped in [((5.0, -7.0), (1.0, -1.0)), ((-3.0, 2.0), (-1.0, 1.0)),
                         ((1e30, 0.5), (1.0, 0.5))]:
        o1, r1, *_ = e1.step(np.array(big))
        o2, r2, *_ = e2.step(np.array(clipped, dtype=np.float32))
        np.testing.assert_array_equal(o1, o2)
        assert r1 == r2
    assert e1.batch.cars.u0[0] == e2.batch.cars.u0[0]


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
@pytest.mark.parametrize("where", [0, 1])
def test_non_finite_action_raises(bad, where):
    env = TyreWearEnv(route="straight")
    env.reset(seed=0)
    a = np.zeros(2)
    a[where] = bad
    with pytest.raises(ValueError, match="finite"):
        env.step(a)


@pytest.mark.parametrize("shape", [(3,), (1,), (2, 2), (0,)])
def test_wrong_action_shape_raises(shape):
    env = TyreWearEnv(route="straight")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(shape))


def test_slip_mode_actions_scale_by_range():
    # 10 % slip asks ~200 kW at the wheels: a car with the power for it (the slip controller
    # keeps within max_power, docs/MODEL.md section 10.7).
    env = TyreWearEnv(route="straight", action_mode="slip", initial_speed=15.0,
                      vehicle={"max_power": 400e3})
    env.reset(seed=0)
    env.step(np.array([0.5, -0.4], dtype=np.float32))
    cfg = env.config
    assert env.batch.cars.u0[0] == pytest.approx(0.5 * cfg.slip_ratio_range)
    assert env.batch.cars.u1[0] == pytest.approx(-0.4 * cfg.slip_angle_range, rel=1e-6)
    for _ in range(20):
        _, _, _, _, info = env.step(np.array([0.5, 0.0], dtype=np.float32))
    # Driven (front) wheels near the target slip.
    np.testing.assert_allclose(info["slip_ratio"][:2], 0.5 * cfg.slip_ratio_range, rtol=0.1)


# --- episode end ----------------------------------------------------------------------------------


def test_finishing_straight_succeeds_with_positive_return():
    env = gym.make(tyrewear_gym.ENV_ID, route="straight")
    obs, info = env.reset(seed=0)
    total, steps = 0.0, 0
    while True:
        obs, reward, terminated, truncated, info = env.step(lane_keeper(obs))
        total += reward
        steps += 1
        assert abs(info["lateral_offset"]) < 1.0
        if terminated or truncated:
            break
    assert terminated and not truncated
    assert info["is_success"] is True
    assert info["reward_terms"]["success"] == env.unwrapped.config.reward.success
    assert info["distance"] >= 1000.0 - 0.5
    assert total > 0.0, f"return {total:.1f} at default weights"


def test_the_verge_costs_its_depth_and_beyond_it_the_episode_ends():
    env = TyreWearEnv(route="straight")
    env.reset(seed=0)
    cfg = env.config
    on_verge = 0
    for _ in range(300):
        _, reward, terminated, truncated, info = env.step(np.array([0.5, 0.3], np.float32))
        depth = abs(info["lateral_offset"]) - cfg.route.half_width
        if terminated or truncated:
            break
        # Past the edge but within the verge: the car drives on, paying for the depth.
        assert info["reward_terms"]["verge"] == pytest.approx(
            -cfg.reward.verge * max(depth, 0.0) * cfg.control_period, rel=1e-9, abs=1e-12)
        on_verge += depth > 0.0
    assert on_verge > 0, "the car never drove on the verge"
    assert terminated and not truncated
    assert info["is_success"] is False
    assert depth > cfg.verge_width
    assert info["reward_terms"]["off_road"] == -cfg.reward.off_road
    assert info["reward_terms"]["success"] == 0.0
    assert reward == pytest.approx(sum(info["reward_terms"].values()), abs=1e-9)


def test_a_car_that_stands_still_stalls_after_the_grace():
    env = TyreWearEnv(route="straight")
    env.reset(seed=0)
    cfg = env.config
    for _ in range(1000):
        _, _, terminated, truncated, info = env.step(np.array([-1.0, 0.0], np.float32))
        if terminated or truncated:
            break
    assert terminated and not truncated and not info["is_success"]
    assert info["time"] == pytest.approx(cfg.stall_grace)
    assert info["reward_terms"]["stall"] == -cfg.reward.stall


@pytest.mark.parametrize("speed, stalls", [(0.5, True), (3.0, False)])
def test_the_stall_rule_reads_the_speed(speed, stalls):
    env = TyreWearEnv(route="straight", initial_speed=speed, stall_speed=1.0, stall_grace=0.0,
                      randomisation={})
    env.reset(seed=0)
    _, _, terminated, _, info = env.step(np.zeros(2, np.float32))
    assert terminated == stalls
    assert info["reward_terms"]["stall"] == (-env.config.reward.stall if stalls else 0.0)


def test_with_a_stall_time_a_car_that_stops_and_moves_off_again_has_not_stalled():
    # From 15 m/s, braked to a stop for 2 s, then driven on: below the 3 s of stall_time.
    env = TyreWearEnv(route="straight", initial_speed=15.0, stall_grace=0.0, stall_time=3.0,
                      randomisation={})
    env.reset(seed=0)
    stopped_for, terminated, info = 0.0, False, {}
    while stopped_for < 2.0 and not terminated:
        *_, terminated, _, info = env.step(np.array([-1.0, 0.0], np.float32))
        stopped_for += env.config.control_period if info["speed"] < 1.0 else 0.0
    assert not terminated and env.batch.cars.still[0] == pytest.approx(2.0)
    for _ in range(50):
        *_, terminated, _, info = env.step(np.array([1.0, 0.0], np.float32))
        assert not terminated
    assert info["speed"] > 5.0 and env.batch.cars.still[0] == 0.0


def test_with_a_stall_time_a_car_stalls_once_it_has_stood_that_long():
    env = TyreWearEnv(route="straight", initial_speed=15.0, stall_grace=0.0, stall_time=3.0,
                      randomisation={})
    env.reset(seed=0)
    first_still = None
    for _ in range(200):
        *_, terminated, _, info = env.step(np.array([-1.0, 0.0], np.float32))
        if first_still is None and info["speed"] < 1.0:
            first_still = info["time"]
        if terminated:
            break
    assert terminated and info["reward_terms"]["stall"] == -env.config.reward.stall
    # The first step below the stall speed counts a control period of standing still.
    assert info["time"] - first_still == pytest.approx(3.0 - env.config.control_period)


def test_stall_speed_zero_turns_the_rule_off():
    env = TyreWearEnv(route="straight", stall_speed=0.0, time_limit=30.0)
    env.reset(seed=0)
    for _ in range(300):
        _, _, terminated, truncated, info = env.step(np.array([-1.0, 0.0], np.float32))
        assert not terminated
        if truncated:
            break
    assert truncated and info["time"] == pytest.approx(30.0)


def test_truncation_at_time_limit():
    env = TyreWearEnv(route="straight", time_limit=2.0)
    env.reset(seed=0)
    for k in range(1, 21):
        _, _, terminated, truncated, info = env.step(np.zeros(2, np.float32))
        assert not terminated
        assert truncated == (k == 20), k
    assert info["time"] == pytest.approx(2.0)
    assert info["is_success"] is False


# --- info and observation -------------------------------------------------------------------------


def test_info_keys_shapes_and_reward_terms():
    env = TyreWearEnv(route="country", time_limit=20.0)
    obs, info = env.reset(seed=0)
    keys = set(PER_TYRE) | set(SCALARS) | {"reward_terms", "is_success"}
    assert set(info) == keys
    actions = random_actions(60, seed=4)
    for a in actions:
        obs, reward, terminated, truncated, info = env.step(a)
        assert set(info) == keys
        for k in PER_TYRE:
            assert isinstance(info[k], np.ndarray) and info[k].shape == (4,), k
        for k in SCALARS:
            assert isinstance(info[k], float), k
        assert isinstance(info["is_success"], bool)
        assert tuple(info["reward_terms"]) == REWARD_TERMS
        assert all(type(v) is float for v in info["reward_terms"].values())
        assert reward == pytest.approx(sum(info["reward_terms"].values()), abs=1e-9)
        assert isinstance(reward, float)
        if terminated or truncated:
            break
    # Info arrays are copies: later steps do not change them.
    snapshot = {k: info[k].copy() for k in PER_TYRE}
    env.reset(seed=1)
    env.step(np.array([1.0, 0.5], np.float32))
    for k in PER_TYRE:
        np.testing.assert_array_equal(info[k], snapshot[k])
    assert info["speed"] == pytest.approx(obs[I_SPEED] * SPEED_SCALE, rel=1e-5)


def test_observation_in_box_and_finite_under_harsh_driving():
    env = TyreWearEnv(route="city", time_limit=15.0, **RANDOMISED)
    rng = np.random.default_rng(0)
    for seed in range(3):
        obs, _ = env.reset(seed=seed)
        assert env.observation_space.contains(obs)
        for _ in range(150):
            a = rng.choice([-1.0, 0.0, 1.0], size=2).astype(np.float32)
            obs, _, terminated, truncated, info = env.step(a)
            assert obs.dtype == np.float32 and obs.shape == (OBS_SIZE,)
            assert np.isfinite(obs).all()
            assert env.observation_space.contains(obs)
            if terminated or truncated:
                break


def test_observation_table_in_the_docstring_is_what_the_step_computes():
    # The docstring's table is rendered from LAYOUT; the compiled step scales with the arrays
    # LAYOUT.scales() gives. Read back from the text, every row must name the entries, and
    # give the offset and scale, that the step uses at those indices.
    doc = TyreWearEnv.__doc__
    assert "OBSERVATION_TABLE" not in doc
    assert f"Box(-10, 10, ({OBS_SIZE},), float32)" in doc
    rows = re.findall(r"^\| (\d+)(?:-(\d+))? \| (\w+):[^|]*\|[^|]*\| (?:\(x - ([\d.e+]+)\) )?"
                      r"/ ([\d.e+]+) \|$", doc, flags=re.M)
    assert [r[2] for r in rows] == LAYOUT.names
    covered = []
    for start, stop, name, offset, scale in rows:
        indices = range(int(start), int(stop or start) + 1)
        assert LAYOUT.slice(name) == slice(indices.start, indices.stop), name
        for i in indices:
            assert core._OBS_SCALE[i] == float(scale), (name, i)
            assert core._OBS_OFFSET[i] == float(offset or 0.0), (name, i)
        covered += indices
    assert covered == list(range(OBS_SIZE))


def test_observation_entries_are_the_scaled_quantities():
    env = TyreWearEnv(route="straight", initial_speed=12.0)
    obs, info = env.reset(seed=0)
    for _ in range(10):
        obs, _, _, _, info = env.step(np.array([0.2, 0.05], np.float32))

    def raw(name):
        e = entry(name)
        return obs[LAYOUT.slice(name)] * e.scale + e.offset

    np.testing.assert_allclose(raw("speed"), info["speed"], rtol=1e-5)
    np.testing.assert_allclose(raw("temperature"), info["temperature"], rtol=1e-6)
    np.testing.assert_allclose(raw("pressure"), info["pressure"], rtol=1e-6)
    np.testing.assert_allclose(raw("normal_load"), info["fz"], rtol=1e-5)
    np.testing.assert_allclose(raw("slip_ratio"), info["slip_ratio"], rtol=1e-4, atol=1e-7)
    np.testing.assert_allclose(raw("lateral_offset"), info["lateral_offset"], atol=1e-6)
    np.testing.assert_allclose(raw("progress"), info["distance"] / 1000.0, rtol=1e-5)
    # 10 steps at 12 m/s are ~12 m, under the rate's 100 m floor.
    floor_km = core.EPISODE_WEAR_RATE_MIN_DISTANCE / 1000.0
    np.testing.assert_allclose(raw("episode_wear_rate"), info["wear_mm3"].sum() / floor_km,
                               rtol=1e-5)
    np.testing.assert_allclose(raw("speed_limit_preview"), 100 / 3.6, rtol=1e-5)
    np.testing.assert_allclose(raw("curvature_preview"), 0.0, atol=1e-9)


def test_layout_physical_undoes_the_scaling_of_one_value_entries():
    env = TyreWearEnv(route="straight", initial_speed=12.0)
    obs, info = env.reset(seed=0)
    obs, _, _, _, info = env.step(np.array([0.2, 0.05], np.float32))
    assert LAYOUT.physical(obs, "speed") == pytest.approx(info["speed"], rel=1e-5)
    # An entry with an offset as well as a scale.
    assert LAYOUT.physical(obs, "air_temperature") == pytest.approx(info["air_temperature"],
                                                                    rel=1e-6)
    batch = np.stack([obs, obs, obs])
    assert LAYOUT.physical(batch, "lateral_offset").shape == (3,)
    with pytest.raises(KeyError, match="no observation entry 'speeed'"):
        LAYOUT.physical(obs, "speeed")
    with pytest.raises(KeyError, match="'temperature' has 4 values"):
        LAYOUT.physical(obs, "temperature")


# --- rendering ------------------------------------------------------------------------------------


def test_rgb_array_render():
    env = gym.make(tyrewear_gym.ENV_ID, route="oval", render_mode="rgb_array")
    env.reset(seed=0)
    env.step(np.array([0.3, 0.0], np.float32))
    frame = env.render()
    assert isinstance(frame, np.ndarray) and frame.dtype == np.uint8
    assert frame.ndim == 3 and frame.shape[2] == 3 and frame.shape[0] > 0 and frame.shape[1] > 0
    assert frame.std() > 0  # not blank
    env.close()


def test_record_video(tmp_path):
    pytest.importorskip("moviepy")
    from gymnasium.wrappers import RecordVideo

    env = gym.make(tyrewear_gym.ENV_ID, route="straight", render_mode="rgb_array", time_limit=1.0)
    videos = tmp_path / "videos"
    env = RecordVideo(env, str(videos), episode_trigger=lambda e: True, disable_logger=True)
    env.reset(seed=0)
    done = False
    while not done:
        _, _, terminated, truncated, _ = env.step(np.array([0.3, 0.0], np.float32))
        done = terminated or truncated
    env.close()
    assert list(videos.glob("*.mp4"))


def test_tyre_life_is_projected_from_the_episode_wear_so_far():
    """info["tyre_life_km"] is the life at this episode's average wear per km; the last
    step's rate has a key of its own (issue: a gentle drive ending at 91,000 km while its
    average implied 9,000)."""
    from tyrewear_gym.drivers import EcoController
    from tyrewear_gym.physics import projected_life, tread_depth

    env = TyreWearEnv(route="country")
    obs, info = env.reset(seed=0)
    driver = EcoController()
    for _ in range(1500):
        obs, _, terminated, truncated, info = env.step(driver.predict(obs)[0])
        if terminated or truncated:
            break
    b = env.batch
    tyre = env.config.tyre
    wear = b.state.wear[0]
    expected = projected_life(tread_depth(wear, tyre), wear / b.odometer[0], tyre) / 1e3
    np.testing.assert_allclose(info["tyre_life_km"], expected, rtol=1e-9)
    assert not np.allclose(info["tyre_life_now_km"], info["tyre_life_km"])


def test_grade_is_felt_and_reported():
    """On the mountain route the car climbs: info["grade"] is the route's grade at the car,
    and the observation previews it."""
    from tyrewear_gym.drivers import EcoController
    from tyrewear_gym.envs.observation import LAYOUT
    from tyrewear_gym.road import get_route

    env = TyreWearEnv(route="mountain", initial_speed=10.0)
    obs, info = env.reset(seed=0)
    route = get_route("mountain")
    driver = EcoController()
    grades = []
    for _ in range(600):
        obs, _, _, _, info = env.step(driver.predict(obs)[0])
        grades.append(info["grade"])
        assert info["grade"] == pytest.approx(route.grade_at(env.batch.s_local[0]), abs=1e-9)
    preview = obs[LAYOUT.slice("grade_preview")] * 0.1
    assert preview[0] == pytest.approx(route.grade_at(env.batch.s_local[0]), abs=1e-6)
    assert max(grades) > 0.05


def test_a_randomised_initial_speed_is_drawn_after_the_rest():
    kwargs = {"route": "straight", "air_temperature": (280.0, 300.0)}
    fixed = TyreWearEnv(**kwargs, randomisation={"payload": (0.0, 300.0)})
    rolling = TyreWearEnv(**kwargs, randomisation={"payload": (0.0, 300.0),
                                                   "initial_speed": (5.0, 10.0)})
    speeds = []
    for seed in range(5):
        _, a = fixed.reset(seed=seed)
        _, b = rolling.reset(seed=seed)
        # The older draws are untouched: the same air and car for the same seed.
        assert a["air_temperature"] == b["air_temperature"]
        assert fixed.batch.cars.mass[0] == rolling.batch.cars.mass[0]
        assert a["speed"] == 0.0 and 5.0 <= b["speed"] <= 10.0
        speeds.append(b["speed"])
    assert len(set(speeds)) == 5


def test_the_default_episode_varies_with_the_seed():
    env = TyreWearEnv(route="straight")
    seen = set()
    for seed in range(3):
        _, info = env.reset(seed=seed)
        seen.add((info["air_temperature"], float(env.batch.cars.mass[0])))
    assert len(seen) == 3
    _, again = env.reset(seed=0)
    assert (again["air_temperature"], float(env.batch.cars.mass[0])) in seen


def test_standing_starts_put_that_share_of_randomised_starts_at_rest():
    env = TyreWearEnv(route="straight", randomisation={"initial_speed": (5.0, 10.0),
                                                       "standing_starts": 0.5})
    speeds = np.array([env.reset(seed=s)[1]["speed"] for s in range(200)])
    at_rest = speeds == 0.0
    assert 0.35 < at_rest.mean() < 0.65
    assert np.all((speeds[~at_rest] >= 5.0) & (speeds[~at_rest] <= 10.0))


def test_standing_starts_without_a_speed_range_are_refused():
    with pytest.raises(ValueError, match=r"standing_starts=0\.5: .*initial_speed"):
        TyreWearEnv(route="straight", randomisation={"standing_starts": 0.5})
