"""Segments: validation, curvature, exact local geometry."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from tyrewear_gym.road import Arc, Clothoid, Straight
from tyrewear_gym.road.segments import LEFT, RIGHT, bend


@pytest.mark.parametrize(
    ("make", "field", "value"),
    [
        (lambda: Straight(0.0), "length", "0.0"),
        (lambda: Straight(-5), "length", "-5"),
        (lambda: Straight(float("nan")), "length", "nan"),
        (lambda: Arc(10.0, 0.0, LEFT), "radius", "0.0"),
        (lambda: Arc(10.0, 20.0, 2), "direction", "2"),
        (lambda: Clothoid(10.0, 0.0, float("inf")), "curvature_end", "inf"),
        (lambda: Straight(10.0, speed_limit=0.0), "speed_limit", "0.0"),
        (lambda: Straight(10.0, friction=1.6), "friction", "1.6"),
        (lambda: Straight(10.0, friction=0.0), "friction", "0.0"),
    ],
)
def test_invalid_values_name_field_and_value(make, field, value):
    with pytest.raises(ValueError, match=rf"\.{field} .*{value}"):
        make()


def test_non_numbers_are_type_errors():
    with pytest.raises(TypeError, match=r"Straight\.length .*'long'"):
        Straight("long")
    with pytest.raises(TypeError, match=r"length .*True"):
        Straight(True)


def test_segments_are_frozen_and_normalised():
    seg = Arc(10, 20, RIGHT, speed_limit=10)
    assert isinstance(seg.length, float) and isinstance(seg.speed_limit, float)
    assert seg == Arc(10.0, 20.0, RIGHT, speed_limit=10.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        seg.length = 5.0
    with pytest.raises(TypeError):
        Straight(10.0, 5.0)  # speed_limit is keyword-only


def test_curvatures():
    assert Straight(5.0).heading_change == 0.0
    arc = Arc(30.0, 20.0, RIGHT)
    assert arc.curvature_start == arc.curvature_end == -1.0 / 20.0
    assert arc.heading_change == pytest.approx(-1.5)
    clo = Clothoid(40.0, 0.0, 0.05)
    assert clo.curvature_at(np.array([0.0, 20.0, 40.0])) == pytest.approx([0.0, 0.025, 0.05])
    assert clo.heading_change == pytest.approx(1.0)


def test_arc_local_pose_is_the_circle():
    radius, u = 25.0, np.linspace(0.0, 60.0, 7)
    x, y, h = Arc(60.0, radius, LEFT).local_pose(u)
    np.testing.assert_allclose(h, u / radius)
    np.testing.assert_allclose(np.hypot(x, y - radius), radius)  # centre at (0, R)


def test_clothoid_matches_fine_quadrature():
    length, k0, k1 = 50.0, 0.01, -0.06
    x, y, h = Clothoid(length, k0, k1).local_pose(np.array([17.3, length]))
    t = np.linspace(0.0, length, 400_001)
    ht = k0 * t + 0.5 * (k1 - k0) / length * t**2
    assert h[1] == pytest.approx(0.5 * (k0 + k1) * length)
    assert x[1] == pytest.approx(np.trapezoid(np.cos(ht), t), abs=1e-8)
    assert y[1] == pytest.approx(np.trapezoid(np.sin(ht), t), abs=1e-8)


def test_bend_turns_exactly_and_rejects_long_transitions():
    pieces = bend(40.0, math.pi / 2, RIGHT, 15.0, speed_limit=12.0)
    assert [type(p) for p in pieces] == [Clothoid, Arc, Clothoid]
    assert sum(p.heading_change for p in pieces) == pytest.approx(-math.pi / 2)
    assert all(p.speed_limit == 12.0 for p in pieces)
    assert bend(40.0, 1.0, LEFT) == [Arc(40.0, 40.0, LEFT)]
    with pytest.raises(ValueError, match=r"bend\.transition .*50"):
        bend(40.0, 1.0, LEFT, 50.0)
