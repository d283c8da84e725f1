"""Harmonic balance with the alternating frequency-time (AFT) scheme.

Ansatz per mode: q(tau) = a_0 + sum_k (a_k cos k tau + b_k sin k tau), tau = w_b t, with the
base frequency w_b = Omega/2 under axial excitation (so the harmonics k w_b include the
half-harmonics Omega/2, 3 Omega/2 of parametric resonance) and w_b = Omega under lateral
excitation. q, q', q'' are sampled at `time_points` equispaced phases, the residual is evaluated
in time and projected back (Galerkin). With time_points >= 4H + 1 the projection of the cubic
terms is exact (no aliasing). The Jacobian is exact: the pointwise derivatives dr/dq, dr/dq',
dr/dq'' in time, transformed with the same DFT matrices.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from fcrm.continuation.model import (
    Problem,
    excitation_amplitude_derivative,
    excitation_signals,
    half_peak_to_peak,
    residual,
    residual_jacobians,
    tip_scale,
)
from fcrm.errors import FcrmInputError, as_written


@dataclass(frozen=True)
class HarmonicBalance:
    """Harmonic balance method for `fcrm.continuation`.

    Parameters
    ----------
    harmonics : int
        Harmonics H of the base frequency, H >= 1.
    time_points : int, optional
        AFT time samples per period (default 4H + 4; >= 4H + 1 keeps the cubic terms
        exact).

    Examples
    --------
    >>> from fcrm.continuation import HarmonicBalance
    >>> method = HarmonicBalance(harmonics=3)
    """

    harmonics: int = 5
    time_points: int | None = None

    def __post_init__(self) -> None:
        h = self.harmonics
        if not isinstance(h, int | np.integer) or isinstance(h, bool) or not 1 <= h <= 200:
            raise FcrmInputError(f"harmonics: must be an integer in 1..200 (got {as_written(h)})")
        if self.time_points is not None and not (isinstance(self.time_points, int | np.integer)
                                                 and self.time_points >= 2 * h + 1):
            raise FcrmInputError(f"time_points: must be an integer >= 2H+1 = {2 * h + 1} "
                                 f"(got {as_written(self.time_points)})")

    @property
    def samples(self) -> int:
        """AFT time samples per period.

        Returns
        -------
        int
            `time_points`, or 4H + 4 when not given.

        Examples
        --------
        >>> from fcrm.continuation import HarmonicBalance
        >>> HarmonicBalance(harmonics=3).samples, HarmonicBalance(3, time_points=13).samples
        (16, 13)
        """
        return int(self.time_points) if self.time_points is not None else 4 * self.harmonics + 4


@lru_cache(maxsize=32)
def basis(harmonics: int, samples: int) -> tuple[np.ndarray, ...]:
    """(tau, E, P, D): phases (T,), synthesis E (T, 2H+1), projection P (2H+1, T) with
    P E = I, and d/dtau in coefficient space D (2H+1, 2H+1)."""
    h = harmonics
    tau = 2 * np.pi * np.arange(samples) / samples
    k = np.arange(1, h + 1)
    E = np.empty((samples, 2 * h + 1))
    E[:, 0] = 1.0
    E[:, 1::2] = np.cos(np.outer(tau, k))
    E[:, 2::2] = np.sin(np.outer(tau, k))
    P = E.T * (2.0 / samples)
    P[0] *= 0.5
    D = np.zeros((2 * h + 1, 2 * h + 1))
    for j in range(1, h + 1):
        # d/dtau (a cos j tau + b sin j tau) = j b cos j tau - j a sin j tau
        D[2 * j - 1, 2 * j] = j
        D[2 * j, 2 * j - 1] = -j
    for a in (tau, E, P, D):
        a.setflags(write=False)
    return tau, E, P, D


class HBSystem:
    """Discretised periodic problem F(x, lam) = 0 for the continuation. x holds the harmonic
    coefficients, mode-major, in units of mm of tip deflection / a_ref_mm (well scaled)."""

    def __init__(self, problem: Problem, method: HarmonicBalance, a_ref_mm: float) -> None:
        self.problem, self.method = problem, method
        self.H, self.K = method.harmonics, 2 * method.harmonics + 1
        self.N = problem.rom.modes
        self.n = self.N * self.K
        self.tau, self.E, self.P, self.D = basis(self.H, method.samples)
        self.E1, self.E2 = self.E @ self.D, self.E @ self.D @ self.D
        sx = tip_scale(problem.rom) / a_ref_mm
        kd = np.abs(np.diag(problem.rom.stiffness)) + 1e-300
        self.sx = np.repeat(sx, self.K)
        self.sr = np.repeat(sx / kd, self.K)
        fine = np.linspace(0, 2 * np.pi, max(512, 16 * self.H), endpoint=False)
        Ef = np.empty((fine.size, self.K))
        Ef[:, 0] = 1.0
        kk = np.arange(1, self.H + 1)
        Ef[:, 1::2], Ef[:, 2::2] = np.cos(np.outer(fine, kk)), np.sin(np.outer(fine, kk))
        self.E_fine = Ef

    # -- layout ---------------------------------------------------------------------------
    def coefficients(self, x: np.ndarray) -> np.ndarray:
        """Harmonic coefficients (2H+1, N) [m kg^0.5]: [a0, a1, b1, ..., aH, bH] per mode."""
        return (np.asarray(x) / self.sx).reshape(self.N, self.K).T

    def pack(self, coeffs: np.ndarray) -> np.ndarray:
        return np.asarray(coeffs).T.ravel() * self.sx

    def _signals(self, Qc: np.ndarray, w: float):
        return self.E @ Qc, w * (self.E1 @ Qc), w * w * (self.E2 @ Qc)

    # -- residual and exact Jacobian ------------------------------------------------------
    def evaluate(self, x: np.ndarray, lam: float, jac: bool = True):
        """(F, dF/dx, dF/dlam) in scaled units; lam physical (Hz, m/s^2 or kg)."""
        pb = self.problem
        rom, exc = pb.at(lam)
        Qc = self.coefficients(x)
        w = exc.base_omega
        q, v, a = self._signals(Qc, w)
        ax, ay = excitation_signals(exc, self.tau)
        r = residual(rom, q, v, a, ax, ay)
        F = (self.P @ r).T.ravel() * self.sr
        if not jac:
            return F, None, None
        jq, jv, ja = residual_jacobians(rom, q, v, a, ax)
        P, E = self.P, self.E
        # dR[k, m] / dQ[j, n] = P_kt (jq_tmn E_tj + w jv_tmn E1_tj + w^2 ja_tmn E2_tj)
        J4 = (np.einsum("kt,tmn,tj->mknj", P, jq, E, optimize=True)
              + w * np.einsum("kt,tmn,tj->mknj", P, jv, self.E1, optimize=True)
              + w * w * np.einsum("kt,tmn,tj->mknj", P, ja, self.E2, optimize=True))
        Jx = J4.reshape(self.n, self.n) * self.sr[:, None] / self.sx[None, :]
        Jl = self._dparam(x, lam, rom, exc, Qc, q, v, a, jv, ja) * self.sr
        return F, Jx, Jl

    def _dparam(self, x, lam, rom, exc, Qc, q, v, a, jv, ja) -> np.ndarray:
        p = self.problem.parameter
        if p.endswith("_frequency"):
            w = exc.base_omega
            dw = w / exc.frequency_hz  # d w_b / d f
            # v = w E1 Q, a = w^2 E2 Q: dr/dw = jv (v / w) + ja (2 a / w)
            dr = np.einsum("tmn,tn->tm", jv, v / w) + np.einsum("tmn,tn->tm", ja, 2 * a / w)
            return (self.P @ (dr * dw)).T.ravel()
        if p.endswith("_amplitude"):
            dr = excitation_amplitude_derivative(exc, self.tau, rom, q)
            return (self.P @ dr).T.ravel()
        # payload mass: the model itself changes (new modes); one central difference column
        h = 1e-4 * max(abs(lam), 1e-2)
        fp = self.evaluate(x, lam + h, jac=False)[0]
        fm = self.evaluate(x, max(lam - h, 0.0), jac=False)[0]
        return (fp - fm) / (lam + h - max(lam - h, 0.0)) / self.sr

    # -- derived quantities ---------------------------------------------------------------
    def tip_amplitude_mm(self, x: np.ndarray, lam: float) -> float:
        """Half the peak-to-peak tip deflection over the period [mm]."""
        rom, _ = self.problem.at(lam)
        w = self.E_fine @ self.coefficients(x) @ rom.tip_shape
        return 1e3 * half_peak_to_peak(w)

    def hill_matrices(self, x: np.ndarray, lam: float):
        """Quadratic Hill problem (s^2 A2 + s A1 + A0) p = 0 of the linearised equations
        around the orbit, unscaled; y = exp(s t) p(t)."""
        rom, exc = self.problem.at(lam)
        Qc = self.coefficients(x)
        w = exc.base_omega
        q, v, a = self._signals(Qc, w)
        ax, _ = excitation_signals(exc, self.tau)
        jq, jv, ja = residual_jacobians(rom, q, v, a, ax)
        P, E = self.P, self.E
        ein = np.einsum
        A0 = (ein("kt,tmn,tj->mknj", P, jq, E, optimize=True)
              + w * ein("kt,tmn,tj->mknj", P, jv, self.E1, optimize=True)
              + w * w * ein("kt,tmn,tj->mknj", P, ja, self.E2, optimize=True))
        A1 = (ein("kt,tmn,tj->mknj", P, jv, E, optimize=True)
              + 2 * w * ein("kt,tmn,tj->mknj", P, ja, self.E1, optimize=True))
        A2 = ein("kt,tmn,tj->mknj", P, ja, E, optimize=True)
        n = self.n
        return A0.reshape(n, n), A1.reshape(n, n), A2.reshape(n, n), w

    def multipliers(self, x: np.ndarray, lam: float) -> np.ndarray:
        """Floquet multipliers over the base period by Hill's method (2N,)."""
        from fcrm.continuation.stability import hill_multipliers
        A0, A1, A2, w = self.hill_matrices(x, lam)
        return hill_multipliers(A0, A1, A2, w, self.N, self.K)

    def initial_guess_linear(self, lam: float) -> np.ndarray:
        """The linear forced response (nonlinear terms dropped) as a starting point."""
        x0 = np.zeros(self.n)
        F, J, _ = self.evaluate(x0, lam)
        return np.linalg.solve(J, -F)
