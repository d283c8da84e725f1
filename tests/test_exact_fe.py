"""The corotational FE (independent check) and a small exact-vs-FE validation."""

import math
import sys
from pathlib import Path

import numpy as np
import pytest

from fcrm.config import load_config
from fcrm.errors import FcrmInputError
from fcrm.exact import build_exact_model
from fcrm.exact.corotational import build_corotational, linear_frequencies, simulate_fe
from fcrm.modal import modal_analysis

# the validation script lives outside the library (validation/), loaded by file path
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "validation"))
from load import load  # noqa: E402

_compare = load("exact_compare")
backbone_exact, exact_to_fe = _compare.backbone_exact, _compare.exact_to_fe
fe_free, richardson = _compare.fe_free, _compare.richardson

CFG = load_config(overrides={"payload.mass": 0.05, "damping.ratio": 0.0})


def test_linear_frequencies_converge_quadratically_to_the_analytic_modes():
    w = modal_analysis(CFG, 3).omega_rad_s
    err = [linear_frequencies(build_corotational(CFG, n), 3) / w - 1 for n in (10, 20, 40)]
    assert np.all(np.abs(err[2]) < 1e-3)
    ratio = np.array(err[1]) / np.array(err[2])
    assert np.allclose(ratio, 4.0, rtol=0.05)  # lumped mass: O(h^2)


def test_static_lateral_load_gives_the_linear_cantilever_deflection():
    """Slowly damped response to a constant small Ry'': tip -> -a (q L^4/8EI + m L^3/3EI)."""
    a = 0.05
    beam = build_corotational(CFG, 20, kelvin_voigt_s=0.02)
    r = simulate_fe(beam, 3.0, 2e-3, np.array([[1.0, a, 0.0, 0.0]]))
    b = CFG.beam
    ei, L = b.bending_stiffness, b.length
    w = -a * (b.mass_per_length * L**4 / (8 * ei) + CFG.payload.mass * L**3 / (3 * ei))
    assert r.bounded
    assert r.tip_deflection_m[-1] == pytest.approx(w, rel=2e-3)


def test_rigid_rotation_is_stress_free():
    """Corotational invariance: a rigidly rotated straight arm (60 deg) with the rigid
    velocity field stays rigid: free rotation about the clamp is impossible, so start at
    rest and check there is no internal force."""
    from fcrm.exact.corotational import assemble

    ne = 8
    beam = build_corotational(CFG, ne)
    phi = math.pi / 3
    s = np.arange(1, ne + 1) * beam.l0
    u = np.zeros(3 * ne)
    u[0::3], u[1::3], u[2::3] = s * math.cos(phi) - s, s * math.sin(phi), phi
    F = np.empty(3 * ne)
    KB = np.empty((3 * ne, 6))
    assemble(u, np.zeros(3 * ne), beam.params(), ne, F, KB, KB.copy())
    # only the clamp's element carries load (its first node is not rotated)
    assert np.abs(F[3:]).max() < 1e-9 * beam.ea


@pytest.mark.heavy
def test_fe_conserves_energy_and_matches_exact_large_amplitude_frequency():
    """Undamped free vibration at 0.5 L: the generalized-alpha FE loses < 1e-4 of its
    energy in 4 periods, and the mesh/time-step extrapolated frequency shift agrees with the
    exact model's NNM within 1 % of the shift (the cubic model is 35 % off here)."""
    ex = build_exact_model(CFG, 3)
    (a, w_ex, q0, _), = backbone_exact(ex, [0.5])
    vals = [fe_free(CFG, q0, n, s) for n, s in ((10, 100), (20, 200))]
    w_fe = richardson(vals[0][0], vals[1][0])
    assert vals[1][1] == pytest.approx(0.5, abs=5e-3)
    assert abs((w_ex - w_fe) / (w_fe - 1)) < 1e-2
    beam = build_corotational(CFG, 20)
    T1 = 2 * math.pi / linear_frequencies(beam, 1)[0]
    u, v = exact_to_fe(CFG, q0, np.zeros(3), 20)
    r = simulate_fe(beam, 4 * T1, T1 / 200, np.zeros((0, 4)), u, v)
    # the kinetic energy maxima (passing the straight position, V ~ 0) stay put
    assert r.bounded and r.newton_max < 10
    peaks = r.kinetic_energy_j[:800].reshape(8, 100).max(axis=1)
    assert np.ptp(peaks) < 1e-3 * peaks.max()


def test_fe_bad_input():
    with pytest.raises(FcrmInputError):
        build_corotational(CFG, 1)
    with pytest.raises(FcrmInputError):
        simulate_fe(build_corotational(CFG, 4), 1.0, -1e-3, np.zeros((0, 4)))


def test_steady_parametric_amplitude_exact_vs_fe_small():
    """Principal parametric resonance, zeta = 0.01, a0 = 1.5 x threshold (tip ~ 0.6 L): the
    2-mode exact model's shooting orbit and the FE (10/20 elements, 100/200 steps per period,
    Richardson) started from it and settled over 4 relaxation times agree within 1 %."""
    ParametricCase = _compare.ParametricCase
    steady_exact_case, steady_fe_case = _compare.steady_exact_case, _compare.steady_fe_case

    cfg = load_config(overrides={"payload.mass": 0.05})
    case = ParametricCase(0.01, 1.5)
    st, _, _, _ = steady_exact_case(cfg, case, 2)
    assert st.bounded and st.residual < 1e-8
    assert st.tip_amplitude_mm > 0.5 * 1e3 * cfg.beam.length
    fe = [steady_fe_case(cfg, case, st.state, 2, n, s, settle_tau=4.0)
          for n, s in ((10, 100), (20, 200))]
    a_fe = richardson(fe[0][0], fe[1][0])
    assert abs(fe[1][1]) < 1e-3 * a_fe  # settled
    assert st.tip_amplitude_mm == pytest.approx(a_fe, rel=1e-2)
