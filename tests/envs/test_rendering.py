"""Tests of the top-down renderer (tyrewear_gym.envs.rendering), pygame and numpy backends."""

from __future__ import annotations

import dataclasses
import subprocess
import sys

import numpy as np
import pytest

from tyrewear_gym.envs import rendering as rd
from tyrewear_gym.envs.rendering import CarView, Renderer, temperature_colour
from tyrewear_gym.road import get_route, list_routes
from tyrewear_gym.vehicle import VehicleParams

PARAMS = VehicleParams()
WARM = (320.0, 320.0, 320.0, 320.0)
#: Frame rows above this fraction of the height hold the minimap and readout, not the scene.
UI_BAND = 0.3
#: Clearances for pixel classification, m: clear of the edge lines, dashes and the car.
LINE_CLEARANCE = 0.4
GRASS_CLEARANCE = 2.0
CAR_CLEARANCE = 3.5
GRID_STEP_PX = 6

try:
    import pygame  # noqa: F401

    BACKENDS = ["pygame", "numpy"]
except ImportError:
    BACKENDS = ["numpy"]


def car_on_route(route, s: float, temps=WARM, **kw) -> CarView:
    """A car on the centreline at arc length ``s``, pointing along the road."""
    x, y, h = route.pose_at(s)
    return CarView(x=x, y=y, yaw=h, steer=0.0, speed=15.0, tyre_temperature=temps,
                   wear_mm3=(1.0, 2.0, 3.0, 4.0), time_s=12.5, distance_m=s, **kw)


def world_to_px(r: Renderer, car: CarView, x, y):
    """Pixel (column, row) of world points, the renderer's north-up mapping."""
    return (np.floor(r.width / 2 + (np.asarray(x) - car.x) * r.scale).astype(int),
            np.floor(r.height / 2 - (np.asarray(y) - car.y) * r.scale).astype(int))


def classify(r: Renderer, car: CarView):
    """Scene pixels (on a grid, below the UI band) well inside the road, and far off it."""
    cols, rows = np.meshgrid(np.arange(0, r.width, GRID_STEP_PX),
                             np.arange(int(UI_BAND * r.height), r.height, GRID_STEP_PX))
    wx = car.x + (cols + 0.5 - r.width / 2) / r.scale
    wy = car.y - (rows + 0.5 - r.height / 2) / r.scale
    ra = r.route.arrays
    near = (np.abs(ra.x - car.x) < 2 * r.view_radius) & (np.abs(ra.y - car.y) < 2 * r.view_radius)
    cx, cy = ra.x[near], ra.y[near]
    d = np.sqrt(((wx[..., None] - cx) ** 2 + (wy[..., None] - cy) ** 2).min(axis=-1))
    from_car = np.hypot(wx - car.x, wy - car.y)
    hw = r.route.half_width
    on_road = (d > LINE_CLEARANCE) & (d < hw - LINE_CLEARANCE) & (from_car > CAR_CLEARANCE)
    off_road = d > hw + GRASS_CLEARANCE
    return (rows[on_road], cols[on_road]), (rows[off_road], cols[off_road])


def assert_scene(r: Renderer, car: CarView, frame: np.ndarray) -> None:
    """Car body at the centre, road colour on the road, grass well off it."""
    assert frame.shape == (r.height, r.width, 3) and frame.dtype == np.uint8
    assert tuple(frame[r.height // 2, r.width // 2]) == rd.CAR_BODY
    road, grass = classify(r, car)
    assert road[0].size > 50 and grass[0].size > 50
    assert np.all(frame[road] == rd.ROAD)
    assert np.all(frame[grass] == rd.GRASS)


@pytest.fixture(params=BACKENDS)
def backend(request) -> str:
    return request.param


# ------------------------------------------------------------------------- frame basics


@pytest.mark.parametrize("size, view_radius", [((600, 600), 40.0), ((320, 200), 40.0),
                                               ((200, 320), 8.0), ((600, 400), 400.0)])
def test_frame_shape_dtype_and_car_at_centre(backend, size, view_radius):
    route = get_route("mountain")
    r = Renderer(route, PARAMS, *size, view_radius, backend=backend)
    assert r.backend == backend and r.scale == size[1] / (2 * view_radius)
    frame = r.rgb_array(car_on_route(route, 500.0))
    assert frame.shape == (size[1], size[0], 3) and frame.dtype == np.uint8
    assert tuple(frame[size[1] // 2, size[0] // 2]) == rd.CAR_BODY


@pytest.mark.parametrize("name", list_routes())
def test_every_route_shows_road_and_grass(backend, name):
    route = get_route(name)
    r = Renderer(route, PARAMS, backend=backend)
    for s in (0.3 * route.length, 0.7 * route.length):
        car = car_on_route(route, s)
        assert_scene(r, car, r.rgb_array(car))


@pytest.mark.parametrize("s", [0.0, 0.2, -0.2, 4.0, -4.0])
def test_closed_loop_across_the_seam(backend, s):
    route = get_route("oval")
    assert route.closed
    r = Renderer(route, PARAMS, backend=backend)
    car = car_on_route(route, s % route.length)
    frame = r.rgb_array(car)
    assert_scene(r, car, frame)
    # Road on both sides of the seam, beside the centreline dashes.
    for ds in (-15.0, 15.0):
        x, y, h = route.pose_at((s + ds) % route.length)
        c, rw = world_to_px(r, car, x - 1.5 * np.sin(h), y + 1.5 * np.cos(h))
        assert tuple(frame[rw, c]) == rd.ROAD


def test_backends_agree():
    if "pygame" not in BACKENDS:
        pytest.skip("pygame not installed")
    route = get_route("mountain")
    car = dataclasses.replace(car_on_route(route, 1500.0, temps=(280.0, 310.0, 340.0, 370.0)),
                              steer=0.3)
    frames = [Renderer(route, PARAMS, backend=b).rgb_array(car) for b in BACKENDS]
    scene = slice(int(UI_BAND * 600), None)
    same = np.all(frames[0][scene] == frames[1][scene], axis=-1).mean()
    assert same > 0.98


# --------------------------------------------------------------------------- the car


def test_temperature_colour_map():
    blue, green, red = (c for _, c in (rd.TEMPERATURE_STOPS[0], rd.TEMPERATURE_STOPS[1],
                                       rd.TEMPERATURE_STOPS[-1]))
    assert tuple(temperature_colour(250.0)) == tuple(temperature_colour(290.0)) == blue
    assert tuple(temperature_colour(320.0)) == green
    assert tuple(temperature_colour(360.0)) == tuple(temperature_colour(500.0)) == red
    cold, hot = temperature_colour(290.0).astype(int), temperature_colour(360.0).astype(int)
    assert cold[2] > cold[0] and hot[0] > hot[2]  # blue-dominant vs red-dominant
    ramp = temperature_colour(np.linspace(290.0, 360.0, 8))
    assert ramp.shape == (8, 3) and ramp.dtype == np.uint8
    assert len({tuple(c) for c in ramp}) == 8  # every step a different colour


def test_wheels_take_their_tyre_colours(backend):
    route = get_route("straight")
    r = Renderer(route, PARAMS, backend=backend)
    temps = (280.0, 320.0, 345.0, 370.0)
    car = CarView(x=500.0, y=0.0, yaw=0.0, steer=0.0, speed=10.0, tyre_temperature=temps,
                  wear_mm3=(0.0,) * 4)
    frame = r.rgb_array(car)
    pos = PARAMS.wheel_positions  # yaw 0: forward = +x, left = +y
    cols, rows = world_to_px(r, car, car.x + pos[:, 0], car.y + pos[:, 1])
    for i, t in enumerate(temps):
        assert tuple(frame[rows[i], cols[i]]) == tuple(temperature_colour(t))
    hot = r.rgb_array(dataclasses.replace(car, tyre_temperature=(370.0,) * 4))
    assert not np.array_equal(frame, hot)
    assert tuple(hot[rows[0], cols[0]]) == tuple(temperature_colour(370.0))


def test_steer_turns_front_wheels_only(backend):
    route = get_route("straight")
    r = Renderer(route, PARAMS, backend=backend)
    car = car_on_route(route, 500.0)
    straight, steered = r.rgb_array(car), r.rgb_array(dataclasses.replace(car, steer=0.5))
    changed = np.argwhere(np.any(straight != steered, axis=-1))
    assert changed.size
    assert np.all(changed[:, 1] > r.width / 2)  # only ahead of the centre (yaw 0: +x)


def test_yaw_rotates_the_car(backend):
    route = get_route("straight")
    r = Renderer(route, PARAMS, backend=backend)
    car = car_on_route(route, 500.0)
    ahead = int(1.8 * r.scale)  # px: inside the body's nose, clear of the wheels
    side = 2  # px: off the centreline (its dashes), clear of the widened wheels
    row, col = r.height // 2 + side, r.width // 2
    assert tuple(r.rgb_array(car)[row, col + ahead]) == rd.CAR_BODY
    turned = r.rgb_array(dataclasses.replace(car, yaw=np.pi / 2))  # nose up (north)
    assert tuple(turned[row, col + ahead]) == rd.ROAD
    assert tuple(turned[r.height // 2 - ahead, col + side]) == rd.CAR_BODY


# ------------------------------------------------------------------ trail, minimap, text


def test_trail_minimap_and_readout(backend):
    route = get_route("country")
    r = Renderer(route, PARAMS, backend=backend)
    s = 1000.0
    x, y, _ = route.pose_at(np.linspace(s - 30.0, s - 5.0, 50))
    car = car_on_route(route, s)
    plain = r.rgb_array(car)
    trailed = r.rgb_array(dataclasses.replace(car, trail=np.stack((x, y), axis=1)))
    assert not np.any(np.all(plain == rd.TRAIL, axis=-1))
    assert np.any(np.all(trailed == rd.TRAIL, axis=-1))
    # The minimap marker moves with the car; the readout changes with the speed.
    marker = np.all(plain == rd.MINIMAP_CAR, axis=-1)
    assert marker.any() and not marker[int(UI_BAND * r.height):].any()
    far = r.rgb_array(car_on_route(route, 4000.0))
    assert not np.array_equal(marker, np.all(far == rd.MINIMAP_CAR, axis=-1))
    faster = r.rgb_array(dataclasses.replace(car, speed=30.0))
    ui = slice(0, int(UI_BAND * r.height))
    assert not np.array_equal(plain[ui], faster[ui])
    assert np.array_equal(plain[ui.stop:], faster[ui.stop:])  # the scene stays the same


def test_empty_trail_and_trail_off_screen(backend):
    route = get_route("straight")
    r = Renderer(route, PARAMS, backend=backend)
    car = car_on_route(route, 500.0)
    base = r.rgb_array(car)
    for trail in (np.empty((0, 2)), np.array([[0.0, 0.0], [1.0, 0.0]])):  # [] and 500 m away
        assert np.array_equal(r.rgb_array(dataclasses.replace(car, trail=trail)), base)


# ------------------------------------------------------------------ fallback, window, args


def test_numpy_fallback_when_pygame_is_missing(monkeypatch):
    monkeypatch.setitem(sys.modules, "pygame", None)  # makes `import pygame` raise
    route = get_route("city")
    r = Renderer(route, PARAMS)
    assert r.backend == "numpy"
    car = car_on_route(route, 800.0)
    assert_scene(r, car, r.rgb_array(car))
    with pytest.raises(ImportError, match="pygame"):
        Renderer(route, PARAMS, backend="pygame")
    with pytest.raises(ImportError, match="pygame"):
        r.show(r.rgb_array(car))


def test_import_does_not_load_pygame():
    code = "import sys, tyrewear_gym.envs.rendering; assert 'pygame' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True)


def test_show_and_close_headless(monkeypatch):
    pytest.importorskip("pygame")
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    route = get_route("oval")
    r = Renderer(route, PARAMS, 160, 120)
    frame = r.rgb_array(car_on_route(route, 10.0))
    assert r.show(frame) is True
    assert r.show(frame, fps=1000.0) is True
    with pytest.raises(ValueError, match="shape"):
        r.show(frame[:, :-1])
    r.close()
    r.close()  # idempotent
    assert r.show(frame) is True  # reopens
    r.close()


@pytest.mark.parametrize("kwargs, name", [
    ({"width": 0}, "width"), ({"width": -3}, "width"), ({"height": 0}, "height"),
    ({"width": 10.5}, "width"), ({"view_radius": 0.0}, "view_radius"),
    ({"view_radius": float("nan")}, "view_radius"), ({"backend": "opengl"}, "backend"),
])
def test_bad_arguments(kwargs, name):
    value = next(iter(kwargs.values()))
    with pytest.raises(ValueError, match=rf"{name}.*{value}"):
        Renderer(get_route("straight"), PARAMS, **kwargs)


def test_bad_types_and_car_views():
    route = get_route("straight")
    with pytest.raises(TypeError, match="route"):
        Renderer("straight", PARAMS)
    with pytest.raises(TypeError, match="vehicle_params"):
        Renderer(route, None)
    with pytest.raises(ValueError, match="tyre_temperature"):
        CarView(x=0, y=0, yaw=0, steer=0, speed=0, tyre_temperature=(300.0,) * 3,
                wear_mm3=(0.0,) * 4)
    car = car_on_route(route, 10.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        car.x = 1.0  # type: ignore[misc]
    with pytest.raises(TypeError, match="CarView"):
        Renderer(route, PARAMS, backend="numpy").rgb_array((0.0, 0.0))
