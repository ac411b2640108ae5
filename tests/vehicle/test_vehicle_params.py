"""VehicleParams: defaults, validation (the field is named), derived quantities."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from tyrewear_gym.physics import G, TyreParams
from tyrewear_gym.vehicle import (
    N_WHEELS,
    WHEEL_LABELS,
    WHEELS,
    Drivetrain,
    VehicleConsts,
    VehicleParams,
    peak_slip_ratio,
)

POSITIVE_FIELDS = ["mass", "yaw_inertia", "wheelbase", "track", "cg_height", "wheel_inertia",
                   "frontal_area", "air_density", "max_drive_torque", "max_power",
                   "max_brake_torque", "max_steer", "max_steer_rate", "load_transfer_time",
                   "slip_control_min_speed"]


def test_defaults_are_the_documented_car():
    p = VehicleParams()
    assert p.mass == 1529.0
    assert p.drivetrain is Drivetrain.FWD
    assert p.abs_enabled and p.traction_control  # ESC, mandatory in the EU since 2014
    # The thesis' 3750 N on each wheel (equal static loads, cg_front_fraction 0.5).
    np.testing.assert_allclose(p.static_wheel_loads, p.mass * G / 4)
    assert p.static_wheel_loads.sum() == pytest.approx(p.weight)
    assert WHEELS == ("front_left", "front_right", "rear_left", "rear_right") and N_WHEELS == 4
    assert WHEEL_LABELS == ("FL", "FR", "RL", "RR")


@pytest.mark.parametrize("field", POSITIVE_FIELDS)
@pytest.mark.parametrize("value", [0.0, -1.0, math.nan, math.inf])
def test_non_positive_or_non_finite_raises_naming_the_field(field, value):
    with pytest.raises(ValueError, match=rf"VehicleParams\.{field}="):
        VehicleParams(**{field: value})


@pytest.mark.parametrize("field", ["mass", "wheelbase"])
@pytest.mark.parametrize("value", ["1500", None, True])
def test_non_numbers_raise_type_error(field, value):
    with pytest.raises(TypeError, match=field):
        VehicleParams(**{field: value})


@pytest.mark.parametrize("field", ["cg_front_fraction", "brake_bias_front"])
@pytest.mark.parametrize("value", [0.0, 1.0, -0.2, 1.5])
def test_fractions_out_of_range(field, value):
    with pytest.raises(ValueError, match=field):
        VehicleParams(**{field: value})


@pytest.mark.parametrize("value", [-0.1, math.nan, math.inf])
def test_drag_coefficient(value):
    with pytest.raises(ValueError, match="drag_coefficient"):
        VehicleParams(drag_coefficient=value)
    assert VehicleParams(drag_coefficient=0.0).consts().drag_area == 0.0


def test_max_steer_below_right_angle():
    with pytest.raises(ValueError, match="max_steer"):
        VehicleParams(max_steer=math.pi / 2)


@pytest.mark.parametrize("value", [3, -1, 7, "sideways"])
def test_bad_drivetrain(value):
    with pytest.raises(ValueError, match="drivetrain") as e:
        VehicleParams(drivetrain=value)
    assert "FWD" in str(e.value) and "AWD" in str(e.value)


def test_drivetrain_from_int():
    assert VehicleParams(drivetrain=1).drivetrain is Drivetrain.RWD
    assert VehicleParams(drivetrain=Drivetrain.AWD).drivetrain is Drivetrain.AWD


@pytest.mark.parametrize("value", [0.0, 0.1, -1.0, -1.5, math.nan])
def test_abs_slip_out_of_range(value):
    with pytest.raises(ValueError, match="abs_slip"):
        VehicleParams(abs_slip=value)


@pytest.mark.parametrize("value", [0.0, -0.1, 1.0, 2.0, math.inf])
def test_tc_slip_out_of_range(value):
    with pytest.raises(ValueError, match="tc_slip"):
        VehicleParams(tc_slip=value)


def test_explicit_slip_targets_are_used():
    p = VehicleParams(abs_slip=-0.15, tc_slip=0.08)
    assert p.abs_target_slip == -0.15 and p.tc_target_slip == 0.08
    c = p.consts()
    assert c.abs_slip == -0.15 and c.tc_slip == 0.08


def test_default_slip_targets_are_the_brush_peak():
    p = VehicleParams()
    peak = peak_slip_ratio(p.tyre)
    assert 0.03 < peak < 0.25
    assert p.abs_target_slip == -peak and p.tc_target_slip == peak


def test_bad_tyre():
    with pytest.raises(TypeError, match="tyre"):
        VehicleParams(tyre={"mu0": 1.0})


def test_frozen_and_replace_validates():
    p = VehicleParams()
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.mass = 1000.0  # type: ignore[misc]
    q = p.replace(mass=1800.0)
    assert q.mass == 1800.0 and p.mass == 1529.0
    with pytest.raises(ValueError, match="mass"):
        p.replace(mass=-5.0)


@pytest.mark.parametrize("drivetrain", list(Drivetrain))
def test_shares_sum_to_one(drivetrain):
    p = VehicleParams(drivetrain=drivetrain, brake_bias_front=0.7)
    assert p.drive_shares.sum() == pytest.approx(1.0)
    assert p.brake_shares.sum() == pytest.approx(1.0)
    np.testing.assert_allclose(p.brake_shares, [0.35, 0.35, 0.15, 0.15])
    driven = {Drivetrain.FWD: [1, 1, 0, 0], Drivetrain.RWD: [0, 0, 1, 1],
              Drivetrain.AWD: [1, 1, 1, 1]}[drivetrain]
    np.testing.assert_array_equal(p.drive_shares > 0, np.array(driven, dtype=bool))


def test_geometry():
    p = VehicleParams(cg_front_fraction=0.4)
    assert p.cg_to_front + p.cg_to_rear == pytest.approx(p.wheelbase)
    loads = p.static_wheel_loads
    assert loads.sum() == pytest.approx(p.weight)
    # Moment balance about the centre of gravity.
    assert 2 * loads[0] * p.cg_to_front == pytest.approx(2 * loads[2] * p.cg_to_rear)
    pos = p.wheel_positions
    assert pos.shape == (4, 2)
    np.testing.assert_allclose(pos[:, 1], [p.track / 2, -p.track / 2] * 2)
    assert p.rolling_radius == p.tyre.r_new


def test_consts_are_plain_floats():
    p = VehicleParams(tyre=TyreParams(r_new=0.3))
    c = p.consts()
    assert isinstance(c, VehicleConsts)
    assert c.rolling_radius == 0.3
    assert c.drag_area == pytest.approx(0.5 * p.air_density * p.drag_coefficient * p.frontal_area)
    for name, value in c._asdict().items():
        if isinstance(value, tuple):
            assert len(value) == N_WHEELS and all(type(v) is float for v in value), name
        else:
            assert type(value) is float, name
