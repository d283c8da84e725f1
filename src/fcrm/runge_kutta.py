"""The one home of the explicit Runge-Kutta tableaux and their step-size control.

Every model-specialised integrator (fcrm.simulate.integrators for the cubic model,
fcrm.exact.integrate / fcrm.simulate.exact_path for the exact one) reads its coefficients
from here; they differ only in the right-hand side they inline.

* RK4: classical fixed-step Runge-Kutta, nodes RK4_C (with a trailing 0 so that a stage loop
  can read the next node) and weights RK4_W.
* DP5: Dormand-Prince 5(4) (Hairer, Norsett & Wanner, Solving ODEs I, II.5): nodes DP5_C,
  matrix DP5_A (row 6 = the 5th-order weights, FSAL), error row DP5_E = b4 - b5 (only its
  square enters the RMS error norm, so the sign is a convention), dense output DP5_P:
  y(t + th h) = y + h sum_s K_s sum_j P[s, j] th^(j+1) (Shampine's 4th-order interpolant,
  the one of Hairer's contd5 and scipy's RK45; its last column is the r4 weight row).
* DOP853: Dormand-Prince 8(5,3), read from scipy (the method of scipy's DOP853): 12 stages,
  the 13th is f(t + h, y_new) (FSAL), 3 more for the 7th-order dense output.

Step-size control (Hairer, Norsett & Wanner II.4): `reject_factor` after a rejected step,
`accept_factor` after an accepted one, with SAFETY, MIN_FACTOR, MAX_FACTOR.
"""

from __future__ import annotations

import numba
import numpy as np
from scipy.integrate._ivp import dop853_coefficients as _d853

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


@numba.njit(cache=True, _nrt=False, inline="always")
def reject_factor(err: float, expo: float) -> float:
    """Step-size factor after a rejected step with error norm err > 1 (expo = -1/(q+1))."""
    return max(MIN_FACTOR, SAFETY * err ** expo)


@numba.njit(cache=True, _nrt=False, inline="always")
def accept_factor(err: float, expo: float) -> float:
    """Step-size factor after an accepted step with error norm err <= 1."""
    return MAX_FACTOR if err == 0.0 else min(MAX_FACTOR, SAFETY * err ** expo)
