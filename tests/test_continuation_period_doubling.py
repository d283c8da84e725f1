"""Period doubling in continuation, on a system that has one: the forced softening Duffing
oscillator q'' + 2 zeta w q' + w^2 q - w^2 q^3 = -A cos(2 pi f t) (one fcrm mode, lateral
forcing; in tau = w t it is x'' + 0.1 x' + x - x^3 = 0.1 cos(f tau), f in units of the
natural frequency 1 Hz).

The system is symmetric under (q, t) -> (-q, t + T/2), and symmetric orbits cannot
period-double (Swift & Wiesenfeld 1984). Sweeping f down, the resonant symmetric orbit loses
symmetry at a branch point (a multiplier through +1, f_bp ~ 0.642 Hz); the asymmetric orbit
born there is stable and then period-doubles (a multiplier through -1, f_pd ~ 0.632 Hz)
- the start of the softening-Duffing cascade to escape (Szemplinska-Stupnicka 1988).

Independent reference (scipy only): DOP853 at rtol 1e-11 with the 2 x 2 variational
equations; symmetric orbits as fixed points of the half-period map y -> -phi_{T/2}(y), whose
eigenvalue -1 marks the symmetry breaking (brentq on det(I - Phi_{T/2})); the asymmetric
orbit by settling a perturbed symmetric orbit, then Newton on the full period map, and
brentq on det(I + Phi_T) (a multiplier at -1).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from fcrm.continuation import HarmonicBalance, Shooting, continue_branch
from fcrm.errors import FcrmInputError
from fcrm.rom_types import ReducedOrderModel

W, ZETA, F = 2 * math.pi, 0.05, 0.1  # rad/s, -, forcing / (w^2 x_escape)
A = F * W * W  # lateral base acceleration [m/s^2]; escape amplitude 1 m
F_SYM, F_ASYM = 0.66, 0.64  # Hz: start of the symmetric / of the asymmetric branch
RT = dict(method="DOP853", rtol=1e-11, atol=1e-13)
PARAM = "excitation.lateral_frequency"


def duffing() -> ReducedOrderModel:
    one = lambda v: np.array([[v]])  # noqa: E731
    return ReducedOrderModel(mass=one(1.0), damping=one(2 * ZETA * W), stiffness=one(W * W),
                             parametric=one(0.0), forcing=np.array([1.0]),
                             cubic=np.full((1,) * 4, -W * W), inertia=np.zeros((1,) * 4),
                             tip_shape=np.array([1.0]), length=10.0)


def _rhs(t, y, f):
    # state and 2 x 2 variational equations, scalar arithmetic (the reference's hot loop)
    q, v = y[0], y[1]
    a = -2 * ZETA * W * v - W * W * q + W * W * q**3 - A * math.cos(2 * math.pi * f * t)
    if len(y) == 2:
        return [v, a]
    j, c = W * W * (3 * q * q - 1), -2 * ZETA * W
    return [v, a, y[4], y[5], j * y[2] + c * y[4], j * y[3] + c * y[5]]


def _flow(y0, f, frac, rtol=1e-11):
    s = solve_ivp(_rhs, (0.0, frac / f), np.concatenate([y0, np.eye(2).ravel()]), args=(f,),
                  method="DOP853", rtol=rtol, atol=1e-2 * rtol)
    return s.y[:2, -1], s.y[2:, -1].reshape(2, 2)


def _orbit(y0, f, half, rtol=1e-11):
    """Fixed point of the period map (half: of y -> -phi_{T/2}(y), a symmetric orbit) and
    the map's Jacobian there."""
    for _ in range(40):
        yT, P = _flow(y0, f, 0.5 if half else 1.0, rtol)
        if half:
            yT, P = -yT, -P
        dy = np.linalg.solve(P - np.eye(2), y0 - yT)
        y0 = y0 + dy
        if np.abs(dy).max() < 10 * rtol * (1 + np.abs(y0).max()):
            return y0, P
    raise AssertionError(f"scipy Newton failed at f = {f}")


@pytest.fixture(scope="module")
def ref():
    y = np.zeros(2)
    for f in np.arange(1.3, F_SYM - 1e-9, -0.08):  # the unique orbit far above resonance
        y = _orbit(y, f, True, 1e-8)[0]  # a walk to Newton guesses: loose tolerance
    state = [y]

    def g_bp(f):  # the half map's eigenvalue -1 <=> a multiplier +1 breaking the symmetry
        state[0], P = _orbit(state[0], f, True)
        return np.linalg.det(np.eye(2) + P)

    assert g_bp(F_SYM) * g_bp(F_ASYM) < 0
    f_bp = brentq(g_bp, F_SYM, F_ASYM, xtol=1e-10)
    y_sym = _orbit(y, F_SYM, True)[0]
    y_bp = _orbit(y, F_ASYM, True)[0]  # symmetric, unstable, just below the BP
    # settle the perturbed symmetric orbit (loose tolerance: only a Newton guess)
    s = solve_ivp(_rhs, (0.0, 60 / F_ASYM), y_bp + [0.01, 0.0], args=(F_ASYM,),
                  method="DOP853", rtol=1e-8, atol=1e-10)
    y_asym, P = _orbit(s.y[:, -1], F_ASYM, False)
    mu_asym = np.linalg.eigvals(P)
    state = [y_asym]

    def g_pd(f):
        state[0], P = _orbit(state[0], f, False)
        return np.linalg.det(np.eye(2) + P)

    fs = np.arange(F_ASYM, 0.626, -0.002)
    gs = [g_pd(v) for v in fs]
    i = next(k for k in range(len(gs) - 1) if gs[k] * gs[k + 1] < 0)
    g_pd(fs[i])
    f_pd = brentq(g_pd, fs[i], fs[i + 1], xtol=1e-10)
    return dict(y_sym=y_sym, y_bp=y_bp, y_asym=y_asym, mu_asym=mu_asym, f_bp=f_bp, f_pd=f_pd,
                mirror=-_flow(y_asym, F_ASYM, 0.5)[0])


def test_reference_orbit_is_asymmetric_and_stable(ref):
    # the mirror image -q(t + T/2) starts elsewhere: a genuinely asymmetric orbit
    assert np.abs(ref["mirror"] - ref["y_asym"]).max() > 0.1 * np.abs(ref["y_asym"]).max()
    assert np.abs(ref["mu_asym"]).max() < 1.0  # stable where the branch starts
    assert ref["f_pd"] < ref["f_bp"]  # born at the branch point, period-doubles below it


@pytest.mark.heavy
def test_period_doubling_on_the_asymmetric_branch(ref):
    """Start from the perturbed (unstable) symmetric orbit, let fcrm settle onto the
    asymmetric orbit (settle_periods), continue down in f: one period doubling, at the
    scipy f_pd (measured 7e-10 relative; 1e-5 is ~1000 x finer than a 1 % error), with a
    multiplier -1 (measured 3.5e-8)."""
    b = continue_branch(duffing(), Shooting(), PARAM, (0.625, F_ASYM), amplitude_m_s2=A,
                        start=ref["y_bp"] + [0.01, 0.0], start_parameter=F_ASYM,
                        settle_periods=150, direction=-1)
    y0 = b.coefficients[0]
    # fcrm's settled orbit is scipy's asymmetric orbit or its mirror image (measured 1e-9)
    err = min(np.abs(y0 - ref["y_asym"]).max(), np.abs(y0 - ref["mirror"]).max())
    assert err < 1e-6 * np.abs(ref["y_asym"]).max()
    assert b.stable[0] and not b.stable[-1]
    assert [p.type for p in b.special_points] == ["period_doubling"]
    p = b.special_points[0]
    assert abs(p.parameter - ref["f_pd"]) < 1e-5 * ref["f_pd"]
    assert abs(p.multiplier - (-1.0)) < 1e-6


def _hb_coefficients(y0, f, H):
    """[a0, a1, b1, ..., aH, bH] of scipy's orbit from y0 (DFT of 4H+4 samples)."""
    n = 4 * H + 4
    s = solve_ivp(_rhs, (0.0, 1 / f), y0, args=(f,), t_eval=np.arange(n) / (n * f), **RT)
    c = np.fft.rfft(s.y[0]) / n
    out = np.empty((2 * H + 1, 1))
    out[0, 0], out[1::2, 0], out[2::2, 0] = c[0].real, 2 * c[1:H + 1].real, -2 * c[1:H + 1].imag
    return out


def test_period_doubling_with_harmonic_balance(ref):
    """HB with all harmonics and the constant term holds the asymmetric orbit; Hill's method
    must keep both real negative multipliers (before the fix in stability.py the two
    members +-w/2 of one family were both taken and the period doubling was missed).
    H = 12: f_pd to 1e-10 relative, multiplier -1 to 4e-8 (measured; H = 16 and 20 agree)."""
    H = 12
    b = continue_branch(duffing(), HarmonicBalance(H), PARAM, (0.625, F_ASYM),
                        amplitude_m_s2=A, start=_hb_coefficients(ref["y_asym"], F_ASYM, H),
                        start_parameter=F_ASYM, direction=-1)
    assert [p.type for p in b.special_points] == ["period_doubling"]
    p = b.special_points[0]
    assert abs(p.parameter - ref["f_pd"]) < 1e-5 * ref["f_pd"]
    assert abs(p.multiplier - (-1.0)) < 1e-6
    # Liouville: the two multipliers multiply to exp(-2 zeta w T) on every orbit
    np.testing.assert_allclose(np.prod(b.multipliers, axis=1).real,
                               np.exp(-2 * ZETA * W * b.period_s), rtol=1e-6)


def test_symmetric_branch_has_a_branch_point_not_a_period_doubling(ref):
    """The symmetric primary branch, continued down from scipy's orbit at 0.66 Hz through
    the symmetry breaking: a branch point at the scipy +1 crossing (measured 6.8e-8
    relative, multiplier 1 - 1.6e-5; located by the bordered determinant's sign change, whose
    Newton fails at the singular point itself, so the accuracy varies with the steps: 2.8e-5
    when continued from 1.3 Hz) with a real multiplier near +1, and no period doubling
    although the branch is unstable below."""
    b = continue_branch(duffing(), Shooting(), PARAM, (0.636, F_SYM), amplitude_m_s2=A,
                        start=ref["y_sym"], start_parameter=F_SYM, direction=-1)
    assert [p.type for p in b.special_points] == ["branch_point"]
    p = b.special_points[0]
    assert abs(p.parameter - ref["f_bp"]) < 1e-5 * ref["f_bp"]
    assert abs(p.multiplier.imag) < 1e-9 and abs(p.multiplier - 1) < 1e-3
    assert b.stable[0] and not b.stable[-1]


@pytest.mark.parametrize("kwargs, match", [
    (dict(start=[0.1, 0.2, 0.3]), r"start: must be the state \(q, q'\) of shape \(2,\)"),
    (dict(start=[0.1, np.nan]), "start: must be finite"),
    (dict(start=["a", 1]), "start: must be an array of numbers"),
    (dict(start=[0.1, 0.0], settle_periods=-1), "settle_periods: must be an integer >= 0"),
    (dict(settle_periods=5), "settle_periods: needs a start state"),
    (dict(start=[5.0, 0.0], settle_periods=20), "start: the response diverged"),
])
def test_start_is_validated(kwargs, match):
    with pytest.raises(FcrmInputError, match=match):
        continue_branch(duffing(), Shooting(), PARAM, (0.625, F_ASYM), amplitude_m_s2=A,
                        start_parameter=F_ASYM, **kwargs)


def test_start_is_validated_for_harmonic_balance():
    kw = dict(amplitude_m_s2=A, start_parameter=F_ASYM)
    with pytest.raises(FcrmInputError, match=r"start: must be the harmonic coefficients .* "
                                             r"of shape \(7, 1\)"):
        continue_branch(duffing(), HarmonicBalance(3), PARAM, (0.625, F_ASYM),
                        start=np.zeros(2), **kw)
    with pytest.raises(FcrmInputError, match="settle_periods: needs method=Shooting"):
        continue_branch(duffing(), HarmonicBalance(3), PARAM, (0.625, F_ASYM),
                        start=np.zeros((7, 1)), settle_periods=3, **kw)


@pytest.mark.parametrize("jump", [True, False], ids=["jump", "crossing"])
def test_a_located_neimark_sacker_point_has_a_multiplier_on_the_circle(monkeypatch, jump):
    """The locator only sees the count of unstable multipliers change. If the Hill
    representatives jump (|mu| 0.08 -> 1.5 with nothing on the circle, as seen on a very
    strongly nonlinear HB orbit), the change is rejected and recorded in the branch meta;
    a genuine crossing |mu| = exp(lam - lam*) is still reported, at lam*, with |mu| = 1."""
    from fcrm.continuation.hb import HBSystem

    lam_star = 0.35

    def fake(self, x, lam):
        r = (0.08 if lam < lam_star else 1.5) if jump else math.exp(40 * (lam - lam_star))
        return np.array([r * np.exp(1j), r * np.exp(-1j)])

    monkeypatch.setattr(HBSystem, "multipliers", fake)
    b = continue_branch(duffing(), HarmonicBalance(1), PARAM, (0.3, 0.4), amplitude_m_s2=A)
    if jump:
        assert b.special_points == ()
        (rej,) = b.meta["rejected_crossings"]
        assert rej["type"] == "neimark_sacker" and abs(rej["multiplier_abs"] - 1) > 0.4
        assert abs(rej["parameter"] - lam_star) < 1e-6
    else:
        (p,) = b.special_points
        assert p.type == "neimark_sacker" and abs(p.parameter - lam_star) < 1e-6
        assert abs(abs(p.multiplier) - 1) < 1e-4 and "rejected_crossings" not in b.meta
