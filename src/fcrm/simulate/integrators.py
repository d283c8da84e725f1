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

The stepping kernels are fcrm.runge_kutta's, generated from its tableaux for the cubic model
(its right-hand side, fcrm.simulate.rhs.state_derivative, is bound to them there by type and
inlined); this module holds the cubic model's entry points. The kernels are compiled without
numba's reference counting (``_nrt=False``; they
allocate nothing): with it, every use of the model / excitation tuples inside the inlined
right-hand side cost an atomic incref / decref pair, which was 4x the arithmetic for N = 3.
"""

from __future__ import annotations

import numba
import numpy as np
from numba import prange

from fcrm._docfill import docfill
from fcrm.runge_kutta import DIVERGED, NONFINITE, OK, STEP_FAIL, rk4_loop, run_adaptive
from fcrm.simulate import rhs as _rhs  # noqa: F401 (binds the cubic model to the kernels)

STATUS_TEXT = {OK: "ok", DIVERGED: "tip deflection exceeded the limit",
               NONFINITE: "state became non-finite", STEP_FAIL: "step size underflow or "
               "step budget exhausted"}


# the Parameters the integrators share (dopri5 and dop853: one signature, two tableaux)
_MODEL_STATE = """mdl : tuple
    The compiled model, `fcrm.simulate.rhs.model_tuple` of a ReducedOrderModel.
exc : tuple
    The base motion, `fcrm.excitation.BaseMotion.pack` (harm, seg, rip, mv).
y0 : numpy.ndarray
    Initial state [q, q'] (2N,) [m kg^0.5, m kg^0.5 / s].
t0 : float
    Initial time [s]."""
_ADAPTIVE = "Parameters\n----------\n" + _MODEL_STATE + """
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
    a run that reached t_eval[-1]."""
# the Examples setup: the kernels, and a free decay from 1e-4 of the one-mode ROM with its
# damped period td [s]
_KERNELS = """>>> import numpy as np
>>> import fcrm
>>> from fcrm.excitation import axial
>>> from fcrm.simulate import dop853, dopri5, rk4, rk4_batch
>>> from fcrm.simulate.rhs import model_tuple"""
doc = docfill(adaptive_signature=_ADAPTIVE, model_state=_MODEL_STATE, kernels=_KERNELS,
              decay=_KERNELS + """
>>> rom = fcrm.build_rom(fcrm.load_config(), modes=1)
>>> mdl, still, y0 = model_tuple(rom), axial(0.0, 1.0).pack(), np.array([1e-4, 0.0])
>>> w, z = rom.natural_frequencies[0], rom.damping_ratios[0]
>>> td = 2 * np.pi / (w * np.sqrt(1 - z * z))""")


@numba.njit(cache=True)
def _check_sizes(mdl: tuple, n2: int, Y: np.ndarray) -> None:
    # the kernels take the state size from the model's type (no bounds checks): guard it
    if n2 != 2 * mdl[12].ndim or (Y.shape[0] > 0 and Y.shape[1] != n2):
        raise ValueError("state and output sizes must be 2N for the model's N modes")


@numba.njit(cache=True)
def _adaptive(mdl: tuple, exc: tuple, y0: np.ndarray, t0: float, t_eval: np.ndarray,
              rtol: float, atol: float, h0: float, hmax: float, tip_limit: float,
              max_steps: int, Y: np.ndarray, eight: bool) -> tuple[int, int, float, int]:
    # dopri5 and dop853: the same run but for the tableau (DOP853 if eight)
    n2 = y0.shape[0]
    _check_sizes(mdl, n2, Y)
    return run_adaptive(mdl, exc, y0, t0, t_eval, rtol, atol, h0, hmax, tip_limit, max_steps,
                        Y, eight, np.empty((n2 // 2, n2 // 2 + 1)))


@numba.njit(cache=True)
@doc
def dopri5(mdl: tuple, exc: tuple, y0: np.ndarray, t0: float, t_eval: np.ndarray,
           rtol: float, atol: float, h0: float, hmax: float, tip_limit: float,
           max_steps: int, Y: np.ndarray) -> tuple[int, int, float, int]:
    """Integrate from (t0, y0) and write the state at the times t_eval into Y (compiled).

    Dormand-Prince 5(4) with 4th-order dense output.

    %(adaptive_signature)s

    Examples
    --------
    A free decay over one damped period T_d falls by exp(-zeta omega T_d) = 0.93910:

    %(decay)s
    >>> Y = np.zeros((2, 2))
    >>> dopri5(mdl, still, y0, 0.0, np.array([0.0, td]), 1e-10, 1e-14, 0.0, 1.0, 1.0, 10**6,
    ...        Y)[:2]
    (0, 2)
    >>> print(f"{Y[1, 0] / Y[0, 0]:.5f}")
    0.93910
    """
    return _adaptive(mdl, exc, y0, t0, t_eval, rtol, atol, h0, hmax, tip_limit, max_steps, Y,
                     False)


@numba.njit(cache=True)
@doc
def dop853(mdl: tuple, exc: tuple, y0: np.ndarray, t0: float, t_eval: np.ndarray,
           rtol: float, atol: float, h0: float, hmax: float, tip_limit: float,
           max_steps: int, Y: np.ndarray) -> tuple[int, int, float, int]:
    """As `dopri5`, with the Dormand-Prince 8(5,3) pair and its 7th-order dense output.

    The method of scipy's DOP853: same tableau, error norm and step-size control.

    %(adaptive_signature)s

    Examples
    --------
    Half a damped period after release the free decay is at -exp(-zeta omega T_d / 2):

    %(decay)s
    >>> out = np.zeros((2, 2))
    >>> status = dop853(mdl, still, y0, 0.0, np.array([0.0, td / 2]), 1e-10, 1e-14, 0.0, 1.0,
    ...                 1.0, 10**6, out)[0]
    >>> print(status, f"{out[1, 0] / out[0, 0]:.6f} vs {-np.exp(-z * w * td / 2):.6f}")
    0 -0.969071 vs -0.969071
    """
    return _adaptive(mdl, exc, y0, t0, t_eval, rtol, atol, h0, hmax, tip_limit, max_steps, Y,
                     True)


@numba.njit(cache=True)
@doc
def rk4(mdl: tuple, exc: tuple, y0: np.ndarray, t0: float, h: float, nsteps: int,
        stride: int, tip_limit: float, Y: np.ndarray) -> tuple[int, int]:
    """Take nsteps fixed classical RK4 steps of h [s] (compiled).

    Parameters
    ----------
    %(model_state)s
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

    %(decay)s
    >>> rows = np.zeros((3, 2))
    >>> rk4(mdl, still, y0, 0.0, td / 400, 800, 400, 1.0, rows)
    (0, 3)
    >>> print((rows[:, 0] / rows[0, 0]).round(5))
    [1.      0.9391  0.88191]
    """
    n2 = y0.shape[0]
    _check_sizes(mdl, n2, Y)
    return rk4_loop(mdl, exc, y0.copy(), t0, h, nsteps, stride, tip_limit, Y, True,
                    np.empty(n2), np.empty(n2), np.empty(n2), np.empty((n2 // 2, n2 // 2 + 1)))


@numba.njit(cache=True, parallel=True)
@doc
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

    %(kernels)s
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
        st, _ = rk4_loop(mdl, (harm[b], seg, rip, mv), y, t0, h[b], nsteps, 1, tip_limit,
                         Yend, False, np.empty(n2), np.empty(n2), np.empty(n2),
                         np.empty((n2 // 2, n2 // 2 + 1)))
        for i in range(n2):
            Yend[b, i] = y[i]
        status[b] = st
