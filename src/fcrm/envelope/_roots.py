"""Root finding on ln(max multiplier): the vectorised Illinois regula falsi."""

from __future__ import annotations

import numpy as np

LOG_MU_CAP = 700.0  # ln of an overflowing multiplier, keeps root finding finite


def _log_mu(mu: np.ndarray) -> np.ndarray:
    return np.minimum(np.log(np.maximum(mu, 1e-300)), LOG_MU_CAP)


def _illinois(fun, xa, xb, ya, yb, rtol: float = 1e-6, maxit: int = 80) -> np.ndarray:
    """Vectorised Illinois regula falsi for roots of fun(x, idx) in [xa, xb] with ya < 0 <= yb
    (or the reverse); stops when the bracket is below rtol (relative, absolute near 0)."""
    xa, xb, ya, yb = (np.array(v, float) for v in (xa, xb, ya, yb))
    for _ in range(maxit):
        act = np.flatnonzero(np.abs(xb - xa) > rtol * np.maximum(1.0, np.abs(xb)))
        if act.size == 0:
            break
        a, b, fa, fb = xa[act], xb[act], ya[act], yb[act]
        c = b - fb * (b - a) / (fb - fa)
        bad = ~np.isfinite(c) | (c <= np.minimum(a, b)) | (c >= np.maximum(a, b))
        c[bad] = 0.5 * (a + b)[bad]
        fc = fun(c, act)
        flip = fc * fb < 0
        # Illinois: halve the retained end's value when the same end is kept twice
        na = np.where(flip, b, a)
        nfa = np.where(flip, fb, 0.5 * fa)
        xa[act], ya[act], xb[act], yb[act] = na, nfa, c, fc
        done = fc == 0
        xa[act[done]] = c[done]
    return 0.5 * (xa + xb)

