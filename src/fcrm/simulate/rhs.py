"""Compiled right-hand side of the reduced-order model and of the base excitation.

Equations (see fcrm.rom_types):

    M(q) q'' = -(C q' + K q - Rx''(t) G q + Ry''(t) f + K3[q,q,q] + E[q,q',q'])

The state is y = [q, q'] (2N). Every function here writes into caller-provided arrays and
allocates nothing, so the integrators can call them millions of times.

The model travels through numba as the tuple ``mdl = (M0, C, K, G, f, K3, E, tip)``; the base
excitation as ``exc = (harm, seg, rip, mv)``:

* harm (nh, 4): rows (direction 0=axial / 1=lateral, amplitude [m/s^2], omega [rad/s], phase)
  giving a cos(omega t + phase).
* seg (ns, 5): piecewise-cubic base position of a point-to-point move, rows
  (t_start [s], x [m], v [m/s], a [m/s^2], jerk [m/s^3]); the last row holds the rest state.
* rip (nr, 5): servo ripple rows (order n of the motor rotation, value, phase, kind, direction):
  kind 0: value is a speed-ripple fraction r, dv = r v sin(n theta + phase);
  kind 1: value is an acceleration amplitude [m/s^2], A sin(n theta + phase) while moving;
  theta = 2 pi x / lead is the motor angle; direction 0 = axial, 1 = lateral.
* mv (3,): (active 0/1, direction 0=axial / 1=lateral, screw lead [m/rev]).
"""

from __future__ import annotations

import math

import numba
import numpy as np

TWO_PI = 2.0 * math.pi


@numba.njit(cache=True, inline="always")
def move_state(t: float, seg: np.ndarray) -> tuple[float, float, float]:
    """Base position [m], speed [m/s] and acceleration [m/s^2] of the move at time t [s]."""
    ns = seg.shape[0]
    if ns == 0:
        return 0.0, 0.0, 0.0
    k = 0
    if t <= seg[0, 0]:
        return seg[0, 1], 0.0, 0.0
    while k + 1 < ns and t >= seg[k + 1, 0]:
        k += 1
    tau = t - seg[k, 0]
    x0, v0, a0, j = seg[k, 1], seg[k, 2], seg[k, 3], seg[k, 4]
    a = a0 + j * tau
    v = v0 + tau * (a0 + 0.5 * j * tau)
    x = x0 + tau * (v0 + tau * (0.5 * a0 + j * tau / 6.0))
    return x, v, a


@numba.njit(cache=True)
def base_acceleration(t: float, harm: np.ndarray, seg: np.ndarray, rip: np.ndarray,
                      mv: np.ndarray) -> tuple[float, float]:
    """(Rx'', Ry'') [m/s^2] at time t [s]: harmonics plus the move with its servo ripple."""
    ax = 0.0
    ay = 0.0
    for h in range(harm.shape[0]):
        val = harm[h, 1] * math.cos(harm[h, 2] * t + harm[h, 3])
        if harm[h, 0] == 0.0:
            ax += val
        else:
            ay += val
    if mv[0] != 0.0:
        x, v, a = move_state(t, seg)
        if mv[1] == 0.0:
            ax += a
        else:
            ay += a
        # ripple at multiples of the motor angle theta = 2 pi x / lead:
        # dv = r v sin(n theta + phi)  ->  d(dv)/dt = r a sin(.) + r v n theta' cos(.)
        thd = TWO_PI * v / mv[2]
        th = TWO_PI * x / mv[2]
        for r in range(rip.shape[0]):
            arg = rip[r, 0] * th + rip[r, 2]
            if rip[r, 3] == 0.0:
                acc = rip[r, 1] * (a * math.sin(arg) + v * rip[r, 0] * thd * math.cos(arg))
            elif v != 0.0:
                acc = rip[r, 1] * math.sin(arg)
            else:
                acc = 0.0
            if rip[r, 4] == 0.0:
                ax += acc
            else:
                ay += acc
    return ax, ay


@numba.njit(cache=True)
def accel_into(y: np.ndarray, ax: float, ay: float, mdl: tuple, out: np.ndarray, off: int,
               mw: np.ndarray) -> bool:
    """q'' of the state y = [q, q'] into out[off:off+N] for base accelerations ax, ay
    [m/s^2]; mw is an (N, N+1) workspace. No slicing, no allocation.

    Solves M(q) q'' = rhs by Gaussian elimination with partial pivoting (N is small).
    Returns False if the mass matrix is singular or the result is not finite.
    """
    M0, C, K, G, f, K3, E, tip = mdl
    n = M0.shape[0]
    for m in range(n):
        s = ay * f[m]
        for l in range(n):
            s += C[m, l] * y[n + l] + (K[m, l] - ax * G[m, l]) * y[l]
            mw[m, l] = M0[m, l]
        for j in range(n):
            qj = y[j]
            for k in range(n):
                qjk = qj * y[k]
                qjvk = qj * y[n + k]
                for l in range(n):
                    e = E[m, j, k, l]
                    s += (K3[m, j, k, l] * qjk * y[l]) + e * qjvk * y[n + l]
                    mw[m, l] += e * qjk
        mw[m, n] = -s
    # forward elimination
    for c in range(n):
        p = c
        big = abs(mw[c, c])
        for r in range(c + 1, n):
            if abs(mw[r, c]) > big:
                big = abs(mw[r, c])
                p = r
        if not (big > 0.0) or not math.isfinite(big):
            return False
        if p != c:
            for k in range(c, n + 1):
                tmp = mw[c, k]
                mw[c, k] = mw[p, k]
                mw[p, k] = tmp
        piv = mw[c, c]
        for r in range(c + 1, n):
            fac = mw[r, c] / piv
            if fac != 0.0:
                for k in range(c, n + 1):
                    mw[r, k] -= fac * mw[c, k]
    for r in range(n - 1, -1, -1):
        s = mw[r, n]
        for k in range(r + 1, n):
            s -= mw[r, k] * out[off + k]
        out[off + r] = s / mw[r, r]
        if not math.isfinite(out[off + r]):
            return False
    return True


@numba.njit(cache=True)
def state_derivative(t: float, y: np.ndarray, mdl: tuple, exc: tuple, dy: np.ndarray,
                     mw: np.ndarray) -> bool:
    """dy/dt of y = [q, q'] at time t [s] into dy (2N); False on singular / non-finite."""
    n = y.shape[0] // 2
    harm, seg, rip, mv = exc
    ax, ay = base_acceleration(t, harm, seg, rip, mv)
    for i in range(n):
        dy[i] = y[n + i]
    return accel_into(y, ax, ay, mdl, dy, n, mw)


@numba.njit(cache=True)
def tip_value(y: np.ndarray, tip: np.ndarray) -> float:
    """Tip deflection [m] of the state y = [q, q']."""
    w = 0.0
    for i in range(tip.shape[0]):
        w += tip[i] * y[i]
    return w


def model_tuple(rom) -> tuple:
    """The numba model tuple (M0, C, K, G, f, K3, E, tip) of a ReducedOrderModel."""
    return tuple(np.ascontiguousarray(a, dtype=np.float64) for a in (
        rom.mass, rom.damping, rom.stiffness, rom.parametric, rom.forcing, rom.cubic,
        rom.inertia, rom.tip_shape))


def make_python_rhs(rom, exc_eval):
    """Reference pure-numpy right-hand side f(t, y) for scipy (exc_eval(t) -> (ax, ay))."""
    n = rom.modes

    def fun(t, y):
        ax, ay = exc_eval(t)
        return np.concatenate([y[n:], rom.acceleration(y[:n], y[n:], ax, ay)])

    return fun
