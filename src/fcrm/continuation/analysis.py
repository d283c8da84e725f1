"""The analysis functions: continue one branch, the trivial branch and its branch points, and
the whole diagram (trivial branch + every branch born on it)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from scipy.optimize import brentq

from fcrm.continuation.hb import HarmonicBalance, HBSystem
from fcrm.continuation.model import PARAMETERS, Excitation, Problem
from fcrm.continuation.palc import Continuation, PalcOptions, Point
from fcrm.continuation.results import Branch, SpecialPoint
from fcrm.continuation.shooting import ExactShootingSystem, Shooting, ShootingSystem
from fcrm.continuation.stability import (
    critical_multiplier,
    crossing_type,
    is_stable,
    n_unstable,
)
from fcrm.errors import FcrmInputError, as_written
from fcrm.rom_types import ReducedOrderModel

Method = HarmonicBalance | Shooting
# | |mu| - 1 | above which a located period doubling / Neimark-Sacker point is rejected
# (located points measure <= 1e-6; see tests/test_continuation_period_doubling.py)
LOCATED_MU_TOL = 1e-3
EXACT_NEEDS_SHOOTING = ("method: harmonic balance needs the cubic model; with "
                        "model.kinematics = exact use method='shooting'")


def _finite(name: str, v: Any, positive: bool = False) -> float:
    try:
        f = float(v)
    except (TypeError, ValueError):
        raise FcrmInputError(f"{name}: must be a number (got {as_written(v)})") from None
    if not math.isfinite(f) or f < 0 or (positive and f == 0):
        raise FcrmInputError(f"{name}: must be finite and {'> 0' if positive else '>= 0'} "
                             f"(got {as_written(v)})")
    return f


def make_problem(rom: ReducedOrderModel, parameter: str, *, config: Any = None,
                 direction: str | None = None, amplitude_m_s2: float | None = None,
                 frequency_hz: float | None = None) -> Problem:
    """The periodic problem for `parameter` with the fixed excitation values taken from the
    arguments, else from `config.excitation` (amplitude [m/s^2], frequency [Hz])."""
    if parameter not in PARAMETERS:
        raise FcrmInputError(f"parameter: must be one of {', '.join(PARAMETERS)} "
                             f"(got {parameter!r})")
    if direction is None:
        if parameter.startswith("excitation.axial"):
            direction = "axial"
        elif parameter.startswith("excitation.lateral"):
            direction = "lateral"
        else:
            direction = "lateral" if config is not None and \
                config.excitation.axial_amplitude == 0 else "axial"
    if direction not in ("axial", "lateral"):
        raise FcrmInputError(f"excitation: must be 'axial' or 'lateral' (got {direction!r})")
    ex = config.excitation if config is not None else None
    if amplitude_m_s2 is None and parameter.endswith("_amplitude"):
        amplitude_m_s2 = 0.0  # set by the continuation
    if amplitude_m_s2 is None:
        if ex is None:
            raise FcrmInputError(f"{direction}_amplitude: required (m/s^2) or pass config")
        amplitude_m_s2 = ex.axial_amplitude if direction == "axial" else ex.lateral_amplitude
    if frequency_hz is None:
        frequency_hz = (ex.axial_frequency if direction == "axial" else ex.lateral_frequency) \
            if ex is not None else 1.0
    amp = _finite(f"excitation.{direction}_amplitude", amplitude_m_s2)
    freq = _finite(f"excitation.{direction}_frequency", frequency_hz)
    return Problem(rom, Excitation(direction, amp, freq), parameter, config)


def make_system(problem: Problem, method: Method, a_ref_mm: float):
    from fcrm.models import is_exact

    if is_exact(problem.rom):
        if isinstance(method, Shooting):
            return ExactShootingSystem(problem, method, a_ref_mm)
        raise FcrmInputError(EXACT_NEEDS_SHOOTING)
    if isinstance(method, HarmonicBalance):
        return HBSystem(problem, method, a_ref_mm)
    if isinstance(method, Shooting):
        return ShootingSystem(problem, method, a_ref_mm)
    raise FcrmInputError(f"method: must be HarmonicBalance(...) or Shooting(...) "
                         f"(got {method!r})")


def _check_range(parameter: str, rng: Any) -> tuple[float, float]:
    try:
        lo, hi = (float(v) for v in rng)
    except (TypeError, ValueError):
        raise FcrmInputError(f"range: expected two numbers (got {rng!r})") from None
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise FcrmInputError(f"range: values must be finite (got {lo} .. {hi})")
    strict = parameter.endswith("_frequency")
    if lo < 0 or (strict and lo == 0):
        raise FcrmInputError(f"range: start must be {'> 0' if strict else '>= 0'} for "
                             f"{parameter} (got {lo})")
    if hi <= lo:
        raise FcrmInputError(f"range: stop must exceed start (got {lo} .. {hi})")
    return lo, hi


class _Driver:
    """Shared machinery of one analysis: system, continuation, branch assembly."""

    def __init__(self, problem: Problem, method: Method, rng: tuple[float, float],
                 options: PalcOptions | None, max_tip_mm: float | None) -> None:
        L_mm = problem.rom.length * 1e3
        self.a_ref = 0.05 * L_mm
        self.max_tip = 0.5 * L_mm if max_tip_mm is None else _finite("max_tip_mm", max_tip_mm,
                                                                      True)
        self.problem, self.method = problem, method
        self.sys = make_system(problem, method, self.a_ref)
        self.lo, self.hi = rng
        self.cont = Continuation(self.sys, self.lo, self.hi, (self.hi - self.lo) / 1.0,
                                 options)
        self.method_name = "harmonic_balance" if isinstance(method, HarmonicBalance) \
            else "shooting"
        self.rejected: list[dict] = []  # stability changes with no multiplier on the circle

    def with_mu(self, p: Point) -> None:
        if p.mu is None:
            p.mu = self.sys.multipliers(p.x, p.lam)

    def period(self, lam: float) -> float:
        return self.problem.at(lam)[1].period_s

    def assemble(self, pts: list[Point], stop: str, index: int, kind: str = "periodic",
                 specials: tuple[SpecialPoint, ...] = ()) -> Branch:
        for p in pts:
            self.with_mu(p)
        amp = [0.0 if kind == "trivial" else self.sys.tip_amplitude_mm(p.x, p.lam) for p in pts]
        return Branch(
            parameter_name=self.problem.parameter, parameter=[p.lam for p in pts],
            tip_amplitude_mm=amp, stable=[is_stable(p.mu) for p in pts],
            multipliers=np.array([p.mu for p in pts]), period_s=[self.period(p.lam) for p in pts],
            coefficients=np.array([self.sys.coefficients(p.x) for p in pts]),
            special_points=specials, kind=kind, method=self.method_name, stop=stop,
            meta=self._meta(index))

    def _meta(self, index: int) -> dict:
        rej = [r for r in self.rejected if r["branch"] == index]
        return {"index": index, "rejected_crossings": rej} if rej else {"index": index}

    def special(self, kind: str, p: Point, index: int, mu: complex | None = None
                ) -> SpecialPoint:
        self.with_mu(p)
        if mu is None:
            mu = complex(p.mu[np.argmin(np.abs(np.abs(p.mu) - 1))])
        return SpecialPoint(kind, float(p.lam), self.sys.tip_amplitude_mm(p.x, p.lam), index, mu)

    def detect(self, pts: list[Point], index: int) -> list[SpecialPoint]:
        """Folds (tangent's parameter component changes sign), branch points (bordered
        determinant changes sign), period doubling / Neimark-Sacker (a multiplier leaves the
        unit circle through -1 / as a complex pair), each located by regula falsi."""
        out: list[SpecialPoint] = []
        c = self.cont
        for a, b in zip(pts[:-1], pts[1:], strict=True):
            if a.det_sign == 0.0:
                continue  # the singular start point (a branch point of q = 0)
            self.with_mu(a)
            self.with_mu(b)
            if a.tau[-1] * b.tau[-1] < 0:
                p = c.locate(a, b, lambda p: p.tau[-1])
                if p is not None:
                    out.append(self.special("fold", p, index))
            elif a.det_sign * b.det_sign < 0:
                p = c.locate(a, b, lambda p: p.det_sign)
                if p is not None:
                    out.append(self.special("branch_point", p, index))
            na, nb = n_unstable(a.mu), n_unstable(b.mu)
            if na != nb:
                mu = critical_multiplier(a.mu, b.mu)
                typ = crossing_type(mu)
                if typ == "real_plus_one":
                    continue  # a fold or branch point: caught by the two robust tests above

                def g(p: Point, na=na, nb=nb) -> float:
                    self.with_mu(p)
                    return float(n_unstable(p.mu) - 0.5 * (na + nb)) * (1 if nb > na else -1)

                p = c.locate(a, b, g)
                if p is None:
                    continue
                sp = self.special(typ, p, index)
                # a real crossing leaves a multiplier on the circle at the located point; a
                # jump of the Hill representatives (strongly nonlinear orbits, many
                # harmonics) can change n_unstable with none there: not a bifurcation
                if abs(abs(sp.multiplier) - 1) > LOCATED_MU_TOL:
                    self.rejected.append({"type": typ, "parameter": sp.parameter,
                                          "multiplier_abs": abs(sp.multiplier),
                                          "branch": index})
                    continue
                out.append(sp)
        return out

    # -- trivial branch ----------------------------------------------------------------------
    def trivial(self, n_scan: int) -> tuple[Branch, list[SpecialPoint], list[tuple]]:
        """q = 0 over the range: Hill/monodromy stability on a grid, branch points where the
        Jacobian is singular (brentq on sign(det) |det|^(1/n)), with their null vectors."""
        n = self.sys.n
        x0 = np.zeros(n)

        def g(lam: float) -> float:
            J = self.sys.evaluate(x0, lam)[1]
            s, ld = np.linalg.slogdet(J)
            return float(s * math.exp(ld / n))

        lams = np.linspace(self.lo, self.hi, n_scan)
        gs = np.array([g(v) for v in lams])
        pts = [Point(x=x0, lam=float(v), tau=np.zeros(n + 1), det_sign=float(np.sign(gv)),
                     iters=0) for v, gv in zip(lams, gs, strict=True)]
        for p in pts:
            self.with_mu(p)
        specials, starts = [], []
        for i in range(n_scan - 1):
            a, b = pts[i], pts[i + 1]
            if gs[i] * gs[i + 1] < 0:
                lam = brentq(g, a.lam, b.lam, xtol=1e-12 * max(1.0, abs(a.lam)))
                J = self.sys.evaluate(x0, lam)[1]
                v = np.linalg.svd(J)[2][-1]
                p = Point(x=x0, lam=lam, tau=np.zeros(n + 1), det_sign=0.0, iters=0)
                specials.append(self.special("branch_point", p, 0, mu=complex(1.0)))
                starts.append((lam, v))
                continue
            na, nb = n_unstable(a.mu), n_unstable(b.mu)
            if na != nb:
                typ = crossing_type(critical_multiplier(a.mu, b.mu))
                lo_, hi_ = a.lam, b.lam
                for _ in range(40):
                    mid = 0.5 * (lo_ + hi_)
                    nm = n_unstable(self.sys.multipliers(x0, mid))
                    lo_, hi_ = (mid, hi_) if nm == na else (lo_, mid)
                p = Point(x=x0, lam=0.5 * (lo_ + hi_), tau=np.zeros(n + 1), det_sign=0.0,
                          iters=0)
                specials.append(self.special("branch_point" if typ == "real_plus_one"
                                             else typ, p, 0))
        return self.assemble(pts, "range_boundary", 0, "trivial", tuple(specials)), \
            specials, starts

    # -- one branch ----------------------------------------------------------------------------
    def from_branch_point(self, lam: float, v: np.ndarray, index: int,
                          direction: float = 1.0) -> tuple[Branch, list[SpecialPoint], str]:
        tau0 = np.append(direction * v / np.linalg.norm(v), 0.0)
        x0 = np.zeros(self.sys.n)
        eps = self.cont.opt.ds0
        peak = [0.0]

        def stop(p: Point) -> str | None:
            nrm = float(np.linalg.norm(p.x))
            peak[0] = max(peak[0], nrm)
            if self.sys.tip_amplitude_mm(p.x, p.lam) > self.max_tip:
                return "max_tip_amplitude"
            if peak[0] > 4 * eps and nrm < 0.5 * eps:
                return "trivial_solution"
            return None

        pts, why = self.cont.run(x0, lam, tau0, stop=stop, first_is_singular=True)
        sp = self.detect(pts, index)
        return self.assemble(pts, why, index, specials=tuple(sp)), sp, why

    def from_state(self, x0: np.ndarray, lam0: float, index: int, direction: float = 1.0
                   ) -> tuple[Branch, list[SpecialPoint], str]:
        out = self.cont.newton_fixed(x0, lam0)
        if out is None:
            raise FcrmInputError(f"start: Newton did not converge at {self.problem.parameter}"
                                 f" = {lam0:g}")
        tau0 = np.zeros(self.sys.n + 1)
        tau0[-1] = direction

        def stop(p: Point) -> str | None:
            if self.sys.tip_amplitude_mm(p.x, p.lam) > self.max_tip:
                return "max_tip_amplitude"
            return None

        pts, why = self.cont.run(out[0], lam0, tau0, stop=stop)
        sp = self.detect(pts, index)
        return self.assemble(pts, why, index, specials=tuple(sp)), sp, why
