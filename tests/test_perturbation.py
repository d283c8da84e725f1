"""Multiple-scales analysis on hand-built single-mode models: closed forms (Nayfeh & Mook 1979,
Secs. 4.1 and 5.7), harmonic balance, Floquet theory and direct integration as second methods."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq, fsolve

from fcrm.errors import FcrmInputError
from fcrm.perturbation import (
    averaged_jacobian,
    averaged_rhs,
    averaged_rhs_polar,
    critical_a0,
    excitation_response,
    frequency_response,
    mode_coefficients,
    primary_jacobian,
    primary_resonance,
    primary_rhs,
    steady_amplitude,
    transition_curve,
)
from fcrm.rom_types import ReducedOrderModel

TWO_PI = 2 * math.pi


def one_mode(omega=1.0, zeta=0.005, m=1.0, g=1.0, k3=0.0, e=0.0, f=1.0, phi=0.1, L=1.0):
    """m q'' + 2 zeta omega m q' + m omega^2 q - Rx'' g q + Ry'' f + k3 q^3
    + e (q^2 q'' + q q'^2) = 0, tip deflection phi q, arm length L."""
    return ReducedOrderModel(
        mass=[[m]], damping=[[2 * zeta * omega * m]], stiffness=[[m * omega**2]],
        parametric=[[g]], forcing=[f], cubic=[[[[k3]]]], inertia=[[[[e]]]], tip_shape=[phi],
        length=L)


def duffing_mathieu_a2(omega, mu, alpha, P, Omega):
    """Nayfeh & Mook (1979) Eq. 5.7.x for u'' + 2 mu u' + omega^2 u + alpha u^3
    - P u cos(Omega t) = 0: a^2 = 4 omega/(3 alpha) [sigma +- sqrt(P^2/(4 omega^2) - 4 mu^2)],
    sigma = Omega - 2 omega (written in their 2 eps f = P form)."""
    sigma = Omega - 2 * omega
    root = math.sqrt(P**2 / (4 * omega**2) - 4 * mu**2)
    return [4 * omega / (3 * alpha) * (sigma + sg * root) for sg in (1, -1)]


# --- coefficients, threshold ----------------------------------------------------------------

def test_coefficients_and_threshold_closed_form():
    rom = one_mode(omega=30.0, zeta=0.02, m=2.5, g=0.7, k3=40.0, e=0.01, phi=0.3, L=0.5)
    c = mode_coefficients(rom, 1)
    assert c.omega == pytest.approx(30.0, rel=1e-12)
    assert c.zeta == pytest.approx(0.02, rel=1e-12)
    assert c.parametric_gain == pytest.approx(0.5 * 0.7 / 2.5, rel=1e-12)
    lam_big = (3 * 40.0 - 2 * 900.0 * 0.01) / 2.5
    assert c.nonlinear_coefficient == pytest.approx(lam_big, rel=1e-12)
    # omega_NL = omega + Lambda a^2/(8 omega) with w_tip = phi a
    assert c.kappa == pytest.approx(lam_big * 0.25 / (8 * 900 * 0.09), rel=1e-12)
    assert c.character == "hardening"
    assert critical_a0(rom, 1) == pytest.approx(4 * 0.02 * 900 * 2.5 / 0.7, rel=1e-12)
    soft = one_mode(k3=1.0, e=2.0)
    assert mode_coefficients(soft, 1).character == "softening"


def test_bad_mode_and_inputs():
    rom = one_mode(k3=1.0)
    for bad in (0, 2, 1.5):
        with pytest.raises(FcrmInputError, match="mode"):
            mode_coefficients(rom, bad)
    with pytest.raises(FcrmInputError, match="a0"):
        frequency_response(rom, 1, -1.0)
    with pytest.raises(FcrmInputError, match="frequencies"):
        frequency_response(rom, 1, 0.1, [0.3, float("nan")])
    with pytest.raises(FcrmInputError, match="frequency"):
        steady_amplitude(rom, 1, -2.0, 0.1)
    with pytest.raises(FcrmInputError, match="lateral"):
        primary_resonance(rom, 1, 0.0)


# --- steady amplitude and transition curve vs closed forms -----------------------------------

@pytest.mark.parametrize("detune", [-0.004, 0.0, 0.003, 0.009])
def test_steady_amplitude_matches_mathieu_duffing_closed_form(detune):
    omega, zeta, alpha, g = 1.0, 0.005, 2.0, 1.0
    rom = one_mode(omega, zeta, k3=alpha, g=g, phi=0.1)
    a0 = 0.04  # P = g a0 / m = 0.04 > 4 zeta omega^2 = 0.02
    Omega = 2 * omega + detune
    roots = [r for r in duffing_mathieu_a2(omega, zeta * omega, alpha, g * a0, Omega) if r > 0]
    fz = Omega / TWO_PI
    got = steady_amplitude(rom, 1, fz, a0)
    assert got == pytest.approx(1e3 * 0.1 * math.sqrt(max(roots)), rel=1e-10)
    fr = frequency_response(rom, 1, a0, [fz])
    amps = sorted(float(b.tip_amplitude_mm[np.isclose(b.frequency_hz, fz)][0])
                  for b in fr.branches if b.kind == "nontrivial" and np.isclose(b.x, fz).any())
    assert amps == pytest.approx(sorted(1e2 * math.sqrt(r) for r in roots), rel=1e-10)


def test_transition_curve_closed_form_and_width():
    omega, zeta, g, L = 3.0, 0.01, 0.8, 0.4
    rom = one_mode(omega, zeta, g=g, L=L, k3=1.0)
    a0c = 4 * zeta * omega**2 / (g / 1.0)  # m = 1: P = g a0 = (L G/M) a0 / L
    a0 = np.array([0.5 * a0c, a0c, 1.5 * a0c, 3 * a0c])
    tc = transition_curve(rom, 1, a0)
    P = g * a0
    with np.errstate(invalid="ignore"):
        sigma = np.sqrt(P**2 / (4 * omega**2) - 4 * (zeta * omega) ** 2)  # Nayfeh & Mook 5.7
    np.testing.assert_allclose(tc.frequency_upper_hz[1:], (2 * omega + sigma[1:]) / TWO_PI,
                               rtol=1e-12)
    np.testing.assert_allclose(tc.frequency_lower_hz[1:], (2 * omega - sigma[1:]) / TWO_PI,
                               rtol=1e-12)
    assert np.isnan(tc.frequency_upper_hz[0])
    assert tc.critical == pytest.approx((2 * omega / TWO_PI, a0c), rel=1e-12)
    assert tc.width_hz(3 * a0c) == pytest.approx(2 * sigma[3] / TWO_PI, rel=1e-12)
    assert tc.width_hz(0.5 * a0c) == 0.0
    ds = tc.to_xarray()
    np.testing.assert_array_equal(ds["frequency_upper_hz"].values, tc.frequency_upper_hz)
    pts = tc.curve_points()
    assert len(pts) == 6 and pts[0]["a0_m_s2"] == pytest.approx(3 * a0c)


def _floquet_max_multiplier(omega, zeta, P, Omega):
    """Largest |multiplier| of x'' + 2 zeta omega x' + (omega^2 - P cos Omega t) x = 0."""
    T = TWO_PI / Omega

    def rhs(t, y):
        return [y[1], -2 * zeta * omega * y[1] - (omega**2 - P * math.cos(Omega * t)) * y[0]]

    cols = [solve_ivp(rhs, (0, T), y0, rtol=1e-11, atol=1e-13, method="DOP853").y[:, -1]
            for y0 in ([1.0, 0.0], [0.0, 1.0])]
    return float(np.abs(np.linalg.eigvals(np.array(cols).T)).max())


def test_transition_curve_against_floquet_boundary():
    omega, zeta = 1.0, 0.002
    rom = one_mode(omega, zeta, g=1.0, k3=1.0)
    a0 = 2.0 * critical_a0(rom, 1)
    tc = transition_curve(rom, 1, [a0])
    half_ms = (tc.frequency_upper_hz[0] - tc.frequency_lower_hz[0]) / 2
    center = 2 * omega / TWO_PI
    h = lambda f: _floquet_max_multiplier(omega, zeta, a0, TWO_PI * f) - 1.0  # noqa: E731
    up = brentq(h, center, center + 3 * half_ms, xtol=1e-10)
    lo = brentq(h, center - 3 * half_ms, center, xtol=1e-10)
    # boundary within 2 % of the half-width for small a0 (issue acceptance)
    assert up - center == pytest.approx(half_ms, rel=0.02)
    assert center - lo == pytest.approx(half_ms, rel=0.02)


# --- averaged equations: Jacobian, residuals, polar form ------------------------------------

def test_jacobians_match_finite_differences_and_polar_form():
    rom = one_mode(omega=2.0, zeta=0.01, g=1.3, k3=3.0, e=0.2, f=0.7)
    c = mode_coefficients(rom, 1)
    rng = np.random.default_rng(1)
    for _ in range(5):
        uv = rng.normal(size=2) * 0.3
        fz, a0 = (4.0 + rng.normal() * 0.05) / TWO_PI, 0.2
        for rhs, jac in ((lambda x, fz=fz, a0=a0: averaged_rhs(c, x, fz, a0),
                          averaged_jacobian(c, uv, fz, a0)),
                         (lambda x, fz=fz: primary_rhs(c, x, fz / 2, 0.3),
                          primary_jacobian(c, uv, fz / 2))):
            h = 1e-7
            fd = np.array([(rhs(uv + h * e) - rhs(uv - h * e)) / (2 * h) for e in np.eye(2)]).T
            np.testing.assert_allclose(jac, fd, rtol=1e-6, atol=1e-8)
        # polar: u = a cos(g/2), v = a sin(g/2)
        a, gam = math.hypot(*uv), 2 * math.atan2(uv[1], uv[0])
        da, dg = averaged_rhs_polar(c, a, gam, fz, a0)
        du = averaged_rhs(c, uv, fz, a0)
        assert da == pytest.approx((uv @ du) / a, rel=1e-9, abs=1e-12)
        assert dg == pytest.approx(2 * (uv[0] * du[1] - uv[1] * du[0]) / a**2, rel=1e-9)


def test_branches_are_steady_complete_and_stability_checked_by_integration():
    rom = one_mode(omega=1.0, zeta=0.005, g=1.0, k3=2.0, e=0.1)
    c = mode_coefficients(rom, 1)
    a0 = 0.03
    f = np.linspace(1.98, 2.03, 101) / TWO_PI
    fr = frequency_response(rom, 1, a0, f)
    p, mu, lam = c.p_of_a0(a0), c.mu, c.lam
    for fz in f:  # count from the quadratic (lam r^2 - nu)^2 + mu^2 - p^2 = 0 in r^2
        nu = TWO_PI * fz / 2 - 1.0
        r = np.roots([lam**2, -2 * lam * nu, nu**2 + mu**2 - p**2])
        n_exp = int(np.sum((np.abs(r.imag) < 1e-14) & (r.real > 0)))
        n_got = sum(int(np.isclose(b.x, fz, rtol=0, atol=1e-14).any() and
                        b.tip_amplitude_mm[np.isclose(b.x, fz, rtol=0, atol=1e-14)][0] > 0)
                    for b in fr.branches if b.kind == "nontrivial")
        assert n_got == n_exp
    assert fr.saddle_nodes == () and len(fr.bifurcations) == 2
    for b in fr.branches:
        # every point is a steady state of the averaged system
        r2 = c.modal_amplitude(b.tip_amplitude_mm) ** 2
        nu = c.nu_of_hz(b.x)
        if b.kind == "nontrivial":
            assert np.all(np.abs((lam * r2 - nu) ** 2 + mu**2 - p**2) < 1e-12)
    # stability by integrating the averaged system from perturbed states (upper/lower/trivial)
    fz = 2.012 / TWO_PI  # nu = 0.006 > s = sqrt(p^2 - mu^2) = 0.0056: bistable
    up, lo = (next(b for b in fr.branches if b.name == n) for n in ("upper", "lower"))
    fr1 = frequency_response(rom, 1, a0, [fz])
    for b in fr1.branches:
        r = float(c.modal_amplitude(b.tip_amplitude_mm[0]))
        gam = math.atan2(mu / p, (lam * r * r - (TWO_PI * fz / 2 - 1)) / p)
        x0 = np.array([r * math.cos(gam / 2), r * math.sin(gam / 2)]) * 1.02 + 1e-4
        sol = solve_ivp(lambda t, x: averaged_rhs(c, x, fz, a0), (0, 3000), x0, rtol=1e-9)
        returned = abs(math.hypot(*sol.y[:, -1]) - r) < 1e-3 * max(r, 0.1)
        assert returned == bool(b.stable[0]), b.name
    assert up.stable[1:].all() and not lo.stable[1:-1].any()


def test_excitation_response_saddle_node_and_character():
    omega, zeta, alpha = 1.0, 0.005, 2.0
    rom = one_mode(omega, zeta, k3=alpha)
    a0c = critical_a0(rom, 1)
    nu = 0.004
    er = excitation_response(rom, 1, (2 + 2 * nu) / TWO_PI, np.linspace(0, 4 * a0c, 200))
    assert er.character == "subcritical"
    # fold at p = mu where a^2 = 8 omega nu / (3 alpha); trivial unstable above sqrt(mu^2+nu^2)
    assert er.saddle_node[0] == pytest.approx(a0c, rel=1e-12)
    assert er.saddle_node[1] == pytest.approx(100 * math.sqrt(8 * nu / (3 * alpha)), rel=1e-9)
    assert er.bifurcation_a0_m_s2 == pytest.approx(4 * math.hypot(0.005, nu), rel=1e-9)
    up = next(b for b in er.branches if b.name == "upper")
    lo = next(b for b in er.branches if b.name == "lower")
    assert up.stable.all() and not lo.stable[1:-1].any()
    assert lo.a0_m_s2.max() == pytest.approx(er.bifurcation_a0_m_s2, rel=1e-12)
    sup = excitation_response(rom, 1, (2 - 2 * nu) / TWO_PI)
    assert sup.character == "supercritical" and sup.saddle_node is None
    assert [b.name for b in sup.branches] == ["trivial", "upper"]


# --- direct numerical integration of the single-DOF model ------------------------------------

def _simulate_amplitude(rom, a0, ay, Omega, q0, t_end, period, qd0=0.0):
    m, c_, k = rom.mass[0, 0], rom.damping[0, 0], rom.stiffness[0, 0]
    g, f, k3, e = rom.parametric[0, 0], rom.forcing[0], rom.cubic[0, 0, 0, 0], \
        rom.inertia[0, 0, 0, 0]

    def rhs(t, y):
        q, qd = y
        ax, ayy = a0 * math.cos(Omega * t), ay * math.cos(Omega * t)
        return [qd, -(c_ * qd + k * q - ax * g * q + ayy * f + k3 * q**3 + e * q * qd * qd)
                / (m + e * q * q)]

    t_eval = np.linspace(t_end - 4 * period, t_end, 800)
    sol = solve_ivp(rhs, (0, t_end), [q0, qd0], method="DOP853", rtol=1e-9, atol=1e-12,
                    t_eval=t_eval)
    q = sol.y[0]
    assert np.all(np.isfinite(q))
    return 1e3 * rom.tip_shape[0] * 0.5 * (q.max() - q.min())


@pytest.mark.parametrize("Lam_sign, nu", [(1, 0.0), (1, 0.0058), (-1, -0.004)])
def test_parametric_amplitude_matches_direct_integration(Lam_sign, nu):
    # Lambda = 3 k3 - 2 omega^2 e = +-6.9; tip amplitude ~ 1 % of L
    k3, e = (2.5, 0.3) if Lam_sign > 0 else (-2.1, 0.3)
    rom = one_mode(omega=1.0, zeta=0.005, g=1.0, k3=k3, e=e, phi=0.1, L=1.0)
    a0 = 0.04  # p = 2 mu
    Omega = 2 * (1.0 + nu)
    pred = steady_amplitude(rom, 1, Omega / TWO_PI, a0)
    assert 0 < pred < 20.0  # mm, below 2 % of L
    q0 = 1.05 * pred / (1e3 * 0.1)
    got = _simulate_amplitude(rom, a0, 0.0, Omega, q0, 2000.0, TWO_PI / Omega * 2)
    assert got == pytest.approx(pred, rel=0.05)


def test_primary_resonance_closed_form_folds_and_integration():
    omega, zeta, alpha = 1.0, 0.005, 1.0
    rom = one_mode(omega, zeta, k3=alpha, f=1.0, phi=0.1)
    ay = 0.002
    f = np.linspace(0.97, 1.06, 181) / TWO_PI
    pr = primary_resonance(rom, 1, ay, f)
    mu, F0 = zeta * omega, ay  # u'' + 2 mu u' + u + alpha u^3 = -F0 cos(Omega t)
    for b in pr.branches:  # Nayfeh & Mook Eq. 4.1.x: [mu^2 + (sig - 3 alpha a^2/8w)^2] a^2
        a = b.tip_amplitude_mm / 100.0
        sig = TWO_PI * b.frequency_hz - omega
        np.testing.assert_allclose((mu**2 + (sig - 3 * alpha * a**2 / 8) ** 2) * a**2,
                                   F0**2 / 4, rtol=1e-8)
    # peak a = F0/(2 omega mu) at sig = 3 alpha a^2/(8 omega)
    assert pr.peak[1] == pytest.approx(100 * F0 / (2 * mu), rel=1e-12)
    # folds vs a brute-force count of sign changes of the cubic on a fine x grid
    x = np.linspace(1e-6, 1.2 * (F0 / (2 * mu)) ** 2, 40001)
    lam = 3 * alpha / 8

    def nroots(s):
        gx = x * (mu**2 + (s - lam * x) ** 2) - F0**2 / 4
        return int(np.sum(np.sign(gx[1:]) != np.sign(gx[:-1])))

    sg = np.linspace(0.0, 0.03, 601)
    counts = np.array([nroots(s) for s in sg])
    changes = sg[1:][np.diff(counts) != 0]
    assert len(pr.saddle_nodes) == 2 == len(changes)
    got = sorted(TWO_PI * fz - omega for fz, _ in pr.saddle_nodes)
    np.testing.assert_allclose(got, changes, atol=2 * (sg[1] - sg[0]))
    names = sorted(b.name for b in pr.branches)
    assert names == ["lower", "middle", "upper"]
    mid = next(b for b in pr.branches if b.name == "middle")
    assert not mid.stable[1:-1].any()
    assert all(b.stable.all() for b in pr.branches if b.name != "middle")
    # direct integration on the upper branch in the bistable band, started on the MS phase
    sig = 0.0135
    x3 = np.sort(np.roots([lam**2, -2 * sig * lam, sig**2 + mu**2, -F0**2 / 4]).real)
    assert len(x3) == 3
    pred = 100 * math.sqrt(x3[-1])
    fz = (omega + sig) / TWO_PI
    upper = next(b for b in pr.branches if b.name == "upper")
    assert upper.frequency_hz[0] <= fz <= upper.frequency_hz[-1]
    d = sig - lam * x3[-1]
    # linear limit: q = Re(-F0 e^{i W t}/(w^2 - W^2 + 2 i mu W)) ~ (F0/2w)(sig cos - mu sin)/..
    u, v = d * F0 / 2 / (mu**2 + d**2), -mu * F0 / 2 / (mu**2 + d**2)
    assert math.hypot(u, v) * 100 == pytest.approx(pred, rel=1e-9)
    got = _simulate_amplitude(rom, 0.0, ay, TWO_PI * fz, u, 1500.0, 1 / fz,
                              qd0=v * TWO_PI * fz)
    assert got == pytest.approx(pred, rel=0.05)


def test_harmonic_balance_with_inertia_nonlinearity():
    """Independent one-term harmonic balance of the full single-DOF equation (with the
    q^2 q'' + q q'^2 inertia term) agrees with the multiple-scales amplitude."""
    omega, zeta, g, k3, e = 1.0, 0.004, 1.0, 0.3, 5.0  # Lambda = 0.9 - 10 < 0: softening
    rom = one_mode(omega, zeta, g=g, k3=k3, e=e)
    a0, Omega = 0.03, 2 * (1 - 0.004)
    pred = steady_amplitude(rom, 1, Omega / TWO_PI, a0) / 100.0
    t = np.linspace(0, 2 * TWO_PI / Omega, 256, endpoint=False)
    w = Omega / 2

    def residual(uv):
        u, v = uv
        q = u * np.cos(w * t) + v * np.sin(w * t)
        qd = w * (-u * np.sin(w * t) + v * np.cos(w * t))
        qdd = -w * w * q
        r = (qdd + 2 * zeta * omega * qd + omega**2 * q - a0 * np.cos(Omega * t) * g * q
             + k3 * q**3 + e * (q * q * qdd + q * qd * qd))
        return [np.mean(r * np.cos(w * t)), np.mean(r * np.sin(w * t))]

    c = mode_coefficients(rom, 1)
    p, nu = c.p_of_a0(a0), c.nu_of_hz(Omega / TWO_PI)
    gam = math.atan2(c.mu / p, (c.lam * pred**2 - nu) / p)
    uv = fsolve(residual, [pred * math.cos(gam / 2), pred * math.sin(gam / 2)], xtol=1e-13)
    assert pred < 0.1 and e * pred**2 < 0.05  # weakly nonlinear
    assert math.hypot(*uv) == pytest.approx(pred, rel=0.01)
