"""Quartic bending energy of an inextensible arm in both planes, as tensors over the modes.

To fourth order in the deflections, with the twist condensed (quasi-static: its frequencies
lie far above the bending ones, its inertia is neglected), no tip torque:

    V4 = 1/2 int [EI_in (w'w'')^2 + EI_out ((v'v'')^2 + 2 v'v''w'w'')] dx
         - Delta int S v''w' dx - Delta^2 / (2 GJ) int S^2 dx,
    S(x) = int_x^L v''w'' ds,   Delta = EI_out - EI_in

(docs/spatial.md derives it from the section's rotation; an isotropic section has Delta = 0).
With V4 = 1/2 D[q, q, q, q] the cubic stiffness is K3 = 2 sym(D).
"""

from __future__ import annotations

from itertools import permutations

import numpy as np

from fcrm.quadrature import composite_gauss, running_integral

ORDER = 16  # Gauss points per panel


def symmetrize(d: np.ndarray) -> np.ndarray:
    """The fully symmetric part of a 4-index tensor."""
    return sum(np.transpose(d, p) for p in permutations(range(4))) / 24.0


def quartic_tensor(length: float, shapes, n: int, ei_in: float, ei_out: float,
                   gj: float) -> np.ndarray:
    """D (2n, 2n, 2n, 2n) of V4 = 1/2 D qqqq, q = [q_w (n); q_v (n)], SI.

    shapes(x, d): (n, len(x)) d-th derivative of the mass-normalised modes (both planes);
    gj [N m^2]: the twist stiffness (inf: a torsionally rigid arm)."""
    panels = max(8, 3 * n)
    x, wq = composite_gauss(length, panels, ORDER)
    p1, p2 = shapes(x, 1), shapes(x, 2)
    own = np.einsum("aq,bq,cq,dq,q->abcd", p1, p2, p1, p2, wq)
    d = np.zeros((2 * n,) * 4)
    w, v = slice(0, n), slice(n, 2 * n)
    d[w, w, w, w] = ei_in * own
    d[v, v, v, v] = ei_out * own
    d[v, v, w, w] = ei_out * own
    d[w, w, v, v] = ei_out * own
    delta = ei_out - ei_in
    if delta != 0.0:
        pp = np.einsum("aq,bq->abq", p2, p2)  # v''_A w''_B at the nodes
        total = pp @ wq
        tail = total[..., None] - running_integral(pp, length, panels, ORDER)  # int_x^L
        # - Delta int S v''w' : A (v) B (w) of S, C (v) of v'', D (w) of w'
        d[v, w, v, w] += -2.0 * delta * np.einsum("abq,cq,dq,q->abcd", tail, p2, p1, wq)
        if np.isfinite(gj):
            d[v, w, v, w] += -(delta**2 / gj) * np.einsum("abq,cdq,q->abcd", tail, tail, wq)
    return d
