"""JSON files: round trip and errors that say where."""

from __future__ import annotations

import json

import pytest

from tyrewear_gym.road import get_route, list_routes, load_route, random_route, save_route
from tyrewear_gym.road.segments import Arc

GOOD = {
    "name": "demo",
    "speed_limit": 20.0,
    "segments": [
        {"type": "straight", "length": 100},
        {"type": "clothoid", "length": 20, "curvature_start": 0.0, "curvature_end": 0.025},
        {"type": "arc", "length": 40, "radius": 40, "direction": "left", "speed_limit": 12.0},
    ],
}


def write(tmp_path, data, name="route.json"):
    path = tmp_path / name
    path.write_text(data if isinstance(data, str) else json.dumps(data))
    return path


@pytest.mark.parametrize("name", list_routes())
def test_round_trip_builtins(tmp_path, name):
    route = get_route(name)
    save_route(route, tmp_path / "r.json")
    assert load_route(tmp_path / "r.json") == route


def test_round_trip_random_and_hand_written(tmp_path):
    route = random_route(11)
    save_route(route, tmp_path / "r.json")
    assert load_route(tmp_path / "r.json") == route
    demo = load_route(write(tmp_path, GOOD))
    assert demo.segments[2] == Arc(40.0, 40.0, 1, speed_limit=12.0)
    assert not demo.closed and demo.speed_limit == 20.0


def broken(**changes):
    data = json.loads(json.dumps(GOOD))
    for key, value in changes.items():
        if key.startswith("seg") and key[3].isdigit():  # seg<index>_<field>
            index, field = key[3:].split("_", 1)
            seg = data["segments"][int(index)]
            if value is None:
                del seg[field]
            else:
                seg[field] = value
        else:
            data[key] = value
    return data


@pytest.mark.parametrize(
    ("data", "match"),
    [
        ("{not json", r"route\.json: not valid route JSON"),
        ('{"name": "x", "segments": [{"type": "straight", "length": NaN}]}', r"non-finite .*NaN"),
        ([1, 2], r"route\.json: top level must be an object"),
        (broken(seg1_type="spiral"), r"route\.json: segments\[1\]: unknown segment type 'spiral'"),
        (broken(seg2_radius=None), r"route\.json: segments\[2\]: missing key 'radius'"),
        (broken(seg2_direction="up"), r"segments\[2\]: key 'direction' must be 'left' or 'right'"),
        (broken(seg0_length=-3), r"segments\[0\]: Straight\.length must be > 0, got -3"),
        (broken(seg0_length="long"), r"segments\[0\]: Straight\.length must be a real number"),
        (broken(seg0_lenght=3), r"segments\[0\]: unknown key 'lenght'"),
        (broken(segments=[]), r"key 'segments' must be a non-empty list"),
        (broken(half_widht=3.0), r"route\.json: unknown key 'half_widht'"),
        (broken(closed=True), r"route\.json: closed Route 'demo' does not close"),
        ({"segments": GOOD["segments"]}, r"route\.json: missing key 'name'"),
    ],
)
def test_bad_files_say_where(tmp_path, data, match):
    with pytest.raises(ValueError, match=match):
        load_route(write(tmp_path, data))


def test_save_needs_a_route(tmp_path):
    with pytest.raises(TypeError, match="needs a Route"):
        save_route({"name": "x"}, tmp_path / "x.json")
