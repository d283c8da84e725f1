"""Shooting: periodic orbits as fixed points of the period map, with the monodromy matrix from
the variational equations integrated alongside (exact Newton Jacobian Phi(T) - I).

The right-hand side, its state Jacobian and a fixed-step classical Runge-Kutta integrator over
one period are compiled with numba. The step is h = c / omega_max with c = (100 rtol)^(1/4)
(at most 0.05, so rtol = 1e-9 gives ~0.018 rad of the fastest mode per step); the tip
deflection is sampled at every step for the amplitude.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from fcrm.continuation.model import Problem, equilibrium_of, half_peak_to_peak, tip_scale
from fcrm.errors import FcrmInputError, as_written
from fcrm.excitation.kernel import harmonic_acceleration
from fcrm.simulate.rhs import _assemble, model_tuple


@dataclass(frozen=True)
class Shooting:
    """Shooting method for `fcrm.continuation`.

    Parameters
    ----------
    rtol : float
        Target relative accuracy of the period map (sets the RK4 step, see the module doc).
    steps : int, optional
        An explicit number of RK4 steps per response period, >= 16.

    Examples
    --------
    >>> from fcrm.continuation import Shooting
    >>> Shooting(steps=400).steps_for(0.2381, 300.0)
    400
    """

    rtol: float = 1e-9
    steps: int | None = None

    def __post_init__(self) -> None:
        v = self.rtol
        if not (isinstance(v, float | int) and math.isfinite(v) and 0 < v < 1e-2):
            raise FcrmInputError(f"rtol: must be in (0, 1e-2) (got {as_written(v)})")
        if self.steps is not None and not (isinstance(self.steps, int) and self.steps >= 16):
            raise FcrmInputError(f"steps: must be an integer >= 16 (got {self.steps!r})")

    def steps_for(self, period_s: float, omega_max: float) -> int:
        """RK4 steps per period.

        Parameters
        ----------
        period_s : float
            Response period [s].
        omega_max : float
            Highest natural angular frequency of the model [rad/s].

        Returns
        -------
        int
            Steps per period.

        Examples
        --------
        Unless `steps` is given the RK4 step is c / omega_max with c = (100 rtol)^(1/4)
        (at most 0.05), and at least 256 steps: at rtol 1e-9, ceil(0.2381 * 300 / 0.017783)
        = 4017 steps.

        >>> from fcrm.continuation import Shooting
        >>> Shooting(rtol=1e-9).steps_for(0.2381, 300.0)
        4017
        """
        if self.steps is not None:
            return int(self.steps)
        c = min(0.05, (100 * self.rtol) ** 0.25)
        return max(256, int(math.ceil(period_s * omega_max / c)))


@numba.njit(cache=True)
def _rhs(t, z, n, harm, mdl, mw, var):
    # the equations of motion are fcrm.simulate.rhs's (assembled M(q) and right-hand side);
    # only the variational equations are this module's
    q, v = z[:n], z[n:2 * n]
    ax, ay = harmonic_acceleration(t, harm)
    _, C, K, G, _, K3, E = mdl[:7]
    _assemble(z, ax, ay, mdl, mw, True)  # the full M(q): solved by LAPACK below
    M = np.ascontiguousarray(mw[:, :n])
    a = np.linalg.solve(M, np.ascontiguousarray(mw[:, n]))
    dz = np.zeros(z.size)
    dz[:n] = v
    dz[n:2 * n] = a
    if var:
        jq = K - ax * G
        jv = C.copy()
        for m in range(n):
            for p in range(n):
                for i in range(n):
                    for k in range(n):
                        jq[m, p] += (K3[m, p, i, k] + K3[m, i, p, k] + K3[m, i, k, p]) * q[i] * q[k]
                        jq[m, p] += E[m, p, i, k] * q[i] * a[k]
                        jq[m, p] += E[m, i, p, k] * q[i] * a[k] + E[m, p, i, k] * v[i] * v[k]
                        jv[m, p] += E[m, i, p, k] * q[i] * v[k] + E[m, i, k, p] * q[i] * v[k]
        bq = np.linalg.solve(M, jq)
        bv = np.linalg.solve(M, jv)
        m2 = 2 * n
        phi = z[m2:].reshape(m2, m2)
        dphi = np.zeros((m2, m2))
        for r in range(n):
            dphi[r] = phi[n + r]
            for c2 in range(m2):
                s = 0.0
                for j in range(n):
                    s -= bq[r, j] * phi[j, c2] + bv[r, j] * phi[n + j, c2]
                dphi[n + r, c2] = s
        dz[m2:] = dphi.ravel()
    return dz


@numba.njit(cache=True)
def _period_map(z0, nsteps, T, n, harm, mdl, var, tip):
    """RK4 over one period; returns (z(T), tip deflection after each step)."""
    h = T / nsteps
    z = z0.copy()
    wt = np.empty(nsteps)
    mw = np.empty((n, n + 1))
    t = 0.0
    for s in range(nsteps):
        k1 = _rhs(t, z, n, harm, mdl, mw, var)
        k2 = _rhs(t + 0.5 * h, z + 0.5 * h * k1, n, harm, mdl, mw, var)
        k3 = _rhs(t + 0.5 * h, z + 0.5 * h * k2, n, harm, mdl, mw, var)
        k4 = _rhs(t + h, z + h * k3, n, harm, mdl, mw, var)
        z = z + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        t += h
        y = 0.0
        for i in range(n):
            y += tip[i] * z[i]
        if not math.isfinite(y) or abs(y) > 1e6:
            z[:] = np.nan  # diverged: reported as NaN, never as a number
            wt[:] = np.nan
            return z, wt
        wt[s] = y
    return z, wt


def excitation_rows(model, exc, omega: float) -> tuple[np.ndarray, np.ndarray]:
    """Harmonic rows of fcrm.excitation's kernel (direction, amplitude [m/s^2], omega
    [rad/s], phase): the excitation A cos(omega t), plus the static load under gravity
    (zero-frequency rows); and the static equilibrium q0 (zeros without gravity)."""
    rows = [[0.0 if exc.direction == "axial" else 1.0, exc.amplitude_m_s2, omega, 0.0]]
    eq = equilibrium_of(model)
    if eq is None:
        return np.array(rows), np.zeros(model.modes)
    rows += [[0.0, eq[0], 0.0, 0.0], [1.0, eq[1], 0.0, 0.0]]
    return np.array(rows), np.asarray(eq[2], float)


class ShootingSystem:
    """F(x, lam) = phi_T(y0) - y0 on the scaled initial state x = S y0."""

    def __init__(self, problem: Problem, method: Shooting, a_ref_mm: float) -> None:
        self.problem, self.method = problem, method
        rom = problem.rom
        self.N = rom.modes
        self.n = 2 * self.N
        sq = tip_scale(rom) / a_ref_mm
        self.S = np.concatenate([sq, sq / rom.natural_frequencies.min()])

    def coefficients(self, x: np.ndarray) -> np.ndarray:
        """Initial state (q(0), q'(0)) [m kg^0.5, m kg^0.5/s] (2N,)."""
        return np.asarray(x) / self.S

    def pack(self, y0: np.ndarray) -> np.ndarray:
        return np.asarray(y0) * self.S

    def integrate(self, y0: np.ndarray, lam: float, var: bool = True):
        """(z(T), tip deflection samples) over one base period from y0 (physical); z holds the
        monodromy after the state if var. Under gravity y0, z(T) and the tip are about the
        static equilibrium; the full equations are integrated (the static load as
        zero-frequency rows of the excitation kernel, as fcrm.simulate does)."""
        rom, exc = self.problem.at(lam)
        ns = self.method.steps_for(exc.period_s, float(rom.natural_frequencies.max()))
        harm, q0 = excitation_rows(rom, exc, float(exc.index) * exc.base_omega)
        y = np.array(y0, float)
        y[: self.N] += q0
        z0 = np.concatenate([y, np.eye(self.n).ravel()]) if var else y
        zT, wt = _period_map(z0, ns, exc.period_s, self.N, harm, self._model(rom), var,
                             rom.tip_shape)
        zT[: self.N] -= q0
        return zT, wt - float(rom.tip_shape @ q0)

    def _model(self, rom) -> tuple:
        # fcrm.simulate.rhs's model tuple, rebuilt only when the continued ROM changes
        if getattr(self, "_mdl_rom", None) is not rom:
            self._mdl_rom, self._mdl = rom, model_tuple(rom)
        return self._mdl

    def evaluate(self, x: np.ndarray, lam: float, jac: bool = True):
        y0 = self.coefficients(x)
        zT = self.integrate(y0, lam, var=jac)[0]
        F = (zT[: self.n] - y0) * self.S
        if not jac:
            return F, None, None
        phi = zT[self.n:].reshape(self.n, self.n)
        Fx = (phi - np.eye(self.n)) * self.S[:, None] / self.S[None, :]
        # one extra column: the period map is smooth in lam, central difference
        h = 1e-6 * max(abs(lam), 1e-3)
        lp, lm = lam + h, max(lam - h, 0.0)
        yp = self.integrate(y0, lp, var=False)[0]
        ym = self.integrate(y0, lm, var=False)[0]
        Fl = (yp - ym) / (lp - lm) * self.S
        return F, Fx, Fl

    def monodromy(self, x: np.ndarray, lam: float) -> np.ndarray:
        """Monodromy matrix over the response period (2N, 2N)."""
        return self.integrate(self.coefficients(x), lam, var=True)[0][self.n:].reshape(
            self.n, self.n)

    def multipliers(self, x: np.ndarray, lam: float) -> np.ndarray:
        from fcrm.continuation.stability import monodromy_multipliers
        return monodromy_multipliers(self.monodromy(x, lam))

    def tip_amplitude_mm(self, x: np.ndarray, lam: float) -> float:
        """Half the peak-to-peak tip deflection over the period [mm]."""
        _, wt = self.integrate(self.coefficients(x), lam, var=False)
        return 1e3 * half_peak_to_peak(wt)

    def initial_guess_linear(self, lam: float) -> np.ndarray:
        """Zero state (Newton on the period map finds the forced orbit)."""
        return np.zeros(self.n)


class ExactShootingSystem(ShootingSystem):
    """Shooting on the geometrically exact model (fcrm.exact.ExactModel).

    Period map: the compiled fixed-step RK4 of the exact equations
    (fcrm.simulate.exact_path.rk4_exact) with the step rule of `Shooting.steps_for`; the tip
    deflection samples are the exact y(L). Monodromy: central finite differences of the
    period map in the scaled state x (step 1e-5 max(1, |x|), i.e. 1e-5 of a_ref = L/20 of tip
    deflection; the fixed-step map is smooth in the initial state, so the error is
    O(step^2) + O(roundoff / step) ~ 1e-10). This costs 4N + 1 period maps per Jacobian.
    A diverging orbit (|theta(L)| > pi or a non-finite state) is reported as NaN.
    """

    def __init__(self, problem: Problem, method: Shooting, a_ref_mm: float) -> None:
        super().__init__(problem, method, a_ref_mm)
        self._models: dict[float, object] = {}

    def model_at(self, lam: float):
        """(ExactModel, Excitation) with the parameter set to lam."""
        pb = self.problem
        if pb.parameter != "payload.mass":
            return pb.at(lam)
        key = round(float(lam), 15)
        if key not in self._models:
            from fcrm.exact.model import build_exact_model

            if len(self._models) > 64:
                self._models.clear()
            cfg = pb.config.with_overrides({"payload.mass": max(float(lam), 0.0)})
            self._models[key] = build_exact_model(cfg, modes=pb.rom.modes)
        return self._models[key], pb.excitation

    def _map(self, model, exc_tuple, y0: np.ndarray, ns: int, T: float, Y: np.ndarray):
        from fcrm.simulate.exact_path import OK, rk4_exact

        st, _ = rk4_exact(model.as_tuple(), exc_tuple, np.ascontiguousarray(y0, float), 0.0,
                          T / ns, ns, math.pi, Y)
        return st == OK

    def integrate(self, y0: np.ndarray, lam: float, var: bool = True):
        """(z(T), exact tip deflection after each step) over one response period from y0;
        z holds the monodromy (finite differences) after the state if var."""
        from fcrm.simulate.exact_path import tips_into

        model, exc = self.model_at(lam)
        T = exc.period_s
        ns = self.method.steps_for(T, float(model.natural_frequencies.max()))
        harm, q0 = excitation_rows(model, exc, 2 * math.pi * exc.frequency_hz)
        et = (harm, np.zeros((0, 5)), np.zeros((0, 5)), np.array([0.0, 0.0, 1.0]))
        n = self.n
        # under gravity the state is about the equilibrium: the full equations at q0 + y
        y0 = np.array(y0, float)
        y0[: self.N] += q0
        Y = np.empty((ns + 1, n))
        nan = (np.full(n + n * n if var else n, np.nan), np.full(ns, np.nan))
        if not self._map(model, et, y0, ns, T, Y):
            return nan
        tips = np.empty((ns, 3))
        tips_into(Y[1:], model.as_tuple(), tips)
        if np.any(q0 != 0.0):
            tips[:, 0] -= model.tip(q0)[0]  # the exact static tip deflection
        zT = Y[-1].copy()
        zT[: self.N] -= q0
        if not var:
            return zT, tips[:, 0]
        x = (y0 - np.concatenate([q0, np.zeros(self.N)])) * self.S
        hx = 1e-5 * max(1.0, float(np.abs(x).max()))
        phi = np.empty((n, n))
        Yp = np.empty_like(Y)
        for j in range(n):
            d = hx / self.S[j]
            e = np.zeros(n)
            e[j] = d
            if not self._map(model, et, y0 + e, ns, T, Yp):
                return nan
            zp = Yp[-1].copy()
            if not self._map(model, et, y0 - e, ns, T, Yp):
                return nan
            phi[:, j] = (zp - Yp[-1]) / (2 * d)
        return np.concatenate([zT, phi.ravel()]), tips[:, 0]
