"""Galerkin coefficients against classic values and independent routes."""

import numpy as np
import pytest
from scipy.integrate import quad

from fcrm import load_config
from fcrm.fem import assemble, fem_modes
from fcrm.modal import modal_analysis
from fcrm.rom import build_rom, dimensionless_form, mode_summary, quadrature_convergence

UNIT = {"beam.length": 1.0, "beam.area": 1.0, "beam.density": 1.0, "beam.second_moment": 1.0,
        "beam.youngs_modulus": 1.0}


def test_classic_single_mode_coefficients():
    """Crespo da Silva & Glynn / Nayfeh & Pai: unit cantilever, unit-mass modes."""
    rom = build_rom(load_config(overrides=UNIT), modes=2)
    assert rom.cubic[0, 0, 0, 0] == pytest.approx(40.44, rel=5e-3)
    assert rom.inertia[0, 0, 0, 0] == pytest.approx(4.597, rel=5e-3)
    assert rom.cubic[1, 1, 1, 1] == pytest.approx(13418, rel=5e-3)
    assert rom.inertia[1, 1, 1, 1] == pytest.approx(144.7, rel=5e-3)
    np.testing.assert_allclose(np.abs(rom.forcing), [0.7830, 0.4339], atol=1e-4)


def test_hardening_first_softening_second_bare_arm():
    s = mode_summary(build_rom(load_config(), modes=3))
    assert [m["character"] for m in s[:2]] == ["hardening", "softening"]


def test_linear_part_reproduces_modal_frequencies():
    for mt in (0.0, 0.05, 0.1):
        rom = build_rom(load_config(overrides={"payload.mass": mt}), modes=5)
        w2 = np.sort(np.linalg.eigvals(np.linalg.solve(rom.mass, rom.stiffness)).real)
        np.testing.assert_allclose(np.sqrt(w2), rom.natural_frequencies, rtol=1e-10)
        np.testing.assert_allclose(rom.mass, np.eye(5), atol=1e-10)


@pytest.mark.parametrize("mt,jt", [(0.0, 0.0), (0.05, 0.0), (0.1, 1e-5)])
def test_parametric_matrix_equals_geometric_stiffness_route(mt, jt):
    """G_ij = int (rho A (L - x) + m_t) phi_i' phi_j' via the FE geometric stiffness."""
    cfg = load_config(overrides={"payload.mass": mt, "payload.rotary_inertia": jt})
    rom = build_rom(cfg, modes=3)
    fe = fem_modes(cfg, elements=60, modes=3)
    kg = assemble(cfg, elements=60).Kg
    g_fe = fe.vectors.T @ kg @ fe.vectors
    np.testing.assert_allclose(g_fe, rom.parametric, rtol=1e-4, atol=1e-6 * np.abs(g_fe).max())


def test_forcing_participation_closed_form():
    """f_1 = int rho A phi_1 + m_t phi_1(L); for m_t = 0 the bare-cantilever value
    2 sigma / beta (unit-mass, L = 1) with sigma = (sinh - sin)/(cosh + cos)."""
    rom = build_rom(load_config(overrides=UNIT), modes=1)
    lam = 1.8751040687
    sigma = (np.sinh(lam) - np.sin(lam)) / (np.cosh(lam) + np.cos(lam))
    assert abs(rom.forcing[0]) == pytest.approx(2 * sigma / lam, rel=1e-8)


def test_invariance_under_normalisation_and_epsilon():
    cfg = load_config(overrides={"payload.mass": 0.05, "payload.rotary_inertia": 1e-5})
    a = build_rom(cfg, modes=3)
    b = build_rom(cfg, modes=3, normalization="paper")
    sa, sb = mode_summary(a), mode_summary(b)
    for x, y in zip(sa, sb, strict=True):
        for key in ("omega_rad_s", "parametric_gain", "backbone_coefficient"):
            assert x[key] == pytest.approx(y[key], rel=1e-10)
    # physical response to the same tip state: accelerations map by the mode scaling
    s = b.tip_shape / a.tip_shape
    qa = np.array([2e-3, -1e-4, 3e-5]) / a.tip_shape[0]
    qb = qa / s
    acc_a = a.acceleration(qa, 0.3 * qa, 2.0, 0.7)
    acc_b = b.acceleration(qb, 0.3 * qb, 2.0, 0.7)
    np.testing.assert_allclose(acc_b * s, acc_a, rtol=1e-9)
    for eps in (0.01, 0.3, 1.0):
        c = build_rom(cfg.with_overrides({"model.epsilon": eps}), modes=3)
        for key in ("stiffness", "parametric", "cubic", "inertia", "damping"):
            np.testing.assert_array_equal(getattr(c, key), getattr(a, key))


def test_quadrature_converged():
    # (its speed is bench material, not a test: no wall-clock assertion here)
    cfg = load_config(overrides={"payload.mass": 0.1})
    assert quadrature_convergence(cfg, 10) < 1e-12


def test_dimensionless_form_frequencies():
    cfg = load_config(overrides={"payload.mass": 0.05})
    rom = build_rom(cfg, modes=3)
    d = dimensionless_form(rom, cfg)
    np.testing.assert_allclose(np.sqrt(np.diag(d.stiffness)), rom.natural_frequencies
                               * cfg.beam.time_scale, rtol=1e-10)
    assert d.damping_ratios == pytest.approx(rom.damping_ratios)


def test_dimensionless_form_is_the_same_motion_term_by_term():
    """tau = t/T, y = q/Q with Q = L sqrt(rho A L), base accelerations as Rx'' T^2 / L: each
    term of M q'' + C q' + K q - Rx'' G q + Ry'' f + K3[q,q,q] + E[q,q',q'] = 0, times
    T^2/Q, must be the dimensionless model's term at (y, y' = q' T/Q, Rx'' T^2/L), so every
    scaling (cubic Q^2 T^2, inertia Q^2, forcing 1/sqrt(rho A L), parametric L, damping T,
    stiffness T^2) is checked on its own, at full size."""
    cfg = load_config(overrides={"payload.mass": 0.05, "payload.rotary_inertia": 1e-5})
    rom = build_rom(cfg, modes=3)
    d = dimensionless_form(rom, cfg)
    L, T = cfg.beam.length, cfg.beam.time_scale
    Q = L * np.sqrt(cfg.beam.mass_per_length * L)
    q = np.array([0.2, -0.03, 0.01]) * L / rom.tip_shape[0]
    qd = rom.natural_frequencies[0] * np.array([0.1, 0.3, -0.2]) * L / rom.tip_shape[0]
    y, yd = q / Q, qd * T / Q
    ax, ay = 30.0, 4.0
    k = T**2 / Q
    zero = np.zeros(3)
    terms = [
        ("damping", rom.damping @ qd, d.damping @ yd),
        ("stiffness", rom.stiffness @ q, d.stiffness @ y),
        ("parametric", ax * (rom.parametric @ q), ax * T**2 / L * (d.parametric @ y)),
        ("forcing", ay * rom.forcing, ay * T**2 / L * d.forcing),
        ("cubic", rom.nonlinear_force(q, zero), d.nonlinear_force(y, zero)),
        ("inertia", rom.nonlinear_force(q, qd) - rom.nonlinear_force(q, zero),
         d.nonlinear_force(y, yd) - d.nonlinear_force(y, zero)),
        # M(q) times an acceleration a (here numerically qd): y'' = a T^2 / Q
        ("mass", rom.mass_matrix(q) @ qd, d.mass_matrix(y) @ (qd * T**2 / Q)),
    ]
    for name, phys, dim in terms:
        assert np.abs(phys).max() > 0, name
        np.testing.assert_allclose(k * phys, dim, rtol=1e-10, atol=1e-13 * np.abs(dim).max(),
                                   err_msg=name)
    # and the whole motion: q'' = (Q / T^2) y''
    np.testing.assert_allclose(rom.acceleration(q, qd, ax, ay),
                               Q / T**2 * d.acceleration(y, yd, ax * T**2 / L, ay * T**2 / L),
                               rtol=1e-10)
    # the dimensionless tip deflection is w(L)/L
    assert d.tip_shape @ y == pytest.approx(rom.tip_shape @ q / L, rel=1e-12)


def test_paper_formulation_differs_where_errata_say():
    cfg = load_config(overrides={"payload.mass": 0.05})
    ours = build_rom(cfg, modes=2)
    paper = build_rom(cfg.with_overrides({"model.formulation": "ju2017"}), modes=2)
    np.testing.assert_allclose(paper.stiffness, ours.stiffness)
    # half the tip-mass contribution in forcing and parametric terms
    rho_a_part = ours.forcing - 0.05 * ours.tip_shape
    np.testing.assert_allclose(paper.forcing, rho_a_part + 0.025 * ours.tip_shape)
    assert not np.allclose(paper.cubic, ours.cubic)


def test_ju2017_halves_the_tip_mass_in_the_parametric_term():
    """G_ij = int_0^L (rho A (L - x) + c m_t) phi_i' phi_j' dx with c = 1 (consistent) and
    c = 1/2 (the paper's Eq. 15 as printed), the integrals by scipy quad on the modes."""
    mt = 0.05
    cfg = load_config(overrides={"payload.mass": mt})
    modes = modal_analysis(cfg, 2)
    ours = build_rom(cfg, modes=2)
    paper = build_rom(cfg.with_overrides({"model.formulation": "ju2017"}), modes=2)
    L, rho_a = cfg.beam.length, cfg.beam.mass_per_length

    def integral(i, j, weight):
        return quad(lambda x: weight(x) * modes.shapes(np.array([x]), 1)[i, 0]
                    * modes.shapes(np.array([x]), 1)[j, 0], 0.0, L, epsabs=0, epsrel=1e-12,
                    limit=200)[0]

    for i in range(2):
        for j in range(2):
            beam = integral(i, j, lambda x: rho_a * (L - x))
            beta = integral(i, j, lambda x: 1.0)
            scale = abs(ours.parametric).max()
            assert ours.parametric[i, j] == pytest.approx(beam + mt * beta, abs=1e-9 * scale)
            assert paper.parametric[i, j] == pytest.approx(beam + 0.5 * mt * beta,
                                                           abs=1e-9 * scale)
            # and the tip part is a large share here, so the halving is no rounding matter
            assert mt * beta > 0.2 * abs(beam) if i == j else True
