"""Compiled time integrators for the reduced-order model.

* `dop853`: Dormand-Prince 8(5,3) with step-size control and its 7th-order continuous
  extension (Hairer, Norsett & Wanner, 1993, II.5-II.6; the tableau of scipy's DOP853, read
  from scipy at import), for output at arbitrary times. The default adaptive method: at the
  tolerances used here (rtol 1e-8 .. 1e-12) it takes several times fewer right-hand-side
  evaluations than DP5.
* `dopri5`: Dormand-Prince 5(4) with step-size control and its 4th-order continuous
  extension (the one scipy's RK45 uses).
* `rk4`, `rk4_batch`: classical fixed-step RK4, one trajectory or a batch in parallel (prange).

All of them stop a run as soon as the tip deflection leaves [-tip_limit, tip_limit] [m] or the
state is not finite, and return a status code instead of producing NaN:

    OK = 0, DIVERGED = 1 (|w_tip| > limit), NONFINITE = 2, STEP_FAIL = 3 (h underflow / budget)

The stepping kernels are compiled without numba's reference counting (``_nrt=False``; they
allocate nothing): with it, every use of the model / excitation tuples inside the inlined
right-hand side cost an atomic incref / decref pair, which was 4x the arithmetic for N = 3.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import prange

from fcrm.runge_kutta import (
    DOP853_A,
    DOP853_C,
    DOP853_D,
    DOP853_E3,
    DOP853_E5,
    DOP853_EXPONENT,
    DOP853_STAGES,
    DP5_A,
    DP5_B,
    DP5_C,
    DP5_E,
    DP5_EXPONENT,
    DP5_P,
    RK4_C,
    RK4_W,
    accept_factor,
    reject_factor,
)
from fcrm.simulate.rhs import state_derivative, tip_value

OK, DIVERGED, NONFINITE, STEP_FAIL = 0, 1, 2, 3
STATUS_TEXT = {OK: "ok", DIVERGED: "tip deflection exceeded the limit",
               NONFINITE: "state became non-finite", STEP_FAIL: "step size underflow or "
               "step budget exhausted"}

# the tableaux and the step-size control live in fcrm.runge_kutta (one home for every model)
_C, _A, _B, _E, _P = DP5_C, DP5_A, DP5_B, DP5_E, DP5_P
_NS8, _A8, _C8, _E3_8, _E5_8, _D8 = (DOP853_STAGES, DOP853_A, DOP853_C, DOP853_E3, DOP853_E5,
                                     DOP853_D)
_RK4_C, _RK4_W = RK4_C, RK4_W
# stage ranges for _stages: DP5 1..6, DOP853 1..12 and its dense-output stages 13..15 (read
# from an array: integer constants would be typed as literals, one compilation per value)
_RANGES = np.array([[1, 7], [1, _NS8 + 1], [_NS8 + 1, 16]], dtype=np.int64)


@numba.njit(cache=True)
def _check_sizes(mdl: tuple, n2: int, Y: np.ndarray) -> None:
    # the kernels take the state size from the model's type (no bounds checks): guard it
    if n2 != 2 * mdl[12].ndim or (Y.shape[0] > 0 and Y.shape[1] != n2):
        raise ValueError("state and output sizes must be 2N for the model's N modes")


@numba.njit(cache=True, _nrt=False)
def _check(y: np.ndarray, tip: np.ndarray, tip_limit: float) -> int:
    for i in range(y.shape[0]):
        if not math.isfinite(y[i]):
            return NONFINITE
    if abs(tip_value(y, tip)) > tip_limit:
        return DIVERGED
    return OK


@numba.njit(cache=True, _nrt=False)
def _f_once(t: float, y: np.ndarray, mdl: tuple, exc: tuple, dy: np.ndarray,
            mw: np.ndarray) -> bool:
    """state_derivative out of line, for the calls made once per run (compile size)."""
    return state_derivative(t, y, mdl, exc, dy, mw)


@numba.njit(cache=True, _nrt=False)
def _initial_step(order: int, mdl: tuple, exc: tuple, t: float, y: np.ndarray,
                  f0: np.ndarray, ys: np.ndarray, f1: np.ndarray, mw: np.ndarray,
                  rtol: float, atol: float, span: float) -> float:
    """Starting step [s] (Hairer, Norsett & Wanner II.4; scipy's select_initial_step)."""
    n2 = 2 * mdl[12].ndim  # static: the stage loops unroll
    d0 = 0.0
    d1 = 0.0
    for i in range(n2):
        sc = atol + rtol * abs(y[i])
        d0 += (y[i] / sc) ** 2
        d1 += (f0[i] / sc) ** 2
    d0 = math.sqrt(d0 / n2)
    d1 = math.sqrt(d1 / n2)
    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    h0 = min(h0, span)
    for i in range(n2):
        ys[i] = y[i] + h0 * f0[i]
    if not _f_once(t + h0, ys, mdl, exc, f1, mw):
        return h0
    d2 = 0.0
    for i in range(n2):
        sc = atol + rtol * abs(y[i])
        d2 += ((f1[i] - f0[i]) / sc) ** 2
    d2 = math.sqrt(d2 / n2) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / (order + 1))
    return min(100.0 * h0, h1, span)


@numba.njit(cache=True, _nrt=False)
def _stages(mdl: tuple, exc: tuple, t: float, h: float, y: np.ndarray, K: np.ndarray,
            ys: np.ndarray, mw: np.ndarray, A: np.ndarray, C: np.ndarray, s0: int,
            s1: int) -> bool:
    """Explicit Runge-Kutta stages s0 .. s1-1: K[s] = f(t + C[s] h, y + h sum_r A[s, r] K[r]).
    The one place (per method family) where the right-hand side is inlined."""
    n2 = 2 * mdl[12].ndim  # static: the stage loops unroll
    for s in range(s0, s1):
        for i in range(n2):
            acc = 0.0
            for r in range(s):
                acc += A[s, r] * K[r, i]
            ys[i] = y[i] + h * acc
        if not state_derivative(t + C[s] * h, ys, mdl, exc, K[s], mw):
            return False
    return True


@numba.njit(cache=True, _nrt=False)
def _dp5_attempt(mdl: tuple, exc: tuple, t: float, h: float, y: np.ndarray, K: np.ndarray,
                 ys: np.ndarray, ynew: np.ndarray, mw: np.ndarray, rtol: float,
                 atol: float) -> float:
    """One DP5(4) step of h [s] from (t, y) with K[0] = f(t, y): ynew, K[1..6] (K[6] =
    f(t + h, ynew), FSAL); returns the RMS error norm, inf on a failed evaluation."""
    n2 = 2 * mdl[12].ndim  # static: the stage loops unroll
    if not _stages(mdl, exc, t, h, y, K, ys, mw, _A, _C, _RANGES[0, 0], _RANGES[0, 1]):
        return np.inf
    err = 0.0
    for i in range(n2):
        ynew[i] = ys[i]  # stage 7 is evaluated at the 5th-order solution (FSAL)
        e = 0.0
        for s in range(7):
            e += _E[s] * K[s, i]
        sc = atol + rtol * max(abs(y[i]), abs(ynew[i]))
        err += (h * e / sc) ** 2
    err = math.sqrt(err / n2)
    return err if math.isfinite(err) else np.inf


@numba.njit(cache=True, _nrt=False, inline="always")
def _dp5_eval(K: np.ndarray, y: np.ndarray, h: float, th: float, Y: np.ndarray, io: int,
              n2: int) -> None:
    for i in range(n2):
        acc = 0.0
        for s in range(7):
            ps = _P[s, 0] * th + (_P[s, 1] + (_P[s, 2] + _P[s, 3] * th) * th) * th * th
            acc += K[s, i] * ps
        Y[io, i] = y[i] + h * acc


@numba.njit(cache=True, _nrt=False)
def _dop853_attempt(mdl: tuple, exc: tuple, t: float, h: float, y: np.ndarray,
                    K: np.ndarray, ys: np.ndarray, ynew: np.ndarray, mw: np.ndarray,
                    rtol: float, atol: float) -> float:
    """One DOP853 step of h [s] from (t, y) with K[0] = f(t, y): ynew, K[1..12] (K[12] =
    f(t + h, ynew), FSAL); returns scipy's combined 5th / 3rd-order error norm, inf on a
    failed evaluation."""
    n2 = 2 * mdl[12].ndim  # static: the stage loops unroll
    # stage 12 (row 12 of A8 = the weights) is evaluated at y_new: FSAL
    if not _stages(mdl, exc, t, h, y, K, ys, mw, _A8, _C8, _RANGES[1, 0], _RANGES[1, 1]):
        return np.inf
    for i in range(n2):
        ynew[i] = ys[i]
    e5 = 0.0
    e3 = 0.0
    for i in range(n2):
        sc = atol + rtol * max(abs(y[i]), abs(ynew[i]))
        a5 = 0.0
        a3 = 0.0
        for s in range(_NS8 + 1):
            a5 += _E5_8[s] * K[s, i]
            a3 += _E3_8[s] * K[s, i]
        e5 += (a5 / sc) ** 2
        e3 += (a3 / sc) ** 2
    if e5 == 0.0 and e3 == 0.0:
        return 0.0
    err = abs(h) * e5 / math.sqrt((e5 + 0.01 * e3) * n2)
    return err if math.isfinite(err) else np.inf


@numba.njit(cache=True, _nrt=False)
def _dop853_dense(mdl: tuple, exc: tuple, t: float, h: float, y: np.ndarray,
                  ynew: np.ndarray, K: np.ndarray, ys: np.ndarray, F: np.ndarray,
                  mw: np.ndarray) -> bool:
    """The 7th-order interpolant of the accepted step (t, y) -> (t + h, ynew) into F (7, 2N)
    (three more stages, K[13..15])."""
    n2 = 2 * mdl[12].ndim  # static: the stage loops unroll
    if not _stages(mdl, exc, t, h, y, K, ys, mw, _A8, _C8, _RANGES[2, 0], _RANGES[2, 1]):
        return False
    for i in range(n2):
        dy = ynew[i] - y[i]
        F[0, i] = dy
        F[1, i] = h * K[0, i] - dy
        F[2, i] = 2.0 * dy - h * (K[_NS8, i] + K[0, i])
        for j in range(4):
            acc = 0.0
            for s in range(16):
                acc += _D8[j, s] * K[s, i]
            F[3 + j, i] = h * acc
    return True


@numba.njit(cache=True, _nrt=False, inline="always")
def _dop853_eval(F: np.ndarray, y: np.ndarray, x: float, Y: np.ndarray, io: int,
                 n2: int) -> None:
    for i in range(n2):
        acc = 0.0
        for j in range(6, -1, -1):
            acc += F[j, i]
            acc *= x if (6 - j) % 2 == 0 else 1.0 - x
        Y[io, i] = y[i] + acc


@numba.njit(cache=True, _nrt=False)
def _adaptive(mdl: tuple, exc: tuple, y: np.ndarray, t0: float,
              t_eval: np.ndarray, rtol: float, atol: float, h0: float, hmax: float,
              tip_limit: float, max_steps: int, Y: np.ndarray, K: np.ndarray, ys: np.ndarray,
              ynew: np.ndarray, F: np.ndarray, mw: np.ndarray) -> tuple[int, int, float, int]:
    """Step-size controlled driver shared by dop853 (K has 16 rows) and dopri5 (7 rows); y is
    overwritten. One compiled variant serves both (the method is a run-time branch per step).
    """
    eight = K.shape[0] == 16
    n2 = 2 * mdl[12].ndim  # static: the stage loops unroll
    tip = mdl[7]
    nt = t_eval.shape[0]
    t = t0
    if nt == 0:
        return OK, 0, h0, 0
    fsal = _NS8 if eight else 6
    expo = DOP853_EXPONENT if eight else DP5_EXPONENT
    t_end = t_eval[nt - 1]
    io = 0
    while io < nt and t_eval[io] <= t0:
        for i in range(n2):
            Y[io, i] = y[i]
        io += 1
    st = _check(y, tip, tip_limit)
    if st != OK:
        return st, io, h0, 0
    if not _f_once(t, y, mdl, exc, K[0], mw):
        return NONFINITE, io, h0, 0
    h = h0
    if h <= 0.0 and t_end > t:
        h = _initial_step(7 if eight else 4, mdl, exc, t, y, K[0], ys, K[1], mw, rtol, atol,
                          t_end - t)
    nacc = 0
    rejected = False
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
        if eight:
            err = _dop853_attempt(mdl, exc, t, h, y, K, ys, ynew, mw, rtol, atol)
        else:
            err = _dp5_attempt(mdl, exc, t, h, y, K, ys, ynew, mw, rtol, atol)
        if err == np.inf:
            h *= 0.25
            rejected = True
            continue
        if err > 1.0:
            h *= reject_factor(err, expo)
            rejected = True
            continue
        # accepted: dense output for the output times inside (t, t + h]
        tn = t_end if last else t + h
        dense = False
        while io < nt and t_eval[io] <= tn:
            th = (t_eval[io] - t) / h
            if eight:
                if not dense:
                    if not _dop853_dense(mdl, exc, t, h, y, ynew, K, ys, F, mw):
                        return NONFINITE, io, h, nacc
                    dense = True
                _dop853_eval(F, y, th, Y, io, n2)
            else:
                _dp5_eval(K, y, h, th, Y, io, n2)
            io += 1
        t = tn
        for i in range(n2):
            y[i] = ynew[i]
            K[0, i] = K[fsal, i]
        nacc += 1
        st = _check(y, tip, tip_limit)
        if st != OK:
            return st, io, h, nacc
        fac = accept_factor(err, expo)
        if rejected:
            fac = min(1.0, fac)
        rejected = False
        if not last:
            h *= fac
    return OK, io, h, nacc


@numba.njit(cache=True)
def dopri5(mdl: tuple, exc: tuple, y0: np.ndarray, t0: float, t_eval: np.ndarray,
           rtol: float, atol: float, h0: float, hmax: float, tip_limit: float,
           max_steps: int, Y: np.ndarray) -> tuple[int, int, float, int]:
    """Integrate from (t0, y0) and write the state at the times t_eval into Y (compiled).

    Dormand-Prince 5(4) with 4th-order dense output.

    Parameters
    ----------
    mdl : tuple
        The compiled model, `fcrm.simulate.rhs.model_tuple` of a ReducedOrderModel.
    exc : tuple
        The base motion, `fcrm.excitation.BaseMotion.pack` (harm, seg, rip, mv).
    y0 : numpy.ndarray
        Initial state [q, q'] (2N,) [m kg^0.5, m kg^0.5 / s].
    t0 : float
        Initial time [s].
    t_eval : numpy.ndarray
        Increasing output times [s], t_eval[0] >= t0.
    rtol : float
        Relative tolerance [-].
    atol : float
        Absolute tolerance [m kg^0.5] (mixed test ``err_i <= atol + rtol |y_i|``, RMS norm).
    h0 : float
        First step [s]; h0 <= 0 picks it (Hairer, Norsett & Wanner II.4).
    hmax : float
        Largest step [s].
    tip_limit : float
        Tip deflection [m] that stops the run (status code for unbounded).
    max_steps : int
        Largest number of accepted steps.
    Y : numpy.ndarray
        Output (len(t_eval), 2N), the state at t_eval.

    Returns
    -------
    tuple
        (status code, rows of Y written, last step size [s], accepted steps); status 0 is
        a run that reached t_eval[-1].

    Examples
    --------
    A free decay over one damped period T_d falls by exp(-zeta omega T_d) = 0.93910:

    >>> import numpy as np
    >>> import fcrm
    >>> from fcrm.excitation import axial
    >>> from fcrm.simulate import dopri5
    >>> from fcrm.simulate.rhs import model_tuple
    >>> rom = fcrm.build_rom(fcrm.load_config(), modes=1)
    >>> w, z = rom.natural_frequencies[0], rom.damping_ratios[0]
    >>> td = 2 * np.pi / (w * np.sqrt(1 - z * z))
    >>> Y = np.zeros((2, 2))
    >>> dopri5(model_tuple(rom), axial(0.0, 1.0).pack(), np.array([1e-4, 0.0]), 0.0,
    ...        np.array([0.0, td]), 1e-10, 1e-14, 0.0, 1.0, 1.0, 10**6, Y)[:2]
    (0, 2)
    >>> print(f"{Y[1, 0] / Y[0, 0]:.5f}")
    0.93910
    """
    n2 = y0.shape[0]
    _check_sizes(mdl, n2, Y)
    return _adaptive(mdl, exc, y0.copy(), t0, t_eval, rtol, atol, h0, hmax, tip_limit,
                     max_steps, Y, np.zeros((7, n2)), np.empty(n2), np.empty(n2),
                     np.empty((1, n2)), np.empty((n2 // 2, n2 // 2 + 1)))


@numba.njit(cache=True)
def dop853(mdl: tuple, exc: tuple, y0: np.ndarray, t0: float, t_eval: np.ndarray,
           rtol: float, atol: float, h0: float, hmax: float, tip_limit: float,
           max_steps: int, Y: np.ndarray) -> tuple[int, int, float, int]:
    """As `dopri5`, with the Dormand-Prince 8(5,3) pair and its 7th-order dense output.

    The method of scipy's DOP853: same tableau, error norm and step-size control.

    Parameters
    ----------
    mdl : tuple
        The compiled model, `fcrm.simulate.rhs.model_tuple` of a ReducedOrderModel.
    exc : tuple
        The base motion, `fcrm.excitation.BaseMotion.pack` (harm, seg, rip, mv).
    y0 : numpy.ndarray
        Initial state [q, q'] (2N,) [m kg^0.5, m kg^0.5 / s].
    t0 : float
        Initial time [s].
    t_eval : numpy.ndarray
        Increasing output times [s], t_eval[0] >= t0.
    rtol : float
        Relative tolerance [-].
    atol : float
        Absolute tolerance [m kg^0.5] (mixed test ``err_i <= atol + rtol |y_i|``, RMS norm).
    h0 : float
        First step [s]; h0 <= 0 picks it (Hairer, Norsett & Wanner II.4).
    hmax : float
        Largest step [s].
    tip_limit : float
        Tip deflection [m] that stops the run (status code for unbounded).
    max_steps : int
        Largest number of accepted steps.
    Y : numpy.ndarray
        Output (len(t_eval), 2N), the state at t_eval.

    Returns
    -------
    tuple
        (status code, rows of Y written, last step size [s], accepted steps); status 0 is
        a run that reached t_eval[-1].

    Examples
    --------
    Half a damped period after release the free decay is at -exp(-zeta omega T_d / 2):

    >>> import numpy as np
    >>> import fcrm
    >>> from fcrm.excitation import axial
    >>> from fcrm.simulate import dop853
    >>> from fcrm.simulate.rhs import model_tuple
    >>> one = fcrm.build_rom(fcrm.load_config(), modes=1)
    >>> zw = one.damping_ratios[0] * one.natural_frequencies[0]
    >>> half = np.pi / np.sqrt(one.natural_frequencies[0]**2 - zw**2)
    >>> out = np.zeros((2, 2))
    >>> status = dop853(model_tuple(one), axial(0.0, 1.0).pack(), np.array([1e-4, 0.0]), 0.0,
    ...                 np.array([0.0, half]), 1e-10, 1e-14, 0.0, 1.0, 1.0, 10**6, out)[0]
    >>> print(status, f"{out[1, 0] / out[0, 0]:.6f} vs {-np.exp(-zw * half):.6f}")
    0 -0.969071 vs -0.969071
    """
    n2 = y0.shape[0]
    _check_sizes(mdl, n2, Y)
    return _adaptive(mdl, exc, y0.copy(), t0, t_eval, rtol, atol, h0, hmax, tip_limit,
                     max_steps, Y, np.zeros((16, n2)), np.empty(n2), np.empty(n2),
                     np.empty((7, n2)), np.empty((n2 // 2, n2 // 2 + 1)))


@numba.njit(cache=True, _nrt=False)
def rk4_step(mdl: tuple, exc: tuple, t: float, y: np.ndarray, h: float, k1: np.ndarray,
             k2: np.ndarray, k3: np.ndarray, k4: np.ndarray, ys: np.ndarray,
             mw: np.ndarray) -> bool:
    """One classical RK4 step of size h [s], y updated in place; False on failure.
    (k1 stage derivative, k2 weighted sum; k3, k4 unused: one call site of the inlined
    right-hand side instead of four keeps the compiled code small.)"""
    n2 = 2 * mdl[12].ndim  # static: the loops unroll
    ok = True
    for i in range(n2):
        ys[i] = y[i]
        k2[i] = 0.0
    for s in range(4):
        ok &= state_derivative(t + _RK4_C[s] * h, ys, mdl, exc, k1, mw)
        w = _RK4_W[s]
        c = _RK4_C[s + 1] * h
        for i in range(n2):
            k2[i] += w * k1[i]
            ys[i] = y[i] + c * k1[i]
    for i in range(n2):
        y[i] += h * k2[i]
    return ok


@numba.njit(cache=True, _nrt=False)
def _rk4_loop(mdl: tuple, exc: tuple, y: np.ndarray, t0: float, h: float, nsteps: int,
              stride: int, tip_limit: float, Y: np.ndarray, record: bool, k1: np.ndarray,
              k2: np.ndarray, k3: np.ndarray, k4: np.ndarray, ys: np.ndarray,
              mw: np.ndarray) -> tuple[int, int]:
    """nsteps RK4 steps from (t0, y) (y updated); with record, Y[k] = state at t0 + k stride h
    (Y[0] = y). Returns (status, rows written)."""
    n2 = 2 * mdl[12].ndim  # static: the stage loops unroll
    tip = mdl[7]
    io = 0
    if record:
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
        if record and (k + 1) % stride == 0:
            for i in range(n2):
                Y[io, i] = y[i]
            io += 1
    return OK, io


@numba.njit(cache=True)
def rk4(mdl: tuple, exc: tuple, y0: np.ndarray, t0: float, h: float, nsteps: int,
        stride: int, tip_limit: float, Y: np.ndarray) -> tuple[int, int]:
    """Take nsteps fixed classical RK4 steps of h [s] (compiled).

    Parameters
    ----------
    mdl : tuple
        The compiled model, `fcrm.simulate.rhs.model_tuple` of a ReducedOrderModel.
    exc : tuple
        The base motion, `fcrm.excitation.BaseMotion.pack` (harm, seg, rip, mv).
    y0 : numpy.ndarray
        Initial state [q, q'] (2N,) [m kg^0.5, m kg^0.5 / s].
    t0 : float
        Initial time [s].
    h : float
        Step [s].
    nsteps : int
        Number of steps.
    stride : int
        Steps between output rows: Y[k] is the state at t0 + k stride h.
    tip_limit : float
        Tip deflection [m] that stops the run.
    Y : numpy.ndarray
        Output (nsteps // stride + 1, 2N).

    Returns
    -------
    tuple of int
        (status code, rows of Y written); status 0 is a completed run.

    Examples
    --------
    400 steps per damped period reproduce the free decay exp(-zeta omega k T_d) to 1e-6:

    >>> import numpy as np
    >>> import fcrm
    >>> from fcrm.excitation import axial
    >>> from fcrm.simulate import rk4
    >>> from fcrm.simulate.rhs import model_tuple
    >>> m1 = fcrm.build_rom(fcrm.load_config(), modes=1)
    >>> period = 2 * np.pi / (m1.natural_frequencies[0] * np.sqrt(1 - m1.damping_ratios[0]**2))
    >>> rows = np.zeros((3, 2))
    >>> rk4(model_tuple(m1), axial(0.0, 1.0).pack(), np.array([1e-4, 0.0]), 0.0, period / 400,
    ...     800, 400, 1.0, rows)
    (0, 3)
    >>> print((rows[:, 0] / rows[0, 0]).round(5))
    [1.      0.9391  0.88191]
    """
    n2 = y0.shape[0]
    _check_sizes(mdl, n2, Y)
    return _rk4_loop(mdl, exc, y0.copy(), t0, h, nsteps, stride, tip_limit, Y, True,
                     np.empty(n2), np.empty(n2), np.empty(n2), np.empty(n2), np.empty(n2),
                     np.empty((n2 // 2, n2 // 2 + 1)))


@numba.njit(cache=True, parallel=True)
def rk4_batch(mdl: tuple, harm: np.ndarray, seg: np.ndarray, rip: np.ndarray, mv: np.ndarray,
              Y0: np.ndarray, t0: float, h: np.ndarray, nsteps: int, tip_limit: float,
              Yend: np.ndarray, status: np.ndarray) -> None:
    """Run B independent fixed-step RK4 integrations in parallel (compiled, prange).

    Run b uses the harmonic rows harm[b] and the step h[b]; all share the move.

    Parameters
    ----------
    mdl : tuple
        The compiled model, `fcrm.simulate.rhs.model_tuple` of a ReducedOrderModel.
    harm : numpy.ndarray
        Harmonic rows per run (B, nh, 4), see `fcrm.excitation.kernel.harmonic_acceleration`.
    seg : numpy.ndarray
        The shared move's segments (`fcrm.excitation.BaseMotion.pack`).
    rip : numpy.ndarray
        The shared move's servo-ripple rows.
    mv : numpy.ndarray
        The shared move's header (mv[0] = 0: no move).
    Y0 : numpy.ndarray
        Initial states (B, 2N) [m kg^0.5, m kg^0.5 / s].
    t0 : float
        Initial time [s].
    h : numpy.ndarray
        Step of each run (B,) [s].
    nsteps : int
        Steps of every run.
    tip_limit : float
        Tip deflection [m] that stops a run.
    Yend : numpy.ndarray
        Output: final states (B, 2N).
    status : numpy.ndarray
        Output: status code of each run (B,), 0 for a completed run.

    Returns
    -------
    None
        The results are written into Yend and status.

    Examples
    --------
    Two free decays, one started twice as far out: the arm is linear at 0.1 mm, so the
    final states scale by 2.

    >>> import numpy as np
    >>> import fcrm
    >>> from fcrm.excitation import axial
    >>> from fcrm.simulate import rk4_batch
    >>> from fcrm.simulate.rhs import model_tuple
    >>> _, seg, rip, mv = axial(0.0, 1.0).pack()
    >>> harm = np.zeros((2, 1, 4))  # no harmonics
    >>> y0 = np.array([[1e-5, 0.0], [2e-5, 0.0]])
    >>> yend, st = np.zeros((2, 2)), np.zeros(2, dtype=np.int64)
    >>> rk4_batch(model_tuple(fcrm.build_rom(fcrm.load_config(), modes=1)), harm, seg, rip, mv,
    ...           y0, 0.0, np.array([1e-4, 1e-4]), 1000, 1.0, yend, st)
    >>> st.tolist(), f"{yend[1, 0] / yend[0, 0]:.6f}"
    ([0, 0], '2.000000')
    """
    nb = Y0.shape[0]
    n2 = Y0.shape[1]
    _check_sizes(mdl, n2, Yend)
    for b in prange(nb):
        y = Y0[b].copy()
        st, _ = _rk4_loop(mdl, (harm[b], seg, rip, mv), y, t0, h[b], nsteps, 1, tip_limit,
                          Yend, False, np.empty(n2), np.empty(n2), np.empty(n2),
                          np.empty(n2), np.empty(n2), np.empty((n2 // 2, n2 // 2 + 1)))
        for i in range(n2):
            Yend[b, i] = y[i]
        status[b] = st
