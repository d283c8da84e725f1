"""Composite Gauss-Legendre quadrature on [0, L] with spectrally accurate running integrals."""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from numpy.polynomial import legendre


@lru_cache(maxsize=32)
def _reference(order: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Gauss nodes t, weights w on [-1, 1] and S with (S f)_a = int_{-1}^{t_a} p(s) ds for the
    degree order-1 interpolant p of f at the nodes."""
    t, w = legendre.leggauss(order)
    V = legendre.legvander(t, order - 1)  # V[a, b] = P_b(t_a)
    W = np.empty_like(V)
    for b in range(order):
        cb = np.zeros(order + 1)
        cb[b] = 1.0
        ib = legendre.legint(cb, lbnd=-1)
        W[:, b] = legendre.legval(t, ib)
    S = W @ np.linalg.inv(V)
    return t, w, S


def composite_gauss(length: float, panels: int, order: int = 16) -> tuple[np.ndarray, np.ndarray]:
    """Nodes x [m] and weights on [0, length]: `panels` equal panels of `order` Gauss points."""
    t, w, _ = _reference(order)
    h = length / panels
    starts = np.arange(panels) * h
    x = (starts[:, None] + 0.5 * h * (t[None, :] + 1)).ravel()
    return x, np.tile(0.5 * h * w, panels)


def running_integral(values: np.ndarray, length: float, panels: int, order: int = 16
                     ) -> np.ndarray:
    """int_0^{x_q} f dx at every composite node x_q, for f sampled there (last axis)."""
    _, w, S = _reference(order)
    h = length / panels
    f = values.reshape(values.shape[:-1] + (panels, order))
    within = 0.5 * h * np.einsum("ab,...pb->...pa", S, f)
    totals = 0.5 * h * f @ w  # (..., panels)
    offsets = np.cumsum(totals, axis=-1) - totals
    return (within + offsets[..., None]).reshape(values.shape)
