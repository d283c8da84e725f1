"""The one home of the explicit Runge-Kutta tableaux, their step-size control and the stepping
kernels generated from them.

The kernels (`rk4_step`, `rk4_loop`, `adaptive` for DOPRI5 / DOP853 with dense output) are
written once, against three model hooks that each model module binds for the type of its
numba model tuple with ``numba.extending.overload(..., inline="always")``:

* ``rhs(t, y, mdl, exc, dy, ws) -> bool``: dy/dt into dy (False on failure), ws the model's
  work arrays: fcrm.simulate.rhs.state_derivative (cubic), fcrm.exact.model.exact_rhs;
* ``state_size(mdl, y) -> int``: 2N (a compile-time constant for the cubic model, so the
  small loops unroll);
* ``stop_value(mdl, y) -> float``: the quantity a run stops on when |.| passes the limit
  (tip deflection of the cubic model, tip rotation of the exact one).

numba compiles each kernel once per model type, with that model's right-hand side inlined
(what a hand-written kernel per model did), and caches it (cache=True: the binding is
resolved by type, no closure). A dispatcher passed as an argument instead was measured 40 %
slower per RK4 step at N = 3 (not inlined). Note on the cache: a cached kernel keeps the
machine code of the right-hand side it inlined, and numba checks only this file; after
changing a model's right-hand side, delete fcrm/__pycache__/runge_kutta.*.nb[ic] too.

* RK4: classical fixed-step Runge-Kutta, nodes RK4_C (with a trailing 0 so that a stage loop
  can read the next node) and weights RK4_W.
* DP5: Dormand-Prince 5(4) (Hairer, Norsett & Wanner, Solving ODEs I, II.5): nodes DP5_C,
  matrix DP5_A (row 6 = the 5th-order weights, FSAL), error row DP5_E = b4 - b5 (only its
  square enters the RMS error norm, so the sign is a convention), dense output DP5_P:
  y(t + th h) = y + h sum_s K_s sum_j P[s, j] th^(j+1) (Shampine's 4th-order interpolant,
  the one of Hairer's contd5 and scipy's RK45; its last column is the r4 weight row).
* DOP853: Dormand-Prince 8(5,3), read from scipy (the method of scipy's DOP853): 12 stages,
  the 13th is f(t + h, y_new) (FSAL), 3 more for the 7th-order dense output.

RK4's stability region reaches 2 sqrt(2) = 2.83 on the imaginary axis: `check_rk4_steps` is
the one guard of the fixed-step callers (a lightly damped mode with omega h past it blows up,
a numerical artefact that would be reported as an unbounded response).

Step-size control (Hairer, Norsett & Wanner II.4): `reject_factor` after a rejected step,
`accept_factor` after an accepted one, with SAFETY, MIN_FACTOR, MAX_FACTOR.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from scipy.integrate._ivp import dop853_coefficients as _d853

from fcrm.errors import FcrmInputError

RK4_C = np.array([0.0, 0.5, 0.5, 1.0, 0.0])
RK4_W = np.array([1.0, 2.0, 2.0, 1.0]) / 6.0

DP5_C = np.array([0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0, 1.0])
DP5_A = np.zeros((7, 6))
DP5_A[1, :1] = [1 / 5]
DP5_A[2, :2] = [3 / 40, 9 / 40]
DP5_A[3, :3] = [44 / 45, -56 / 15, 32 / 9]
DP5_A[4, :4] = [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729]
DP5_A[5, :5] = [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656]
DP5_A[6, :6] = [35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84]
DP5_B = DP5_A[6].copy()
DP5_E = np.array([-71 / 57600, 0.0, 71 / 16695, -71 / 1920, 17253 / 339200, -22 / 525,
                  1 / 40])
DP5_P = np.array([
    [1.0, -8048581381 / 2820520608, 8663915743 / 2820520608, -12715105075 / 11282082432],
    [0.0, 0.0, 0.0, 0.0],
    [0.0, 131558114200 / 32700410799, -68118460800 / 10900136933,
     87487479700 / 32700410799],
    [0.0, -1754552775 / 470086768, 14199869525 / 1410260304, -10690763975 / 1880347072],
    [0.0, 127303824393 / 49829197408, -318862633887 / 49829197408,
     701980252875 / 199316789632],
    [0.0, -282668133 / 205662961, 2019193451 / 616988883, -1453857185 / 822651844],
    [0.0, 40617522 / 29380423, -110615467 / 29380423, 69997945 / 29380423]])
DP5_EXPONENT = -1.0 / 5.0

DOP853_STAGES = _d853.N_STAGES
DOP853_A = np.ascontiguousarray(_d853.A, dtype=np.float64)
DOP853_C = np.ascontiguousarray(_d853.C, dtype=np.float64)
DOP853_E3 = np.ascontiguousarray(_d853.E3, dtype=np.float64)
DOP853_E5 = np.ascontiguousarray(_d853.E5, dtype=np.float64)
DOP853_D = np.ascontiguousarray(_d853.D, dtype=np.float64)
DOP853_EXPONENT = -1.0 / 8.0
assert DOP853_STAGES == 12 and DOP853_A.shape == (16, 16) and DOP853_D.shape == (4, 16)

SAFETY, MIN_FACTOR, MAX_FACTOR = 0.9, 0.2, 10.0
OK, DIVERGED, NONFINITE, STEP_FAIL = 0, 1, 2, 3  # the kernels' status codes
# stage ranges for `stages`: DP5 1..6, DOP853 1..12 and its dense-output stages 13..15 (read
# from an array: integer constants would be typed as literals, one compilation per value)
_RANGES = np.array([[1, 7], [1, DOP853_STAGES + 1], [DOP853_STAGES + 1, 16]], dtype=np.int64)
RK4_MAX_WH = 2.5  # largest omega h accepted: 2 sqrt(2) with a margin


def check_rk4_steps(omega_max_rad_s: float, period_s: float, samples_per_period: int) -> None:
    """Refuse samples_per_period fixed RK4 steps per period_s [s] past RK4's stability limit.

    Parameters
    ----------
    omega_max_rad_s : float
        The model's highest natural frequency [rad/s].
    period_s : float
        The longest excitation period integrated [s].
    samples_per_period : int
        RK4 steps per period.

    Raises
    ------
    FcrmInputError
        Naming samples_per_period, with the number of steps needed (omega h <= 2).
    """
    if omega_max_rad_s * period_s / samples_per_period > RK4_MAX_WH:
        need = math.ceil(omega_max_rad_s * period_s / 2.0)
        raise FcrmInputError(
            f"samples_per_period: {samples_per_period} rk4 steps per excitation period "
            f"({period_s:.4g} s) are unstable for the highest mode "
            f"({omega_max_rad_s / (2 * math.pi):.4g} Hz); use >= {need} or method='dopri5'")


@numba.njit(cache=True, _nrt=False, inline="always")
def reject_factor(err: float, expo: float) -> float:
    """Step-size factor after a rejected step with error norm err > 1 (expo = -1/(q+1))."""
    return max(MIN_FACTOR, SAFETY * err ** expo)


@numba.njit(cache=True, _nrt=False, inline="always")
def accept_factor(err: float, expo: float) -> float:
    """Step-size factor after an accepted step with error norm err <= 1."""
    return MAX_FACTOR if err == 0.0 else min(MAX_FACTOR, SAFETY * err ** expo)


# --- model hooks (bound per model type by numba.extending.overload in the model modules) ----

def rhs(t, y, mdl, exc, dy, ws):  # pragma: no cover (compiled only)
    """dy/dt of the state y at time t [s] into dy; False on a failed evaluation."""
    raise NotImplementedError("bound per model by numba.extending.overload")


def state_size(mdl, y):  # pragma: no cover (compiled only)
    """2N, the state size of the model."""
    raise NotImplementedError("bound per model by numba.extending.overload")


def stop_value(mdl, y):  # pragma: no cover (compiled only)
    """The quantity a run stops on when its magnitude passes the limit."""
    raise NotImplementedError("bound per model by numba.extending.overload")


# --- explicit Runge-Kutta kernels ------------------------------------------------------------

@numba.njit(cache=True, _nrt=False)
def weighted_sum(w: np.ndarray, y: np.ndarray) -> float:
    """sum_i w[i] y[i] over the length of w (a linear tip value of the state y)."""
    a = 0.0
    for i in range(w.shape[0]):
        a += w[i] * y[i]
    return a


# inlined: a call would pass the whole model tuple (13 array structs for the cubic model) once
# per step
@numba.njit(cache=True, _nrt=False, inline="always")
def check_state(y: np.ndarray, mdl: tuple, limit: float) -> int:
    """NONFINITE for a non-finite state, DIVERGED when |stop_value| > limit, else OK."""
    for i in range(y.shape[0]):
        if not math.isfinite(y[i]):
            return NONFINITE
    if abs(stop_value(mdl, y)) > limit:
        return DIVERGED
    return OK


@numba.njit(cache=True, _nrt=False)
def rhs_once(t: float, y: np.ndarray, mdl: tuple, exc: tuple, dy: np.ndarray,
             ws) -> bool:
    """rhs out of line, for the calls made once per run (compile size)."""
    return rhs(t, y, mdl, exc, dy, ws)


@numba.njit(cache=True, _nrt=False)
def initial_step(order: int, mdl: tuple, exc: tuple, t: float, y: np.ndarray,
                 f0: np.ndarray, ys: np.ndarray, f1: np.ndarray, ws,
                 rtol: float, atol: float, span: float) -> float:
    """Starting step [s] (Hairer, Norsett & Wanner II.4; scipy's select_initial_step)."""
    n2 = state_size(mdl, y)  # static for the cubic model: the loops unroll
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
    if not rhs_once(t + h0, ys, mdl, exc, f1, ws):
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
def stages(mdl: tuple, exc: tuple, t: float, h: float, y: np.ndarray, K: np.ndarray,
           ys: np.ndarray, ws, A: np.ndarray, C: np.ndarray, s0: int,
           s1: int) -> bool:
    """Explicit Runge-Kutta stages s0 .. s1-1: K[s] = f(t + C[s] h, y + h sum_r A[s, r] K[r]).
    The one place (per method family) where the right-hand side is inlined."""
    n2 = state_size(mdl, y)  # static for the cubic model: the loops unroll
    for s in range(s0, s1):
        for i in range(n2):
            acc = 0.0
            for r in range(s):
                acc += A[s, r] * K[r, i]
            ys[i] = y[i] + h * acc
        if not rhs(t + C[s] * h, ys, mdl, exc, K[s], ws):
            return False
    return True


@numba.njit(cache=True, _nrt=False)
def dp5_attempt(mdl: tuple, exc: tuple, t: float, h: float, y: np.ndarray, K: np.ndarray,
                ys: np.ndarray, ynew: np.ndarray, ws, rtol: float,
                atol: float) -> float:
    """One DP5(4) step of h [s] from (t, y) with K[0] = f(t, y): ynew, K[1..6] (K[6] =
    f(t + h, ynew), FSAL); returns the RMS error norm, inf on a failed evaluation."""
    n2 = state_size(mdl, y)  # static for the cubic model: the loops unroll
    if not stages(mdl, exc, t, h, y, K, ys, ws, DP5_A, DP5_C, _RANGES[0, 0], _RANGES[0, 1]):
        return np.inf
    err = 0.0
    for i in range(n2):
        ynew[i] = ys[i]  # stage 7 is evaluated at the 5th-order solution (FSAL)
        e = 0.0
        for s in range(7):
            e += DP5_E[s] * K[s, i]
        sc = atol + rtol * max(abs(y[i]), abs(ynew[i]))
        err += (h * e / sc) ** 2
    err = math.sqrt(err / n2)
    return err if math.isfinite(err) else np.inf


@numba.njit(cache=True, _nrt=False, inline="always")
def dp5_eval(K: np.ndarray, y: np.ndarray, h: float, th: float, Y: np.ndarray, io: int,
             n2: int) -> None:
    for i in range(n2):
        acc = 0.0
        for s in range(7):
            ps = DP5_P[s, 0] * th + (DP5_P[s, 1] + (DP5_P[s, 2] + DP5_P[s, 3] * th) * th) * th * th
            acc += K[s, i] * ps
        Y[io, i] = y[i] + h * acc


@numba.njit(cache=True, _nrt=False)
def dop853_attempt(mdl: tuple, exc: tuple, t: float, h: float, y: np.ndarray,
                   K: np.ndarray, ys: np.ndarray, ynew: np.ndarray, ws,
                   rtol: float, atol: float) -> float:
    """One DOP853 step of h [s] from (t, y) with K[0] = f(t, y): ynew, K[1..12] (K[12] =
    f(t + h, ynew), FSAL); returns scipy's combined 5th / 3rd-order error norm, inf on a
    failed evaluation."""
    n2 = state_size(mdl, y)  # static for the cubic model: the loops unroll
    # stage 12 (row 12 of A8 = the weights) is evaluated at y_new: FSAL
    if not stages(mdl, exc, t, h, y, K, ys, ws, DOP853_A, DOP853_C, _RANGES[1, 0], _RANGES[1, 1]):
        return np.inf
    for i in range(n2):
        ynew[i] = ys[i]
    e5 = 0.0
    e3 = 0.0
    for i in range(n2):
        sc = atol + rtol * max(abs(y[i]), abs(ynew[i]))
        a5 = 0.0
        a3 = 0.0
        for s in range(DOP853_STAGES + 1):
            a5 += DOP853_E5[s] * K[s, i]
            a3 += DOP853_E3[s] * K[s, i]
        e5 += (a5 / sc) ** 2
        e3 += (a3 / sc) ** 2
    if e5 == 0.0 and e3 == 0.0:
        return 0.0
    err = abs(h) * e5 / math.sqrt((e5 + 0.01 * e3) * n2)
    return err if math.isfinite(err) else np.inf


@numba.njit(cache=True, _nrt=False)
def dop853_dense(mdl: tuple, exc: tuple, t: float, h: float, y: np.ndarray,
                 ynew: np.ndarray, K: np.ndarray, ys: np.ndarray, F: np.ndarray,
                 ws) -> bool:
    """The 7th-order interpolant of the accepted step (t, y) -> (t + h, ynew) into F (7, 2N)
    (three more stages, K[13..15])."""
    n2 = state_size(mdl, y)  # static for the cubic model: the loops unroll
    if not stages(mdl, exc, t, h, y, K, ys, ws, DOP853_A, DOP853_C, _RANGES[2, 0], _RANGES[2, 1]):
        return False
    for i in range(n2):
        dy = ynew[i] - y[i]
        F[0, i] = dy
        F[1, i] = h * K[0, i] - dy
        F[2, i] = 2.0 * dy - h * (K[DOP853_STAGES, i] + K[0, i])
        for j in range(4):
            acc = 0.0
            for s in range(16):
                acc += DOP853_D[j, s] * K[s, i]
            F[3 + j, i] = h * acc
    return True


@numba.njit(cache=True, _nrt=False, inline="always")
def dop853_eval(F: np.ndarray, y: np.ndarray, x: float, Y: np.ndarray, io: int,
                n2: int) -> None:
    for i in range(n2):
        acc = 0.0
        for j in range(6, -1, -1):
            acc += F[j, i]
            acc *= x if (6 - j) % 2 == 0 else 1.0 - x
        Y[io, i] = y[i] + acc


@numba.njit(cache=True, _nrt=False)
def adaptive(mdl: tuple, exc: tuple, y: np.ndarray, t0: float,
             t_eval: np.ndarray, rtol: float, atol: float, h0: float, hmax: float,
             tip_limit: float, max_steps: int, Y: np.ndarray, K: np.ndarray, ys: np.ndarray,
             ynew: np.ndarray, F: np.ndarray, ws) -> tuple[int, int, float, int]:
    """Step-size controlled driver shared by DOP853 (K has 16 rows) and DOPRI5 (7 rows), from
    (t0, y) (y overwritten) to the state at the increasing times t_eval in Y; stops with
    check_state's status (the model's stop_value against tip_limit). One compiled variant
    serves both (the method is a run-time branch per step). Returns (status, rows written,
    last step [s], accepted steps)."""
    eight = K.shape[0] == 16
    n2 = state_size(mdl, y)  # static for the cubic model: the loops unroll
    nt = t_eval.shape[0]
    t = t0
    if nt == 0:
        return OK, 0, h0, 0
    fsal = DOP853_STAGES if eight else 6
    expo = DOP853_EXPONENT if eight else DP5_EXPONENT
    t_end = t_eval[nt - 1]
    io = 0
    while io < nt and t_eval[io] <= t0:
        for i in range(n2):
            Y[io, i] = y[i]
        io += 1
    st = check_state(y, mdl, tip_limit)
    if st != OK:
        return st, io, h0, 0
    if not rhs_once(t, y, mdl, exc, K[0], ws):
        return NONFINITE, io, h0, 0
    h = h0
    if h <= 0.0 and t_end > t:
        h = initial_step(7 if eight else 4, mdl, exc, t, y, K[0], ys, K[1], ws, rtol, atol,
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
            err = dop853_attempt(mdl, exc, t, h, y, K, ys, ynew, ws, rtol, atol)
        else:
            err = dp5_attempt(mdl, exc, t, h, y, K, ys, ynew, ws, rtol, atol)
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
                    if not dop853_dense(mdl, exc, t, h, y, ynew, K, ys, F, ws):
                        return NONFINITE, io, h, nacc
                    dense = True
                dop853_eval(F, y, th, Y, io, n2)
            else:
                dp5_eval(K, y, h, th, Y, io, n2)
            io += 1
        t = tn
        for i in range(n2):
            y[i] = ynew[i]
            K[0, i] = K[fsal, i]
        nacc += 1
        st = check_state(y, mdl, tip_limit)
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
def run_adaptive(mdl: tuple, exc: tuple, y0: np.ndarray, t0: float, t_eval: np.ndarray,
                 rtol: float, atol: float, h0: float, hmax: float, limit: float,
                 max_steps: int, Y: np.ndarray, eight: bool, ws) -> tuple[int, int, float, int]:
    """`adaptive` from (t0, y0) (y0 kept) with its stage arrays allocated: DOP853 if eight,
    else DOPRI5; ws the model's work arrays. Returns (status, rows, last step [s], steps)."""
    n2 = y0.shape[0]
    return adaptive(mdl, exc, y0.copy(), t0, t_eval, rtol, atol, h0, hmax, limit, max_steps,
                    Y, np.zeros((16 if eight else 7, n2)), np.empty(n2), np.empty(n2),
                    np.empty((7 if eight else 1, n2)), ws)


@numba.njit(cache=True, _nrt=False)
def rk4_step(mdl: tuple, exc: tuple, t: float, y: np.ndarray, h: float, k: np.ndarray,
             acc: np.ndarray, ys: np.ndarray, ws) -> bool:
    """One classical RK4 step (RK4_C, RK4_W) of size h [s], y updated in place; False on a
    failed evaluation. k: the stage derivative, acc: the weighted sum (one call site of the
    inlined right-hand side instead of four keeps the compiled code small)."""
    n2 = state_size(mdl, y)  # static for the cubic model: the loops unroll
    ok = True
    for i in range(n2):
        ys[i] = y[i]
        acc[i] = 0.0
    for s in range(4):
        ok &= rhs(t + RK4_C[s] * h, ys, mdl, exc, k, ws)
        w = RK4_W[s]
        c = RK4_C[s + 1] * h
        for i in range(n2):
            acc[i] += w * k[i]
            ys[i] = y[i] + c * k[i]
    for i in range(n2):
        y[i] += h * acc[i]
    return ok


@numba.njit(cache=True, _nrt=False)
def rk4_loop(mdl: tuple, exc: tuple, y: np.ndarray, t0: float, h: float, nsteps: int,
             stride: int, tip_limit: float, Y: np.ndarray, record: bool, k: np.ndarray,
             acc: np.ndarray, ys: np.ndarray, ws) -> tuple[int, int]:
    """nsteps RK4 steps from (t0, y) (y updated); with record, Y[j] = state at t0 + j stride h
    (Y[0] = y). Stops with check_state's status. Returns (status, rows written)."""
    n2 = state_size(mdl, y)  # static for the cubic model: the loops unroll
    io = 0
    if record:
        for i in range(n2):
            Y[0, i] = y[i]
        io = 1
    st = check_state(y, mdl, tip_limit)
    if st != OK:
        return st, io
    for j in range(nsteps):
        if not rk4_step(mdl, exc, t0 + j * h, y, h, k, acc, ys, ws):
            return NONFINITE, io
        st = check_state(y, mdl, tip_limit)
        if st != OK:
            return st, io
        if record and (j + 1) % stride == 0:
            for i in range(n2):
                Y[io, i] = y[i]
            io += 1
    return OK, io
