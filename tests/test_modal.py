"""Analytic modes: literature roots, tip-mass tables, boundary conditions, orthogonality."""

import numpy as np
import pytest
import sympy as sp
from scipy.optimize import brentq

from fcrm import load_config
from fcrm.fem import fem_modes
from fcrm.modal import beta_l_roots, frequency_determinant, frequency_equation, modal_analysis

CLAMPED_FREE = [1.87510, 4.69409, 7.85476, 10.99554, 14.13717]
# published clamped-free roots with tip mass ratio m_bar (e.g. Gurgoze 1984; Laura et al. 1974)
TIP_MASS_TABLE = {0.5: [1.41996, 4.11113, 7.19034], 1.0: [1.24792, 4.03114, 7.13413]}


def test_clamped_free_literature_roots():
    np.testing.assert_allclose(beta_l_roots(5, 0.0), CLAMPED_FREE, atol=6e-6)


@pytest.mark.parametrize("m_bar", sorted(TIP_MASS_TABLE))
def test_tip_mass_tables(m_bar):
    np.testing.assert_allclose(beta_l_roots(3, m_bar), TIP_MASS_TABLE[m_bar], atol=6e-6)


def test_reduces_to_paper_eq25_without_rotary_inertia():
    """Roots of the paper's Eq. (25), found independently with brentq on its own grid."""
    m_bar = 0.456

    def eq25(lam):
        return (m_bar * lam * (np.sinh(lam) * np.cos(lam) - np.sin(lam) * np.cosh(lam))
                + np.cos(lam) * np.cosh(lam) + 1)

    grid = np.linspace(0.05, 12, 4000)
    v = eq25(grid)
    ref = [brentq(eq25, a, b)
           for a, b, fa, fb in zip(grid[:-1], grid[1:], v[:-1], v[1:], strict=True)
           if fa * fb < 0]
    np.testing.assert_allclose(beta_l_roots(len(ref), m_bar), ref, rtol=1e-10)


def test_closed_form_with_rotary_inertia_derived_symbolically():
    """det of the classic (cos-cosh, sin-sinh) boundary system, derived with sympy."""
    lam, mb, jb, xi = sp.symbols("lam mb jb xi", positive=True)
    c1 = sp.cos(lam * xi) - sp.cosh(lam * xi)
    c2 = sp.sin(lam * xi) - sp.sinh(lam * xi)

    def d(f, n):
        return sp.diff(f, xi, n).subs(xi, 1)

    mat = sp.Matrix([[d(c1, 2) - jb * lam**4 * d(c1, 1), d(c2, 2) - jb * lam**4 * d(c2, 1)],
                     [d(c1, 3) + mb * lam**4 * d(c1, 0), d(c2, 3) + mb * lam**4 * d(c2, 0)]])
    det = sp.lambdify((lam, mb, jb), sp.simplify(mat.det() / (2 * lam**5)), "numpy")
    for m_bar, j_bar in [(0.3, 0.0), (1.0, 0.1), (2.5, 0.02)]:
        for lv in np.linspace(0.3, 9.0, 23):
            assert np.isclose(det(lv, m_bar, j_bar), frequency_equation(lv, m_bar, j_bar),
                              rtol=1e-9, atol=1e-9)
        roots = beta_l_roots(3, m_bar, j_bar)
        assert np.all(np.abs([frequency_equation(r, m_bar, j_bar) for r in roots]) < 1e-8
                      * np.cosh(roots) * (1 + m_bar * j_bar * roots**4))


def test_mode_20_no_overflow_and_no_missed_roots():
    res = modal_analysis(load_config(), modes=20)
    assert np.all(np.isfinite(res.beta_l)) and np.all(np.diff(res.beta_l) > 2.5)
    # asymptotics (k - 1/2) pi for the bare cantilever
    np.testing.assert_allclose(res.beta_l[5:], (np.arange(6, 21) - 0.5) * np.pi, atol=1e-6)
    assert res.boundary_residuals().max() < 1e-8
    assert np.abs(res.mass_matrix() - np.eye(20)).max() < 1e-10
    for k in (1, 5, 20):
        assert len(res.nodes_m(k)) == k - 1


@pytest.mark.parametrize("mt,jt", [(0.0, 0.0), (0.05, 0.0), (0.1, 2e-5), (2.0, 1e-3)])
def test_boundary_conditions_and_orthogonality_with_payload(mt, jt):
    cfg = load_config(overrides={"payload.mass": mt, "payload.rotary_inertia": jt})
    res = modal_analysis(cfg, modes=8)
    assert res.boundary_residuals().max() < 1e-8
    assert np.abs(res.mass_matrix() - np.eye(8)).max() < 1e-10
    # second route: FE frequencies within 0.05 % for the first five
    fe = fem_modes(cfg, elements=40, modes=5)
    np.testing.assert_allclose(fe.frequencies_hz, res.frequencies_hz[:5], rtol=5e-4)
    for k in (2, 3):
        np.testing.assert_allclose(fe.nodes_m(k), res.nodes_m(k), atol=1e-5)


def test_payload_moves_nodes_outward_and_lowers_frequencies():
    f, n2 = [], []
    for mt in (0.0, 0.05, 0.1):
        res = modal_analysis(load_config(overrides={"payload.mass": mt}), modes=3)
        f.append(res.frequencies_hz)
        n2.append(res.nodes_m(2)[0])
    assert np.all(np.diff(np.array(f), axis=0) < 0)
    assert n2[0] < n2[1] < n2[2]


def test_paper_normalisation_has_unit_cos_coefficient():
    res = modal_analysis(load_config(overrides={"payload.mass": 0.05}), modes=3)
    x = np.linspace(0, 0.4, 7)
    for k in (1, 2, 3):
        lam = res.beta_l[k - 1] / 0.4
        mu = res.paper_mu(k)
        ref = np.cos(lam * x) - np.cosh(lam * x) + mu * (np.sin(lam * x) - np.sinh(lam * x))
        np.testing.assert_allclose(res.mode_shape(k, x, normalization="paper"), ref, atol=1e-9)


def test_determinant_is_bounded_at_high_lambda():
    vals = [frequency_determinant(lv, 0.5, 0.01) for lv in np.linspace(50, 200, 50)]
    assert np.all(np.isfinite(vals)) and np.max(np.abs(vals)) < 10
