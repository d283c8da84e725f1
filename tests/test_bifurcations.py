"""Bifurcation detection and steady-state classification on systems where the answer is
known independently of fcrm:

- two coupled oscillators under parametric excitation at the summed combination resonance
  f1 + f2: the trivial solution loses stability through a complex pair of multipliers (a
  Neimark-Sacker / torus bifurcation). The tongue edges are located independently by a
  scipy DOP853 monodromy (4 x 4 variational equations) and brentq on max|mu| = 1; with
  cubic stiffness the response inside the tongue is quasi-periodic (nu1 + nu2 = Omega, nu1
  free), which a scipy time integration confirms;
- a forced softening Duffing oscillator (one mode): its two multipliers multiply to
  exp(-2 zeta w T) < 1 (Liouville), so a complex pair lies inside the unit circle and a
  Neimark-Sacker point is impossible: a fold must be reported as a fold only.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from fcrm.continuation import HarmonicBalance, PalcOptions, Shooting, continuation_diagram
from fcrm.rom_types import ReducedOrderModel
from fcrm.simulate import steady_state

F1, F2, ZETA, A0 = 1.0, 2.3, 0.01, 6.0  # Hz, Hz, -, m/s^2 (threshold ~ 4 sqrt(z1 z2) w1 w2)
W = 2 * np.pi * np.array([F1, F2])
FC = F1 + F2


def coupled(alpha: float = 2e4) -> ReducedOrderModel:
    """q'' + 2 zeta w q' + w^2 q - Rx'' G q + alpha q^3 = 0 with G = [[0, 1], [1, 0]]: only the
    combination resonance f1 + f2 (no principal tongue of either mode near it)."""
    k3 = np.zeros((2,) * 4)
    k3[0, 0, 0, 0] = k3[1, 1, 1, 1] = alpha
    return ReducedOrderModel(
        mass=np.eye(2), damping=np.diag(2 * ZETA * W), stiffness=np.diag(W**2),
        parametric=np.array([[0.0, 1.0], [1.0, 0.0]]), forcing=np.zeros(2), cubic=k3,
        inertia=np.zeros((2,) * 4), tip_shape=np.array([1.0, 1.0]), length=1.0)


def monodromy(f: float) -> np.ndarray:
    """Linearised (q = 0) monodromy over one excitation period 1/f, scipy DOP853."""
    G = np.array([[0.0, 1.0], [1.0, 0.0]])

    def rhs(t, y):
        Y = y.reshape(4, 4)
        q, v = Y[:2], Y[2:]
        a = -(2 * ZETA * W[:, None] * v + W[:, None] ** 2 * q
              - A0 * math.cos(2 * math.pi * f * t) * (G @ q))
        return np.vstack([v, a]).ravel()

    s = solve_ivp(rhs, (0.0, 1.0 / f), np.eye(4).ravel(), method="DOP853", rtol=1e-12,
                  atol=1e-14)
    return s.y[:, -1].reshape(4, 4)


@pytest.fixture(scope="module")
def tongue():
    """The tongue edges [Hz] from the scipy monodromy, and the multipliers there."""
    def g(f):
        return np.abs(np.linalg.eigvals(monodromy(f))).max() - 1.0

    assert g(FC) > 0 and g(FC - 0.1) < 0 and g(FC + 0.1) < 0
    edges = [brentq(g, FC - 0.1, FC, xtol=1e-11), brentq(g, FC, FC + 0.1, xtol=1e-11)]
    mus = [np.linalg.eigvals(monodromy(f)) for f in edges]
    return edges, mus


@pytest.mark.parametrize("method", [HarmonicBalance(harmonics=5), Shooting()],
                         ids=["hb", "shooting"])
def test_neimark_sacker_at_the_combination_tongue_edges(tongue, method):
    edges, mus = tongue
    width = edges[1] - edges[0]
    res = continuation_diagram(coupled(), method, "excitation.axial_frequency",
                               (FC - 0.1, FC + 0.1), amplitude_m_s2=A0, n_scan=41)
    sp = res.special_points
    assert [p.type for p in sp] == ["neimark_sacker", "neimark_sacker"]
    for p, f_ref, mu_ref in zip(sp, edges, mus, strict=True):
        # measured 1e-8 of the width; a 1 % error in the frequency is 40x the width
        assert abs(p.parameter - f_ref) < 1e-4 * width
        # fcrm's multiplier is over the response period 2/f = two excitation periods
        crit = mu_ref[np.argmax(np.abs(mu_ref))] ** 2
        assert abs(abs(p.multiplier) - 1) < 1e-6
        assert abs(np.angle(p.multiplier)) == pytest.approx(abs(np.angle(crit)), abs=1e-5)
        assert 0.05 * np.pi < abs(np.angle(p.multiplier)) < 0.95 * np.pi  # truly complex
    tb = res.branches[0]
    inside = (tb.parameter > edges[0]) & (tb.parameter < edges[1])
    assert not tb.stable[inside].any() and tb.stable[~inside].all()


def _response(alpha: float, periods: int, per_period: int = 20) -> np.ndarray:
    """(q1, q2, q1', q2') of the nonlinear response at per_period samples per excitation
    period (every per_period-th row a Poincare point), scipy DOP853."""
    def rhs(t, y):
        q, v = y[:2], y[2:]
        a = -(2 * ZETA * W * v + W**2 * q - A0 * math.cos(2 * math.pi * FC * t) * q[::-1]
              + alpha * q**3)
        return np.concatenate([v, a])

    T = 1.0 / FC
    s = solve_ivp(rhs, (0.0, periods * T), [1e-4, 1e-4, 0.0, 0.0], method="DOP853",
                  rtol=1e-8, atol=1e-11, t_eval=np.arange(periods * per_period + 1)
                  * (T / per_period))
    return s.y.T


@pytest.mark.heavy
def test_quasi_periodic_and_not_converged_classification():
    """Inside the combination tongue the cubic model settles on a torus: steady_state says
    quasi-periodic (bounded, not converged, amplitude given); with too few periods it says
    still transient. scipy's Poincare points confirm both: no repetition within 8 periods
    on a stationary envelope (periods 500-900), and growth still under way after 60."""
    rom = coupled()
    q0 = np.array([1e-4, 1e-4])  # 0.5 % of the torus: ~300 periods of growth first
    st = steady_state(rom, FC, A0, q0=q0, method="rk4", samples_per_period=40,
                      max_periods=3000)
    assert st.bounded and not st.converged and st.quasi_periodic and not st.period_doubling
    assert st.period_s is None and st.period_multiple == 0
    assert "quasi-periodic" in st.warning
    short = steady_state(rom, FC, A0, q0=q0, method="rk4", samples_per_period=40,
                         max_periods=60)
    assert short.bounded and not short.converged and not short.quasi_periodic
    assert "still transient" in short.warning
    # a sweep stores both with status NOT_CONVERGED (value kept, message the reason)
    from fcrm.sweep import NOT_CONVERGED
    from fcrm.sweep.quantities import Flagged, steady_value

    for res, why in ((st, "quasi-periodic"), (short, "still transient")):
        v = steady_value(res)
        assert isinstance(v, Flagged) and v.code == NOT_CONVERGED and why in v.message
        assert v.value == res.tip_amplitude_mm
    Y = _response(2e4, 900)
    P = Y[::20]
    tip = P[:, 0] + P[:, 1]
    dense_tip = Y[500 * 20:, 0] + Y[500 * 20:, 1]
    late = P[500:]
    scale = np.abs(late[:, :2]).max()
    for m in range(1, 9):  # not periodic with any period up to 8 T
        assert np.abs(late[m:, :2] - late[:-m, :2]).max() > 1e-2 * scale, m
    env = [np.abs(tip[k:k + 200]).max() for k in (500, 700)]
    assert env[1] == pytest.approx(env[0], rel=1e-2)  # stationary envelope (measured 2e-4)
    assert np.abs(tip[40:61]).max() < 0.8 * env[1]  # at 60 periods: still growing
    # the two integrators see the same torus: peak tip deflection within 0.5 % (measured
    # 3e-4; scipy samples 20 points a period, so its peak is a little low)
    assert 1e3 * 0.5 * (dense_tip.max() - dense_tip.min()) == pytest.approx(
        st.tip_amplitude_mm, rel=5e-3)


def test_fold_of_a_one_mode_oscillator_is_not_a_neimark_sacker_point():
    """Forced softening Duffing, zeta = 0.02: one fold on the resonant branch, no NS/PD (a
    complex pair has |mu| = exp(-zeta w T) < 1). Before the fix the stable side's complex
    pair labelled every fold a Neimark-Sacker point too."""
    w = 2 * math.pi
    one = lambda v: np.array([[v]])  # noqa: E731
    rom = ReducedOrderModel(mass=one(1.0), damping=one(2 * 0.02 * w), stiffness=one(w * w),
                            parametric=one(0.0), forcing=np.array([1.0]),
                            cubic=np.full((1,) * 4, -w * w), inertia=np.zeros((1,) * 4),
                            tip_shape=np.array([1.0]), length=10.0)
    res = continuation_diagram(rom, HarmonicBalance(harmonics=9), "excitation.lateral_frequency",
                               (0.5, 1.1), amplitude_m_s2=0.12 * w * w, max_tip_mm=1200.0,
                               options=PalcOptions(ds_max=0.05))
    assert [p.type for p in res.special_points] == ["fold"]
    b = res.branches[0]
    dets = np.prod(b.multipliers, axis=1)  # Liouville: exp(-2 zeta w T) along the branch
    np.testing.assert_allclose(dets.real, np.exp(-2 * 0.02 * w * b.period_s), rtol=1e-6)
