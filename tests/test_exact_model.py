"""Consistency of the geometrically exact model with the linear modes and the cubic model."""

import math

import numpy as np
import pytest

from fcrm.config import load_config
from fcrm.errors import FcrmInputError
from fcrm.exact import build_exact_model
from fcrm.exact.simulate import simulate_exact, steady_exact
from fcrm.modal import modal_analysis
from fcrm.quadrature import composite_gauss, running_integral
from fcrm.rom import build_rom, mode_summary

# tip mass and rotary inertia both present so every term of the kinetic energy is exercised
CFG = load_config(overrides={"payload.mass": 0.05, "payload.rotary_inertia": 2e-5,
                             "damping.ratio": 0.0})


@pytest.fixture(scope="module")
def pair():
    return build_exact_model(CFG, 3), build_rom(CFG, 3)


def test_linearisation_reproduces_cubic_model(pair):
    ex, rom = pair
    z = np.zeros(3)
    M, F = ex.mass_and_force(z, z)
    assert np.allclose(M, rom.mass, atol=1e-12)
    assert np.allclose(ex.stiffness, rom.stiffness, rtol=1e-12, atol=1e-9)
    w = np.sqrt(np.linalg.eigvalsh(np.linalg.solve(M, ex.stiffness)))
    assert np.allclose(w, rom.natural_frequencies, rtol=1e-12)
    # lateral base acceleration: M q'' = -Ry'' f
    _, F = ex.mass_and_force(z, z, 0.0, 1.0)
    assert np.allclose(F, -rom.forcing, rtol=1e-12, atol=1e-14)
    # axial base acceleration: M q'' = +Rx'' G q to first order (central difference in q)
    eps = 1e-5
    G = np.empty((3, 3))
    for j in range(3):
        e = eps * np.eye(3)[j]
        fp = ex.mass_and_force(e, z, 1.0)[1] - ex.mass_and_force(e, z, 0.0)[1]
        fm = ex.mass_and_force(-e, z, 1.0)[1] - ex.mass_and_force(-e, z, 0.0)[1]
        G[:, j] = (fp - fm) / (2 * eps)
    assert np.allclose(G, rom.parametric, rtol=1e-7, atol=1e-7 * np.abs(rom.parametric).max())


def test_default_quadrature_converged_at_large_rotation():
    q = np.array([0.08, 0.002, -0.001])
    qd = np.array([1.0, -2.0, 3.0])
    ref = build_exact_model(CFG, 3, panels=16, order=16)
    assert abs(ref.tip(q)[2]) > 1.0  # tip rotation beyond 57 degrees
    M0, F0 = ref.mass_and_force(q, qd, 3.0, 2.0)
    M, F = build_exact_model(CFG, 3).mass_and_force(q, qd, 3.0, 2.0)
    assert np.abs(M - M0).max() < 1e-11 * np.abs(M0).max()
    assert np.abs(F - F0).max() < 1e-11 * np.abs(F0).max()


def test_velocity_terms_follow_from_the_mass_matrix(pair):
    """Lagrange: with K = 0, F = -(dM/dt q' - 1/2 d(q'^T M q')/dq); dM/dq by central FD."""
    ex, _ = pair
    q = np.array([0.06, -0.004, 0.001])
    qd = np.array([1.5, -3.0, 2.0])
    h = 1e-6
    dM = np.empty((3, 3, 3))
    for k in range(3):
        e = h * np.eye(3)[k]
        dM[k] = (ex.mass_matrix(q + e) - ex.mass_matrix(q - e)) / (2 * h)
    lagrange = -(np.einsum("kml,k,l->m", dM, qd, qd) - 0.5 * np.einsum("mjl,j,l->m", dM, qd, qd))
    F_vel = ex.mass_and_force(q, qd)[1] - ex.mass_and_force(q, 0 * qd)[1]
    assert np.allclose(F_vel, lagrange, rtol=1e-6, atol=1e-7 * np.abs(lagrange).max())


def _projection(q, qd):
    """Modal coordinates p = <y, phi>_M and p' of the exact centreline (numpy, fine rule)."""
    modal = modal_analysis(CFG, 3)
    L = CFG.beam.length
    P, O = 12, 16
    s, w = composite_gauss(L, P, O)
    phi, psi = modal.shapes(s), modal.shapes(s, 1)
    t0, t1 = modal.shapes(np.array([L]))[:, 0], modal.shapes(np.array([L]), 1)[:, 0]
    rho_a, mt, jt = CFG.beam.mass_per_length, CFG.payload.mass, CFG.payload.rotary_inertia
    th, thd = q @ psi, qd @ psi
    y = running_integral(np.sin(th), L, P, O)
    yd = running_integral(np.cos(th) * thd, L, P, O)
    thl, thdl = q @ t1, qd @ t1
    p = rho_a * (phi * w) @ y + mt * (np.sin(th) @ w) * t0 + jt * np.sin(thl) * t1
    pd = rho_a * (phi * w) @ yd + mt * ((np.cos(th) * thd) @ w) * t0 \
        + jt * np.cos(thl) * thdl * t1
    return p, pd


def test_quartic_lagrangian_reproduces_cubic_model_K3_and_E(pair):
    """The exact model in the coordinates p (modal projection of the exact deflection y(s))
    has the cubic model's Lagrangian to quartic order: T - T_cubic(p, p') and V - V_cubic(p)
    have no eps^2 or eps^4 part (E and K3 are reproduced), only eps^6 and higher."""
    ex, rom = pair
    q1, qd1 = np.array([0.03, 0.004, -0.001]), np.array([0.5, -2.0, 3.0])
    eps = np.array([0.02, 0.04, 0.08, 0.16, 0.32])
    dT, dV, T4, V4 = [], [], [], []
    for e in eps:
        q, qd = e * q1, e * qd1
        p, pd = _projection(q, qd)
        t_ex = 0.5 * qd @ ex.mass_matrix(q) @ qd
        v_ex = 0.5 * q @ ex.stiffness @ q
        dT.append(t_ex - 0.5 * pd @ rom.mass_matrix(p) @ pd)
        k3p = np.einsum("mjkl,m,j,k,l->", rom.cubic, p, p, p, p)
        dV.append(v_ex - 0.5 * p @ rom.stiffness @ p - 0.25 * k3p)
        T4.append(np.einsum("mikl,i,k,m,l->", rom.inertia, q, q, qd, qd) / 2)
        V4.append(np.einsum("mjkl,m,j,k,l->", rom.cubic, q, q, q, q) / 4)
    A = np.stack([eps**2, eps**4, eps**6, eps**8], axis=1)
    cT = np.linalg.lstsq(A, np.array(dT), rcond=None)[0]
    cV = np.linalg.lstsq(A, np.array(dV), rcond=None)[0]
    t4 = np.array(T4)[0] / eps[0] ** 4
    v4 = np.array(V4)[0] / eps[0] ** 4
    assert abs(cT[0]) < 1e-9 * (0.5 * qd1 @ qd1)
    assert abs(cT[1]) < 1e-4 * abs(t4)
    assert abs(cV[1]) < 1e-4 * abs(v4)
    assert abs(cT[2]) > 1e-3 * abs(t4)  # the exact model does differ at the next order


def test_energy_conserved_over_100_periods():
    # the integrator's drift grows linearly (1.4e-10 per 100 periods, 1.4e-9 per 1000): 100
    # periods at 1e-9 is the same 7x margin per period as 1000 at 1e-8, in a tenth of the time;
    # an inconsistent term of the equations of motion changes E at O(1) within one period
    ex = build_exact_model(CFG, 1)
    period = 2 * math.pi / ex.natural_frequencies[0]
    q0 = np.array([0.6 * CFG.beam.length / ex.tip_shape[0]])  # 0.5 L tip deflection
    t = np.linspace(0.0, 100 * period, 401)
    sim = simulate_exact(ex, t[-1], q0=q0, t_eval=t, rtol=1e-12, atol=1e-15)
    assert sim.bounded and sim.tip_deflection_m.max() > 0.45 * CFG.beam.length
    E = np.array([ex.energy(a, b) for a, b in zip(sim.q, sim.qd, strict=True)])
    assert np.abs(E - E[0]).max() < 1e-9 * E[0]


def _frequency_ratio(ex, amp_over_l):
    q0 = np.array([amp_over_l * CFG.beam.length / ex.tip_shape[0]])
    period = 2 * math.pi / ex.natural_frequencies[0]
    t = np.linspace(0.0, 12 * period, 12 * 400 + 1)
    sim = simulate_exact(ex, t[-1], q0=q0, t_eval=t, rtol=1e-12, atol=1e-15)
    y = sim.tip_deflection_m
    i = np.nonzero((y[:-1] < 0) & (y[1:] >= 0))[0]
    tz = t[i] - y[i] * (t[i + 1] - t[i]) / (y[i + 1] - y[i])
    T = (tz[-1] - tz[0]) / (len(tz) - 1)
    amp = 0.5 * (y.max() - y.min()) / CFG.beam.length
    return period / T, amp


def test_small_amplitude_backbone_matches_cubic_coefficient():
    """Free vibration of the one-mode exact model: omega/omega_0 - 1 = kappa A^2 + O(A^4)
    with the cubic model's kappa (Richardson over A = 0.05 L, 0.1 L)."""
    ex = build_exact_model(CFG, 1)
    kappa = mode_summary(build_rom(CFG, 1))[0]["backbone_coefficient"]
    s = []
    for a in (0.05, 0.1):
        r, amp = _frequency_ratio(ex, a)
        s.append((r - 1.0) / amp**2)
    est = (4 * s[0] - s[1]) / 3
    assert est == pytest.approx(kappa, rel=1e-2)


def test_bad_input_and_divergence_flag(pair):
    ex, _ = pair
    with pytest.raises(FcrmInputError):
        simulate_exact(ex, -1.0)
    with pytest.raises(FcrmInputError):
        simulate_exact(ex, 1.0, axial=(float("nan"), 8.0))
    with pytest.raises(FcrmInputError):
        ex.mass_matrix(np.zeros(2))
    with pytest.raises(FcrmInputError):
        build_exact_model(CFG, 0)
    # a large initial spin folds the arm past the limit angle: reported, not returned as data
    sim = simulate_exact(ex, 0.5, qd0=np.array([40.0, 0.0, 0.0]), theta_limit_rad=2.0)
    assert not sim.bounded and np.all(np.isfinite(sim.q))
    st = steady_exact(ex, axial=(1.0, 8.0), settle_periods=2, shooting_iterations=2)
    assert st.bounded and st.tip_amplitude_mm < 1e-6  # below threshold: the trivial orbit
