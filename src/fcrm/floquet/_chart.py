"""Stability charts over (Omega, a0): grid, refined critical amplitude, labelled tongues."""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.ndimage

from fcrm.errors import FcrmInputError
from fcrm.floquet._core import DEFAULT_ORDER, evaluate, lane_width, prepare
from fcrm.floquet._docs import doc
from fcrm.jsonable import JsonAlias
from fcrm.rom_types import ReducedOrderModel
from fcrm.statics import static_state

# |mu| above this counts as unstable; the margin keeps round-off of undamped (|mu| = 1) models
# from flagging neutral points
UNSTABLE = 1.0 + 1e-9


@dataclass(frozen=True)
@doc
class UnstableRegion:
    """One connected unstable region of a chart and the resonance it is closest to.

    Parameters
    ----------
    label : str
        E.g. "2f1" (principal), "2f2/2" (k-th order), "f1+f2" (sum), "f2-f1" (difference).
    kind : str
        "principal", "parametric order k", "combination sum" or "combination difference".
    modes : tuple of int
        The 1-based modes of the resonance.
    order : int
        The k of 2 f_p / k (1 for combination resonances).
    frequency_hz : float
        Region centre at its lowest unstable grid a0 [Hz].
    resonance_hz : float
        The named resonance frequency [Hz].
    a0_min_m_s2 : float
        Lowest unstable grid amplitude of the region [m/s^2].
    cells : int
        Number of unstable grid cells.

    Examples
    --------
    %(chart)s
    >>> region = chart.regions[0]
    >>> print(f"{region.label} at {region.resonance_hz:.3f} Hz")
    2f1 at 8.379 Hz
    """

    label: str
    kind: str
    modes: tuple[int, ...]
    order: int
    frequency_hz: float
    resonance_hz: float
    a0_min_m_s2: float
    cells: int

    def to_dict(self) -> dict:
        return {"label": self.label, "kind": self.kind, "modes": list(self.modes),
                "order": self.order, "frequency_hz": self.frequency_hz,
                "resonance_hz": self.resonance_hz, "a0_min_m_s2": self.a0_min_m_s2,
                "cells": self.cells}


@dataclass(frozen=True)
@doc
class StabilityChart(JsonAlias):
    """Largest Floquet multiplier ``|mu|`` (NF, NA) on frequencies [Hz] x a0 [m/s^2].

    Returned by `stability_chart`.

    Parameters
    ----------
    frequency_hz : numpy.ndarray
        (NF,) excitation frequencies [Hz].
    a0_m_s2 : numpy.ndarray
        (NA,) axial base acceleration amplitudes [m/s^2].
    max_multiplier : numpy.ndarray
        (NF, NA) largest ``|mu|`` [-].
    critical_a0 : numpy.ndarray
        (NF,) lowest unstable a0 [m/s^2] per frequency, refined to `critical_rtol` (NaN where
        the range holds no instability).
    regions : tuple of UnstableRegion
        Labelled unstable regions.
    natural_frequencies_hz : numpy.ndarray
        (N,) the model's natural frequencies [Hz].
    critical_rtol : float
        Relative tolerance of `critical_a0` [-].
    steps_per_period : numpy.ndarray
        (NF,) Taylor steps per period used.

    Attributes
    ----------
    stable : numpy.ndarray
        (NF, NA) bool: trivial solution asymptotically stable.

    Examples
    --------
    %(chart)s
    >>> print(f"lowest critical a0: {np.nanmin(chart.critical_a0):.2f} m/s^2")
    lowest critical a0: 8.64 m/s^2
    """

    frequency_hz: np.ndarray
    a0_m_s2: np.ndarray
    max_multiplier: np.ndarray
    critical_a0: np.ndarray
    regions: tuple[UnstableRegion, ...]
    natural_frequencies_hz: np.ndarray
    critical_rtol: float
    steps_per_period: np.ndarray = field(repr=False)

    @property
    def stable(self) -> np.ndarray:
        """Boolean (NF, NA): trivial solution asymptotically stable.

        Examples
        --------
        %(chart)s
        >>> bool(chart.stable[:, 0].all())  # no excitation: stable everywhere
        True
        """
        return self.max_multiplier <= UNSTABLE

    @property
    def resonance_labels(self) -> list[str]:
        return [r.label for r in self.regions]

    def to_xarray(self) -> Any:
        """Return the chart as an xarray Dataset.

        Returns
        -------
        xarray.Dataset
            ``max_multiplier`` [-] over (frequency_hz [Hz], a0_m_s2 [m/s^2]) and
            ``critical_a0`` [m/s^2] over frequency_hz; units in the attrs.

        Examples
        --------
        %(chart)s
        >>> chart.to_xarray()["max_multiplier"].dims
        ('frequency_hz', 'a0_m_s2')
        """
        import xarray as xr

        return xr.Dataset(
            {"max_multiplier": (("frequency_hz", "a0_m_s2"), self.max_multiplier,
                                {"long_name": "largest Floquet multiplier modulus", "units": "1"}),
             "critical_a0": (("frequency_hz",), self.critical_a0,
                             {"long_name": "lowest unstable axial amplitude",
                              "units": "m/s^2"})},
            coords={"frequency_hz": ("frequency_hz", self.frequency_hz, {"units": "Hz"}),
                    "a0_m_s2": ("a0_m_s2", self.a0_m_s2, {"units": "m/s^2"})},
            attrs={"natural_frequencies_hz": self.natural_frequencies_hz,
                   "critical_rtol": self.critical_rtol,
                   "regions": json.dumps([r.to_dict() for r in self.regions])})

    def plot(self, ax: Any = None, rom: ReducedOrderModel | None = None) -> Any:
        """Plot log10 max|mu| over (frequency [Hz], a0 [m/s^2]).

        Draws the mu = 1 contour, critical a0 and tongue labels; with `rom`, the
        multiple-scales tongue boundaries too.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw on; a new figure when None.
        rom : ReducedOrderModel, optional
            The model of the chart, for the tongue boundaries.

        %(returns_axes)s

        %(ex_chart)s
        >>> ax = chart.plot()
        """
        from fcrm.floquet._boundaries import tongue_boundaries
        from fcrm.plots.chart import draw_stability_chart

        return draw_stability_chart(self, ax, () if rom is None else
                                    tongue_boundaries(self, rom))

    def to_dict(self) -> dict:
        """Return the chart as a JSON-ready dict (non-finite values as None).

        Returns
        -------
        dict
            ``frequency_hz`` [Hz], ``a0_m_s2`` [m/s^2], ``max_multiplier`` [-],
            ``critical_a0_m_s2``, ``natural_frequencies_hz`` and ``regions``.

        Examples
        --------
        %(chart)s
        >>> chart.to_dict()["regions"][0]["label"]
        '2f1'
        """
        crit = [None if not np.isfinite(c) else float(c) for c in self.critical_a0]
        mm = [[None if not np.isfinite(v) else float(v) for v in row]
              for row in self.max_multiplier]
        return {"frequency_hz": self.frequency_hz.tolist(), "a0_m_s2": self.a0_m_s2.tolist(),
                "max_multiplier": mm, "critical_a0_m_s2": crit,
                "natural_frequencies_hz": self.natural_frequencies_hz.tolist(),
                "regions": [r.to_dict() for r in self.regions]}


def _check_grid(name: str, v: np.ndarray, positive: bool) -> None:
    if v.ndim != 1 or v.size == 0:
        raise FcrmInputError(f"{name}: need a non-empty 1-D grid")
    if not np.all(np.isfinite(v)):
        raise FcrmInputError(f"{name}: values must be finite")
    if np.any(v <= 0) if positive else np.any(v < 0):
        raise FcrmInputError(f"{name}: values must be {'> 0' if positive else '>= 0'}")
    if v.size > 1 and np.any(np.diff(v) <= 0):
        raise FcrmInputError(f"{name}: values must be strictly increasing")


def _refine(prep, f: np.ndarray, lo: np.ndarray, hi: np.ndarray, mlo: np.ndarray,
            mhi: np.ndarray, rtol: float, order: int) -> np.ndarray:
    """Shrink brackets [lo (stable), hi (unstable)] by lanes-fold sections, all rows at once."""
    # at most 16 sections per pass: below POLY_MIN_LANES, the sections stay on the per-lane path
    lanes = min(lane_width(prep.n), 16)
    lo, hi, mlo, mhi = lo.copy(), hi.copy(), mlo.copy(), mhi.copy()
    active = np.arange(f.size)
    for _ in range(60):
        active = active[(hi[active] - lo[active]) > rtol * hi[active]]
        if active.size == 0:
            break
        frac = np.arange(1, lanes + 1) / (lanes + 1)
        pts = lo[active, None] + (hi[active] - lo[active])[:, None] * frac
        mu, _ = evaluate(prep, 1.0 / f[active], [np.array([[2 * np.pi * x, 1.0, 0.0]])
                                                  for x in f[active]], pts, order=order)
        for r, row in enumerate(active):
            uns = np.nonzero(mu[r] > UNSTABLE)[0]
            j = uns[0] if uns.size else lanes
            if j > 0:
                lo[row], mlo[row] = pts[r, j - 1], mu[r, j - 1]
            if j < lanes:
                hi[row], mhi[row] = pts[r, j], mu[r, j]
    # linear interpolation of |mu| - 1 inside the final bracket
    with np.errstate(invalid="ignore", divide="ignore"):
        w = np.where(np.isfinite(mhi) & (mhi > mlo), (UNSTABLE - mlo) / (mhi - mlo), 0.5)
    return lo + np.clip(w, 0.0, 1.0) * (hi - lo)


MAX_ORDER = 6  # tongues 2 f_p / k, k = 1..6 (higher orders are too thin to matter)


def _candidates(fn: np.ndarray) -> list[tuple[str, str, tuple[int, ...], int, float]]:
    out = []
    n = fn.size
    for p in range(n):
        for k in range(1, MAX_ORDER + 1):
            lab = f"2f{p + 1}" + ("" if k == 1 else f"/{k}")
            out.append((lab, "principal" if k == 1 else "parametric order k", (p + 1,), k,
                        2 * fn[p] / k))
    for i in range(n):
        for j in range(i + 1, n):
            out.append((f"f{i + 1}+f{j + 1}", "combination sum", (i + 1, j + 1), 1,
                        fn[i] + fn[j]))
            out.append((f"f{j + 1}-f{i + 1}", "combination difference", (i + 1, j + 1), 1,
                        abs(fn[j] - fn[i])))
    return out


@doc
def label_regions(frequency_hz: np.ndarray, a0_m_s2: np.ndarray, max_multiplier: np.ndarray,
                  natural_frequencies_hz: np.ndarray) -> tuple[UnstableRegion, ...]:
    """Find the connected unstable regions of a chart and name them.

    Each is named by the closest of 2 f_p / k (k = 1..6), ``f_i + f_j`` and ``|f_i - f_j|``
    (i != j) to its centre frequency at its lowest a0.

    Parameters
    ----------
    frequency_hz : numpy.ndarray
        (NF,) excitation frequencies [Hz].
    a0_m_s2 : numpy.ndarray
        (NA,) amplitudes [m/s^2].
    max_multiplier : numpy.ndarray
        (NF, NA) largest ``|mu|`` [-].
    natural_frequencies_hz : numpy.ndarray
        (N,) natural frequencies [Hz].

    Returns
    -------
    tuple of UnstableRegion
        Sorted by centre frequency.

    Examples
    --------
    >>> import numpy as np
    >>> from fcrm.floquet import label_regions
    >>> mu = np.array([[0.9, 0.9], [0.9, 1.2], [0.9, 0.9]])
    >>> [r.label for r in label_regions(np.array([9.0, 10.0, 11.0]), np.array([0.0, 5.0]),
    ...                                  mu, np.array([5.0, 30.0]))]
    ['2f1']
    """
    mask = ~(max_multiplier <= UNSTABLE)
    lab, nreg = scipy.ndimage.label(mask)
    cands = _candidates(np.asarray(natural_frequencies_hz, float))
    regions = []
    for r in range(1, nreg + 1):
        fi, ai = np.nonzero(lab == r)
        amin = ai.min()
        fc = float(np.mean(frequency_hz[fi[ai == amin]]))
        best = min(cands, key=lambda c: abs(c[4] - fc))
        regions.append(UnstableRegion(best[0], best[1], best[2], best[3], fc, float(best[4]),
                                      float(a0_m_s2[amin]), int(fi.size)))
    return tuple(sorted(regions, key=lambda x: x.frequency_hz))


def _linear_frequencies_hz(rom: ReducedOrderModel, prep) -> np.ndarray:
    """Natural frequencies [Hz] of the chart's linear system: about the static equilibrium
    for a model built under gravity (the tongues open at those, not at the unloaded ones)."""
    if static_state(rom) is None:
        return np.asarray(rom.natural_frequencies_hz)
    w2 = np.sort(np.linalg.eigvals(prep.kt).real)
    return np.sqrt(w2) / (2 * np.pi)


@doc
def stability_chart(rom: ReducedOrderModel, frequencies_hz: Sequence[float],
                    a0_m_s2: Sequence[float], *, refine: bool = True,
                    critical_rtol: float = 1e-5, order: int = DEFAULT_ORDER,
                    step_factor: float = 1.0) -> StabilityChart:
    """Floquet chart of the linearised model for Rx'' = a0 cos(2 pi f t).

    critical_a0 is bracketed by the grid (last stable / first unstable a0 per frequency; 0
    when the first grid value is already unstable) and refined to critical_rtol (relative),
    not the grid spacing.

    Parameters
    ----------
    %(rom)s
    frequencies_hz : sequence of float
        Excitation frequencies f [Hz], > 0 and increasing.
    a0_m_s2 : sequence of float
        Axial base acceleration amplitudes [m/s^2], >= 0 and increasing.
    refine : bool
        Refine each frequency's critical amplitude between its grid bracket.
    critical_rtol : float
        Relative tolerance of the refined critical amplitude [-].
    order : int
        Taylor order of the monodromy integration.
    step_factor : float
        Multiplies the number of Taylor steps per period (> 1: smaller steps).

    Returns
    -------
    StabilityChart
        ``max_multiplier`` (NF, NA) [-], ``critical_a0`` (NF,) [m/s^2], labelled ``regions``.

    Examples
    --------
    >>> import numpy as np
    >>> import fcrm
    >>> from fcrm import floquet
    >>> rom = fcrm.build_rom(fcrm.load_config(overrides={"payload.mass": 0.05}), modes=2)
    >>> chart = floquet.stability_chart(rom, np.linspace(8.0, 9.0, 11), [0.0, 10.0, 20.0])
    >>> [region.label for region in chart.regions]
    ['2f1']
    """
    f = np.asarray(frequencies_hz, float)
    a = np.asarray(a0_m_s2, float)
    _check_grid("frequencies_hz", f, positive=True)
    _check_grid("a0_m_s2", a, positive=False)
    if not (0 < critical_rtol < 0.1):
        raise FcrmInputError("critical_rtol: must lie in (0, 0.1)")
    prep = prepare(rom)
    mu, nsteps = evaluate(prep, 1.0 / f, [np.array([[2 * np.pi * x, 1.0, 0.0]]) for x in f],
                          np.broadcast_to(a, (f.size, a.size)), order=order,
                          step_factor=step_factor)
    crit = np.full(f.size, np.nan)
    uns = mu > UNSTABLE
    rows = np.nonzero(uns.any(axis=1))[0]
    if rows.size:
        first = np.argmax(uns[rows], axis=1)
        hi = a[first]
        mhi = mu[rows, first]
        lo = np.where(first > 0, a[np.maximum(first - 1, 0)], 0.0)
        mlo = np.where(first > 0, mu[rows, np.maximum(first - 1, 0)], np.nan)
        need0 = first == 0
        if np.any(need0):
            m0, _ = evaluate(prep, 1.0 / f[rows[need0]],
                             [np.array([[2 * np.pi * x, 1.0, 0.0]]) for x in f[rows[need0]]],
                             np.zeros((int(need0.sum()), 1)), order=order)
            mlo[need0] = m0[:, 0]
        neutral = mlo > UNSTABLE  # unstable already at a0 = 0 (undamped or negative damping)
        if refine:
            c = _refine(prep, f[rows], lo, hi, mlo, mhi, critical_rtol, order)
        else:
            c = hi
        crit[rows] = np.where(neutral, 0.0, c)
    fn = _linear_frequencies_hz(rom, prep)
    regions = label_regions(f, a, mu, fn)
    return StabilityChart(f, a, mu, crit, regions, fn,
                          critical_rtol if refine else float("nan"), nsteps)
