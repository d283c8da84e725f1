"""Laurent polynomials in r on the unit circle (conj(r) = 1 / r): the nonplanar fixed points of
the one-to-one modulation equations as the roots of one polynomial."""

from __future__ import annotations

import numpy as np


class Laurent:
    """sum_k c[k] r^(low + k) with complex c."""

    def __init__(self, coeffs, low: int = 0):
        self.c = np.atleast_1d(np.asarray(coeffs, dtype=complex))
        self.low = int(low)

    def __add__(self, other: Laurent | complex) -> Laurent:
        o = other if isinstance(other, Laurent) else Laurent([other])
        lo = min(self.low, o.low)
        hi = max(self.low + len(self.c), o.low + len(o.c))
        out = np.zeros(hi - lo, dtype=complex)
        out[self.low - lo:self.low - lo + len(self.c)] += self.c
        out[o.low - lo:o.low - lo + len(o.c)] += o.c
        return Laurent(out, lo)

    __radd__ = __add__

    def __neg__(self) -> Laurent:
        return Laurent(-self.c, self.low)

    def __sub__(self, other: Laurent | complex) -> Laurent:
        return self + (-(other if isinstance(other, Laurent) else Laurent([other])))

    def __rsub__(self, other: complex) -> Laurent:
        return Laurent([other]) - self

    def __mul__(self, other: Laurent | complex) -> Laurent:
        if not isinstance(other, Laurent):
            return Laurent(self.c * other, self.low)
        return Laurent(np.convolve(self.c, other.c), self.low + other.low)

    __rmul__ = __mul__

    def conj(self) -> Laurent:
        """The conjugate on |r| = 1: sum conj(c_k) r^-k."""
        return Laurent(np.conj(self.c[::-1]), -(self.low + len(self.c) - 1))

    def __call__(self, r: complex) -> complex:
        return complex(np.sum(self.c * r ** (self.low + np.arange(len(self.c)))))

    def unit_roots(self, tol: float = 1e-6) -> np.ndarray:
        """Roots with |r| within tol of 1, projected on the circle (empty if it vanishes)."""
        c = self.c
        scale = np.abs(c).max() if c.size else 0.0
        if scale == 0.0:
            return np.array([], dtype=complex)
        nz = np.flatnonzero(np.abs(c) > 1e-13 * scale)
        c = c[nz[0]:nz[-1] + 1]
        if len(c) < 2:
            return np.array([], dtype=complex)
        roots = np.roots(c[::-1])
        keep = roots[np.abs(np.abs(roots) - 1.0) < tol]
        return keep / np.abs(keep)
