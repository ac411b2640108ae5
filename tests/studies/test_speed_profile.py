"""The wear-optimal speed-profile solver and its quasi-steady tyre model."""

from __future__ import annotations

import csv
import dataclasses
import math
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tyrewear_gym.physics import (
    TyreParams,
    TyreState,
    WearLaw,
    archard_wear,
    brush_forces,
    friction_coefficients,
    frictional_energy_wear,
    gauge_pressure,
    step_tyre,
)
from tyrewear_gym.physics.constants import G
from tyrewear_gym.road import Route, Straight, VerticalProfile, get_route, list_routes
from tyrewear_gym.road.segments import kmh
from tyrewear_gym.studies import quasi_steady as qs
from tyrewear_gym.studies import speed_profile as sp
from tyrewear_gym.studies.speed_profile import model, solver
from tyrewear_gym.vehicle import VehicleParams, wheel_loads_kernel

#: The brief's tolerance of the trip time met by bisection.
TRIP_TIME_RTOL = 0.01
#: Allowance for a perturbation to beat the optimum: the refinement converges to a local
#: optimum of the continuous problem (far inside the brief's 1-2 % grid allowance).
PERTURBATION_RTOL = 0.002
#: Relative agreement of the model with the hand computations (round-off and the slip solve).
HAND_RTOL = 1e-6
#: Tyres whose carcass cannot heat up: the hand computation then has a constant pressure. Both
#: calibrations: the real-world default (frictional-energy wear, two-node temperatures) and the
#: thesis' (Archard wear on the sliding region, one lumped temperature).
ISOTHERMAL_TYRE = TyreParams().replace(mass=1e12)
ISOTHERMAL_THESIS_TYRE = TyreParams.thesis(mass=1e12)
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


#: The car without toe: the hand computations below leave the toe's slip out
#: (test_toe_wears_every_wheel_as_its_slip_angle_says holds it).
def no_toe(**kwargs):
    return VehicleParams(toe_front=0.0, toe_rear=0.0, **kwargs)


def rolling_resistance(tyre, v, fz):
    """Wong's rolling-resistance force, N (docs/MODEL.md section 4)."""
    return tyre.rr_coeff * (1 + v / tyre.rr_speed_ref) * fz


def drag_force(vehicle, v):
    return 0.5 * vehicle.air_density * vehicle.drag_coefficient * vehicle.frontal_area * v**2


@pytest.mark.parametrize("grade", [0.0, 0.06, -0.04])
def test_transition_balances_the_car(grade):
    vehicle = no_toe()
    v1, v2, ds, kappa = 14.0, 14.5, 5.0, 1.0 / 120.0
    tr = qs.transition(v1, v2, ds, curvature=kappa, grade=grade, vehicle=vehicle)
    assert tr.status == qs.Status.FEASIBLE
    v = 0.5 * (v1 + v2)
    a = (v2**2 - v1**2) / (2 * ds)
    assert tr.time_s == pytest.approx(ds / v)
    theta = math.atan(grade)
    # Normal loads carry m g cos(theta); the load transfer sees the specific force a + g sin.
    loads = wheel_loads_kernel(vehicle.mass, a + G * math.sin(theta), v**2 * kappa,
                               math.cos(theta), vehicle.consts())
    np.testing.assert_allclose(tr.fz, loads, rtol=1e-12)
    assert tr.fz.sum() == pytest.approx(vehicle.mass * G * math.cos(theta), rel=1e-12)
    tyre = vehicle.tyre
    np.testing.assert_allclose(tr.f_roll, rolling_resistance(tyre, v, tr.fz), rtol=1e-12)
    # The tyres push the body against inertia, drag and gravity; rolling resistance is each
    # wheel's own moment, so it is not a body force.
    body = vehicle.mass * a + drag_force(vehicle, v) + vehicle.mass * G * math.sin(theta)
    assert tr.fx.sum() == pytest.approx(body, rel=1e-12)
    # Each wheel's spin balance: J a / Re = T - Re Fx - Re F_rr. The rear wheels of the FWD
    # car are not driven: their tyres carry their own rolling resistance and spin-up.
    re, inertia = vehicle.rolling_radius, vehicle.wheel_inertia
    torque = re * (tr.fx + tr.f_roll) + inertia * a / re
    np.testing.assert_allclose(torque[2:], 0.0, atol=1e-9)
    np.testing.assert_allclose(torque[:2] / torque.sum(), vehicle.drive_shares[:2], rtol=1e-12)
    assert tr.fy.sum() == pytest.approx(vehicle.mass * v**2 * kappa, rel=1e-12)
    # Lateral force: steady yaw balance between the axles, load-proportional within each.
    lf, lr = vehicle.cg_to_front, vehicle.cg_to_rear
    assert lf * tr.fy[:2].sum() == pytest.approx(lr * tr.fy[2:].sum(), rel=1e-12)
    assert tr.fy[0] / tr.fz[0] == pytest.approx(tr.fy[1] / tr.fz[1], rel=1e-12)
    # The tyres produce those forces at the solved slip (physics core, array API).
    gx, gy = forces_at_slip(tr.sigma_x, tr.sigma_y, tr.fz, v, tyre.t_cold, tyre)
    np.testing.assert_allclose(gx, tr.fx, atol=1e-6)
    np.testing.assert_allclose(gy, tr.fy, atol=1e-6)


@settings(max_examples=60, deadline=None)
@given(v1=st.floats(1.0, 35.0), v2=st.floats(1.0, 35.0), curvature=st.floats(-0.02, 0.02),
       grade=st.floats(-0.12, 0.12), temperature=st.floats(280.0, 340.0))
def test_every_transition_balances_the_body_and_the_wheels(v1, v2, curvature, grade,
                                                           temperature):
    """Whatever the move (feasible or not): the loads carry m g cos(theta), the tyres carry
    inertia, drag and gravity along the road, every wheel's rolling resistance is its own, and
    a priced tyre wears a finite, non-negative volume."""
    vehicle = VehicleParams()
    ds = 5.0
    tr = qs.transition(v1, v2, ds, curvature=curvature, grade=grade,
                       temperatures=temperature, vehicle=vehicle)
    if tr.status == qs.Status.WHEEL_LIFT:
        return
    theta = math.atan(grade)
    v, a = 0.5 * (v1 + v2), (v2**2 - v1**2) / (2 * ds)
    assert tr.fz.sum() == pytest.approx(vehicle.mass * G * math.cos(theta), rel=1e-12)
    body = vehicle.mass * a + drag_force(vehicle, v) + vehicle.mass * G * math.sin(theta)
    assert tr.fx.sum() == pytest.approx(body, rel=1e-9, abs=1e-6)
    np.testing.assert_allclose(tr.f_roll, rolling_resistance(vehicle.tyre, v, tr.fz),
                               rtol=1e-12)
    priced = np.isfinite(tr.wear_mm3)
    assert np.all(tr.wear_mm3[priced] >= 0)
    if tr.status == qs.Status.FEASIBLE:
        assert priced.all()


def test_transition_brakes_with_the_brake_shares():
    vehicle = VehicleParams()
    tr = qs.transition(20.0, 19.0, 5.0, vehicle=vehicle)
    re, a = vehicle.rolling_radius, (19.0**2 - 20.0**2) / 10.0
    torque = re * (tr.fx + tr.f_roll) + vehicle.wheel_inertia * a / re
    assert np.all(torque < 0)
    np.testing.assert_allclose(torque / torque.sum(), vehicle.brake_shares, rtol=1e-12)


@pytest.mark.parametrize("tyre", [TyreParams(), TyreParams.thesis()], ids=["real", "thesis"])
def test_transition_wear_is_the_environment_tyre_step(tyre):
    vehicle = no_toe(tyre=tyre)
    temps = np.array([300.0, 302.0, 299.0, 301.0])
    carcass = temps - np.array([3.0, 1.0, 2.0, 0.5])
    tr = qs.transition(18.0, 17.0, 5.0, curvature=-1.0 / 80.0, temperatures=temps,
                       carcass_temperatures=carcass, grade=0.03, vehicle=vehicle)
    assert tr.status == qs.Status.FEASIBLE
    v = 17.5
    vc = v / (1.0 - tr.sigma_x)
    state = TyreState(temperature=temps, carcass_temperature=carcass,
                      pressure=gauge_pressure(carcass, tyre), wear_volume=np.zeros(4),
                      friction_work=np.zeros(4), tread_depth=np.full(4, tyre.tread_new))
    new, out = step_tyre(state, v, -tr.sigma_y * vc, vc, tr.fz, 295.0, tr.time_s, tyre)
    np.testing.assert_allclose(new.wear_volume * MM3, tr.wear_mm3, rtol=1e-12)
    np.testing.assert_allclose(new.temperature, tr.temperature_K, rtol=1e-12)
    np.testing.assert_allclose(new.carcass_temperature, tr.carcass_temperature_K, rtol=1e-12)
    np.testing.assert_allclose(out.fx, tr.fx, atol=1e-6)
    np.testing.assert_allclose(out.p_friction, tr.p_friction_W, rtol=1e-9)
    np.testing.assert_allclose(out.p_slide, tr.p_slide_W, rtol=1e-9)
    np.testing.assert_allclose(out.f_roll, tr.f_roll, rtol=1e-12)
    if tyre.wear_law is WearLaw.ARCHARD:
        np.testing.assert_allclose(tr.wear_mm3, archard_wear(out.p_slide * tr.time_s, tyre) * MM3,
                                   rtol=1e-12)
    else:
        np.testing.assert_allclose(
            tr.wear_mm3, frictional_energy_wear(out.p_friction * tr.time_s, tyre) * MM3,
            rtol=1e-12)


def test_transition_fields_are_the_wheel_record():
    """The Python record has one field per field of the kernels' WheelStep, in its order."""
    names = [f.name for f in dataclasses.fields(qs.Transition)][2:]
    assert len(names) == qs.N_FIELDS
    for name, field in zip(names, qs.WheelStep._fields):
        assert name.removesuffix("_W").removesuffix("_mm3").removesuffix("_K") == field
    rows = np.arange(qs.N_FIELDS * 4, dtype=float).reshape(qs.N_FIELDS, 4)
    tr = qs.Transition.from_rows(0, 1.0, rows)
    np.testing.assert_array_equal(tr.fx, rows[qs.WheelStep._fields.index("fx")])
    np.testing.assert_array_equal(tr.wear_mm3, rows[0] * MM3)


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


def wheel_forces_at_constant_speed(vehicle, v, grade=0.0):
    """Each tyre's longitudinal force and load at constant speed on a straight of ``grade``, by
    hand: the loads of the static split of m g cos(theta), shifted by the specific force
    g sin(theta) (h / L of it); the net wheel torque carries drag, gravity along the road and
    every wheel's rolling resistance; each tyre's force is its torque over Re less its own
    rolling resistance."""
    theta = math.atan(grade)
    weight, pull = vehicle.mass * G * math.cos(theta), vehicle.mass * G * math.sin(theta)
    length, h = vehicle.wheelbase, vehicle.cg_height
    front = 0.5 * (weight * vehicle.cg_to_rear - pull * h) / length
    rear = 0.5 * (weight * vehicle.cg_to_front + pull * h) / length
    fz = np.array([front, front, rear, rear])
    f_roll = rolling_resistance(vehicle.tyre, v, fz)
    traction = drag_force(vehicle, v) + pull + f_roll.sum()
    # A net pull is shared by the drive, a net push (a steep enough descent) by the brakes.
    shares = vehicle.drive_shares if traction >= 0 else vehicle.brake_shares
    return shares * traction - f_roll, fz


def slip_by_bisection(force, fz, v, pressure, tyre, iterations=60):
    """sigma_x at which the brush model gives ``force`` (either sign), by plain bisection."""
    lo, hi = (0.0, 0.1) if force >= 0 else (-0.1, 0.0)
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        slip_speed = v * abs(mid) / (1.0 - mid)
        mu_s, mu_k = friction_coefficients(pressure, slip_speed, params=tyre)
        if brush_forces(mid, 0.0, fz, mu_s, mu_k, tyre).fx < force:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def hand_wear_per_tyre(vehicle, v, grade, distance):
    """Each tyre's wear, mm^3, over ``distance`` m at constant speed: the slip of its force,
    then the wear law of its calibration (thesis 4-2 on the sliding region's power, or the
    frictional energy of the whole contact)."""
    tyre = vehicle.tyre
    pressure = gauge_pressure(tyre.t_cold, tyre)
    forces, loads = wheel_forces_at_constant_speed(vehicle, v, grade)
    wear = []
    for fx, fz in zip(forces, loads):
        sx = slip_by_bisection(fx, fz, v, pressure, tyre)
        vc = v / (1.0 - sx)
        slip_speed = abs(vc - v)
        _, mu_k = friction_coefficients(pressure, slip_speed, params=tyre)
        f = brush_forces(sx, 0.0, fz, tyre.mu0, mu_k, tyre)
        duration = distance / v
        if tyre.wear_law is WearLaw.ARCHARD:
            wear.append(archard_wear(mu_k * f.fz_slide * slip_speed * duration, tyre) * MM3)
        else:
            wear.append(frictional_energy_wear(f.fx * (vc - v) * duration, tyre) * MM3)
    return np.array(wear, dtype=float)


#: The graded straights' length, m, and speed limit, m/s (the built-in straight's).
GRADED_LENGTH_M = 1000.0
GRADED_LIMIT_MPS = kmh(100.0)


def graded(grade):
    """A straight of constant ``grade`` (rise over run)."""
    return Route([Straight(GRADED_LENGTH_M)], f"grade {grade:+.0%}", speed_limit=GRADED_LIMIT_MPS,
                 elevation=VerticalProfile(grades=(grade,)))


@pytest.mark.parametrize("tyre", [ISOTHERMAL_TYRE, ISOTHERMAL_THESIS_TYRE],
                         ids=["real", "thesis"])
def test_constant_speed_on_a_straight_matches_a_hand_computation(tyre):
    vehicle = no_toe(tyre=tyre)
    v = 20.0
    route = get_route("straight")
    nodes = np.linspace(0.0, route.length, 101)
    ev = sp.evaluate_profile(route, nodes, np.full(nodes.shape, v), vehicle=vehicle)
    assert ev.feasible
    assert ev.time_s == pytest.approx(route.length / v)
    per_tyre = hand_wear_per_tyre(vehicle, v, 0.0, route.length)
    # The undriven rear tyres slip against their own rolling resistance, and wear by it.
    assert np.all(per_tyre > 0)
    np.testing.assert_allclose(ev.tyre_wear_mm3, per_tyre, rtol=HAND_RTOL)
    assert ev.wear_mm3 == pytest.approx(per_tyre.sum(), rel=HAND_RTOL)


@pytest.mark.parametrize("tyre", [ISOTHERMAL_TYRE, ISOTHERMAL_THESIS_TYRE],
                         ids=["real", "thesis"])
@pytest.mark.parametrize("grade", [0.05, -0.005, -0.02])
def test_a_constant_grade_costs_what_the_hand_computation_says(tyre, grade):
    vehicle = no_toe(tyre=tyre)
    v = 20.0
    route = graded(grade)
    assert route.grade_at(500.0) == pytest.approx(grade)
    nodes = np.linspace(0.0, route.length, 101)
    ev = sp.evaluate_profile(route, nodes, np.full(nodes.shape, v), vehicle=vehicle)
    assert ev.feasible
    per_tyre = hand_wear_per_tyre(vehicle, v, grade, route.length)
    np.testing.assert_allclose(ev.tyre_wear_mm3, per_tyre, rtol=HAND_RTOL)
    flat = sp.evaluate_profile("straight", nodes, np.full(nodes.shape, v), vehicle=vehicle)
    if grade > 0:  # climbing works the driven tyres harder
        assert ev.tyre_wear_mm3[:2].sum() > flat.tyre_wear_mm3[:2].sum()


def test_the_optimum_climbs_slower_than_it_descends():
    """On a climb the drive works against gravity as well as drag, so each m/s more costs the
    driven tyres more: at the same price of time the optimum climbs slower than it descends,
    and wears more doing it."""
    up = sp.optimal_speed_profile(graded(0.06), time_weight=3.0, v_start=15.0)
    down = sp.optimal_speed_profile(graded(-0.06), time_weight=3.0, v_start=15.0)
    assert up.trip_time_s > down.trip_time_s
    assert up.total_wear_mm3 > down.total_wear_mm3


def test_the_optimum_feels_the_grade_of_a_built_in_route():
    """Mountain climbs: its optimum, priced on the level, would wear differently."""
    route = get_route("mountain")
    p = sp.optimal_speed_profile(route, time_weight=3.0, **SWEEP_GRID)
    level = Route(route.segments, "level mountain", speed_limit=route.speed_limit,
                  half_width=route.half_width)
    on_level = sp.evaluate_profile(level, p.distance_m, p.speed_mps)
    assert p.total_wear_mm3 > 1.1 * on_level.wear_mm3


def test_constant_speed_with_the_thermal_model_matches_stepping_the_tyre():
    vehicle = no_toe()
    tyre = vehicle.tyre
    v, ds = 25.0, 25.0
    route = get_route("straight")
    nodes = np.arange(0.0, route.length + 0.5 * ds, ds)
    ev = sp.evaluate_profile(route, nodes, np.full(nodes.shape, v), vehicle=vehicle)
    forces, loads = wheel_forces_at_constant_speed(vehicle, v)
    state = TyreState.new(temperature=tyre.t_cold, params=tyre)
    for k in range(nodes.size - 1):
        assert ev.temperature_K[k, 0] == pytest.approx(float(state.temperature), rel=1e-12)
        assert ev.carcass_temperature_K[k, 0] == pytest.approx(
            float(state.carcass_temperature), rel=1e-12)
        sx = slip_by_bisection(forces[0], loads[0], v, float(state.pressure), tyre)
        state, _ = step_tyre(state, v, 0.0, v / (1.0 - sx), loads[0], 295.0, ds / v, tyre)
    assert ev.tyre_wear_mm3[0] == pytest.approx(float(state.wear_volume) * MM3, rel=HAND_RTOL)
    assert ev.temperature_K[-1, 0] == pytest.approx(float(state.temperature), rel=1e-9)
    assert ev.carcass_temperature_K[-1, 0] == pytest.approx(float(state.carcass_temperature),
                                                            rel=1e-9)
    # Both nodes warm up: the tread by the contact's friction, the carcass (and with it the
    # inflation pressure) by the hysteresis of rolling.
    assert ev.temperature_K[-1, 0] > tyre.t_cold
    assert ev.carcass_temperature_K[-1, 0] > tyre.t_cold


# --- the optimum ---------------------------------------------------------------------------


def test_numba_bellman_matches_the_numpy_reference():
    problem = solver.Problem("oval", v_start=5.0)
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
    track = model.track(route, p.distance_m)
    re, inertia = vehicle.rolling_radius, vehicle.wheel_inertia
    used = {"friction": 0.0, "drive": 0.0, "brake": 0.0, "power": 0.0}
    for k in range(p.distance_m.size - 1):
        v1, v2 = p.speed_mps[k], p.speed_mps[k + 1]
        tr = qs.transition(v1, v2, track.ds[k], track.curvature[k], track.surface[k],
                           p.temperature_K[k], carcass_temperatures=p.carcass_temperature_K[k],
                           grade=track.grade[k], vehicle=vehicle)
        assert tr.status == qs.Status.FEASIBLE, k
        a = (v2**2 - v1**2) / (2 * track.ds[k])
        torque = re * (tr.fx + tr.f_roll) + inertia * a / re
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
        tr = qs.transition(v1, v2, ds, temperatures=quick.temperature_K[k],
                           carcass_temperatures=quick.carcass_temperature_K[k], vehicle=weak)
        a = (v2**2 - v1**2) / (2 * ds)
        drive = max(np.sum(weak.rolling_radius * (tr.fx + tr.f_roll) + weak.wheel_inertia * a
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


#: The work of one time weight's solve on the country route at the default grid (issue 29,
#: item 17: bounded in solves, not seconds; ``python benchmarks/speed_profile.py`` prints the
#: seconds): lattice solves, Newton refinements, profile evaluations, temperature iterations.
#: Measured 1, 2, 2 and 2; the bounds leave room for a tolerance change, not for a lost loop.
COUNTRY_WORK_BOUNDS = {"dp_solves": 2, "newton_calls": 4, "evaluations": 4, "iterations": 3}


def test_country_solve_does_bounded_work(monkeypatch):
    """Regression guard for the solver's loops (formerly a wall-clock bound of 6 s, which
    failed on a loaded machine): count the expensive calls of one solve instead."""
    from tyrewear_gym.studies.speed_profile import dp, refine, solver

    counts = dict.fromkeys(COUNTRY_WORK_BOUNDS, 0)

    def counted(name, func):
        def wrapper(*args, **kwargs):
            counts[name] += 1
            return func(*args, **kwargs)
        return wrapper

    monkeypatch.setattr(dp, "solve", counted("dp_solves", dp.solve))
    monkeypatch.setattr(refine.Refiner, "newton",
                        counted("newton_calls", refine.Refiner.newton))
    monkeypatch.setattr(solver, "evaluate", counted("evaluations", solver.evaluate))
    profile = sp.optimal_speed_profile("country", time_weight=1.0)
    counts["iterations"] = profile.iterations
    assert profile.converged
    assert all(counts[k] <= COUNTRY_WORK_BOUNDS[k] for k in counts), counts
    assert counts["dp_solves"] >= 1 and counts["newton_calls"] >= 1


# --- the optimum can be trusted (issue 13): every trip time, every time weight ----------------

#: A coarse grid, so that every built-in route sweeps in seconds; the default grid's sweep is
#: ``python benchmarks/speed_profile.py --sweep``.
SWEEP_GRID = {"ds": 20.0, "dv": 1.0}
#: Time weights of the front, mm^3/s: the range the optimiser must handle.
SWEEP_WEIGHTS = (1e-3, 1e-1, 1.0, 10.0, 100.0, 1e3, 1e4)
#: Trip times of the sweep, as multiples of the fastest the front reaches.
SWEEP_FACTORS = (1.003, 1.02, 1.08, 1.3, 1.8, 3.0)
#: The trip time asked of the optimiser (issue 13: +-0.5 %).
ASKED_TIME_RTOL = 0.005
#: Allowance over the front's linear interpolation: the front is convex, so its chords lie
#: above it; the allowance covers the temperature iteration's 1 % tolerance.
FRONT_RTOL = 0.02


@pytest.fixture(scope="module", params=list_routes())
def route_front(request):
    """A route's time-weight front: (name, profiles sorted by weight)."""
    return request.param, [sp.optimal_speed_profile(request.param, time_weight=w, **SWEEP_GRID)
                           for w in SWEEP_WEIGHTS]


def test_time_weight_front_is_feasible_and_monotone(route_front):
    name, front = route_front
    for p in front:
        ev = sp.evaluate_profile(name, p.distance_m, p.speed_mps)
        assert ev.feasible, (p.time_weight, ev.reason)
    times = np.array([p.trip_time_s for p in front])
    wear = np.array([p.total_wear_mm3 for p in front])
    # A higher price of time: never slower, never less wear (but for the refinement's
    # convergence near the fastest trip, where time hardly moves).
    assert np.all(np.diff(times) <= ASKED_TIME_RTOL * times[1:]), times
    assert np.all(np.diff(wear) >= -ASKED_TIME_RTOL * wear[1:]), wear


def test_every_trip_time_from_the_fastest_to_three_times_it(route_front):
    name, front = route_front
    times = np.array([p.trip_time_s for p in front])[::-1]
    wear = np.array([p.total_wear_mm3 for p in front])[::-1]
    fastest = times[0]
    for factor in SWEEP_FACTORS:
        target = factor * fastest
        p = sp.optimal_speed_profile(name, trip_time=target, **SWEEP_GRID)
        ev = sp.evaluate_profile(name, p.distance_m, p.speed_mps)
        assert ev.feasible, (factor, ev.reason)
        assert p.trip_time_s == pytest.approx(target, rel=ASKED_TIME_RTOL), factor
        assert p.total_wear_mm3 <= np.interp(target, times, wear) * (1 + FRONT_RTOL), factor
    with pytest.raises(ValueError, match="expected at least the fastest feasible trip"):
        sp.optimal_speed_profile(name, trip_time=0.97 * fastest, **SWEEP_GRID)


def test_high_time_weights_approach_the_fastest_trip():
    """On the default grid the lattice can only approach the fastest trip in a staircase of
    speed steps against the limits; the refinement must still get there as time grows dear."""
    weights = (300.0, 1e3, 3e3, 1e4)
    front = [sp.optimal_speed_profile("straight", time_weight=w) for w in weights]
    times = np.array([p.trip_time_s for p in front])
    assert np.all(np.diff(times) <= ASKED_TIME_RTOL * times[1:]), times
    assert times[1] <= times[-1] * (1 + 0.01), times  # 1e3 mm^3/s: within 1 % of the fastest


@pytest.mark.parametrize("route_name", ["straight", "city"])
def test_the_fastest_trip_is_the_bound_of_the_trip_times(route_name):
    fastest = sp.fastest_trip_time(route_name, **SWEEP_GRID)
    quick = sp.optimal_speed_profile(route_name, time_weight=1e4, **SWEEP_GRID)
    assert fastest <= quick.trip_time_s
    at = sp.optimal_speed_profile(route_name, trip_time=fastest, **SWEEP_GRID)
    assert sp.evaluate_profile(route_name, at.distance_m, at.speed_mps).feasible
    assert at.trip_time_s == pytest.approx(fastest, rel=ASKED_TIME_RTOL)
    assert at.total_wear_mm3 >= quick.total_wear_mm3 * (1 - FRONT_RTOL)
    with pytest.raises(ValueError, match=f"fastest feasible trip .*{fastest:.6g} s"):
        sp.optimal_speed_profile(route_name, trip_time=0.99 * fastest, **SWEEP_GRID)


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


def test_the_study_runs_as_a_module():
    done = subprocess.run([sys.executable, "-m", "tyrewear_gym.studies.speed_profile", "--help"],
                          capture_output=True, text=True, check=False, timeout=120)
    assert done.returncode == 0, done.stderr
    assert "--route" in done.stdout and "--trip-time" in done.stdout


def test_the_studies_export_the_solver():
    from tyrewear_gym import studies

    for name in ("optimal_speed_profile", "evaluate_profile", "pareto_front",
                 "fastest_trip_time", "SpeedProfile", "ProfileEvaluation", "ParetoFront"):
        assert getattr(studies, name) is getattr(sp, name)
        assert name in studies.__all__



def test_toe_wears_every_wheel_as_its_slip_angle_says():
    """The toe (VehicleParams.toe_front/rear) makes each wheel run at its toe angle on a
    straight, the two sides' forces cancelling: on the undriven rear wheels, whose force is
    only their rolling resistance, the frictional power grows by C_alpha tan(toe)^2 v."""
    v, ds = 20.0, 10.0
    toed = VehicleParams()
    plain = no_toe()
    with_toe = qs.transition(v, v, ds, curvature=0.0, vehicle=toed)
    without = qs.transition(v, v, ds, curvature=0.0, vehicle=plain)
    assert with_toe.status == without.status == qs.Status.FEASIBLE
    assert np.all(with_toe.wear_mm3 > without.wear_mm3)
    tyre = toed.tyre
    fz_rear = without.fz[2]
    c_alpha = 2 * tyre.cy * tyre.a0**2 * fz_rear / tyre.fz0
    extra = with_toe.p_friction_W[2] - without.p_friction_W[2]
    assert extra == pytest.approx(c_alpha * math.tan(toed.toe_rear) ** 2 * v, rel=0.05)
