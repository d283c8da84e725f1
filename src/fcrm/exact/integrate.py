"""Time integration of the geometrically exact model: Dormand-Prince 5(4) and classical RK4.

`dopri5_exact` is the classical embedded pair with step-size control and the 4th-order dense
output (Hairer, Norsett & Wanner, Solving ODEs I, II.4-II.6), `rk4_exact` the fixed-step RK4:
both are fcrm.runge_kutta's kernels (one tableau, one step controller for every model) with
`exact_rhs` bound to them by fcrm.exact.model. A run stops with a status instead of producing
NaN:

    OK = 0, DIVERGED = 1 (|theta(L)| > theta_limit: the arm folded past the limit angle),
    NONFINITE = 2, STEP_FAIL = 3 (step underflow / budget)
"""

from __future__ import annotations

import math

import numba
import numpy as np

from fcrm.exact.model import kernel_workspace  # (importing it binds exact_rhs to the kernels)
from fcrm.runge_kutta import DIVERGED, NONFINITE, OK, STEP_FAIL, rk4_loop, run_adaptive

STATUS_TEXT = {OK: "ok", DIVERGED: "tip rotation exceeded the limit angle",
               NONFINITE: "state became non-finite",
               STEP_FAIL: "step size underflow or step budget exhausted"}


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
    return run_adaptive(mdl, harm, y0, t0, t_eval, rtol, atol, h0, hmax, theta_limit,
                        max_steps, Y, False, kernel_workspace(mdl, y0.shape[0] // 2))


@numba.njit(cache=True)
def rk4_exact(mdl: tuple, exc: tuple, y0: np.ndarray, t0: float, h: float, nstep: int,
              theta_limit: float, Y: np.ndarray) -> tuple[int, int]:
    """Classical fixed-step RK4 of the exact model from (t0 [s], y0), step h [s]; Y[0] = y0,
    Y[s] the state after s steps. Returns (status, rows written); stops on a non-finite state
    or |theta(L)| > theta_limit [rad]. (fcrm.runge_kutta.rk4_loop with exact_rhs bound.)"""
    n2 = y0.shape[0]
    return rk4_loop(mdl, exc, y0.copy(), t0, h, nstep, 1, theta_limit, Y, True, np.empty(n2),
                    np.empty(n2), np.empty(n2), kernel_workspace(mdl, n2 // 2))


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
