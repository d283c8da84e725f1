"""Covariance of least-squares estimates when the residuals are correlated."""

from __future__ import annotations

import numpy as np


def correlation_inflation(resid: np.ndarray, max_lag: int = 64) -> float:
    """Variance inflation 1 + 2 sum_k w_k rho_k (Bartlett weights w_k = 1 - k / (L + 1)) of the
    residuals' autocorrelation rho_k up to lag L; >= 1. The least-squares covariance
    s^2 (J^T J)^-1 assumes independent residuals; model misfit and a smooth record make them
    correlated, and the SDs would then be too small by about the square root of this factor."""
    r = np.asarray(resid, dtype=float)
    r = r - r.mean()
    n = r.size
    lag = int(min(max_lag, n // 4))
    if lag < 1:
        return 1.0
    c0 = float(r @ r)
    if c0 <= 0:
        return 1.0
    rho = np.array([float(r[:-k] @ r[k:]) / c0 for k in range(1, lag + 1)])
    w = 1.0 - np.arange(1, lag + 1) / (lag + 1)
    return float(max(1.0, 1.0 + 2.0 * np.sum(w * rho)))
