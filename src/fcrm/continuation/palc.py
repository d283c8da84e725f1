"""Pseudo-arclength continuation (Keller) with step control, for F(x, lam) = 0.

The unknowns u = (x, s) use the system's scaled x and s = (lam - lam_origin) / lam_unit.
Predictor: tangent step. Corrector: Newton on [F(u); tau . (u - u_pred)] = 0 with the exact
bordered Jacobian. Step control: the step grows/shrinks with the Newton count (target
`opt_iter`), is halved on divergence or when the tangent turns by more than `max_turn_deg`.
At the range boundary the last point is solved at the boundary value exactly.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class PalcOptions:
    """Settings of the pseudo-arclength continuation.

    Parameters
    ----------
    ds0 : float
        Initial step in scaled arclength [-].
    ds_min : float
        Smallest step [-].
    ds_max : float
        Largest step [-].
    max_steps : int
        Largest number of steps per branch.
    tol : float
        Newton tolerance (scaled residual and update) [-].
    max_iter : int
        Newton iterations per step at most.
    opt_iter : int
        Newton iterations aimed at (the step grows below, shrinks above).
    max_turn_deg : float
        Largest tangent turn accepted per step [deg].

    Examples
    --------
    >>> from fcrm.continuation import PalcOptions
    >>> options = PalcOptions(ds_max=0.1)
    """

    ds0: float = 0.02
    ds_min: float = 1e-6
    ds_max: float = 0.25
    max_steps: int = 600
    tol: float = 1e-9
    max_iter: int = 12
    opt_iter: int = 4
    max_turn_deg: float = 15.0


@dataclass
class Point:
    """One converged point: scaled x, physical lam, unit tangent tau (n+1), sign of the
    bordered Jacobian's determinant (branch-point test), Newton iterations."""

    x: np.ndarray
    lam: float
    tau: np.ndarray
    det_sign: float
    iters: int
    mu: np.ndarray | None = None


class Continuation:
    """PALC driver around a system with `evaluate(x, lam, jac) -> (F, Fx, Flam)`."""

    def __init__(self, system, lo: float, hi: float, unit: float,
                 options: PalcOptions | None = None) -> None:
        self.sys, self.lo, self.hi, self.unit = system, lo, hi, unit
        self.opt = options or PalcOptions()

    def lam(self, s: float) -> float:
        return self.lo + s * self.unit

    def s(self, lam: float) -> float:
        return (lam - self.lo) / self.unit

    def _bordered(self, x: np.ndarray, lam: float, tau: np.ndarray):
        F, Fx, Fl = self.sys.evaluate(x, lam)
        A = np.empty((Fx.shape[0] + 1, Fx.shape[1] + 1))
        A[:-1, :-1], A[:-1, -1], A[-1] = Fx, Fl * self.unit, tau
        return F, A

    def _newton(self, system, x: np.ndarray, accept) -> tuple[np.ndarray, int] | None:
        """Newton x <- x - J^-1 F from x, system(x) -> (F, J); accept(x, dx, F) says True
        (converged), False (go on) or None (diverged). (x, iterations), or None on failure."""
        for it in range(1, self.opt.max_iter + 1):
            F, J = system(x)
            if not np.all(np.isfinite(F)):
                return None
            try:
                dx = np.linalg.solve(J, -F)
            except np.linalg.LinAlgError:
                return None
            x = x + dx
            ok = accept(x, dx, F)
            if ok is None:
                return None
            if ok:
                return x, it
        return None

    def newton_fixed(self, x: np.ndarray, lam: float) -> tuple[np.ndarray, int] | None:
        """Newton at fixed lam; None if it does not converge."""
        def system(x):
            F, Fx, _ = self.sys.evaluate(x, lam)
            return F, Fx

        def accept(x, dx, F):
            return bool(np.abs(dx).max() < self.opt.tol * (1 + np.abs(x).max())
                        and np.abs(F).max() < 1e-6)

        return self._newton(system, np.array(x, dtype=float), accept)

    def correct(self, u_pred: np.ndarray, tau: np.ndarray) -> tuple[np.ndarray, int] | None:
        """Newton on the extended system from the predictor; None on failure."""
        def system(u):
            F, A = self._bordered(u[:-1], self.lam(u[-1]), tau)
            return np.append(F, tau @ (u - u_pred)), A

        def accept(u, du, G):
            if np.abs(du).max() > 1e3 * (1 + np.abs(u_pred).max()):
                return None  # the corrector runs away from the predictor
            return bool(np.abs(du).max() < self.opt.tol * (1 + np.abs(u).max()))

        return self._newton(system, u_pred.copy(), accept)

    def point(self, u: np.ndarray, tau_ref: np.ndarray, iters: int) -> Point:
        """Converged point with its tangent oriented along tau_ref."""
        x, lam = u[:-1], self.lam(u[-1])
        _, A = self._bordered(x, lam, tau_ref)
        rhs = np.zeros(len(u))
        rhs[-1] = 1.0
        tau = np.linalg.solve(A, rhs)
        tau /= np.linalg.norm(tau)
        if tau @ tau_ref < 0:
            tau = -tau
        A[-1] = tau
        sign = float(np.sign(np.linalg.slogdet(A)[0]))
        return Point(x=x.copy(), lam=lam, tau=tau, det_sign=sign, iters=iters)

    def run(self, x0: np.ndarray, lam0: float, tau0: np.ndarray,
            stop: Callable[[Point], str | None] | None = None,
            on_point: Callable[[Point], None] | None = None,
            first_is_singular: bool = False) -> tuple[list[Point], str]:
        """Continue from the converged (x0, lam0) along tau0 until the range ends, `stop`
        returns a reason, or the step fails. Returns the points and the stop reason."""
        o = self.opt
        u = np.append(x0, self.s(lam0))
        tau0 = tau0 / np.linalg.norm(tau0)
        if first_is_singular:
            p = Point(x=np.array(x0, float), lam=lam0, tau=tau0, det_sign=0.0, iters=0)
        else:
            p = self.point(u, tau0, 0)
        if on_point:
            on_point(p)
        pts, ds, reason = [p], o.ds0, "max_steps"
        smax = self.s(self.hi)
        for _ in range(o.max_steps):
            cur = pts[-1]
            u = np.append(cur.x, self.s(cur.lam))
            res = None
            while ds >= o.ds_min:
                res = self.correct(u + ds * cur.tau, cur.tau)
                if res is not None:
                    new = self.point(res[0], cur.tau, res[1])
                    turn = np.degrees(np.arccos(np.clip(new.tau @ cur.tau, -1, 1)))
                    if turn <= o.max_turn_deg or ds <= 4 * o.ds_min:
                        break
                res = None
                ds *= 0.5
            if res is None:
                reason = "step_failure"
                break
            s_new = res[0][-1]
            if s_new < -1e-12 or s_new > smax + 1e-12:
                edge = self._edge(cur, new, 0.0 if s_new < 0 else smax)
                if edge is not None:
                    if on_point:
                        on_point(edge)
                    pts.append(edge)
                reason = "range_boundary"
                break
            if on_point:
                on_point(new)
            pts.append(new)
            why = stop(new) if stop else None
            if why:
                reason = why
                break
            ds = float(np.clip(ds * np.clip(o.opt_iter / max(new.iters, 1), 0.5, 1.6),
                               o.ds_min, o.ds_max))
        return pts, reason

    def _edge(self, a: Point, b: Point, s_edge: float) -> Point | None:
        """The branch point at the range boundary s_edge between points a and b."""
        sa, sb = self.s(a.lam), self.s(b.lam)
        th = (s_edge - sa) / (sb - sa) if sb != sa else 1.0
        x = a.x + th * (b.x - a.x)
        out = self.newton_fixed(x, self.lam(s_edge))
        if out is None:
            return None
        return self.point(np.append(out[0], s_edge), b.tau, out[1])

    def locate(self, a: Point, b: Point, g: Callable[[Point], float], iters: int = 30,
               tol: float = 1e-7, on_point: Callable[[Point], None] | None = None
               ) -> Point | None:
        """Zero of the test g between neighbours a, b (g(a) g(b) < 0), along the plane
        family through a's tangent: regula falsi (Illinois) in the step fraction."""
        ua, ub = np.append(a.x, self.s(a.lam)), np.append(b.x, self.s(b.lam))
        h = a.tau @ (ub - ua)
        ga, gb = g(a), g(b)
        if not (np.isfinite(ga) and np.isfinite(gb)) or ga * gb > 0:
            return None
        t0, t1, best = 0.0, 1.0, None
        side = 0
        for _ in range(iters):
            t = (t0 * gb - t1 * ga) / (gb - ga) if gb != ga else 0.5 * (t0 + t1)
            if not (t0 < t < t1):
                t = 0.5 * (t0 + t1)
            res = self.correct(ua + t * h * a.tau, a.tau)
            if res is None:
                return best
            p = self.point(res[0], a.tau, res[1])
            if on_point:
                on_point(p)
            gp = g(p)
            best = p
            if not np.isfinite(gp) or gp == 0 or (t1 - t0) < tol:
                return p
            if gp * ga > 0:
                t0, ga = t, gp
                if side == -1:
                    gb *= 0.5
                side = -1
            else:
                t1, gb = t, gp
                if side == 1:
                    ga *= 0.5
                side = 1
        return best
