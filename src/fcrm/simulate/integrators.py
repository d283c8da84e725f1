"""Compiled time integrators for the reduced-order model.

* `dopri5`: Dormand-Prince 5(4) with step-size control (Hairer, Norsett & Wanner, 1993,
  II.4/II.5) and its 4th-order continuous extension (the one scipy's RK45 uses) for output at
  arbitrary times.
* `rk4`, `rk4_batch`: classical fixed-step RK4, one trajectory or a batch in parallel (prange).

All of them stop a run as soon as the tip deflection leaves [-tip_limit, tip_limit] [m] or the
state is not finite, and return a status code instead of producing NaN:

    OK = 0, DIVERGED = 1 (|w_tip| > limit), NONFINITE = 2, STEP_FAIL = 3 (h underflow / budget)
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import prange

from fcrm.simulate.rhs import state_derivative, tip_value

OK, DIVERGED, NONFINITE, STEP_FAIL = 0, 1, 2, 3
STATUS_TEXT = {OK: "ok", DIVERGED: "tip deflection exceeded the limit",
               NONFINITE: "state became non-finite", STEP_FAIL: "step size underflow or "
               "step budget exhausted"}

# Dormand-Prince 5(4) tableau
_C = np.array([0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0, 1.0])
_A = np.zeros((7, 6))
_A[1, :1] = [1 / 5]
_A[2, :2] = [3 / 40, 9 / 40]
_A[3, :3] = [44 / 45, -56 / 15, 32 / 9]
_A[4, :4] = [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729]
_A[5, :5] = [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656]
_A[6, :6] = [35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84]
_B = _A[6].copy()
_E = np.array([-71 / 57600, 0.0, 71 / 16695, -71 / 1920, 17253 / 339200, -22 / 525, 1 / 40])
# dense output: y(t + th h) = y + h * sum_s K_s * sum_j P[s, j] th^(j+1)
_P = np.array([
    [1.0, -8048581381 / 2820520608, 8663915743 / 2820520608, -12715105075 / 11282082432],
    [0.0, 0.0, 0.0, 0.0],
    [0.0, 131558114200 / 32700410799, -68118460800 / 10900136933,
     87487479700 / 32700410799],
    [0.0, -1754552775 / 470086768, 14199869525 / 1410260304, -10690763975 / 1880347072],
    [0.0, 127303824393 / 49829197408, -318862633887 / 49829197408,
     701980252875 / 199316789632],
    [0.0, -282668133 / 205662961, 2019193451 / 616988883, -1453857185 / 822651844],
    [0.0, 40617522 / 29380423, -110615467 / 29380423, 69997945 / 29380423]])


@numba.njit(cache=True)
def _check(y: np.ndarray, tip: np.ndarray, tip_limit: float) -> int:
    for i in range(y.shape[0]):
        if not math.isfinite(y[i]):
            return NONFINITE
    if abs(tip_value(y, tip)) > tip_limit:
        return DIVERGED
    return OK


@numba.njit(cache=True)
def dopri5(mdl: tuple, exc: tuple, y0: np.ndarray, t0: float, t_eval: np.ndarray,
           rtol: float, atol: float, h0: float, hmax: float, tip_limit: float,
           max_steps: int, Y: np.ndarray) -> tuple[int, int, float, int]:
    """Integrate from (t0, y0) and write the state at the increasing times t_eval into Y.

    Returns (status, rows written, last step size [s], accepted steps). Tolerances are the
    usual mixed ones: err_i <= atol + rtol |y_i| (RMS norm). h0 <= 0 picks the first step.
    """
    n2 = y0.shape[0]
    tip = mdl[7]
    K = np.zeros((7, n2))
    y = y0.copy()
    ynew = np.empty(n2)
    ys = np.empty(n2)
    mw = np.empty((n2 // 2, n2 // 2 + 1))
    nt = t_eval.shape[0]
    t = t0
    if nt == 0:
        return OK, 0, h0, 0
    t_end = t_eval[nt - 1]
    io = 0
    while io < nt and t_eval[io] <= t0:
        for i in range(n2):
            Y[io, i] = y0[i]
        io += 1
    st = _check(y, tip, tip_limit)
    if st != OK:
        return st, io, h0, 0
    if not state_derivative(t, y, mdl, exc, K[0], mw):
        return NONFINITE, io, h0, 0
    h = h0
    if h <= 0.0:
        # Hairer's starting-step heuristic
        d0 = 0.0
        d1 = 0.0
        for i in range(n2):
            sc = atol + rtol * abs(y[i])
            d0 += (y[i] / sc) ** 2
            d1 += (K[0, i] / sc) ** 2
        d0 = math.sqrt(d0 / n2)
        d1 = math.sqrt(d1 / n2)
        h = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
        h = min(h, hmax, t_end - t)
    nacc = 0
    while t < t_end:
        if nacc >= max_steps:
            return STEP_FAIL, io, h, nacc
        h = min(h, hmax)
        last = False
        if t + h >= t_end:
            h = t_end - t
            last = True
        if h < 1e-14 * max(1.0, abs(t)):
            return STEP_FAIL, io, h, nacc
        # stages 2..7
        ok = True
        for s in range(1, 7):
            for i in range(n2):
                acc = y[i]
                for r in range(s):
                    acc += h * _A[s, r] * K[r, i]
                ys[i] = acc
            if not state_derivative(t + _C[s] * h, ys, mdl, exc, K[s], mw):
                ok = False
                break
        err = 0.0
        if ok:
            for i in range(n2):
                ynew[i] = ys[i]  # stage 7 is evaluated at the 5th-order solution (FSAL)
                e = 0.0
                for s in range(7):
                    e += _E[s] * K[s, i]
                sc = atol + rtol * max(abs(y[i]), abs(ynew[i]))
                err += (h * e / sc) ** 2
            err = math.sqrt(err / n2)
            if not math.isfinite(err):
                ok = False
        if not ok:
            h *= 0.25
            continue
        if err > 1.0:
            h *= max(0.2, 0.9 * err ** -0.2)
            continue
        # accepted: dense output for the output times inside (t, t + h]
        tn = t_end if last else t + h
        while io < nt and t_eval[io] <= tn:
            th = (t_eval[io] - t) / h
            for i in range(n2):
                acc = 0.0
                for s in range(7):
                    ps = _P[s, 0] * th + (_P[s, 1] + (_P[s, 2] + _P[s, 3] * th) * th) * th * th
                    acc += K[s, i] * ps
                Y[io, i] = y[i] + h * acc
            io += 1
        t = tn
        for i in range(n2):
            y[i] = ynew[i]
            K[0, i] = K[6, i]
        nacc += 1
        st = _check(y, tip, tip_limit)
        if st != OK:
            return st, io, h, nacc
        fac = 10.0 if err == 0.0 else min(10.0, 0.9 * err ** -0.2)
        if not last:
            h *= fac
    return OK, io, h, nacc


@numba.njit(cache=True)
def rk4_step(mdl: tuple, exc: tuple, t: float, y: np.ndarray, h: float, k1: np.ndarray,
             k2: np.ndarray, k3: np.ndarray, k4: np.ndarray, ys: np.ndarray,
             mw: np.ndarray) -> bool:
    """One classical RK4 step of size h [s], y updated in place; False on failure."""
    n2 = y.shape[0]
    ok = state_derivative(t, y, mdl, exc, k1, mw)
    for i in range(n2):
        ys[i] = y[i] + 0.5 * h * k1[i]
    ok &= state_derivative(t + 0.5 * h, ys, mdl, exc, k2, mw)
    for i in range(n2):
        ys[i] = y[i] + 0.5 * h * k2[i]
    ok &= state_derivative(t + 0.5 * h, ys, mdl, exc, k3, mw)
    for i in range(n2):
        ys[i] = y[i] + h * k3[i]
    ok &= state_derivative(t + h, ys, mdl, exc, k4, mw)
    for i in range(n2):
        y[i] += h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i])
    return ok


@numba.njit(cache=True)
def rk4(mdl: tuple, exc: tuple, y0: np.ndarray, t0: float, h: float, nsteps: int,
        stride: int, tip_limit: float, Y: np.ndarray) -> tuple[int, int]:
    """nsteps fixed RK4 steps of h [s]; Y[k] = state at t0 + k*stride*h. (status, rows)."""
    n2 = y0.shape[0]
    tip = mdl[7]
    y = y0.copy()
    k1 = np.empty(n2)
    k2 = np.empty(n2)
    k3 = np.empty(n2)
    k4 = np.empty(n2)
    ys = np.empty(n2)
    mw = np.empty((n2 // 2, n2 // 2 + 1))
    for i in range(n2):
        Y[0, i] = y[i]
    io = 1
    st = _check(y, tip, tip_limit)
    if st != OK:
        return st, io
    for k in range(nsteps):
        if not rk4_step(mdl, exc, t0 + k * h, y, h, k1, k2, k3, k4, ys, mw):
            return NONFINITE, io
        st = _check(y, tip, tip_limit)
        if st != OK:
            return st, io
        if (k + 1) % stride == 0:
            for i in range(n2):
                Y[io, i] = y[i]
            io += 1
    return OK, io


@numba.njit(cache=True, parallel=True)
def rk4_batch(mdl: tuple, harm: np.ndarray, seg: np.ndarray, rip: np.ndarray, mv: np.ndarray,
              Y0: np.ndarray, t0: float, h: np.ndarray, nsteps: int, tip_limit: float,
              Yend: np.ndarray, status: np.ndarray) -> None:
    """B independent RK4 runs in parallel: run b uses harmonics harm[b] (nh, 4), step h[b].

    Final states into Yend (B, 2N), status codes into status (B,).
    """
    nb = Y0.shape[0]
    for b in prange(nb):
        n2 = Y0.shape[1]
        y = Y0[b].copy()
        k1 = np.empty(n2)
        k2 = np.empty(n2)
        k3 = np.empty(n2)
        k4 = np.empty(n2)
        ys = np.empty(n2)
        mw = np.empty((n2 // 2, n2 // 2 + 1))
        exc = (harm[b], seg, rip, mv)
        st = _check(y, mdl[7], tip_limit)
        for k in range(nsteps):
            if st != OK:
                break
            if not rk4_step(mdl, exc, t0 + k * h[b], y, h[b], k1, k2, k3, k4, ys, mw):
                st = NONFINITE
                break
            st = _check(y, mdl[7], tip_limit)
        for i in range(n2):
            Yend[b, i] = y[i]
        status[b] = st
