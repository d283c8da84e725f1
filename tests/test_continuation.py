"""fcrm.continuation on hand-built single-mode oscillators with closed forms:
Duffing forced response, Mathieu-Duffing parametric response, folds, HB convergence, Hill
versus shooting monodromy, analytic Jacobian versus finite differences."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import fsolve, minimize_scalar

from fcrm.continuation import (
    HarmonicBalance,
    Shooting,
    continuation_diagram,
    continue_branch,
    trace_parametric_resonance,
)
from fcrm.continuation.analysis import make_problem, make_system
from fcrm.continuation.palc import Continuation
from fcrm.errors import FcrmInputError
from fcrm.rom_types import ReducedOrderModel

W = 2 * math.pi  # natural frequency 1 Hz
ALPHA = 1000.0   # cubic stiffness [1/(m^2 s^2)]


def oscillator(zeta=0.01, alpha=ALPHA, g=1.0, w=W):
    """q'' + 2 zeta w q' + w^2 q - Rx'' g q + Ry'' + alpha q^3 = 0, tip deflection = q."""
    one = lambda v: np.array([[v]])  # noqa: E731
    return ReducedOrderModel(mass=one(1.0), damping=one(2 * zeta * w), stiffness=one(w * w),
                             parametric=one(g), forcing=np.array([1.0]),
                             cubic=np.full((1, 1, 1, 1), alpha), inertia=np.zeros((1,) * 4),
                             tip_shape=np.array([1.0]), length=1.0)


def hb_point(rom, H, lam, amp, parameter="excitation.lateral_frequency", guess=None):
    pb = make_problem(rom, parameter, amplitude_m_s2=amp)
    sy = make_system(pb, HarmonicBalance(H), 50.0)
    c = Continuation(sy, 0.1 * lam, 2 * lam, lam)
    x0 = sy.initial_guess_linear(lam) if guess is None else guess
    x, _ = c.newton_fixed(x0, lam)
    return sy, x


def steady_amplitude_ivp(zeta, F, f_hz, periods=80):
    """Half peak-to-peak of the forced Duffing steady state from rest, DOP853 rtol 1e-11."""
    w, T = W, 1 / f_hz

    def rhs(t, y):
        return [y[1], -2 * zeta * w * y[1] - w * w * y[0] - ALPHA * y[0] ** 3
                - F * math.cos(2 * math.pi * f_hz * t)]

    s = solve_ivp(rhs, (0, periods * T), [0.0, 0.0], method="DOP853", rtol=1e-11, atol=1e-13,
                  dense_output=True)
    t = np.linspace((periods - 1) * T, periods * T, 400)
    y = s.sol(t)[0]
    ext = []
    for sgn in (1, -1):
        i = int(np.argmax(sgn * y))
        r = minimize_scalar(lambda tt, sg=sgn: -sg * s.sol(tt)[0], method="bounded",
                            bounds=(t[max(i - 1, 0)], t[min(i + 1, t.size - 1)]),
                            options={"xatol": 1e-12})
        ext.append(s.sol(r.x)[0])
    return 0.5 * (ext[0] - ext[1]), s.sol(periods * T) - s.sol((periods - 1) * T)


def test_duffing_forced_matches_time_integration_and_converges_with_harmonics():
    zeta, F, f = 0.05, 5.0, 0.8  # strongly nonlinear: alpha q^2 ~ 0.6 w^2
    ref, drift = steady_amplitude_ivp(zeta, F, f)
    assert np.abs(drift).max() < 1e-9  # the reference is periodic to 1e-9
    errs = []
    x = None
    for H in (1, 3, 5, 7):
        sy, x = hb_point(oscillator(zeta), H, f, F)
        errs.append(abs(sy.tip_amplitude_mm(x, f) * 1e-3 - ref) / ref)
    assert errs[0] > 1e-2  # one harmonic is visibly wrong here ...
    assert all(b < a / 5 for a, b in zip(errs[:-1], errs[1:], strict=True))  # ... then fast
    assert errs[-1] < 1e-5


def _duffing_hb1_folds(zeta, F):
    """Saddle nodes of the one-harmonic balance [(w^2 - W^2 + 3/4 alpha a^2)^2 +
    (2 zeta w W)^2] a^2 = F^2: G = 0 and dG/d(a^2) = 0, solved for (W, a^2)."""
    def G(W_, u):
        return ((W * W - W_ * W_ + 0.75 * ALPHA * u) ** 2 + (2 * zeta * W * W_) ** 2) * u - F * F

    def dG(W_, u):
        y = W * W - W_ * W_ + 0.75 * ALPHA * u
        return y * y + (2 * zeta * W * W_) ** 2 + 1.5 * ALPHA * u * y

    out = []
    for guess in ((1.036 * W, 0.0036), (1.026 * W, 0.00117)):
        sol = fsolve(lambda z: [G(*z) / F**2, dG(*z) / W**4], guess, xtol=1e-13)
        out.append((sol[0] / (2 * math.pi), math.sqrt(sol[1])))
    return out


def test_duffing_folds_match_closed_form_and_shooting():
    rom, F = oscillator(0.01), 0.05
    b = continue_branch(rom, HarmonicBalance(5), "excitation.lateral_frequency", (0.9, 1.2),
                        amplitude_m_s2=F)
    folds = sorted((s for s in b.special_points if s.type == "fold"), key=lambda s: s.parameter)
    assert len(folds) == 2 and b.stop == "range_boundary"
    closed = sorted(_duffing_hb1_folds(0.01, F))
    for sp, (f_c, a_c) in zip(folds, closed, strict=True):
        assert sp.parameter == pytest.approx(f_c, rel=2e-3)
        assert sp.tip_amplitude_mm * 1e-3 == pytest.approx(a_c, rel=2e-2)
    # the middle segment (traced backwards in frequency, between the folds) is unstable
    back = np.flatnonzero(np.diff(b.parameter) < 0)
    assert back.size >= 3 and not b.stable[back[1:-1] + 1].any()
    assert b.stable[b.parameter < 0.98].all() and b.stable[b.parameter > 1.1].all()
    # shooting finds the same folds (second method)
    bs = continue_branch(rom, Shooting(), "excitation.lateral_frequency", (0.9, 1.2),
                         amplitude_m_s2=F)
    fs = sorted(s.parameter for s in bs.special_points if s.type == "fold")
    assert np.allclose(fs, [s.parameter for s in folds], rtol=1e-6)


def test_mathieu_duffing_matches_first_order_multiple_scales():
    """q'' + 2 mu q' + w^2 q - h cos(Omega t) q + alpha q^3 = 0 near Omega = 2w.
    Multiple scales (first order): q = a cos(Omega t / 2 - gamma/2) with
    a' = -mu a + h a sin(gamma) / (4 w) and a gamma' = sigma a - (3 alpha / (4 w)) a^3
    + h a cos(gamma) / (2 w), sigma = Omega - 2 w. Stationary: (sigma - 2 kappa a^2)^2 +
    4 mu^2 = (h/(2w))^2, kappa = 3 alpha / (8 w), so a^2 = (sigma + sqrt((h/2w)^2 - 4 mu^2))
    / (2 kappa) on the branch born at the lower tongue boundary sigma = -sqrt(...)."""
    zeta = 0.01
    mu = zeta * W
    a0 = 1.5 * 4 * zeta * W**2  # 1.5 x the threshold h = 4 mu w
    kappa = 3 * ALPHA / (8 * W)
    s = math.sqrt((a0 / (2 * W)) ** 2 - 4 * mu**2)
    res = trace_parametric_resonance(oscillator(zeta), 1, a0, (1.95, 2.05))
    bps = sorted(p.parameter for p in res.special_points if p.type == "branch_point")
    assert len(bps) == 2
    assert bps[0] == pytest.approx((2 * W - s) / (2 * math.pi), rel=1e-3)
    assert bps[1] == pytest.approx((2 * W + s) / (2 * math.pi), rel=1e-3)
    triv = res.branches[0]
    inside = (triv.parameter > bps[0] + 1e-3) & (triv.parameter < bps[1] - 1e-3)
    outside = (triv.parameter < bps[0] - 1e-3) | (triv.parameter > bps[1] + 1e-3)
    assert not triv.stable[inside].any() and triv.stable[outside].all()
    up = next(b for b in res.branches[1:] if abs(b.parameter[0] - bps[0]) < 1e-9)
    assert up.stable[1:].all()
    f = np.linspace(bps[0] + 0.004, bps[0] + 0.03, 5)
    a_ms = np.sqrt((2 * math.pi * f - 2 * W + s) / (2 * kappa))
    order = np.argsort(up.parameter)
    a_hb = np.interp(f, up.parameter[order], up.tip_amplitude_mm[order]) * 1e-3
    assert np.allclose(a_hb, a_ms, rtol=0.05)
    # the branch from the upper boundary is unstable (hardening, first order)
    lowb = next(b for b in res.branches[1:] if abs(b.parameter[0] - bps[1]) < 1e-9)
    assert not lowb.stable[3:].any()


def test_parametric_fold_in_amplitude_matches_closed_form():
    """At fixed Omega above 2w, continuation in a0 from the tongue boundary passes a fold at
    p = c: a0 g / 2 = 2 zeta w (Omega/2) (one-harmonic balance), where the unstable lower and
    the stable upper branch meet."""
    zeta = 0.01
    f = 2.0 * 1.01
    res = continuation_diagram(oscillator(zeta), HarmonicBalance(5),
                               "excitation.axial_amplitude", (0.5, 6.0), frequency_hz=f)
    folds = [p for p in res.special_points if p.type == "fold"]
    assert len(folds) == 1
    a_fold = 4 * zeta * W * (math.pi * f)
    assert folds[0].parameter == pytest.approx(a_fold, rel=1e-2)
    bp = [p for p in res.special_points if p.type == "branch_point"]
    # tongue boundary at this Omega: (nu^2 - w^2)^2 = p^2 - c^2
    nu = math.pi * f
    p_bp = math.sqrt((nu * nu - W * W) ** 2 + (2 * zeta * W * nu) ** 2)
    assert bp[0].parameter == pytest.approx(2 * p_bp, rel=5e-3)  # 1-harmonic form


@pytest.mark.parametrize("parameter,lam,amp", [("excitation.lateral_frequency", 1.03, 0.05),
                                                ("excitation.axial_frequency", 2.01, 2.37)])
def test_hill_multipliers_agree_with_shooting_monodromy(parameter, lam, amp):
    rom = oscillator(0.01)
    pb = make_problem(rom, parameter, amplitude_m_s2=amp)
    hb = make_system(pb, HarmonicBalance(9), 50.0)
    sh = make_system(pb, Shooting(rtol=1e-11), 50.0)
    if parameter.startswith("excitation.lateral"):
        branches = [continue_branch(rom, HarmonicBalance(9), parameter, (0.9, 1.2),
                                    amplitude_m_s2=amp)]
    else:  # the stable branch from the lower tongue boundary, the unstable from the upper
        branches = continuation_diagram(rom, HarmonicBalance(9), parameter, (1.95, 2.05),
                                        amplitude_m_s2=amp).branches[1:]
    picks = [(b, i) for b in branches for i in np.linspace(1, len(b) - 1, 6 // len(branches)
                                                           ).astype(int)]
    n_unstable = 0
    for b, i in picks:
        lam_i = b.parameter[i]
        Qc = b.coefficients[i]
        x = hb.pack(Qc)
        mu_h = hb.multipliers(x, lam_i)
        w = pb.at(lam_i)[1].base_omega
        E, E1 = hb.E, hb.E1
        y0 = np.concatenate([E[0] @ Qc, w * (E1[0] @ Qc)])
        xs, _ = Continuation(sh, 0.5, 3.0, 1.0).newton_fixed(sh.pack(y0), lam_i)
        mu_s = sh.multipliers(xs, lam_i)
        assert np.allclose(sh.coefficients(xs), y0, rtol=1e-6, atol=1e-9)
        assert np.allclose(np.sort(np.abs(mu_h)), np.sort(np.abs(mu_s)), rtol=1e-4, atol=1e-6)
        n_unstable += np.abs(mu_s).max() > 1
    assert 0 < n_unstable < len(picks)  # both stable and unstable orbits were compared


def test_exact_jacobian_matches_finite_differences_with_inertia_terms():
    rng = np.random.default_rng(1)
    N = 2
    E = rng.normal(size=(N,) * 4)
    E = E + E.transpose(1, 0, 2, 3)
    E = E + E.transpose(0, 1, 3, 2)
    E = E + E.transpose(2, 3, 0, 1)
    rom = ReducedOrderModel(mass=np.eye(N), damping=np.diag([0.3, 0.8]),
                            stiffness=np.diag([40.0, 400.0]), parametric=rng.normal(size=(N, N)),
                            forcing=np.array([1.0, -0.5]), cubic=rng.normal(size=(N,) * 4) * 50,
                            inertia=0.1 * E, tip_shape=np.array([1.0, 0.7]), length=1.0)
    for parameter in ("excitation.axial_frequency", "excitation.lateral_amplitude"):
        pb = make_problem(rom, parameter, amplitude_m_s2=3.0, frequency_hz=1.7)
        sy = make_system(pb, HarmonicBalance(4), 50.0)
        x = rng.normal(size=sy.n) * 0.5
        lam = 1.7 if parameter.endswith("frequency") else 3.0
        F, Jx, Jl = sy.evaluate(x, lam)
        h = 1e-6
        Jfd = np.column_stack([(sy.evaluate(x + h * e, lam, False)[0]
                                - sy.evaluate(x - h * e, lam, False)[0]) / (2 * h)
                               for e in np.eye(sy.n)])
        Jlfd = (sy.evaluate(x, lam + h, False)[0] - sy.evaluate(x, lam - h, False)[0]) / (2 * h)
        assert np.allclose(Jx, Jfd, rtol=1e-6, atol=1e-7 * np.abs(Jx).max())
        assert np.allclose(Jl, Jlfd, rtol=1e-6, atol=1e-7 * np.abs(Jl).max())


def test_results_export_and_input_errors():
    rom = oscillator(0.01)
    b = continue_branch(rom, HarmonicBalance(3), "excitation.lateral_frequency", (0.9, 1.0),
                        amplitude_m_s2=0.05)
    ds = b.to_xarray()
    assert ds.sizes["point"] == len(b) and set(b.to_json_dict()) >= {"parameter",
                                                                     "tip_amplitude_mm",
                                                                     "stable"}
    assert b.coefficients.shape == (len(b), 7, 1)
    with pytest.raises(FcrmInputError, match="^range: "):
        continue_branch(rom, HarmonicBalance(3), "excitation.lateral_frequency", (1.0, 0.9),
                        amplitude_m_s2=0.05)
    with pytest.raises(FcrmInputError, match="^range: "):
        continue_branch(rom, HarmonicBalance(3), "excitation.lateral_frequency",
                        (float("nan"), 0.9), amplitude_m_s2=0.05)
    with pytest.raises(FcrmInputError, match="^parameter: "):
        continue_branch(rom, HarmonicBalance(3), "beam.length", (0.1, 0.2))
    with pytest.raises(FcrmInputError, match="^harmonics: "):
        HarmonicBalance(0)
    with pytest.raises(FcrmInputError, match="amplitude"):
        continue_branch(rom, HarmonicBalance(3), "excitation.lateral_frequency", (0.9, 1.0),
                        amplitude_m_s2=-1.0)
    with pytest.raises(FcrmInputError, match="branch point"):
        continue_branch(rom, HarmonicBalance(3), "excitation.axial_frequency", (1.5, 1.8),
                        amplitude_m_s2=2.0)
