"""The candidates of `fcrm.shaping.spectrum` (its module docstring states the search): the
significant band of a scored PSD and the families searched on it (standard types over a design
damping grid, two-shaper convolutions, SI, continuous refinement), each scored by Klipper's
estimator into one pool that `design_for_spectrum` chooses from.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence

import numpy as np

from fcrm.errors import FcrmInputError
from fcrm.shaping._docs import doc
from fcrm.shaping.klipper_estimator import (
    KlipperFit,
    excess_threshold,
    remaining_one,
    score_of,
    smoothing_many,
)
from fcrm.shaping.shapers import STANDARD_TYPES, Shaper, convolve, standard_shaper

DESIGN_DAMPING = (0.05, 0.1, 0.15)
CONVOLVED_TYPES = ("zv", "mzv", "ei")
SI_TOLERANCE = 0.05
INDIFFERENCE = 0.0005  # remaining vibrations Klipper's own fit treats as equal (0.05 pp)


@doc
def significant_band(frequency_hz, psd) -> tuple[float, float]:
    """(lowest, highest) frequency [Hz] where the scored PSD exceeds max / 20 (the bins
    Klipper's estimator counts).

    Parameters
    ----------
    frequency_hz, psd : array_like
        The scored PSD and its frequencies [Hz].

    Returns
    -------
    tuple of float
        Band [Hz].

    Examples
    --------
    >>> from fcrm.shaping.spectrum import significant_band
    %(peak50)s
    >>> significant_band(f, p)
    (17.0, 68.0)
    """
    f = np.asarray(frequency_hz, float)
    p = np.asarray(psd, float)
    on = np.flatnonzero(p > p.max() / 20.0)
    return float(f[on[0]]), float(f[on[-1]])


@functools.lru_cache(maxsize=256)
def _unit_curve(kind: str, z: float, zt: float, top: float) -> tuple[np.ndarray, np.ndarray]:
    """V of the unit (1 Hz) design of `kind` at damping z on 8192 ratios 0 .. top, at the
    test damping zt."""
    x = np.linspace(0.0, top, 8192)
    return x, standard_shaper(kind, 1.0, z).vibration(x, zt)


class _Family:
    """One standard type at one design damping over a frequency grid g. At a fixed damping the
    pulse times scale as 1 / g, so V(f) of the design at g is U(f / g), U the unit design's
    V: U is computed once on a fine ratio grid (8192 points, linear interpolation
    error < 1e-3; the candidates near the choice are scored again exactly) and V (grid, bins)
    read from it at each test damping."""

    def __init__(self, kind: str, z: float, grid: np.ndarray, f: np.ndarray,
                 zetas: Sequence[float]):
        unit = standard_shaper(kind, 1.0, z)
        self.kind, self.z, self.grid = kind, z, grid
        self.t = unit.t_s[None, :] / grid[:, None]
        self.a = np.broadcast_to(unit.a, self.t.shape)
        top = 2.0 ** math.ceil(math.log2(1.001 * float(f.max()) / float(grid.min())))
        ratio = f[None, :] / grid[:, None]
        self.v = [np.interp(ratio, *_unit_curve(kind, z, float(zt), top)) for zt in zetas]

    def shaper(self, i: int) -> Shaper:
        return standard_shaper(self.kind, float(self.grid[i]), self.z)


def _remaining(vs: list[np.ndarray], p: np.ndarray) -> np.ndarray:
    """Largest remaining vibration over the test damping ratios from V (n, bins) each."""
    thr, total = excess_threshold(p)
    if total <= 0:
        return np.zeros(vs[0].shape[0])
    return np.max([np.sum(np.maximum(v * p - thr, 0.0), -1) / total for v in vs], axis=0)


class _Pool:
    """Candidates as (shaper maker, family, remaining, smoothing)."""

    def __init__(self, f, p, scv, zetas):
        self.f, self.p, self.scv, self.zetas = f, p, scv, zetas
        self.items: list[tuple] = []

    def extend(self, family: str, makers: list, r: np.ndarray, s: np.ndarray) -> None:
        self.items += [(m, family, float(ri), float(si)) for m, ri, si in zip(makers, r, s,
                                                                               strict=True)]

    def add(self, family: str, shaper: Shaper) -> tuple[float, float]:
        """Score one shaper exactly and add it; return its (remaining, smoothing [mm])."""
        r = remaining_one(shaper, self.f, self.p, self.zetas)
        s = float(smoothing_many(shaper.t_s[None], shaper.a[None], scv_mm_s=self.scv)[0])
        self.extend(family, [lambda s=shaper: s], [r], [s])
        return r, s


def _standard(pool: _Pool, lo: float, hi: float) -> dict:
    """Every standard type at each design damping over 0.6 lo .. 1.6 hi in 0.2 Hz steps."""
    grid = np.arange(max(0.6 * lo, 1.0), 1.6 * hi, 0.2)
    fams = {}
    for kind in STANDARD_TYPES:
        for z in DESIGN_DAMPING:
            fam = _Family(kind, z, grid, pool.f, pool.zetas)
            r = _remaining(fam.v, pool.p)
            s = smoothing_many(fam.t, fam.a, scv_mm_s=pool.scv)
            pool.extend(f"{kind} (damping {z:g})",
                        [lambda fam=fam, i=i: fam.shaper(i) for i in range(grid.size)], r, s)
            fams[kind, z] = fam
    return fams


def _pairs(pool: _Pool, lo: float, hi: float, keep: int = 4) -> None:
    """Two-shaper convolutions (design damping 0.1): V of a convolution is the product of the
    factors' V, exactly, so the pairs of a 2.5 % grid over 0.7 lo .. 1.4 hi are scored from
    the factors' curves; the best `keep` of each type pair are refined on a 0.5 % grid."""
    grid = np.exp(np.arange(np.log(0.7 * lo), np.log(1.4 * hi), 0.025))
    fine = np.exp(np.arange(-0.025, 0.0251, 0.005))
    fams = {k: _Family(k, 0.1, grid, pool.f, pool.zetas) for k in CONVOLVED_TYPES}
    i, j = np.triu_indices(grid.size, 1)

    def score_pairs(f1: _Family, i1, f2: _Family, i2):
        r = _remaining([v1[i1] * v2[i2] for v1, v2 in zip(f1.v, f2.v, strict=True)], pool.p)
        t = (f1.t[i1][:, :, None] + f2.t[i2][:, None, :]).reshape(len(i1), -1)
        a = (f1.a[i1][:, :, None] * f2.a[i2][:, None, :]).reshape(len(i1), -1)
        return r, smoothing_many(t, a, scv_mm_s=pool.scv)

    for k1 in CONVOLVED_TYPES:
        for k2 in CONVOLVED_TYPES:
            r, s = score_pairs(fams[k1], i, fams[k2], j)
            for n in np.argsort(score_of(r, s))[:keep]:
                g1 = _Family(k1, 0.1, grid[i[n]] * fine, pool.f, pool.zetas)
                g2 = _Family(k2, 0.1, grid[j[n]] * fine, pool.f, pool.zetas)
                a1, a2 = (x.ravel() for x in np.meshgrid(np.arange(fine.size),
                                                         np.arange(fine.size), indexing="ij"))
                rr, ss = score_pairs(g1, a1, g2, a2)
                pool.extend(f"{k1}*{k2}", [lambda g1=g1, g2=g2, x=x, y=y: convolve(
                    [g1.shaper(x), g2.shaper(y)]) for x, y in zip(a1, a2, strict=True)], rr, ss)


def _si(pool: _Pool) -> None:
    """The shortest SI shaper with V <= 5 % over the half-power band of the PSD (where it
    exceeds half its peak) at damping 0.1."""
    from fcrm.shaping.si import si_shaper

    on = np.flatnonzero(pool.p > 0.5 * pool.p.max())
    lo, hi = float(pool.f[on[0]]), float(pool.f[on[-1]])
    if not lo > 0:
        return
    try:
        sh = si_shaper([(lo, max(hi, lo), 0.1)], SI_TOLERANCE, points_per_band=24)
    except FcrmInputError:  # no SI shaper for this band: the family is left out
        return
    pool.add("si", sh)


def _refine(pool: _Pool, kref: KlipperFit, starts: list[tuple[str, tuple]]) -> None:
    """Continuous refinement (Nelder-Mead) of a few starting designs: standard shapers in
    (log f, design damping), convolutions in (log f1, log f2, damping 1, damping 2), towards
    the least Klipper score inside the box of Klipper's pick (no more remaining vibration, no
    more smoothing), scored exactly; every design visited joins the pool."""
    from scipy.optimize import minimize

    rk, sk = kref.remaining_vibrations + INDIFFERENCE, kref.smoothing_mm
    ref = float(score_of(kref.remaining_vibrations, sk))

    def build(kinds, x):
        zs = np.clip(x[len(kinds):], 0.0, 0.45)
        parts = [standard_shaper(k, float(np.exp(lf)), float(z))
                 for k, lf, z in zip(kinds, x[:len(kinds)], zs, strict=True)]
        return parts[0] if len(parts) == 1 else convolve(parts)

    for family, (kinds, x0) in starts:
        def cost(x, kinds=kinds, family=family):
            r, sm = pool.add(family, build(kinds, x))
            over = max(0.0, r - rk) / max(rk, 1e-4) + max(0.0, sm - sk) / sk
            return float(score_of(r, sm)) + 10.0 * ref * over

        x0 = np.asarray(x0, float)
        step = np.concatenate([np.full(len(kinds), 0.03), np.full(len(kinds), 0.03)])
        simplex = np.vstack([x0] + [x0 + np.eye(x0.size)[i] * step[i] for i in range(x0.size)])
        minimize(cost, x0, method="Nelder-Mead",
                 options={"maxfev": 40 * x0.size, "initial_simplex": simplex, "xatol": 1e-4,
                          "fatol": 1e-9 * ref})
