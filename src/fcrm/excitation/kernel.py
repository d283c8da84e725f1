"""The one compiled base-acceleration kernel, used by every model and analysis.

The base excitation travels through numba as the tuple ``exc = (harm, seg, rip, mv)`` built
by `fcrm.excitation.BaseMotion.pack`:

* harm (nh, 4): rows (direction 0=axial / 1=lateral, amplitude [m/s^2], omega [rad/s], phase
  [rad]) giving a cos(omega t + phase).
* seg (ns, 5): piecewise-cubic base position of a point-to-point move, rows
  (t_start [s], x [m], v [m/s], a [m/s^2], jerk [m/s^3]); the last row holds the rest state.
* rip (nr, 5): servo ripple rows (order n of the motor rotation, value, phase, kind, direction):
  kind 0: value is a speed-ripple fraction r, dv = r v sin(n theta + phase);
  kind 1: value is an acceleration amplitude [m/s^2], A sin(n theta + phase) while moving;
  theta = 2 pi x / lead is the motor angle; direction 0 = axial, 1 = lateral.
* mv (3,): (active 0/1, direction 0=axial / 1=lateral, screw lead [m/rev]).

Purely harmonic callers (the corotational FE, the exact model's harmonic path) pass the harm
rows alone; `base_accel` takes either form and is resolved at compile time on its type.

Note on numba's cache: a cached caller keeps the machine code of what it inlined when it was
compiled, and numba checks only the caller's own file; after changing this file, delete the
__pycache__/*.nbi / *.nbc files of the modules that use it.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import types
from numba.extending import overload

from fcrm._docfill import docfill

TWO_PI = 2.0 * math.pi

# the time argument and the result of the evaluators
doc = docfill(t="t : float\n    Time [s].",
              acc_returns="Returns\n-------\ntuple of float\n    (Rx'', Ry'') [m/s^2].")


@numba.njit(cache=True, _nrt=False, inline="always")
def _split(ax: float, ay: float, val: float, direction: float) -> tuple[float, float]:
    """(ax, ay) with val added to Rx'' (direction 0) or Ry'' (1): inlined, the same numbers
    and speed as the open-coded branch (measured: 3e6 calls, within the timing noise)."""
    if direction == 0.0:
        return ax + val, ay
    return ax, ay + val


@numba.njit(cache=True, _nrt=False, inline="always")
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
def move_acceleration(t: float, seg: np.ndarray, rip: np.ndarray,
                      mv: np.ndarray) -> tuple[float, float]:
    """(Rx'', Ry'') [m/s^2] of the point-to-point move with its servo ripple at t [s].

    Kept out of line: inlined, this branch made LLVM compile the whole right-hand side
    about 4x slower even for runs without a move."""
    ax = 0.0
    ay = 0.0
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
        ax, ay = _split(ax, ay, acc, rip[r, 4])
    return ax, ay


@numba.njit(cache=True, _nrt=False)
@doc
def harmonic_acceleration(t: float, harm: np.ndarray) -> tuple[float, float]:
    """Evaluate the harmonic base accelerations (Rx'', Ry'') at time t (compiled).

    Each row contributes a cos(omega t + phase) to Rx'' (direction 0) or Ry'' (1).

    Parameters
    ----------
    %(t)s
    harm : numpy.ndarray
        Harmonic rows (nh, 4): direction (0 axial, 1 lateral), amplitude a [m/s^2],
        omega [rad/s], phase [rad].

    %(acc_returns)s

    Examples
    --------
    At t = 25 ms a 10 Hz row is at a quarter period (cos = 0), a 5 Hz one at an eighth
    (cos = 0.70711):

    >>> import numpy as np
    >>> from fcrm.excitation.kernel import harmonic_acceleration
    >>> harm = np.array([[0.0, 2.0, 2 * np.pi * 10, 0.0], [1.0, 0.5, 2 * np.pi * 5, 0.0]])
    >>> print("%.6f %.6f" % harmonic_acceleration(0.025, harm))
    0.000000 0.353553
    """
    ax = 0.0
    ay = 0.0
    for h in range(harm.shape[0]):
        ax, ay = _split(ax, ay, harm[h, 1] * math.cos(harm[h, 2] * t + harm[h, 3]), harm[h, 0])
    return ax, ay


@numba.njit(cache=True, _nrt=False)
@doc
def base_acceleration(t: float, harm: np.ndarray, seg: np.ndarray, rip: np.ndarray,
                      mv: np.ndarray) -> tuple[float, float]:
    """Evaluate (Rx'', Ry'') at time t: harmonics plus the move with its servo ripple.

    Compiled; the arrays are those of `BaseMotion.pack`.

    Parameters
    ----------
    %(t)s
    harm : numpy.ndarray
        Harmonic rows (nh, 4), see `harmonic_acceleration`.
    seg : numpy.ndarray
        The move's acceleration segments.
    rip : numpy.ndarray
        The move's servo-ripple rows.
    mv : numpy.ndarray
        Move header; mv[0] = 0 when there is no move.

    %(acc_returns)s

    Examples
    --------
    >>> from fcrm.excitation import lateral
    >>> from fcrm.excitation.kernel import base_acceleration
    >>> base_acceleration(0.0, *lateral(0.5, 7.0).pack())
    (0.0, 0.5)
    """
    ax, ay = harmonic_acceleration(t, harm)
    if mv[0] != 0.0:
        bx, by = move_acceleration(t, seg, rip, mv)
        ax += bx
        ay += by
    return ax, ay


@doc
def base_accel(t: float, exc) -> tuple[float, float]:
    """Evaluate (Rx'', Ry'') at time t of either excitation form.

    In compiled code the form is resolved at compile time on the type of `exc`.

    Parameters
    ----------
    %(t)s
    exc : numpy.ndarray or tuple
        Harmonic rows (nh, 4) or the packed base motion (harm, seg, rip, mv) of
        `BaseMotion.pack`.

    %(acc_returns)s

    Examples
    --------
    >>> from fcrm.excitation import axial, base_accel
    >>> base_accel(0.0, axial(25.0, 10.0).pack())
    (25.0, 0.0)
    """
    if isinstance(exc, tuple):
        return base_acceleration(t, *exc)
    return harmonic_acceleration(t, exc)


@overload(base_accel, jit_options={"cache": True})
def _base_accel_nb(t, exc):
    # resolved at compile time on the type of exc
    if isinstance(exc, types.BaseTuple):
        def impl(t, exc):
            return base_acceleration(t, exc[0], exc[1], exc[2], exc[3])
        return impl

    def impl_h(t, exc):
        return harmonic_acceleration(t, exc)
    return impl_h
