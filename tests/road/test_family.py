"""Route families: seeded random roads and lists of routes, one integer draw an episode."""

from __future__ import annotations

import pickle

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tyrewear_gym.checks import ArgumentTypeError
from tyrewear_gym.envs import make_config
from tyrewear_gym.road import (
    ROUTE_FAMILIES,
    RandomRoads,
    Route,
    RouteFamily,
    RouteList,
    get_route,
    list_route_families,
    list_routes,
    random_route,
    resolve_roads,
    resolve_route,
)
from tyrewear_gym.road.family import (
    MAX_FAMILY_LENGTH,
    MAX_LATERAL_ACCELERATION,
    MAX_ROAD_SPEED_LIMIT,
)
from tyrewear_gym.road.route import MIN_ROUTE_LENGTH
from tyrewear_gym.road.vertical import MAX_GRADE

SHORT = RandomRoads(length=300.0)


def test_random_resolves_to_the_default_family():
    assert list_route_families() == list(ROUTE_FAMILIES) == ["random"]
    family = resolve_roads("random")
    assert family == RandomRoads() and isinstance(family, RouteFamily)
    assert resolve_roads("random") is family  # made once
    assert resolve_roads(SHORT) is SHORT
    assert resolve_roads("country") is get_route("country")


def test_resolve_route_names_the_family_it_does_not_take():
    with pytest.raises(ValueError, match="'random' is a route family"):
        resolve_route("random")


def test_a_draw_is_one_integer_draw_and_reproducible():
    rng, twin = np.random.default_rng(3), np.random.default_rng(3)
    road = SHORT.draw(rng)
    key = int(twin.integers(SHORT.seeds))
    assert road == SHORT.route(key) and road.name == f"random-{key}"
    assert rng.random() == twin.random()  # the same stream from there on
    assert SHORT.draw(np.random.default_rng(3)) == road


def test_a_key_names_the_road_of_its_offset_seed():
    family = RandomRoads(length=400.0, max_grade=0.02, lateral_acceleration=2.0,
                         seed_offset=1000, seeds=10)
    road = family.route(7)
    assert road == random_route(1007, 400.0, max_grade=0.02, lateral_acceleration=2.0)
    assert road.length == pytest.approx(400.0)
    keys = {family.key(np.random.default_rng(s)) for s in range(100)}
    assert keys == set(range(10))


def test_a_list_family_draws_each_of_its_routes_uniformly():
    family = resolve_roads(["straight", get_route("oval")])
    assert isinstance(family, RouteList)
    assert family.routes == (get_route("straight"), get_route("oval"))
    rng = np.random.default_rng(0)
    counts = {"straight": 0, "oval": 0}
    for _ in range(400):
        counts[family.draw(rng).name] += 1
    assert 150 < counts["straight"] < 250
    assert resolve_roads(("city",)) == RouteList((get_route("city"),))
    assert not family.closed and resolve_roads(["oval"]).closed


def test_a_list_family_takes_json_paths(tmp_path):
    from tyrewear_gym.road import save_route

    path = tmp_path / "road.json"
    save_route(get_route("straight"), path)
    assert resolve_roads([str(path)]).routes[0] == get_route("straight")


def test_families_pickle_and_hash_as_their_parameters():
    for family in (SHORT, resolve_roads(("straight", "oval"))):
        back = pickle.loads(pickle.dumps(family))
        assert back == family and hash(back) == hash(family)


def test_a_config_on_a_family_has_no_single_finish():
    cfg = make_config("random")
    assert cfg.family == RandomRoads()
    with pytest.raises(ValueError, match="finish_distance: route .* is a family.*finish_on"):
        _ = cfg.finish_distance
    with pytest.raises(ValueError, match="episode_time_limit: .*time_limit_on"):
        _ = cfg.episode_time_limit
    assert make_config("random", time_limit=5.0).episode_time_limit == 5.0
    road = get_route("straight")
    assert cfg.finish_on(road) == road.length
    assert cfg.time_limit_on(road) == road.length / cfg.min_average_speed + cfg.time_margin
    assert make_config("country").family is None


def test_laps_need_every_route_of_a_family_closed():
    assert make_config(["oval"], laps=2).laps == 2
    with pytest.raises(ValueError, match="laps=2: route .* has open routes"):
        make_config("random", laps=2)
    with pytest.raises(ValueError, match="has open routes"):
        make_config(["oval", "straight"], laps=2)


# Bad input: every error names the field or item and the value.

_OUT_OF_RANGE = {
    "length": st.one_of(st.floats(-1e6, MIN_ROUTE_LENGTH, exclude_max=True),
                        st.floats(MAX_FAMILY_LENGTH, 1e9, exclude_min=True)),
    "lateral_acceleration": st.one_of(st.floats(-100.0, 0.0),
                                      st.floats(MAX_LATERAL_ACCELERATION, 1e3,
                                                exclude_min=True)),
    "max_grade": st.one_of(st.floats(-1.0, 0.0, exclude_max=True),
                           st.floats(MAX_GRADE, 10.0, exclude_min=True)),
    "speed_limit": st.one_of(st.floats(-100.0, 0.0),
                             st.floats(MAX_ROAD_SPEED_LIMIT, 1e3, exclude_min=True)),
    "min_radius": st.floats(-100.0, 0.0),
    "half_width": st.floats(-10.0, 0.0),
    "sample_spacing": st.floats(-1.0, 0.0),
    "seed_offset": st.integers(-(2**40), -1),
    "seeds": st.integers(-(2**40), 0),
}


@settings(max_examples=60, deadline=None)
@given(st.sampled_from(sorted(_OUT_OF_RANGE)).flatmap(
    lambda name: st.tuples(st.just(name), _OUT_OF_RANGE[name])))
def test_a_family_parameter_out_of_range_is_refused(case):
    name, value = case
    with pytest.raises(ValueError, match=f"RandomRoads.{name}="):
        RandomRoads(**{name: value})


@settings(max_examples=30, deadline=None)
@given(name=st.sampled_from(["length", "max_grade", "seed_offset", "seeds", "half_width"]),
       value=st.one_of(st.booleans(), st.text(max_size=3), st.none(), st.just(float("nan"))))
def test_a_family_parameter_of_the_wrong_kind_is_refused(name, value):
    with pytest.raises(ValueError, match=f"RandomRoads.{name}="):
        RandomRoads(**{name: value})


@settings(max_examples=20, deadline=None)
@given(ratio=st.floats(0.01, 1.0))
def test_bends_tighter_than_the_road_is_wide_are_refused(ratio):
    with pytest.raises(ValueError, match="RandomRoads.min_radius=.*half_width"):
        RandomRoads(half_width=4.0, min_radius=4.0 * ratio)
    with pytest.raises(ValueError, match="RandomRoads.max_radius=.*min_radius"):
        RandomRoads(min_radius=50.0, max_radius=50.0 * ratio * 0.99)


def test_an_empty_list_of_routes_is_refused():
    with pytest.raises(ValueError, match=r"RouteList.routes=\[\]: expected at least one route"):
        RouteList(())
    with pytest.raises(ValueError, match="expected at least one route"):
        make_config([])


@settings(max_examples=20, deadline=None)
@given(bad=st.one_of(st.text(min_size=1, max_size=8).filter(lambda t: t not in list_routes()),
                     st.integers(), st.floats(allow_nan=False)),
       where=st.integers(0, 2))
def test_a_bad_route_in_a_list_is_named_by_its_index(bad, where):
    routes = ["country"] * 3
    routes[where] = bad
    with pytest.raises((TypeError, ValueError), match=rf"^route\[{where}\]: "):
        resolve_roads(routes)
    routes = [get_route("country")] * 3
    routes[where] = bad
    with pytest.raises(TypeError, match=rf"RouteList.routes\[{where}\]=.*expected a Route"):
        RouteList(tuple(routes))


@pytest.mark.parametrize("value", ["country", 3, None])
def test_a_list_family_needs_a_list(value):
    with pytest.raises(TypeError, match="RouteList.routes=.*expected a list or tuple"):
        RouteList(value)


def test_keys_out_of_range_and_bad_generators_are_refused():
    with pytest.raises(ValueError, match="RouteList.route key=2: expected an integer"):
        resolve_roads(("straight", "oval")).route(2)
    with pytest.raises(ValueError, match="RandomRoads.route key=-1"):
        SHORT.route(-1)
    with pytest.raises(TypeError, match="rng=0: expected a numpy.random.Generator"):
        SHORT.draw(0)
    with pytest.raises(ArgumentTypeError, match="key=True"):
        SHORT.route(True)


def test_every_route_of_a_list_is_a_route():
    assert all(isinstance(r, Route) for r in resolve_roads(("city", "oval")).routes)
