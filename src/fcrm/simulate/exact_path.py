"""fcrm.simulate's analyses for the geometrically exact model (fcrm.exact.ExactModel).

`simulate`, `steady_state` and `frequency_sweep` dispatch here when given an ExactModel and
return the same result types as for the cubic model. The differences:

* The state is y = [q, q'] of the rotation-angle coordinates, theta(s) = sum psi_i(s) q_i.
  The tip deflection is the exact transverse tip position y(L) = int_0^L sin theta ds (not
  tip_shape @ q, which is only its linearisation), and the tip acceleration is its exact
  second time derivative, int_0^L (cos theta theta'' - sin theta theta'^2) ds, with q'' from
  the equations of motion at each output sample (no finite differences).
* A run stops (bounded = False) when the tip rotation |theta(L)| exceeds theta_limit_rad
  (default pi: the arm folded back on itself), when the state is not finite, or when the
  sampled |y(L)| exceeds tip_limit_m (default L, which an inextensible arm cannot reach).
* Integrators: the exact model's compiled DOPRI5 (`fcrm.exact.dopri5_exact`, same
  tolerance semantics as the cubic path, steps at most a quarter period of the highest mode)
  or its fixed-step RK4 (`fcrm.exact.integrate.rk4_exact`, fcrm.runge_kutta's kernel); both
  take the packed `BaseMotion` (harmonics, point-to-point moves, servo ripple).
* The Poincare-section steady-state detection is the cubic path's (fcrm.simulate.steady),
  run period by period from Python around the compiled integrators; sweeps run their chains
  one after the other (the exact integrator does not release the GIL).
"""

from __future__ import annotations

import math
import time

import numba
import numpy as np

from fcrm.errors import FcrmInputError
from fcrm.exact.integrate import OK, dopri5_exact, rk4_exact
from fcrm.exact.integrate import STATUS_TEXT as _EXACT_TEXT
from fcrm.exact.model import ExactModel, exact_accel, kernel_workspace, tip_state
from fcrm.excitation import BaseMotion
from fcrm.excitation.kernel import base_acceleration
from fcrm.simulate.core import (
    SimulationResult,
    check_run_arguments,
    run_motion,
    static_of,
)
from fcrm.simulate.steady import (
    NRES,
    R_CONV,
    R_H,
    R_MULT,
    R_QUASI,
    R_STATUS,
    finish_steady,
    poincare_check,
    steady_result,
    steady_setup,
)
from fcrm.simulate.sweep import FrequencySweep, sweep_arguments, sweep_result

TIP_LIMIT = 4
STATUS_TEXT = {**_EXACT_TEXT, TIP_LIMIT: "tip deflection exceeded the tip limit"}


# --- compiled helpers ---------------------------------------------------------------------

@numba.njit(cache=True)
def tips_into(Y: np.ndarray, mdl: tuple, out: np.ndarray) -> None:
    """Exact (y(L) [m], L - x(L) [m], theta(L) [rad]) of each state row of Y into out (nt, 3)."""
    n = Y.shape[1] // 2
    for k in range(Y.shape[0]):
        a, b, c = tip_state(Y[k, :n], mdl)
        out[k, 0] = a
        out[k, 1] = b
        out[k, 2] = c


@numba.njit(cache=True)
def _post(mdl: tuple, exc: tuple, t: np.ndarray, Y: np.ndarray, tips: np.ndarray,
          tacc: np.ndarray, ab: np.ndarray) -> None:
    """Tip state, base accelerations and the exact tip acceleration y''(L) [m/s^2] at the
    samples: y''(L) = int (cos theta theta'' - sin theta theta'^2) ds, theta'' = psi . q''."""
    n = Y.shape[1] // 2
    psi = mdl[3]
    wl = mdl[2]
    g = wl.shape[0]
    nq = psi.shape[1]
    ws = kernel_workspace(mdl, n)
    qdd = np.empty(n)
    harm, seg, rip, mv = exc
    for k in range(t.shape[0]):
        ax, ay = base_acceleration(t[k], harm, seg, rip, mv)
        ab[k, 0] = ax
        ab[k, 1] = ay
        a, b, c = tip_state(Y[k, :n], mdl)
        tips[k, 0] = a
        tips[k, 1] = b
        tips[k, 2] = c
        if not exact_accel(Y[k, :n], Y[k, n:], ax, ay, mdl, ws, qdd):
            tacc[k] = np.nan  # only reachable at a state the integrator already rejected
            continue
        acc = 0.0
        for j in range(nq):
            th = 0.0
            om = 0.0
            al = 0.0
            for i in range(n):
                th += psi[i, j] * Y[k, i]
                om += psi[i, j] * Y[k, n + i]
                al += psi[i, j] * qdd[i]
            acc += wl[j % g] * (math.cos(th) * al - math.sin(th) * om * om)
        tacc[k] = acc


@numba.njit(cache=True)
def _extrema(Yd: np.ndarray, mdl: tuple, carry: np.ndarray) -> tuple[float, float, float]:
    """Max, min (parabola-refined, as fcrm.simulate.steady's kernel) and max |.| of the exact
    tip deflection over the samples Yd; carry holds the two previous samples (updated)."""
    n = Yd.shape[1] // 2
    hi = -np.inf
    lo = np.inf
    big = 0.0
    s2 = carry[0]
    s1 = carry[1]
    for j in range(Yd.shape[0]):
        s = tip_state(Yd[j, :n], mdl)[0]
        big = max(big, abs(s))
        hi = max(hi, s)
        lo = min(lo, s)
        den = s2 - 2.0 * s1 + s
        if den != 0.0 and ((s1 >= s2 and s1 >= s) or (s1 <= s2 and s1 <= s)):
            ext = s1 - (s2 - s) ** 2 / (8.0 * den)
            hi = max(hi, ext)
            lo = min(lo, ext)
        s2 = s1
        s1 = s
    carry[0] = s2
    carry[1] = s1
    return hi, lo, big


# --- helpers ------------------------------------------------------------------------------

def _hmax(model: ExactModel) -> float:
    return 0.25 / float(model.natural_frequencies_hz[-1])


def _atol(model: ExactModel, rtol: float, atol: float | None) -> float:
    # the cubic path's default: rtol x (the modal amplitude of 1 mm at the tip)
    return rtol * 1e-3 / float(np.max(np.abs(model.tip_shape))) if atol is None else float(atol)


def _limits(model: ExactModel, tip_limit_m: float | None, theta_limit_rad: float
            ) -> tuple[float, float]:
    lim = model.length if tip_limit_m is None else float(tip_limit_m)
    if not (math.isfinite(lim) and lim > 0):
        raise FcrmInputError(f"tip_limit: must be > 0 m (got {tip_limit_m})")
    if not (math.isfinite(theta_limit_rad) and theta_limit_rad > 0):
        raise FcrmInputError(f"theta_limit: must be > 0 rad (got {theta_limit_rad})")
    return lim, float(theta_limit_rad)


def initial_state_exact(model: ExactModel, q0, qd0, initial_tip_m: float,
                        mode: int = 1) -> np.ndarray:
    """y0 = [q0, qd0]; default q0 is in mode `mode`'s shape with the exact tip deflection
    y(L) = initial_tip_m [m] (solved for; equal to the linear value for small deflections)."""
    n = model.modes
    if not math.isfinite(initial_tip_m):
        raise FcrmInputError(f"initial_tip: must be finite (got {initial_tip_m})")
    if q0 is None:
        st = static_of(model)
        q0 = np.zeros(n)
        if st is not None:
            # under gravity: about the static equilibrium (linear tip value of the offset)
            q0 = np.array(st[1], dtype=float)
            q0[mode - 1] += initial_tip_m / model.tip_shape[mode - 1]
        elif initial_tip_m != 0.0:
            q0[mode - 1] = _solve_tip(model, mode - 1, initial_tip_m)
    qd0 = np.zeros(n) if qd0 is None else qd0
    y0 = np.concatenate([np.asarray(q0, float).ravel(), np.asarray(qd0, float).ravel()])
    if y0.shape != (2 * n,) or not np.all(np.isfinite(y0)):
        raise FcrmInputError(f"q0/qd0: need {n} finite values each")
    return y0


def _solve_tip(model: ExactModel, i: int, w: float) -> float:
    """Modal coordinate q_i with exact y(L) = w (secant from the linear value)."""
    mdl = model.as_tuple()
    e = np.zeros(model.modes)

    def tip(x: float) -> float:
        e[i] = x
        return tip_state(e, mdl)[0]

    if abs(w) >= 0.9 * model.length:
        raise FcrmInputError(f"initial_tip: |w| must be < 0.9 L (got {w} m)")
    x0 = w / model.tip_shape[i]
    x1 = 1.01 * x0
    f0, f1 = tip(x0) - w, tip(x1) - w
    for _ in range(60):
        if f1 == f0 or abs(f1) <= 1e-14 * model.length:
            break
        x0, x1, f0 = x1, x1 - f1 * (x1 - x0) / (f1 - f0), f1
        f1 = tip(x1) - w
    if not (math.isfinite(x1) and abs(f1) <= 1e-9 * model.length):
        return w / model.tip_shape[i]  # no exact solution in this shape: linear value
    return float(x1)


# --- simulate -----------------------------------------------------------------------------

def simulate_exact_model(model: ExactModel, duration_s: float, axial=None, lateral=None,
                         motion: BaseMotion | None = None, q0=None, qd0=None,
                         initial_tip_m: float = 1e-3, method: str = "dopri5",
                         rtol: float = 1e-9, atol: float | None = None,
                         tip_limit_m: float | None = None, dt_s: float | None = None,
                         samples_per_period: int = 50, max_steps: int = 50_000_000,
                         theta_limit_rad: float = math.pi) -> SimulationResult:
    """`fcrm.simulate.simulate` for the exact model (same arguments; see the module doc).
    The exact model has no DOP853: method "dop853" (the cubic path's default adaptive
    method) integrates with its DOPRI5 at the same tolerances; result.method says "dopri5"."""
    # the motion and output times as fcrm.simulate.core.simulate's (run_motion), with the
    # exact model's own initial state (exact tip deflection) and limits
    check_run_arguments(method, duration_s, rtol, samples_per_period)
    method = "dopri5" if method == "dop853" else method
    lim, thl = _limits(model, tip_limit_m, theta_limit_rad)
    mot, static, t = run_motion(model, axial, lateral, motion, duration_s, dt_s,
                                samples_per_period)
    y0 = initial_state_exact(model, q0, qd0, initial_tip_m)
    nstep = t.size - 1
    dt = duration_s / nstep
    mdl = model.as_tuple()
    exc = mot.pack()
    Y = np.zeros((nstep + 1, 2 * model.modes))
    if method == "dopri5":
        st, nrow, _, _ = dopri5_exact(mdl, exc, y0, 0.0, t, rtol, _atol(model, rtol, atol),
                                      -1.0, _hmax(model), thl, max_steps, Y)
    else:
        st, nrow = rk4_exact(mdl, exc, y0, 0.0, dt, nstep, thl, Y)
    t, Y = t[:nrow], Y[:nrow]
    n = model.modes
    tips = np.zeros((nrow, 3))
    tacc = np.zeros(nrow)
    ab = np.zeros((nrow, 2))
    _post(mdl, exc, t, Y, tips, tacc, ab)
    over = np.nonzero(np.abs(tips[:, 0]) > lim)[0]
    if over.size:  # the tip limit is checked on the output samples
        st, nrow = TIP_LIMIT, int(over[0])
        t, Y, tips, tacc, ab = t[:nrow], Y[:nrow], tips[:nrow], tacc[:nrow], ab[:nrow]
    base = mot.evaluate(t) if mot.move is not None else None
    zeros = np.zeros(nrow)
    tip0 = 0.0
    if static is not None:  # measured about the equilibrium; excitation without gravity
        tip0 = float(tip_state(np.asarray(static[1], float), mdl)[0])
        tips[:, 0] -= tip0
        ab -= np.asarray(static[0])[None, :]
    return SimulationResult(
        t=t, q=Y[:, :n].copy(), qd=Y[:, n:].copy(), tip_deflection_m=tips[:, 0].copy(),
        tip_acceleration_m_s2=tacc, base_axial_acceleration_m_s2=ab[:, 0].copy(),
        base_lateral_acceleration_m_s2=ab[:, 1].copy(),
        base_position_m=zeros if base is None else base["position_m"],
        base_speed_m_s=zeros if base is None else base["speed_m_s"],
        bounded=st == OK, status=STATUS_TEXT[st], method=method, tip_limit_m=lim,
        warning=None if st == OK else f"unbounded: {STATUS_TEXT[st]}", static_tip_m=tip0)


# --- steady state -------------------------------------------------------------------------

def _norm(a: np.ndarray, n: int, om: float) -> float:
    return math.sqrt(float(a[:n] @ a[:n] + (a[n:] @ a[n:]) / om**2))


def steady_loop(model: ExactModel, mdl: tuple, exc: tuple, y: np.ndarray, period: float,
                use_rk4: bool, spp: int, rtol: float, atol: float, tip_limit: float,
                theta_limit: float, min_periods: int, max_periods: int, tol: float,
                atol_q: float, nmax: int, h0: float, res: np.ndarray) -> None:
    """fcrm.simulate.steady.steady_kernel for the exact model (same criteria, same result
    layout res[R_*]; y is updated in place to the last Poincare point)."""
    n2 = y.shape[0]
    n = n2 // 2
    om = 2.0 * math.pi / period
    R = 2 * nmax + 1
    P = np.zeros((R, n2))
    D1 = np.zeros(R)
    pmax = np.full(max_periods + 1, -np.inf)
    pmin = np.full(max_periods + 1, np.inf)
    te = (np.arange(spp) + 1.0) * period / spp
    te[-1] = period
    Yd = np.empty((spp + 1 if use_rk4 else spp, n2))
    P[0] = y
    s0 = tip_state(y[:n], mdl)[0]
    carry = np.array([s0, s0])
    h = h0
    hmax = min(period, _hmax(model))
    res[R_CONV] = res[R_QUASI] = res[R_MULT] = 0.0
    status = OK
    k = 0
    while k < max_periods:
        k += 1
        if use_rk4:
            st, _ = rk4_exact(mdl, exc, y, 0.0, period / spp, spp, theta_limit, Yd)
            samples = Yd[1:]
        else:
            st, _, h, _ = dopri5_exact(mdl, exc, y, 0.0, te, rtol, atol, h, hmax, theta_limit,
                                       100_000_000, Yd)
            samples = Yd
        if st != OK:
            status = st
            break
        pmax[k], pmin[k], big = _extrema(samples, mdl, carry)
        if big > tip_limit:
            status = TIP_LIMIT
            break
        y[:] = samples[-1]
        ik = k % R
        P[ik] = y
        D1[ik] = _norm(P[ik] - P[(k - 1) % R], n, om)
        if k < min_periods:
            continue
        if poincare_check(P, D1, k, nmax, tol, atol_q, n, om, pmax, pmin, res):
            break
    finish_steady(res, pmax, pmin, k, status, h)


def steady_state_exact_model(model: ExactModel, frequency_hz: float, a0_m_s2: float,
                             lateral_amplitude_m_s2: float = 0.0,
                             lateral_frequency_hz: float | None = None, q0=None, qd0=None,
                             initial_tip_m: float = 1e-3, method: str = "dopri5",
                             samples_per_period: int = 50, rtol: float = 1e-9,
                             atol: float | None = None, tol: float | None = None,
                             atol_tip_m: float = 1e-9, min_periods: int = 20,
                             max_periods: int = 5000, max_multiple: int = 8,
                             tip_limit_m: float | None = None,
                             theta_limit_rad: float = math.pi,
                             static_acceleration_m_s2: tuple[float, float] | None = None,
                             response_periods: int = 2, settle_periods: int = 200,
                             shooting_iterations: int = 8):
    """`fcrm.simulate.steady_state` for the exact model (same arguments and criteria).

    method="shooting" (exact model only): a transient of settle_periods excitation periods,
    then Newton shooting on response_periods periods (fcrm.exact.simulate.steady_shooting,
    DOPRI5 at rtol / atol, atol default 1e-13); returns an fcrm.exact.ExactSteadyState
    (bounded False when the orbit diverges)."""
    if method == "shooting":
        from fcrm.exact.simulate import steady_shooting

        if static_acceleration_m_s2 is not None or static_of(model) is not None:
            raise FcrmInputError("method: 'shooting' does not run about a static (gravity) "
                                 "load")
        lat = ((lateral_amplitude_m_s2, frequency_hz if lateral_frequency_hz is None
                else lateral_frequency_hz) if lateral_amplitude_m_s2 > 0 else None)
        return steady_shooting(model, (a0_m_s2, frequency_hz) if a0_m_s2 > 0 else None, lat,
                               response_periods, q0, qd0, settle_periods, shooting_iterations,
                               rtol, 1e-13 if atol is None else atol)
    mot, per, tol, parametric_only = steady_setup(
        model, method, frequency_hz, a0_m_s2, lateral_amplitude_m_s2, lateral_frequency_hz,
        samples_per_period, min_periods, max_periods, max_multiple, static_acceleration_m_s2,
        tol)
    lim, thl = _limits(model, tip_limit_m, theta_limit_rad)
    y = initial_state_exact(model, q0, qd0, initial_tip_m)
    tmax = float(np.max(np.abs(model.tip_shape)))
    res = np.zeros(NRES)
    steady_loop(model, model.as_tuple(), mot.pack(), y, per, method == "rk4",
                samples_per_period, rtol, _atol(model, rtol, atol), lim, thl, min_periods,
                max_periods, tol, atol_tip_m / tmax, max_multiple, -1.0, res)
    return steady_result(res, per, y, parametric_only, STATUS_TEXT)


# --- frequency sweep ----------------------------------------------------------------------

def frequency_sweep_exact_model(model: ExactModel, frequencies_hz, a0_m_s2,
                                direction: str = "both", lateral_amplitude_m_s2: float = 0.0,
                                mode: int = 1, initial_tip_m: float = 1e-3,
                                floor_tip_m: float = 1e-6, method: str = "rk4",
                                samples_per_period: int = 50, rtol: float = 1e-8,
                                atol: float | None = None, tol: float = 1e-5,
                                atol_tip_m: float = 1e-8, min_periods: int = 20,
                                max_periods: int = 1500, max_multiple: int = 4,
                                tip_limit_m: float | None = None, threads: int | None = None,
                                theta_limit_rad: float = math.pi) -> FrequencySweep:
    """`fcrm.simulate.frequency_sweep` for the exact model (same arguments and re-seeding
    rules; `threads` is accepted and ignored: the chains run one after the other)."""
    f, a0 = sweep_arguments(model, frequencies_hz, a0_m_s2, direction, method, mode,
                            lateral_amplitude_m_s2, initial_tip_m, floor_tip_m,
                            samples_per_period, min_periods, max_periods, threads)
    lim, thl = _limits(model, tip_limit_m, theta_limit_rad)
    dirs = ("up", "down") if direction == "both" else (direction,)
    n = model.modes
    y0 = initial_state_exact(model, None, None, initial_tip_m, mode)
    tmax = float(np.max(np.abs(model.tip_shape)))
    at = _atol(model, rtol, atol)
    floor_q = floor_tip_m / tmax
    mdl = model.as_tuple()
    nharm = 2 if lateral_amplitude_m_s2 > 0 else 1
    shape = (len(dirs), a0.size, f.size)
    out = np.zeros(shape + (NRES,))
    t0 = time.perf_counter()
    for di, d in enumerate(dirs):
        order = np.arange(f.size) if d == "up" else np.arange(f.size)[::-1]
        for ia in range(a0.size):
            y = y0.copy()
            h = -1.0
            res = np.zeros(NRES)
            harm = np.zeros((nharm, 4))
            harm[0, 1] = a0[ia]
            if nharm > 1:
                harm[1, 0], harm[1, 1] = 1.0, lateral_amplitude_m_s2
            for i in order:
                om = 2.0 * math.pi * f[i]
                harm[:, 2] = om
                exc = (harm.copy(), np.zeros((0, 5)), np.zeros((0, 5)),
                       np.array([0.0, 0.0, 1.0]))
                if _norm(y, n, om) < floor_q:  # decayed: re-seed in the mode's shape
                    y = y0 * floor_q / _norm(y0, n, om)
                steady_loop(model, mdl, exc, y, 1.0 / f[i], method == "rk4",
                            samples_per_period, rtol, at, lim, thl, min_periods, max_periods,
                            tol, atol_tip_m / tmax, max_multiple, h, res)
                out[di, ia, i] = res
                if res[R_STATUS] != OK:
                    y, h = y0.copy(), -1.0
                else:
                    h = res[R_H]
    return sweep_result(f, a0, dirs, out, method, time.perf_counter() - t0)
