"""Floquet stability of periodic orbits and the bifurcation tests.

Hill's method: perturbations y = exp(s t) p(t), p periodic with the base frequency w_b, turn the
linearised equations Ja y'' + Jv y' + Jq y = 0 into the quadratic eigenproblem
(s^2 A2 + s A1 + A0) p = 0 on the same harmonic basis as the balance (A0 is the HB Jacobian).
Each Floquet exponent appears 2H+1 times shifted by i k w_b; the representative is the one whose
eigenvector, written in complex exponentials e^{i k tau}, has its signed harmonic centroid
sum k |c_k|^2 / sum |c_k|^2 nearest zero (the symmetry criterion of Lazarus & Thomas 2010 and
Guillot et al. 2020; the unsigned centroid fails when a strongly modulated mode spreads over
+-2 harmonics). The
multipliers over the base period T_b = 2 pi / w_b are exp(s T_b).
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import eig

UNIT_TOL = 1e-8  # |mu| - 1 above which an orbit counts as unstable (Hill: ~1e-12 accurate)


def hill_multipliers(A0: np.ndarray, A1: np.ndarray, A2: np.ndarray, w: float, N: int,
                     K: int) -> np.ndarray:
    """Floquet multipliers (2N,) from the Hill matrices (n = N K), sorted by |mu| descending."""
    n = A0.shape[0]
    B = np.linalg.solve(A2, np.hstack([A0, A1]))
    comp = np.zeros((2 * n, 2 * n))
    comp[:n, n:] = np.eye(n)
    comp[n:, :n] = -B[:, :n]
    comp[n:, n:] = -B[:, n:]
    s, z = eig(comp)
    # eigenvectors in complex exponentials: c_{+k} = (a_k - i b_k)/2, c_{-k} = (a_k + i b_k)/2;
    # the representative of each family has its signed harmonic centroid nearest zero
    p = z[:n].reshape(N, K, 2 * n)
    a, b = p[:, 1::2], p[:, 2::2]
    cp = (np.abs(a - 1j * b) ** 2).sum(0)  # (H, 2n) weight at +k
    cm = (np.abs(a + 1j * b) ** 2).sum(0)  # weight at -k
    c0 = (np.abs(p[:, 0]) ** 2).sum(0)
    k = np.arange(1, K // 2 + 1)[:, None]
    centroid = np.abs((k * (cp - cm)).sum(0)) / (c0 + (cp + cm).sum(0) + 1e-300)
    pick = _distinct_families(s, np.argsort(centroid), w, 2 * N)
    with np.errstate(over="ignore"):  # an exponent past exp's range: |mu| = inf, unbounded
        mu = np.exp(s[pick] * 2 * np.pi / w)
    return mu[np.argsort(-np.abs(mu))]


def _distinct_families(s: np.ndarray, order: np.ndarray, w: float, m: int) -> list[int]:
    """The first m exponents in `order`, skipping copies s + i k w (k != 0) of one taken: a
    real negative multiplier's family has two members at +-i w/2 with the same centroid,
    and both were taken (the multiplier twice, its partner lost, so a period doubling was
    missed). Copies fill up only where too few distinct ones remain (a double multiplier)."""
    def copy(a: complex, b: complex) -> bool:
        k = (a - b).imag / w
        return abs((a - b).real) < 1e-3 * w and round(k) != 0 and abs(k - round(k)) < 1e-3

    out: list[int] = []
    for j in order:
        if len(out) < m and not any(copy(s[j], s[i]) for i in out):
            out.append(int(j))
    for j in order:
        if len(out) < m and int(j) not in out:
            out.append(int(j))
    return out


def monodromy_multipliers(monodromy: np.ndarray) -> np.ndarray:
    """Eigenvalues of the monodromy matrix, sorted by |mu| descending."""
    mu = np.linalg.eigvals(monodromy)
    return mu[np.argsort(-np.abs(mu))]


def is_stable(mu: np.ndarray) -> bool:
    """All multipliers inside the unit circle (to UNIT_TOL)."""
    return bool(np.all(np.abs(mu) < 1 + UNIT_TOL))


def n_unstable(mu: np.ndarray) -> int:
    return int(np.sum(np.abs(mu) > 1 + UNIT_TOL))


def critical_multiplier(mu_a: np.ndarray, mu_b: np.ndarray) -> complex:
    """The multiplier that crossed the unit circle between two neighbouring orbits: on the
    side with more unstable multipliers, the unstable one closest to the circle. (Not the one
    of either set closest to the circle: at a fold of a one-mode oscillator the stable side's
    complex pair, at |mu| = exp(-zeta w T), can be nearer than the real mu > 1 that crossed,
    and the fold was reported as a Neimark-Sacker point.)"""
    side = mu_b if n_unstable(mu_b) > n_unstable(mu_a) else mu_a
    out = side[np.abs(side) > 1 + UNIT_TOL]
    if out.size == 0:  # no unstable multiplier on either side: the nearest to the circle
        both = np.concatenate([mu_a, mu_b])
        return complex(both[np.argmin(np.abs(np.abs(both) - 1))])
    return complex(out[np.argmin(np.abs(out))])


def crossing_type(mu: complex, real_tol: float = 0.02) -> str:
    """'real_plus_one' | 'period_doubling' | 'neimark_sacker' from the crossing multiplier."""
    ang = abs(np.angle(mu))
    if ang < real_tol * np.pi:
        return "real_plus_one"
    if ang > (1 - real_tol) * np.pi:
        return "period_doubling"
    return "neimark_sacker"


def stability_test(mu: np.ndarray) -> float:
    """Smooth test function: log of the largest |mu| (zero at a loss of stability)."""
    return float(np.log(np.abs(mu).max()))
