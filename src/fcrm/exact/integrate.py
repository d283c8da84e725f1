"""Time integration of the geometrically exact model: compiled Dormand-Prince 5(4).

`dopri5_exact` is the classical embedded pair with step-size control and the 4th-order dense
output (Hairer, Norsett & Wanner, Solving ODEs I, II.4-II.6), calling `exact_rhs`. A run stops
with a status instead of producing NaN:

    OK = 0, DIVERGED = 1 (|theta(L)| > theta_limit: the arm folded past the limit angle),
    NONFINITE = 2, STEP_FAIL = 3 (step underflow / budget)
"""

from __future__ import annotations

import math

import numba
import numpy as np

from fcrm.exact.model import exact_rhs
from fcrm.runge_kutta import DP5_A, DP5_C, DP5_E, DP5_EXPONENT, DP5_P, accept_factor, reject_factor

OK, DIVERGED, NONFINITE, STEP_FAIL = 0, 1, 2, 3
STATUS_TEXT = {OK: "ok", DIVERGED: "tip rotation exceeded the limit angle",
               NONFINITE: "state became non-finite",
               STEP_FAIL: "step size underflow or step budget exhausted"}

# the tableau and the step-size control are fcrm.runge_kutta's (one home for every model);
# the error row's sign is immaterial (squared in the norm); the dense-output weights r4 are
# the last column of DP5_P
_C, _A, _E = DP5_C, DP5_A, DP5_E
_D = np.ascontiguousarray(DP5_P[:, 3])


# same shape as fcrm.simulate.rhs.tip_value: fcrm.exact may not import fcrm.simulate
@numba.njit(cache=True)
def _tip_angle(y: np.ndarray, ptip: np.ndarray) -> float:
    a = 0.0
    for i in range(ptip.shape[0]):
        a += ptip[i] * y[i]
    return a


@numba.njit(cache=True)
def _status(y: np.ndarray, ptip: np.ndarray, limit: float) -> int:
    for i in range(y.shape[0]):
        if not math.isfinite(y[i]):
            return NONFINITE
    if abs(_tip_angle(y, ptip)) > limit:
        return DIVERGED
    return OK


@numba.njit(cache=True)
def _dense(y: np.ndarray, K: np.ndarray, h: float, th: float, out: np.ndarray) -> None:
    """Shampine's continuous extension of DOPRI5 (as in Hairer's dopri5.f, contd5)."""
    n2 = y.shape[0]
    th1 = 1.0 - th
    for i in range(n2):
        ydiff = h * (35 / 384 * K[0, i] + 500 / 1113 * K[2, i] + 125 / 192 * K[3, i]
                     - 2187 / 6784 * K[4, i] + 11 / 84 * K[5, i])
        bspl = h * K[0, i] - ydiff
        r3 = ydiff - h * K[6, i] - bspl
        d = 0.0
        for s in range(7):
            d += _D[s] * K[s, i]
        r4 = h * d
        out[i] = y[i] + th * (ydiff + th1 * (bspl + th * (r3 + th1 * r4)))


@numba.njit(cache=True)
def dopri5_exact(mdl: tuple, harm: np.ndarray, y0: np.ndarray, t0: float,
                 t_eval: np.ndarray, rtol: float, atol: float, h0: float, hmax: float,
                 theta_limit: float, max_steps: int, Y: np.ndarray
                 ) -> tuple[int, int, float, int]:
    """Integrate y = [q, q'] from (t0, y0), writing the state at increasing t_eval into Y.

    Compiled Dormand-Prince 5(4) on the exact model; the error norm is the RMS of
    ``err_i / (atol + rtol max(abs(y_i), abs(y_i new)))``.

    Parameters
    ----------
    mdl : tuple
        The compiled model, `ExactModel.as_tuple`.
    harm : numpy.ndarray or tuple
        Harmonic rows (nh, 4) or a packed `fcrm.excitation.BaseMotion`.
    y0 : numpy.ndarray
        Initial state [q, q'] (2N,) [m kg^1/2, m kg^1/2 / s].
    t0 : float
        Initial time [s].
    t_eval : numpy.ndarray
        Increasing output times [s].
    rtol : float
        Relative tolerance [-].
    atol : float
        Absolute tolerance [m kg^1/2].
    h0 : float
        First step [s]; h0 <= 0 chooses it.
    hmax : float
        Largest step [s].
    theta_limit : float
        Tip rotation [rad] that stops the run.
    max_steps : int
        Largest number of accepted steps.
    Y : numpy.ndarray
        Output (len(t_eval), 2N).

    Returns
    -------
    tuple
        (status code, rows of Y written, last step [s], accepted steps); status 0 is a run
        that reached t_eval[-1].

    Examples
    --------
    At 0.1 mm the exact arm is linear: over one damped period a free decay falls by
    exp(-zeta omega T_d) = 0.93910 (omega = 44.5238 rad/s, zeta = 0.01).

    >>> import numpy as np
    >>> import fcrm
    >>> from fcrm.exact import build_exact_model, dopri5_exact
    >>> ex = build_exact_model(fcrm.load_config(), modes=1)
    >>> wd = ex.natural_frequencies[0] * np.sqrt(1 - ex.damping_ratios[0]**2)
    >>> Y = np.zeros((2, 2))
    >>> dopri5_exact(ex.as_tuple(), np.zeros((0, 4)), np.array([1e-5, 0.0]), 0.0,
    ...              np.array([0.0, 2 * np.pi / wd]), 1e-10, 1e-15, 0.0, 1e-2, np.pi, 10**6, Y)[:2]
    (0, 2)
    >>> print(f"{Y[1, 0] / Y[0, 0]:.5f}")
    0.93910
    """
    n2 = y0.shape[0]
    n = n2 // 2
    nq = mdl[3].shape[1]
    ws = (np.empty((2 * n + 2, nq)), np.empty(2 * n + 2), np.empty((4, nq)),
          np.empty((n, n + 1)))
    ptip = mdl[4]
    K = np.zeros((7, n2))
    y = y0.copy()
    ys = np.empty(n2)
    nt = t_eval.shape[0]
    if nt == 0:
        return OK, 0, h0, 0
    t = t0
    t_end = t_eval[nt - 1]
    io = 0
    while io < nt and t_eval[io] <= t0:
        Y[io, :] = y0
        io += 1
    st = _status(y, ptip, theta_limit)
    if st != OK:
        return st, io, h0, 0
    if not exact_rhs(t, y, mdl, harm, ws, K[0]):
        return NONFINITE, io, h0, 0
    h = h0
    if h <= 0.0:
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
    # the step loop mirrors fcrm.simulate.integrators._adaptive (same tableau and controller
    # from fcrm.runge_kutta) around a different right-hand side and stage arithmetic, kept so
    # that the exact model's numbers stay as they were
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
        ok = True
        for s in range(1, 7):
            for i in range(n2):
                acc = y[i]
                for r in range(s):
                    acc += h * _A[s, r] * K[r, i]
                ys[i] = acc
            if not exact_rhs(t + _C[s] * h, ys, mdl, harm, ws, K[s]):
                ok = False
                break
        err = 0.0
        if ok:
            for i in range(n2):
                e = 0.0
                for s in range(7):
                    e += _E[s] * K[s, i]
                sc = atol + rtol * max(abs(y[i]), abs(ys[i]))
                err += (h * e / sc) ** 2
            err = math.sqrt(err / n2)
            ok = math.isfinite(err)
        if not ok:
            h *= 0.25
            continue
        if err > 1.0:
            h *= reject_factor(err, DP5_EXPONENT)
            continue
        tn = t_end if last else t + h
        while io < nt and t_eval[io] <= tn:
            _dense(y, K, h, (t_eval[io] - t) / h, Y[io])
            io += 1
        t = tn
        for i in range(n2):
            y[i] = ys[i]  # stage 7 is the 5th-order solution (FSAL)
            K[0, i] = K[6, i]
        nacc += 1
        st = _status(y, ptip, theta_limit)
        if st != OK:
            return st, io, h, nacc
        if not last:
            # (no cap after a rejection here, unlike fcrm.simulate's: numbers kept as they were)
            h *= accept_factor(err, DP5_EXPONENT)
    return OK, io, h, nacc


def harmonic_rows(axial: tuple | None, lateral: tuple | None) -> np.ndarray:
    """Pack harmonic base accelerations as the (nh, 4) rows of the compiled kernels.

    Parameters
    ----------
    axial : tuple or None
        (amplitude [m/s^2], frequency [Hz][, phase rad]) of Rx''.
    lateral : tuple or None
        Likewise for Ry''.

    Returns
    -------
    numpy.ndarray
        (nh, 4) rows (direction 0 axial / 1 lateral, amplitude [m/s^2], angular frequency
        [rad/s], phase [rad]).

    Examples
    --------
    >>> from fcrm.exact import harmonic_rows
    >>> harmonic_rows((25.0, 14.17), None).round(3).tolist()
    [[0.0, 25.0, 89.033, 0.0]]
    """
    rows = []
    for d, spec in ((0.0, axial), (1.0, lateral)):
        if spec is None:
            continue
        vals = [float(v) for v in spec]
        if len(vals) not in (2, 3) or not all(math.isfinite(v) for v in vals):
            from fcrm.errors import FcrmInputError
            name = "axial" if d == 0.0 else "lateral"
            raise FcrmInputError(f"{name}: expected finite (amplitude_m_s2, frequency_hz)")
        if vals[1] < 0:
            from fcrm.errors import FcrmInputError
            raise FcrmInputError("frequency_hz: must be >= 0")
        rows.append([d, vals[0], 2 * math.pi * vals[1], vals[2] if len(vals) == 3 else 0.0])
    return np.array(rows, dtype=np.float64).reshape(-1, 4)
