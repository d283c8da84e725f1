"""Galerkin coefficients against classic values and independent routes."""

import time

import numpy as np
import pytest

from fcrm import load_config
from fcrm.fem import assemble, fem_modes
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


def test_quadrature_converged_and_fast():
    cfg = load_config(overrides={"payload.mass": 0.1})
    assert quadrature_convergence(cfg, 10) < 1e-12
    build_rom(cfg, modes=10)
    t0 = time.perf_counter()
    build_rom(cfg, modes=10)
    assert time.perf_counter() - t0 < 0.5


def test_dimensionless_form_frequencies():
    cfg = load_config(overrides={"payload.mass": 0.05})
    rom = build_rom(cfg, modes=3)
    d = dimensionless_form(rom, cfg)
    np.testing.assert_allclose(np.sqrt(np.diag(d.stiffness)), rom.natural_frequencies
                               * cfg.beam.time_scale, rtol=1e-10)
    assert d.damping_ratios == pytest.approx(rom.damping_ratios)


def test_paper_formulation_differs_where_errata_say():
    cfg = load_config(overrides={"payload.mass": 0.05})
    ours = build_rom(cfg, modes=2)
    paper = build_rom(cfg.with_overrides({"model.formulation": "ju2017"}), modes=2)
    np.testing.assert_allclose(paper.stiffness, ours.stiffness)
    # half the tip-mass contribution in forcing and parametric terms
    rho_a_part = ours.forcing - 0.05 * ours.tip_shape
    np.testing.assert_allclose(paper.forcing, rho_a_part + 0.025 * ours.tip_shape)
    assert not np.allclose(paper.cubic, ours.cubic)
