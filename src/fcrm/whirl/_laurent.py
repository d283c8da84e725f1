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


def nonplanar_starts(lin: np.ndarray, coeffs: np.ndarray, pump: np.ndarray) -> list[np.ndarray]:
    """Start states (Re A_w, Im A_w, Re A_v, Im A_v) of every nonplanar fixed point of the
    one-to-one modulation equations (`fcrm.whirl.modulation`).

    lin: (2,) nu^2 - omega^2 - 2i zeta omega nu per plane; coeffs: (2, 3) the cubic terms'
    coefficients; pump: (2,) a0 g / 2. With A_w = a e^{i al}, A_v = b e^{i be} and
    r = e^{2i(be - al)} both equations are linear in X = a^2, Y = b^2 for a given r; the
    condition |e^{-2i al}| = 1 is then one Laurent polynomial in r, whose roots on the unit
    circle are all the candidates."""
    lw, lv = lin
    (c0, c1, c2), (d0, d1, d2) = coeffs
    pw, pv = pump
    kap = pv / pw
    r = Laurent([0.0, 1.0])
    rb = Laurent([1.0], -1)
    al = -(d1 + d2 * rb) + kap * c0 * rb
    be = -d0 + kap * rb * (c1 + c2 * r)
    ga = -lv + kap * lw * rb
    den = al * be.conj() - al.conj() * be
    nx = ga * be.conj() - ga.conj() * be
    ny = al * ga.conj() - al.conj() * ga
    zz = lw * den - c0 * nx - (c1 + c2 * r) * ny
    g = zz * zz.conj() - (pw * pw) * (den * den.conj())
    out = []
    for root in g.unit_roots():
        d = den(root)
        if abs(d) < 1e-12 * max(np.abs(den.c).max(), 1e-300):
            continue
        x, y = (nx(root) / d).real, (ny(root) / d).real
        if x <= 0.0 or y <= 0.0:
            continue
        z1 = -(lw - c0 * x - (c1 + c2 * root) * y) / pw
        alpha = -0.5 * np.angle(z1)
        beta = alpha + 0.5 * np.angle(root)
        out.append(np.sqrt([x, x, y, y]) * np.array([np.cos(alpha), np.sin(alpha),
                                                     np.cos(beta), np.sin(beta)]))
    return out
