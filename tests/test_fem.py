"""FE cross-check (fcrm.fem) against closed forms, literature values and convergence order."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.linalg import eigh
from scipy.optimize import brentq

from fcrm.config import load_config
from fcrm.errors import FcrmInputError
from fcrm.fem import assemble, fem_modes, geometric_stiffness

# Bare cantilever roots of cos b cosh b + 1 = 0 (Blevins, Formulas for Natural Frequency, 1979)
LITERATURE_BETA = [1.87510, 4.69409, 7.85476, 10.99554, 14.13717]

CFG = load_config()
EI = CFG.beam.bending_stiffness
RHO_A = CFG.beam.mass_per_length
L = CFG.beam.length


def _omega(beta: float) -> float:
    return beta**2 / L**2 * math.sqrt(EI / RHO_A)


def _bracket(f, lo: float, hi: float, n: int = 4000) -> list[float]:
    """All sign-change roots of f on [lo, hi], refined with brentq (xtol 1e-15)."""
    grid = np.linspace(lo, hi, n)
    vals = [f(g) for g in grid]
    return [brentq(f, grid[i], grid[i + 1], xtol=1e-15)
            for i in range(n - 1) if vals[i] * vals[i + 1] < 0]


def _exact_bare(k: int) -> list[float]:
    return _bracket(lambda b: math.cos(b) * math.cosh(b) + 1.0, 0.5, (k + 0.4) * math.pi)[:k]


def _with_payload(m_bar: float = 0.0, j_bar: float = 0.0):
    return CFG.with_overrides({"payload.mass": m_bar * RHO_A * L,
                               "payload.rotary_inertia": j_bar * RHO_A * L**3})


def test_bare_cantilever_matches_literature_roots_at_40_elements():
    modes = fem_modes(CFG, elements=40, modes=5)
    beta = np.array(LITERATURE_BETA)
    assert np.all(np.abs(modes.beta_l / beta - 1) < 5e-4)
    f_lit = np.array([_omega(b) for b in beta]) / (2 * math.pi)
    assert np.all(np.abs(modes.frequencies_hz / f_lit - 1) < 5e-4)
    # sharper: against the roots solved to 1e-15 the FE error at 40 elements is < 1.5e-5
    exact = np.array(_exact_bare(5))
    assert np.allclose(exact, beta, atol=6e-6)  # the literature table itself
    err = (modes.beta_l / exact) ** 2 - 1
    assert np.all(err > 0)  # consistent mass: Rayleigh-Ritz upper bounds
    assert np.all(err < 1.5e-5)
    assert np.allclose(modes.omega_rad_s, 2 * math.pi * modes.frequencies_hz)


def test_frequency_error_converges_like_h4():
    exact = np.array(_exact_bare(3))
    elements = np.array([4, 6, 8, 12, 16, 24])
    errs = np.array([(fem_modes(CFG, int(n), 3).beta_l / exact) ** 2 - 1 for n in elements])
    assert np.all(errs > 0)
    for k in range(3):
        slope = np.polyfit(np.log(L / elements), np.log(errs[:, k]), 1)[0]
        assert 3.5 <= slope <= 4.5, (k, slope)
    # error decreases monotonically with refinement
    assert np.all(np.diff(errs, axis=0) < 0)


def _tip_mass_root(m_bar: float) -> float:
    def f(l):
        return (m_bar * l * (math.sinh(l) * math.cos(l) - math.sin(l) * math.cosh(l))
                + math.cos(l) * math.cosh(l) + 1.0)
    return brentq(f, 0.1, 1.8751, xtol=1e-15)


@pytest.mark.parametrize("m_bar, published", [(0.5, 1.41996), (1.0, 1.24792)])
def test_tip_mass_first_root(m_bar, published):
    root = _tip_mass_root(m_bar)
    assert abs(root - published) < 2e-5  # tabulated tip-mass roots (e.g. Blevins Table 8-1)
    modes = fem_modes(_with_payload(m_bar), elements=40, modes=3)
    assert abs(modes.beta_l[0] / root - 1) < 1e-6


def test_tip_mass_approximate_formula_heavy_payload():
    cfg = _with_payload(5.0)
    m_t = cfg.payload.mass
    approx = math.sqrt(3 * EI / (L**3 * (m_t + 0.2235 * RHO_A * L)))
    omega = fem_modes(cfg, elements=40, modes=1).omega_rad_s[0]
    assert abs(omega / approx - 1) < 0.015
    assert abs(fem_modes(cfg, 40, 1).beta_l[0] / _tip_mass_root(5.0) - 1) < 1e-6


def test_tip_mass_and_rotary_inertia_frequency_equation():
    # closed-form frequency equation with tip mass m_bar and rotary inertia j_bar
    m_bar, j_bar = 1.0, 0.1

    def f(l):
        c, s, ch, sh = math.cos(l), math.sin(l), math.cosh(l), math.sinh(l)
        return (1 + c * ch + l * m_bar * (c * sh - s * ch) - l**3 * j_bar * (ch * s + sh * c)
                + l**4 * m_bar * j_bar * (1 - c * ch))

    roots = np.array(_bracket(f, 0.1, 9.0)[:4])
    modes = fem_modes(_with_payload(m_bar, j_bar), elements=40, modes=4)
    assert np.all(np.abs(modes.beta_l / roots - 1) < 1e-5)


def test_mass_orthogonality_and_modal_stiffness():
    cfg = _with_payload(0.7, 0.05)
    model = assemble(cfg, 40)
    modes = fem_modes(cfg, 40, 8)
    phi = modes.vectors
    assert np.allclose(phi.T @ model.M @ phi, np.eye(8), atol=1e-9)
    assert np.allclose(phi.T @ model.K @ phi, np.diag(modes.omega_rad_s**2),
                       rtol=0, atol=1e-9 * modes.omega_rad_s[-1] ** 2)
    # tip mass and rotary inertia lumped on the last node's w and w' DOFs
    bare = assemble(CFG, 40)
    extra = model.M - bare.M
    expected = np.zeros_like(extra)
    expected[-2, -2], expected[-1, -1] = cfg.payload.mass, cfg.payload.rotary_inertia
    assert np.allclose(extra, expected, atol=1e-15)
    assert np.all(modes.w[-1] > 0)  # tip sign convention
    assert np.all(modes.w[0] == 0) and np.all(modes.slope[0] == 0)  # clamp


def test_rotary_inertia_lowers_frequencies_monotonically():
    freqs = np.array([fem_modes(_with_payload(0.5, j), 20, 5).frequencies_hz
                      for j in (0.0, 0.01, 0.05, 0.2, 1.0)])
    assert np.all(np.diff(freqs, axis=0) < 0)


def test_euler_buckling_load_constant_compression():
    model = assemble(CFG, 40)
    kg = geometric_stiffness(CFG, 40, lambda x: np.ones_like(x))
    p_cr = eigh(model.K, kg, eigvals_only=True, subset_by_index=[0, 0])[0]
    assert abs(p_cr / (math.pi**2 * EI / (4 * L**2)) - 1) < 1e-4
    # the constant-N element matrix is the textbook N/(30h)[[36, 3h, ...]] one
    h = L
    ref = 1 / (30 * h) * np.array([[36, -3 * h], [-3 * h, 4 * h**2]])
    assert np.allclose(geometric_stiffness(CFG, 1, lambda x: 1.0), ref, rtol=1e-13)


def test_greenhill_self_weight_buckling():
    # column under its own weight q per length: (q L^3 / EI)_cr = 7.837 (Greenhill 1881)
    model = assemble(CFG, 40)
    kg = geometric_stiffness(CFG, 40, lambda x: L - x)
    q_cr = eigh(model.K, kg, eigvals_only=True, subset_by_index=[0, 0])[0]
    assert abs(q_cr * L**3 / EI / 7.837 - 1) < 1e-4


def _analytic_mode(beta: float):
    sigma = (math.cosh(beta) + math.cos(beta)) / (math.sinh(beta) + math.sin(beta))
    b = beta / L

    def w(x):
        return (math.cosh(b * x) - math.cos(b * x)
                - sigma * (math.sinh(b * x) - math.sin(b * x)))

    def dw(x):
        return b * (math.sinh(b * x) + math.sin(b * x)
                    - sigma * (math.cosh(b * x) - math.cos(b * x)))

    norm = math.sqrt(RHO_A * quad(lambda x: w(x) ** 2, 0, L, epsabs=0, epsrel=1e-13)[0])
    sign = math.copysign(1.0, w(L))
    return (lambda x: sign * w(x) / norm), (lambda x: sign * dw(x) / norm)


def test_parametric_matrix_against_analytic_modes():
    # G_ij = int (rho A (L - x) + m_t) phi_i' phi_j' dx via phi^T Kg phi vs analytic modes + quad
    modes = fem_modes(CFG, 40, 3)
    model = assemble(CFG, 40)
    g_fem = modes.vectors.T @ model.Kg @ modes.vectors
    d = [_analytic_mode(b)[1] for b in _exact_bare(3)]
    g_ref = np.array([[quad(lambda x, i=i, j=j: RHO_A * (L - x) * d[i](x) * d[j](x), 0, L,
                            epsrel=1e-12, limit=200)[0] for j in range(3)] for i in range(3)])
    assert np.allclose(g_fem, g_ref, rtol=0, atol=1e-5 * np.abs(g_ref).max())


def test_shape_interpolant_matches_analytic_modes():
    modes = fem_modes(CFG, 40, 4)
    x = np.linspace(0, L, 137)
    for k, beta in enumerate(_exact_bare(4), start=1):
        w, dw = _analytic_mode(beta)
        ref = np.array([w(xx) for xx in x])
        assert np.allclose(modes.shape(x, k), ref, atol=2e-5 * np.abs(ref).max())
        dref = np.array([dw(xx) for xx in x])
        assert np.allclose(modes.shape(x, k, derivative=1), dref, atol=2e-4 * np.abs(dref).max())
    full = modes.shape(x)
    assert full.shape == (137, 4)
    assert np.allclose(modes.shape(modes.x), modes.w, atol=1e-14)
    assert np.allclose(modes.shape(modes.x, derivative=1), modes.slope, atol=1e-12)
    assert modes.to_xarray()["w"].shape == (41, 4)


def test_nodes_of_modes():
    modes = fem_modes(CFG, 40, 5)
    # literature node positions x/L of a cantilever (Blevins Table 8-1)
    published = {2: [0.783], 3: [0.504, 0.868], 5: [0.279, 0.500, 0.723, 0.926]}
    for k, ref in published.items():
        assert np.allclose(modes.nodes_m(k) / L, ref, atol=1.5e-3)
    for k in range(1, 6):
        zeros = modes.nodes_m(k)
        assert len(zeros) == k - 1
        assert np.allclose(modes.shape(zeros, k), 0, atol=1e-10)
    # against the analytic mode 3 zeros
    w3, _ = _analytic_mode(_exact_bare(3)[2])
    exact = [brentq(w3, a, b, xtol=1e-15) for a, b in ((0.4 * L, 0.6 * L), (0.8 * L, 0.95 * L))]
    assert np.allclose(modes.nodes_m(3), exact, atol=1e-6 * L)


@pytest.mark.parametrize("call", [
    lambda: assemble(CFG, 0),
    lambda: assemble(CFG, 2.5),
    lambda: fem_modes(CFG, 10, 21),
    lambda: fem_modes(CFG, 10, 0),
    lambda: geometric_stiffness(CFG, 10, 3.0),
    lambda: geometric_stiffness(CFG, 10, lambda x: np.full_like(x, np.nan)),
    lambda: fem_modes(CFG, 10, 3).shape([0.1, 2 * L]),
    lambda: fem_modes(CFG, 10, 3).nodes_m(0),
    lambda: fem_modes(CFG, 10, 3).nodes_m(4),
])
def test_bad_input_raises(call):
    with pytest.raises(FcrmInputError):
        call()


def test_agrees_with_analytic_modal_analysis_and_rom():
    # second method: fcrm.modal's exact frequency equation and fcrm.rom's quadrature of G
    from fcrm.modal import modal_analysis
    from fcrm.rom import build_rom

    cfg = CFG.with_overrides({"payload.mass": 0.05, "payload.rotary_inertia": 2e-5})
    fem = fem_modes(cfg, 40, 5)
    exact = modal_analysis(cfg, 5)
    assert np.all(np.abs(fem.omega_rad_s / exact.omega_rad_s - 1) < 1e-5)
    for k in range(1, 6):
        assert np.allclose(fem.nodes_m(k), exact.nodes_m(k), atol=1e-6 * L)
    rom = build_rom(cfg, modes=4)
    phi = fem.vectors[:, :4]
    g_fem = phi.T @ assemble(cfg, 40).Kg @ phi
    assert np.allclose(g_fem, rom.parametric, rtol=0, atol=1e-5 * np.abs(rom.parametric).max())
    assert np.allclose(fem.w[-1, :4], rom.tip_shape, rtol=1e-5, atol=1e-5)
