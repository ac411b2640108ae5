"""Brush model with parabolic pressure (MODEL.md section 2; thesis 6.2, 6-15 to 6-24)."""

from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from tyrewear_gym.physics import TyreParams
from tyrewear_gym.physics import brush_forces as _brush_forces
from tyrewear_gym.physics.brush import BrushForces, BrushResult, brush_kernel

#: The thesis' isotropic brush (cx = cy), the case of the closed-form checks below.
P = TyreParams.thesis()
brush_forces = functools.partial(_brush_forces, params=P)
#: Slip stiffness at the reference load, N per unit slip: Cx = 2 cx a0^2.
CX = 2.0 * P.cx * P.a0**2
CY = 2.0 * P.cy * P.a0**2

slips = st.floats(-3.0, 3.0)
loads = st.floats(100.0, 20000.0)
mus = st.floats(0.05, 2.0)


def magnitude(f):
    return math.hypot(float(f.fx), float(f.fy))


def psi_one_slip(fz=P.fz0, mu_s=P.mu0):
    """Pure longitudinal slip at which psi = 1."""
    a_sq = P.a0**2 * fz / P.fz0
    return 3.0 * mu_s * fz / (2.0 * P.cx * a_sq)


@settings(max_examples=150, deadline=None)
@given(sx=slips, sy=slips, fz=loads, mu_s=mus, mu_k=mus)
def test_forces_odd_in_slip(sx, sy, fz, mu_s, mu_k):
    f = brush_forces(sx, sy, fz, mu_s, mu_k)
    g = brush_forces(-sx, -sy, fz, mu_s, mu_k)
    assert g.fx == pytest.approx(-f.fx, abs=1e-9)
    assert g.fy == pytest.approx(-f.fy, abs=1e-9)
    # And odd in each component alone (isotropic friction, MODEL.md section 2).
    h = brush_forces(-sx, sy, fz, mu_s, mu_k)
    assert h.fx == pytest.approx(-f.fx, abs=1e-9) and h.fy == pytest.approx(f.fy, abs=1e-9)


@pytest.mark.parametrize("sigma", [1e-6, -1e-6, 1e-5])
def test_linear_small_slip_limit(sigma):
    f = brush_forces(sigma, 0.0, P.fz0, P.mu0, P.mu0)
    assert f.fx == pytest.approx(CX * sigma, rel=1e-2)
    f = brush_forces(0.0, sigma, P.fz0, P.mu0, P.mu0)
    assert f.fy == pytest.approx(CY * sigma, rel=1e-2)
    assert f.fx == 0.0


def test_slip_stiffness_uses_each_directions_bristles():
    params = P.replace(cy=2.0 * P.cx)
    f = _brush_forces(0.0, 1e-6, P.fz0, P.mu0, P.mu0, params)
    assert f.fy == pytest.approx(2.0 * CX * 1e-6, rel=1e-2)


@pytest.mark.parametrize("mu_k", [0.6, 1.2, 1.5])
@pytest.mark.parametrize("angle", [0.0, 0.7, math.pi / 2, 2.5])
def test_continuous_at_full_sliding(mu_k, angle):
    s1 = psi_one_slip()
    eps = 1e-9
    below = brush_forces(s1 * (1 - eps) * math.cos(angle), s1 * (1 - eps) * math.sin(angle),
                         P.fz0, P.mu0, mu_k)
    above = brush_forces(s1 * (1 + eps) * math.cos(angle), s1 * (1 + eps) * math.sin(angle),
                         P.fz0, P.mu0, mu_k)
    assert below.psi < 1.0 <= above.psi
    assert below.fx == pytest.approx(above.fx, abs=1e-5)
    assert below.fy == pytest.approx(above.fy, abs=1e-5)
    assert magnitude(above) == pytest.approx(mu_k * P.fz0, rel=1e-6)


@settings(max_examples=150, deadline=None)
@given(sx=slips, sy=slips, fz=loads, mu_s=mus, mu_k=mus)
def test_force_bounded_by_friction(sx, sy, fz, mu_s, mu_k):
    f = brush_forces(sx, sy, fz, mu_s, mu_k)
    # Adhesion is capped by mu_s, sliding by mu_k; the parts sum to at most max(mu) Fz.
    assert magnitude(f) <= max(mu_s, mu_k) * fz * (1 + 1e-12)
    if mu_k <= mu_s:
        assert magnitude(f) <= mu_s * fz * (1 + 1e-12)
    if f.psi >= 1.0:
        assert magnitude(f) == pytest.approx(mu_k * fz, rel=1e-12)
        assert f.fx_adh == f.fy_adh == 0.0 and f.fz_slide == fz


@settings(max_examples=150, deadline=None)
@given(psi=st.floats(0.0, 0.999), angle=st.floats(-math.pi, math.pi), mu=mus, fz=loads)
def test_equal_frictions_give_the_classical_curve(psi, angle, mu, fz):
    """mu_k = mu_s: |F| = mu Fz (1 - (1 - psi)^3) (Pacejka 2012, eq. 3.23)."""
    s = psi * 3.0 * mu * fz / (2.0 * P.cx * P.a0**2 * fz / P.fz0)
    f = brush_forces(s * math.cos(angle), s * math.sin(angle), fz, mu, mu)
    assert f.psi == pytest.approx(psi, rel=1e-9, abs=1e-12)
    assert magnitude(f) == pytest.approx(mu * fz * (1.0 - (1.0 - psi) ** 3), rel=1e-9, abs=1e-9)


@settings(max_examples=100, deadline=None)
@given(sx=slips, sy=slips, mu_s=mus, mu_k=mus)
def test_sliding_load_and_direction(sx, sy, mu_s, mu_k):
    assume(math.hypot(sx, sy) > 1e-9)
    f = brush_forces(sx, sy, P.fz0, mu_s, mu_k)
    psi = min(float(f.psi), 1.0)
    assert f.fz_slide == pytest.approx(P.fz0 * psi**2 * (3 - 2 * psi), rel=1e-12, abs=1e-12)
    # Sliding force against the slip velocity: along sigma (thesis 6-24).
    beta = math.atan2(sy, sx)
    assert f.fx_slide == pytest.approx(math.cos(beta) * mu_k * f.fz_slide, abs=1e-9)
    assert f.fy_slide == pytest.approx(math.sin(beta) * mu_k * f.fz_slide, abs=1e-9)
    assert f.fx == pytest.approx(f.fx_adh + f.fx_slide)


@settings(max_examples=100, deadline=None)
@given(sx=slips, sy=slips, fz=loads, scale=st.floats(0.1, 10.0), mu_s=mus, mu_k=mus)
def test_psi_independent_of_load_and_forces_proportional(sx, sy, fz, scale, mu_s, mu_k):
    """a = a0 sqrt(Fz / Fz0): slip stiffness grows with load, so psi does not depend on it."""
    f = brush_forces(sx, sy, fz, mu_s, mu_k)
    g = brush_forces(sx, sy, fz * scale, mu_s, mu_k)
    assert g.psi == pytest.approx(f.psi, rel=1e-9, abs=1e-15)
    assert g.fx == pytest.approx(scale * f.fx, rel=1e-9, abs=1e-9)
    assert g.fy == pytest.approx(scale * f.fy, rel=1e-9, abs=1e-9)
    assert g.fz_slide == pytest.approx(scale * f.fz_slide, rel=1e-9, abs=1e-9)


def test_force_peaks_before_full_sliding_when_mu_k_below_mu_s():
    s = np.linspace(0.0, 2.0 * psi_one_slip(), 4001)
    f = brush_forces(s, 0.0, P.fz0, P.mu0, 0.8 * P.mu0)
    peak = int(np.argmax(f.fx))
    assert f.psi[peak] < 1.0
    assert f.fx[peak] > 0.8 * P.mu0 * P.fz0


@pytest.mark.parametrize("fz", [0.0, -100.0])
def test_no_load_no_force(fz):
    f = brush_forces(0.1, 0.05, fz, P.mu0, P.mu0)
    for field in ("fx", "fy", "fx_adh", "fy_adh", "fx_slide", "fy_slide", "fz_slide", "psi"):
        assert getattr(f, field) == 0.0


def test_zero_slip_zero_force():
    f = brush_forces(0.0, 0.0, P.fz0, P.mu0, P.mu0)
    assert (f.fx, f.fy, f.fz_slide, f.psi) == (0.0, 0.0, 0.0, 0.0)


def test_huge_slip_is_finite_full_sliding():
    f = brush_forces(-1e9, 1e3, P.fz0, P.mu0, 0.9)
    assert np.isfinite(f.fx) and f.fx < 0
    assert magnitude(f) == pytest.approx(0.9 * P.fz0)


def test_invalid_and_broadcasting():
    with pytest.raises(ValueError, match="mu_s"):
        brush_forces(0.1, 0.0, P.fz0, 0.0, 1.0)
    with pytest.raises(ValueError, match="mu_k"):
        brush_forces(0.1, 0.0, P.fz0, 1.0, -1.0)
    with pytest.raises(ValueError, match="sigma_x"):
        brush_forces(np.nan, 0.0, P.fz0, 1.0, 1.0)
    assert np.ndim(brush_forces(0.1, 0.0, P.fz0, 1.0, 1.0).fx) == 0
    f = brush_forces(np.linspace(0, 0.1, 3)[:, None], np.zeros(4), P.fz0, 1.0, 1.0)
    assert f.fx.shape == f.psi.shape == (3, 4)


def test_brush_kernel_result_is_named_as_brush_forces():
    # The kernel's result is read by field name (the vehicle reads .fx, the tyre .psi and
    # .fz_slide): its fields are BrushForces', and each holds what BrushForces says.
    assert BrushResult._fields == tuple(f.name for f in dataclasses.fields(BrushForces))
    p = TyreParams()
    r = brush_kernel(0.03, 0.02, 4000.0, 1.1, 0.9, p.a0, p.fz0, p.cx, p.cy)
    f = _brush_forces(0.03, 0.02, 4000.0, 1.1, 0.9, p)
    for name in BrushResult._fields:
        assert getattr(r, name) == float(getattr(f, name)), name
    assert r.fx == r.fx_adh + r.fx_slide and 0.0 < r.psi < 1.0 and 0.0 < r.fz_slide < 4000.0


def _brush_with_branches(sx, sy, fz, mu_s, mu_k):
    """The brush model as the thesis' cases read (thesis 6-24), one branch per case: the
    reference that brush_kernel's selects must give bit for bit."""
    if fz <= 0.0:
        return (0.0,) * 8
    two_a_sq = 2.0 * P.a0 * P.a0 * (fz / P.fz0)
    tx, ty = two_a_sq * P.cx * sx, two_a_sq * P.cy * sy
    kx, ky = P.cx * sx, P.cy * sy
    psi = math.sqrt(kx * kx + ky * ky) * (2.0 * P.a0 * P.a0 / (3.0 * mu_s * P.fz0))
    if psi < 1.0:
        adhesion = (1.0 - psi) * (1.0 - psi)
        fx_adh, fy_adh = tx * adhesion, ty * adhesion
        fz_slide = fz * psi * psi * (3.0 - 2.0 * psi)
    else:
        fx_adh, fy_adh, fz_slide = 0.0, 0.0, fz
    magnitude = math.sqrt(sx * sx + sy * sy)
    scale = mu_k * fz_slide / magnitude if magnitude > 0.0 else 0.0
    return (fx_adh + sx * scale, fy_adh + sy * scale, fx_adh, fy_adh, sx * scale, sy * scale,
            fz_slide, psi)


@settings(max_examples=300, deadline=None)
@given(sx=st.one_of(slips, st.just(0.0)), sy=st.one_of(slips, st.just(0.0)),
       fz=st.one_of(loads, st.floats(-5000.0, 0.0)), mu_s=mus, mu_k=mus)
def test_the_kernels_selects_are_the_cases_branches_bit_for_bit(sx, sy, fz, mu_s, mu_k):
    """brush_kernel computes every case and picks among them (so that a car's wheel loop runs
    in SIMD lanes): the same bits as a branch per case, in adhesion, full sliding, without
    slip and off the ground."""
    got = tuple(brush_kernel(sx, sy, fz, mu_s, mu_k, P.a0, P.fz0, P.cx, P.cy))
    assert got == _brush_with_branches(sx, sy, fz, mu_s, mu_k)
