"""The wear-optimal speed-profile solver and its quasi-steady tyre model."""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest

from tyrewear_gym.physics import (
    TyreParams,
    TyreState,
    archard_wear,
    brush_forces,
    friction_coefficients,
    gauge_pressure,
    step_tyre,
)
from tyrewear_gym.physics.constants import G
from tyrewear_gym.road import Route, Straight, get_route
from tyrewear_gym.studies import quasi_steady as qs
from tyrewear_gym.studies import speed_profile as sp
from tyrewear_gym.vehicle import VehicleParams, wheel_loads_kernel

#: The brief's tolerance of the trip time met by bisection.
TRIP_TIME_RTOL = 0.01
#: Allowance for a perturbation to beat the optimum: the refinement converges to a local
#: optimum of the continuous problem (far inside the brief's 1-2 % grid allowance).
PERTURBATION_RTOL = 0.002
#: Relative agreement of the model with the hand computations (round-off and the slip solve).
HAND_RTOL = 1e-6
#: A tyre that cannot heat up: the hand computation then has a constant pressure.
ISOTHERMAL_TYRE = TyreParams().replace(mass=1e12)
MM3 = 1e9


def interpolate_speed(distance, speed, s):
    """Speed at ``s`` under constant acceleration between nodes (``v^2`` linear in ``s``)."""
    return np.sqrt(np.interp(s, distance, speed**2))


@pytest.fixture(scope="module")
def city_fast():
    """City from rest to rest at a trip time near the fastest: the limits bind."""
    quick = sp.optimal_speed_profile("city", time_weight=sp.FASTEST_TIME_WEIGHT, v_start=0.0,
                                     v_end=0.0)
    return sp.optimal_speed_profile("city", trip_time=1.03 * quick.trip_time_s, v_start=0.0,
                                    v_end=0.0)


@pytest.fixture(scope="module")
def oval_front():
    return sp.pareto_front("oval", weights=[0.0, 0.3, 1.0, 3.0, 10.0, 30.0])


# --- the inverse brush model ---------------------------------------------------------------


def forces_at_slip(sx, sy, fz, speed, temperature, tyre):
    """The forward brush model with Savkoor friction at the slip speed the slip implies."""
    vc = speed / (1.0 - sx)
    slip_speed = vc * np.hypot(sx, sy)
    mu_s, mu_k = friction_coefficients(gauge_pressure(temperature, tyre), slip_speed,
                                       params=tyre)
    f = brush_forces(sx, sy, fz, mu_s, mu_k, tyre)
    return f.fx, f.fy


@pytest.mark.parametrize("tyre", [TyreParams(), TyreParams().replace(cy=3.0e7)],
                         ids=["isotropic", "anisotropic"])
def test_required_slip_reproduces_the_force(tyre):
    rng = np.random.default_rng(1)
    n = 400
    fz = rng.uniform(1500.0, 6000.0, n)
    # Force directions all round, magnitudes up to 90 % of the adhesion limit.
    angle = rng.uniform(-math.pi, math.pi, n)
    magnitude = rng.uniform(0.0, 0.9, n) ** 2 * tyre.mu0 * fz
    fx, fy = magnitude * np.cos(angle), magnitude * np.sin(angle)
    speed = rng.uniform(1.0, 35.0, n)
    temperature = rng.uniform(280.0, 340.0, n)
    sx, sy, ok = qs.required_slip(fx, fy, fz, speed, temperature, tyre=tyre)
    got_x, got_y = forces_at_slip(sx, sy, fz, speed, temperature, tyre)
    reachable = ok
    assert reachable.mean() > 0.9
    np.testing.assert_allclose(got_x[reachable], fx[reachable], atol=1e-6 * fz.max())
    np.testing.assert_allclose(got_y[reachable], fy[reachable], atol=1e-6 * fz.max())
    # The slip lies on the rising branch: a little more slip gives a little more force.
    more_x, more_y = forces_at_slip(sx * 1.001, sy * 1.001, fz, speed, temperature, tyre)
    grows = np.hypot(more_x, more_y) >= np.hypot(got_x, got_y) - 1e-9 * fz
    assert np.all(grows[reachable & (magnitude > 0)])


def test_required_slip_flags_a_force_beyond_the_peak():
    tyre = TyreParams()
    fz, speed = 4000.0, 30.0
    # At 30 m/s the sliding friction has fallen well below mu_s: the peak is below mu_s Fz.
    slips = np.linspace(1e-4, 0.3, 3000)
    fx_curve, _ = forces_at_slip(slips, 0.0, fz, speed, tyre.t_cold, tyre)
    peak = fx_curve.max()
    assert peak < tyre.mu0 * fz
    _, _, ok = qs.required_slip([0.99 * peak, 1.01 * peak], 0.0, fz, speed, tyre.t_cold)
    assert ok.tolist() == [True, False]


# --- one transition ----------------------------------------------------------------------------


def test_transition_balances_the_car():
    vehicle = VehicleParams()
    v1, v2, ds, kappa = 14.0, 14.5, 5.0, 1.0 / 120.0
    tr = qs.transition(v1, v2, ds, curvature=kappa, vehicle=vehicle)
    assert tr.status == qs.Status.FEASIBLE
    v = 0.5 * (v1 + v2)
    a = (v2**2 - v1**2) / (2 * ds)
    assert tr.time_s == pytest.approx(ds / v)
    loads = wheel_loads_kernel(vehicle.mass, a, v**2 * kappa, vehicle.consts())
    np.testing.assert_allclose(tr.fz, loads, rtol=1e-12)
    tyre = vehicle.tyre
    f_roll = np.sum(tyre.rr_coeff * (1 + v / tyre.rr_speed_ref) * tr.fz)
    drag = 0.5 * vehicle.air_density * vehicle.drag_coefficient * vehicle.frontal_area * v**2
    # The tyres push the body; the wheels' spin-up (J a / Re each) is the drive torque's.
    assert tr.fx.sum() == pytest.approx(vehicle.mass * a + drag + f_roll, rel=1e-12)
    assert tr.fy.sum() == pytest.approx(vehicle.mass * v**2 * kappa, rel=1e-12)
    # Lateral force: steady yaw balance between the axles, load-proportional within each.
    lf, lr = vehicle.cg_to_front, vehicle.cg_to_rear
    assert lf * tr.fy[:2].sum() == pytest.approx(lr * tr.fy[2:].sum(), rel=1e-12)
    assert tr.fy[0] / tr.fz[0] == pytest.approx(tr.fy[1] / tr.fz[1], rel=1e-12)
    # The tyres produce those forces at the solved slip (physics core, array API).
    gx, gy = forces_at_slip(tr.sigma_x, tr.sigma_y, tr.fz, v, tyre.t_cold, tyre)
    np.testing.assert_allclose(gx, tr.fx, atol=1e-6)
    np.testing.assert_allclose(gy, tr.fy, atol=1e-6)


def test_transition_wear_is_the_environment_tyre_step():
    vehicle = VehicleParams()
    temps = np.array([300.0, 302.0, 299.0, 301.0])
    tr = qs.transition(18.0, 17.0, 5.0, curvature=-1.0 / 80.0, temperatures=temps,
                       vehicle=vehicle)
    v = 17.5
    vc = v / (1.0 - tr.sigma_x)
    state = TyreState.new((4,), temperature=temps, params=vehicle.tyre)
    new, out = step_tyre(state, v, -tr.sigma_y * vc, vc, tr.fz, 295.0, tr.time_s,
                         vehicle.tyre)
    np.testing.assert_allclose(new.wear_volume * MM3, tr.wear_mm3, rtol=1e-12)
    np.testing.assert_allclose(new.temperature, tr.temperature_K, rtol=1e-12)
    np.testing.assert_allclose(out.fx, tr.fx, atol=1e-6)


@pytest.mark.parametrize(("v1", "v2", "status"), [
    (0.0, 0.0, qs.Status.NO_PROGRESS),
    (10.0, 16.0, qs.Status.DRIVE_TORQUE),
    (25.0, 26.0, qs.Status.POWER),
    (20.0, 16.5, qs.Status.FRICTION),  # 1.3 g: the lightly loaded rear tyres give up
    (20.0, 5.0, qs.Status.WHEEL_LIFT),
])
def test_transition_flags_each_limit(v1, v2, status):
    assert qs.transition(v1, v2, 5.0).status == status


def test_transition_flags_the_brake_limit():
    weak_brakes = VehicleParams(max_brake_torque=1000.0)
    assert qs.transition(20.0, 19.0, 5.0, vehicle=weak_brakes).status == qs.Status.BRAKE_TORQUE


# --- evaluate_profile against a hand computation ------------------------------------------


def front_force_on_straight(vehicle, v):
    """Traction each front tyre of the FWD car needs at constant speed on a straight, N."""
    tyre = vehicle.tyre
    drag = 0.5 * vehicle.air_density * vehicle.drag_coefficient * vehicle.frontal_area * v**2
    rolling = tyre.rr_coeff * (1 + v / tyre.rr_speed_ref) * vehicle.mass * G
    return 0.5 * (drag + rolling)


def slip_by_bisection(force, fz, v, pressure, tyre, iterations=60):
    """sigma_x at which the brush model gives ``force``, by plain bisection."""
    lo, hi = 0.0, 0.1
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        slip_speed = v * mid / (1.0 - mid)
        mu_s, mu_k = friction_coefficients(pressure, slip_speed, params=tyre)
        if brush_forces(mid, 0.0, fz, mu_s, mu_k, tyre).fx < force:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def test_constant_speed_on_a_straight_matches_a_hand_computation():
    vehicle = VehicleParams(tyre=ISOTHERMAL_TYRE)
    tyre = vehicle.tyre
    v = 20.0
    route = get_route("straight")
    nodes = np.linspace(0.0, route.length, 101)
    ev = sp.evaluate_profile(route, nodes, np.full(nodes.shape, v), vehicle=vehicle)
    assert ev.feasible
    assert ev.time_s == pytest.approx(route.length / v)
    # By hand: the two front tyres carry drag and rolling resistance, the rear tyres nothing.
    fz = vehicle.static_wheel_loads[0]
    force = front_force_on_straight(vehicle, v)
    pressure = gauge_pressure(tyre.t_cold, tyre)
    sx = slip_by_bisection(force, fz, v, pressure, tyre)
    slip_speed = v * sx / (1.0 - sx)
    _, mu_k = friction_coefficients(pressure, slip_speed, params=tyre)
    f = brush_forces(sx, 0.0, fz, tyre.mu0, mu_k, tyre)
    p_slide = mu_k * f.fz_slide * slip_speed  # thesis 5-4
    per_tyre = archard_wear(p_slide * route.length / v, tyre) * MM3  # thesis 4-2
    np.testing.assert_allclose(ev.tyre_wear_mm3, [per_tyre, per_tyre, 0.0, 0.0],
                               rtol=HAND_RTOL, atol=1e-12)
    assert ev.wear_mm3 == pytest.approx(2 * per_tyre, rel=HAND_RTOL)


def test_constant_speed_with_the_thermal_model_matches_stepping_the_tyre():
    vehicle = VehicleParams()
    tyre = vehicle.tyre
    v, ds = 25.0, 25.0
    route = get_route("straight")
    nodes = np.arange(0.0, route.length + 0.5 * ds, ds)
    ev = sp.evaluate_profile(route, nodes, np.full(nodes.shape, v), vehicle=vehicle)
    fz = vehicle.static_wheel_loads[0]
    force = front_force_on_straight(vehicle, v)
    state = TyreState.new(temperature=tyre.t_cold, params=tyre)
    for k in range(nodes.size - 1):
        assert ev.temperature_K[k, 0] == pytest.approx(float(state.temperature), rel=1e-12)
        sx = slip_by_bisection(force, fz, v, float(state.pressure), tyre)
        state, _ = step_tyre(state, v, 0.0, v / (1.0 - sx), fz, 295.0, ds / v, tyre)
    assert ev.tyre_wear_mm3[0] == pytest.approx(float(state.wear_volume) * MM3, rel=HAND_RTOL)
    assert ev.temperature_K[-1, 0] == pytest.approx(float(state.temperature), rel=1e-9)
    assert ev.temperature_K[-1, 0] > 296.0  # the tyres warm up


# --- the optimum ---------------------------------------------------------------------------


def test_numba_bellman_matches_the_numpy_reference():
    problem = sp._Problem("oval", v_start=5.0)
    wear = problem.initial_wear()
    grid = problem.grid
    for weight in (0.0, 1.0, 20.0):
        path = np.empty(wear.shape[0] + 1, dtype=np.int64)
        value, _, _ = sp.bellman_kernel(wear, grid.time, grid.counts, 1.0, weight, path)
        ref_path, ref_value = sp.bellman_numpy(wear, grid.time, grid.counts, 1.0, weight)
        assert value == pytest.approx(ref_value, rel=1e-12)
        np.testing.assert_array_equal(path, ref_path)


def test_optimum_respects_every_constraint(city_fast):
    p = city_fast
    route = get_route("city")
    vehicle = VehicleParams()
    # Speed limits everywhere along the road, not only at the nodes.
    s = np.linspace(0.0, route.length, 20_001)
    assert np.all(interpolate_speed(p.distance_m, p.speed_mps, s)
                  <= route.speed_limit_at(s) * (1 + 1e-9))
    # Each step: feasible, and the forces, torques and power checked here independently.
    track = sp._track(route, p.distance_m)
    re, inertia = vehicle.rolling_radius, vehicle.wheel_inertia
    used = {"friction": 0.0, "drive": 0.0, "brake": 0.0, "power": 0.0}
    for k in range(p.distance_m.size - 1):
        v1, v2 = p.speed_mps[k], p.speed_mps[k + 1]
        tr = qs.transition(v1, v2, track.ds[k], track.curvature[k], track.surface[k],
                           p.temperature_K[k], vehicle=vehicle)
        assert tr.status == qs.Status.FEASIBLE, k
        a = (v2**2 - v1**2) / (2 * track.ds[k])
        torque = re * tr.fx + inertia * a / re
        drive, brake = max(torque.sum(), 0.0), max(-torque.sum(), 0.0)
        spin = np.sum(vehicle.drive_shares * max(v1, v2) / (re * (1 - tr.sigma_x)))
        used["friction"] = max(used["friction"],
                               np.max(np.hypot(tr.fx, tr.fy) / (vehicle.tyre.mu0 * tr.fz)))
        used["drive"] = max(used["drive"], drive / vehicle.max_drive_torque)
        used["brake"] = max(used["brake"], brake / vehicle.max_brake_torque)
        used["power"] = max(used["power"], drive * spin / vehicle.max_power)
    assert used["friction"] <= qs.DEFAULT_FRICTION_SAFETY * (1 + 1e-9)
    assert used["drive"] <= 1 + 1e-9 and used["brake"] <= 1 + 1e-9
    assert used["power"] <= 1 + 1e-9
    # Near the fastest trip the car works its tyres hard.
    assert used["friction"] > 0.5 * qs.DEFAULT_FRICTION_SAFETY


def test_power_limit_binds_for_a_weak_car():
    weak = VehicleParams(max_power=30e3)
    quick = sp.optimal_speed_profile("straight", time_weight=sp.FASTEST_TIME_WEIGHT,
                                     vehicle=weak)
    ev = sp.evaluate_profile("straight", quick.distance_m, quick.speed_mps, vehicle=weak)
    assert ev.feasible
    power = []
    for k in range(quick.distance_m.size - 1):
        v1, v2 = quick.speed_mps[k], quick.speed_mps[k + 1]
        ds = quick.distance_m[k + 1] - quick.distance_m[k]
        tr = qs.transition(v1, v2, ds, temperatures=quick.temperature_K[k], vehicle=weak)
        a = (v2**2 - v1**2) / (2 * ds)
        drive = max(np.sum(weak.rolling_radius * tr.fx + weak.wheel_inertia * a
                           / weak.rolling_radius), 0.0)
        spin = np.sum(weak.drive_shares * max(v1, v2) / (weak.rolling_radius * (1 - tr.sigma_x)))
        power.append(drive * spin)
    assert max(power) <= weak.max_power * (1 + 1e-9)
    assert max(power) > 0.9 * weak.max_power


@pytest.mark.parametrize(("v_start", "v_end"), [(0.0, 0.0), (7.3, None), (12.0, 3.25)])
def test_start_and_end_speeds_are_honoured(v_start, v_end):
    p = sp.optimal_speed_profile("oval", time_weight=2.0, v_start=v_start, v_end=v_end)
    assert p.speed_mps[0] == v_start
    if v_end is not None:
        assert p.speed_mps[-1] == v_end
    assert p.distance_m[0] == 0.0
    assert p.distance_m[-1] == pytest.approx(get_route("oval").length)  # one lap


@pytest.mark.parametrize(("route", "trip_time"), [("oval", 75.0), ("oval", 140.0),
                                                  ("city", 180.0), ("city", 400.0)])
def test_bisection_meets_the_trip_time(route, trip_time):
    p = sp.optimal_speed_profile(route, trip_time=trip_time, v_start=0.0, v_end=0.0)
    assert p.trip_time_s == pytest.approx(trip_time, rel=TRIP_TIME_RTOL)
    assert p.time_s[-1] == pytest.approx(p.trip_time_s)


def test_a_trip_time_slower_than_wear_alone_does_not_bind():
    crawl = sp.optimal_speed_profile("oval", time_weight=0.0)
    p = sp.optimal_speed_profile("oval", trip_time=2.0 * crawl.trip_time_s)
    assert p.time_weight == 0.0
    assert p.trip_time_s <= 2.0 * crawl.trip_time_s
    assert p.total_wear_mm3 == pytest.approx(crawl.total_wear_mm3, rel=1e-9)


def test_pareto_front_wear_falls_as_trip_time_grows(oval_front):
    f = oval_front
    assert np.all(np.diff(f.trip_time_s) > 0)
    assert np.all(np.diff(f.wear_mm3) < 0)
    assert np.all(np.diff(f.time_weight) < 0)  # sorted by trip time: the weight falls


def test_no_feasible_perturbation_beats_the_optimum():
    route = get_route("oval")
    p = sp.optimal_speed_profile(route, trip_time=85.0, v_start=0.0)
    s, length = p.distance_m, p.distance_m[-1]
    rng = np.random.default_rng(7)
    feasible = 0
    for trial in range(120):
        if trial % 2:
            k, phase, amp = rng.integers(1, 12), rng.uniform(0, 2 * np.pi), rng.normal(0, 0.04)
            factor = 1 + amp * np.sin(np.pi * k * s / length + phase)
        else:
            centre, width = rng.uniform(0, length), rng.uniform(10, 200)
            factor = 1 + rng.normal(0, 0.06) * np.exp(-0.5 * ((s - centre) / width) ** 2)
        v = p.speed_mps * factor
        # Same trip time: the trip time scales as 1 / speed (the start at rest stays at rest).
        for _ in range(3):
            v = v * sp.evaluate_profile(route, s, v).time_s / p.trip_time_s
        ev = sp.evaluate_profile(route, s, v)
        assert ev.time_s == pytest.approx(p.trip_time_s, rel=1e-9)
        if ev.feasible:
            feasible += 1
            assert ev.wear_mm3 >= p.total_wear_mm3 * (1 - PERTURBATION_RTOL), trial
    assert feasible > 50


def test_refinement_improves_on_the_lattice():
    lattice = sp.optimal_speed_profile("oval", time_weight=3.0, refine=False)
    refined = sp.optimal_speed_profile("oval", time_weight=3.0)
    dv = sp.DEFAULT_DV_MPS
    on_grid = lattice.speed_mps[1:] / dv
    np.testing.assert_allclose(on_grid, np.round(on_grid), atol=1e-9)
    # The refinement minimises the same objective (it may trade wear for time).
    cost = lambda p: p.total_wear_mm3 + 3.0 * p.trip_time_s  # noqa: E731
    assert cost(refined) < cost(lattice)


def test_reported_totals_are_evaluate_profile_of_the_optimum(city_fast):
    p = city_fast
    ev = sp.evaluate_profile("city", p.distance_m, p.speed_mps)
    assert ev.feasible
    assert ev.wear_mm3 == pytest.approx(p.total_wear_mm3, rel=1e-12)
    assert ev.time_s == pytest.approx(p.trip_time_s, rel=1e-12)
    assert p.wear_mm3[-1] == pytest.approx(p.total_wear_mm3)
    np.testing.assert_allclose(ev.temperature_K, p.temperature_K)
    assert np.all(np.diff(p.time_s) > 0) and np.all(np.diff(p.wear_mm3) >= 0)


def test_temperature_iteration_converges():
    # Hot tyres that cool on the way: the first iteration prices with the wrong pressures.
    kwargs = dict(time_weight=2.0, v_start=0.0, tyre_temperature=340.0, t_air=280.0)
    p = sp.optimal_speed_profile("oval", wear_rtol=1e-5, **kwargs)
    assert p.converged and p.iterations >= 2
    # Converged: the temperatures it was last priced with reproduce the simulated wear.
    assert p.temperature_residual < 1e-3
    once = sp.optimal_speed_profile("oval", max_iterations=1, **kwargs)
    assert once.iterations == 1
    assert once.temperature_residual > p.temperature_residual
    # Isothermal tyres need no second iteration.
    iso = sp.optimal_speed_profile("oval", time_weight=2.0, vehicle=VehicleParams(
        tyre=ISOTHERMAL_TYRE))
    assert iso.converged and iso.iterations == 1


def test_wear_falls_with_a_cheaper_time():
    slow = sp.optimal_speed_profile("oval", time_weight=0.5, v_start=0.0)
    fast = sp.optimal_speed_profile("oval", time_weight=5.0, v_start=0.0)
    assert slow.trip_time_s > fast.trip_time_s
    assert slow.total_wear_mm3 < fast.total_wear_mm3


def test_country_solves_quickly():
    """Regression guard for vectorisation (benchmarks/speed_profile.py measures the 2 s target on
    an idle core; this allows for a loaded test machine)."""
    import time

    sp.warm_up()
    start = time.perf_counter()
    sp.optimal_speed_profile("country", time_weight=1.0)
    assert time.perf_counter() - start < 3 * 2.0


# --- bad input -------------------------------------------------------------------------------


@pytest.mark.parametrize(("kwargs", "match"), [
    (dict(), "exactly one of trip_time"),
    (dict(trip_time=100.0, time_weight=1.0), "exactly one of trip_time"),
    (dict(time_weight=1.0, ds=-5.0), "ds=-5.0"),
    (dict(time_weight=1.0, ds=0.0), "ds=0.0"),
    (dict(time_weight=1.0, dv=-0.5), "dv=-0.5"),
    (dict(time_weight=1.0, dv=math.nan), "dv=nan"),
    (dict(time_weight=-1.0), "time_weight=-1.0"),
    (dict(trip_time=-3.0), "trip_time=-3.0"),
    (dict(trip_time=5.0), "trip_time=5.0 s: expected at least the fastest"),
    (dict(time_weight=1.0, v_start=40.0), "v_start=40.0 m/s: expected at most the speed limit"),
    (dict(time_weight=1.0, v_end=-1.0), "v_end=-1.0"),
    (dict(time_weight=1.0, friction_safety=1.5), "friction_safety=1.5"),
    (dict(time_weight=1.0, ds=5000.0), "ds=5000.0 m: expected at most the length"),
    (dict(time_weight=1.0, max_iterations=0), "max_iterations=0"),
])
def test_bad_solver_input_raises(kwargs, match):
    with pytest.raises(ValueError, match=match):
        sp.optimal_speed_profile("oval", **kwargs)


def test_unknown_route_raises():
    with pytest.raises(ValueError, match="nowhere"):
        sp.optimal_speed_profile("nowhere", time_weight=1.0)


@pytest.mark.parametrize(("distance", "speed", "match"), [
    ([0.0, 10.0, 5.0], [1.0, 1.0, 1.0], "strictly increasing"),
    ([0.0, 10.0], [1.0, 1.0, 1.0], "shape"),
    ([0.0, 10.0], [1.0, -1.0], "speed_mps must be >= 0"),
    ([0.0, 2000.0], [1.0, 1.0], "within"),
    ([0.0], [1.0], "at least 2 nodes"),
    ([0.0, math.inf], [1.0, 1.0], "finite"),
])
def test_bad_profile_raises(distance, speed, match):
    with pytest.raises(ValueError, match=match):
        sp.evaluate_profile("straight", distance, speed)


def test_pareto_front_refuses_a_trip_time():
    with pytest.raises(ValueError, match="pass weights"):
        sp.pareto_front("oval", trip_time=80.0)


def test_evaluate_profile_flags_speeding_and_stopping():
    route = Route([Straight(100.0)], "short", speed_limit=10.0)
    s = np.linspace(0.0, 100.0, 21)
    over = sp.evaluate_profile(route, s, np.full(s.shape, 11.0))
    assert not over.feasible and "speed limit" in over.reason
    stop = np.full(s.shape, 5.0)
    stop[5:7] = 0.0
    stopped = sp.evaluate_profile(route, s, stop)
    assert not stopped.feasible and "no_progress" in stopped.reason
    assert math.isinf(stopped.time_s)


# --- the study ---------------------------------------------------------------------------------


def test_study_writes_its_outputs(tmp_path):
    out = tmp_path / "study"
    sp.main(["--route", "oval", "--out", str(out), "--pareto-points", "3"])
    for name in ("profile.csv", "profile.png", "pareto.csv", "pareto.png", "summary.md"):
        assert (out / name).stat().st_size > 0
    with open(out / "profile.csv") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["distance_m", "speed_mps", "time_s", "wear_mm3"]
    table = np.array(rows[1:], dtype=float)
    assert table[0, 0] == 0.0 and table[-1, 0] == pytest.approx(get_route("oval").length)
    with open(out / "pareto.csv") as fh:
        pareto = list(csv.reader(fh))
    assert pareto[0] == ["time_weight_mm3_per_s", "trip_time_s", "wear_mm3"]
    assert len(pareto) == 4
    summary = (out / "summary.md").read_text()
    assert "Saving against the constant cruise" in summary and "Solve:" in summary


def test_study_compares_like_with_like():
    result = sp.run_study("oval", pareto_weights=[1.0])
    p, cruise = result.optimum, result.cruise
    assert cruise.feasible
    assert p.trip_time_s == pytest.approx(cruise.time_s, rel=TRIP_TIME_RTOL)
    assert p.speed_mps[0] == p.speed_mps[-1] == pytest.approx(result.cruise_speed_mps)
    assert result.saving_fraction > 0
