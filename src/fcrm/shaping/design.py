"""Choosing a shaper for the arm: candidates of every type, their residual vibration per mode,
the recommendation, one robust shaper over a payload range and a per-payload schedule.

Rule: the recommendation keeps the residual vibration V of every mode that matters
at the tip (participation above 1 %) at or below the tolerance with the least duration. A
standard type is designed at mode 1 and, while a further mode that matters is left above the
tolerance, convolved with the same type at that mode. For a payload range the modes that matter
anywhere in the range are kept at every payload; a robust shaper must meet the tolerance over
each mode's whole frequency band (its frequency at every payload of the range).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from fcrm.errors import FcrmInputError
from fcrm.shaping._docs import doc
from fcrm.shaping.modes import PARTICIPATION_THRESHOLD, ModeSet
from fcrm.shaping.shapers import (
    ALL_TYPES,
    SCV_MM_S,
    STANDARD_TYPES,
    TARGET_SMOOTHING_MM,
    Shaper,
    check_tolerance,
    check_type,
    convolve,
    klipper_config,
    standard_shaper,
)
from fcrm.shaping.si import si_shaper

_DENSE = 60  # frequencies per mode band when a shaper is checked over a payload range


@doc.result
class Candidate:
    """One shaper and how it does on the arm.

    Returned by `evaluate` and `candidate`; `design_shapers` ranks them.

    Parameters
    ----------
    shaper : Shaper
        The pulse train.
    residual : tuple of dict
        Per mode: mode, frequency_hz [Hz], vibration V [-], matters; for a payload range the
        worst V over the mode's band and where it occurs.
    smoothing_mm : float
        Klipper's smoothing [mm].
    max_accel_mm_s2 : float
        Klipper's maximum acceleration [mm/s^2].
    meets : bool
        V <= tolerance on every mode that matters.

    %(ex_ms)s
    >>> from fcrm.shaping import evaluate, standard_shaper
    >>> c = evaluate(standard_shaper("zv", 4.0), [ms], ms.mattering(), 0.05)
    >>> print(f"worst V = {c.worst:.3f}, meets 5 %: {c.meets}")
    worst V = 0.075, meets 5 %: False
    """

    shaper: Shaper
    residual: tuple[dict, ...]
    smoothing_mm: float
    max_accel_mm_s2: float
    meets: bool

    @property
    def worst(self) -> float:
        """Largest residual vibration over the modes that matter [-].

        Returns
        -------
        float
            max V over the residual entries with matters=True (0 when none matters).

        Examples
        --------
        Only mode 1 of the 50 g arm matters, so the worst is its V:

        %(ms)s
        >>> from fcrm.shaping import evaluate, standard_shaper
        >>> zv4 = evaluate(standard_shaper("zv", 4.0), [ms], ms.mattering(), 0.05)
        >>> zv4.worst == zv4.residual[0]["vibration"]
        True
        """
        v = [r["vibration"] for r in self.residual if r["matters"]]
        return max(v) if v else 0.0

    def to_dict(self) -> dict:
        """JSON-ready (the keys of `fcrm shaper --json`).

        Returns
        -------
        dict
            The shaper's `Shaper.to_dict` with residual, smoothing [mm], max_accel_mm_s2.

        Examples
        --------
        %(ms)s
        >>> from fcrm.shaping import candidate
        >>> row = candidate("zvd", [ms], ms.mattering(), 0.05).to_dict()
        >>> row["meets_tolerance"], [r["mode"] for r in row["residual"]]
        (True, [1, 2, 3])
        """
        d = self.shaper.to_dict()
        d["residual"] = [{"mode": r["mode"], "frequency_hz": r["frequency_hz"],
                          "vibration": r["vibration"], "matters": r["matters"]}
                         for r in self.residual]
        d.update(smoothing=self.smoothing_mm, max_accel_mm_s2=self.max_accel_mm_s2,
                 meets_tolerance=self.meets, label=self.shaper.label())
        return d


def _bands(sets: Sequence[ModeSet], k: int) -> tuple[np.ndarray, np.ndarray]:
    """Frequencies [Hz] and damping of mode k over the sets, densified between neighbours
    (frequency is continuous in the payload), or +- 2 sd of a record."""
    f = np.array([s.frequencies_hz[k] for s in sets])
    z = np.array([s.damping[k] for s in sets])
    sd = np.array([s.frequency_sd_hz[k] for s in sets])
    lo, hi = float(np.min(f - 2 * sd)), float(np.max(f + 2 * sd))
    if len(sets) == 1 and hi == lo:
        return f, z
    order = np.argsort(f)
    fd = np.linspace(lo, hi, _DENSE)
    return np.concatenate([f, fd]), np.concatenate([z, np.interp(fd, f[order], z[order])])


@doc
def evaluate(shaper: Shaper, sets: Sequence[ModeSet], matters: np.ndarray, tolerance: float,
             scv_mm_s: float = SCV_MM_S,
             max_smoothing_mm: float = TARGET_SMOOTHING_MM) -> Candidate:
    """Residual vibration of `shaper` on every mode of `sets`, and its smoothing figures.

    One ModeSet: V at its frequencies; several: the worst V over each mode's band.

    Parameters
    ----------
    shaper : Shaper
        The pulse train.
    %(design_params)s

    Returns
    -------
    Candidate
        The residual per mode, smoothing [mm], max acceleration [mm/s^2], tolerance met.

    %(ex_ms)s
    >>> from fcrm.shaping import evaluate, standard_shaper
    >>> c = evaluate(standard_shaper("zv", 4.19), [ms], ms.mattering(), 0.05)
    >>> print(f"V1 = {c.residual[0]['vibration']:.4f}")
    V1 = 0.0155
    """
    res = []
    for k in range(sets[0].modes):
        f, z = _bands(sets, k)
        v = shaper.vibration(f, z)
        i = int(np.argmax(v))
        if not np.all(np.isfinite(v)):
            raise FcrmInputError("shaper: residual vibration is not finite")
        res.append({"mode": k + 1, "frequency_hz": float(f[i]), "vibration": float(v[i]),
                    "matters": bool(matters[k])})
    meets = all(r["vibration"] <= tolerance * (1 + 1e-9) for r in res if r["matters"])
    return Candidate(shaper, tuple(res), shaper.smoothing(scv_mm_s=scv_mm_s),
                     shaper.max_accel(scv_mm_s, max_smoothing_mm), meets)


def _design_standard(kind: str, f: np.ndarray, z: np.ndarray) -> Shaper:
    """Shaper of type `kind` whose worst V over the frequencies f (damping z) is least
    (design frequency scanned over the band, then refined by bounded Brent)."""
    from scipy.optimize import minimize_scalar

    zd = float(np.mean(z))
    if np.ptp(f) == 0:
        return standard_shaper(kind, float(f[0]), zd)

    def worst(fd: float) -> float:
        return float(np.max(standard_shaper(kind, fd, zd).vibration(f, z)))

    grid = np.linspace(f.min(), f.max(), 41)
    vals = [worst(g) for g in grid]
    i = int(np.argmin(vals))
    lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]
    best = minimize_scalar(worst, bounds=(lo, hi), method="bounded",
                           options={"xatol": 1e-6 * grid[i]})
    fd = float(best.x) if best.fun < vals[i] else float(grid[i])
    return standard_shaper(kind, fd, zd)


@doc
def candidate(kind: str, sets: Sequence[ModeSet], matters: np.ndarray, tolerance: float,
              scv_mm_s: float = SCV_MM_S,
              max_smoothing_mm: float = TARGET_SMOOTHING_MM) -> Candidate:
    """The shaper of type `kind` for the modes that matter (see the module rule).

    Parameters
    ----------
    kind : str
        Shaper type (see ALL_TYPES).
    %(design_params)s

    Returns
    -------
    Candidate
        The designed shaper, evaluated on `sets`.

    %(ex_ms)s
    >>> from fcrm.shaping import candidate
    >>> print(candidate("zvd", [ms], ms.mattering(), 0.05).shaper.label())
    zvd @ 4.19 Hz
    """
    idx = [k for k in range(sets[0].modes) if matters[k]]
    if not idx:
        raise FcrmInputError("modes: no mode matters at the tip")
    if kind == "si":
        robust = len(sets) > 1 or any(np.any(s.frequency_sd_hz > 0) for s in sets)
        bands, nominal = [], []
        for k in idx:
            f, z = _bands(sets, k)
            if robust:
                bands.append((float(f.min()), float(f.max()), float(np.mean(z))))
            if len(sets) == 1:
                nominal.append((float(sets[0].frequencies_hz[k]), float(sets[0].damping[k])))
        sh = si_shaper(bands, tolerance, nominal)
        return evaluate(sh, sets, matters, tolerance, scv_mm_s, max_smoothing_mm)
    factors = [_design_standard(kind, *_bands(sets, idx[0]))]
    for k in idx[1:]:
        f, z = _bands(sets, k)
        if np.max(convolve(factors).vibration(f, z)) > tolerance:
            factors.append(_design_standard(kind, f, z))
    return evaluate(convolve(factors), sets, matters, tolerance, scv_mm_s, max_smoothing_mm)


@doc
def choose(cands: Sequence[Candidate]) -> Candidate:
    """The candidate of least duration among those that meet the tolerance.

    Within 0.5 % of the least duration the earlier type of ALL_TYPES wins (the standard
    shapers before SI); if none meets the tolerance, the one with the least worst residual.

    Parameters
    ----------
    cands : sequence of Candidate
        At least one candidate.

    Returns
    -------
    Candidate
        The chosen one.

    %(ex_ms)s
    >>> from fcrm.shaping import candidate, choose
    >>> cands = [candidate(t, [ms], ms.mattering(), 0.05) for t in ("zvd", "zv")]
    >>> print(choose(cands).shaper.label())
    zv @ 4.19 Hz
    """
    ok = [c for c in cands if c.meets]
    if not ok:
        return min(cands, key=lambda c: (c.worst, c.shaper.duration_s))
    dmin = min(c.shaper.duration_s for c in ok)
    near = [c for c in ok if c.shaper.duration_s <= dmin * 1.005]

    def rank(c: Candidate) -> int:
        base = c.shaper.type.split("*")[0]
        return ALL_TYPES.index(base) if base in ALL_TYPES else len(ALL_TYPES)

    return min(near, key=lambda c: (rank(c), c.shaper.duration_s))


@doc.result
class ShaperDesign:
    """Result of `design_shapers`.

    The recommended shaper, every candidate and, for a payload range, the robust one and the
    schedule per payload.

    Parameters
    ----------
    recommended : Candidate
        The shaper recommended, one of `candidates`.
    candidates : tuple of Candidate
        Every type asked for.
    robust : Candidate or None
        The robust shaper over the payload range (several sets only).
    payload_schedule : tuple
        ((payload_kg [kg], Candidate), ...): the best shaper per payload.
    modes : tuple of ModeSet
        The modes per payload.
    matters : numpy.ndarray of bool
        (N,): the modes that matter.
    tolerance : float
        Largest residual vibration V [-] allowed.
    warning : str or None
        Set when no candidate meets the tolerance.

    %(ex_ms)s
    >>> from fcrm.shaping import design_shapers
    >>> d = design_shapers([ms], types=("zv", "mzv"))
    >>> print(d.recommended.shaper.label(), d.warning)
    zv @ 4.19 Hz None
    """

    recommended: Candidate
    candidates: tuple[Candidate, ...]
    robust: Candidate | None
    payload_schedule: tuple[tuple[float, Candidate], ...]
    modes: tuple[ModeSet, ...]
    matters: np.ndarray
    tolerance: float
    warning: str | None = None

    def to_dict(self) -> dict:
        """Return the design as a JSON-ready dict.

        Keys recommended, candidates, robust, payload_schedule and klipper_config.

        Returns
        -------
        dict
            Also the tolerance, the modes (frequencies [Hz]) and the warning.

        Examples
        --------
        %(ms)s
        >>> from fcrm.shaping import design_shapers
        >>> out = design_shapers([ms], types=("zv", "mzv")).to_dict()
        >>> out["modes_that_matter"], out["klipper_config"].splitlines()[1]
        ([1], 'shaper_type_x: zv')
        """
        sched = []
        for m, c in self.payload_schedule:
            d = {"payload_kg": m}
            d.update(c.to_dict())
            sched.append(d)
        return {"recommended": self.recommended.to_dict(),
                "candidates": [c.to_dict() for c in self.candidates],
                "robust": None if self.robust is None else self.robust.to_dict(),
                "payload_schedule": sched,
                "klipper_config": klipper_config(self.recommended.shaper),
                "tolerance": self.tolerance,
                "modes": [{"payload_kg": s.payload_kg, "source": s.source,
                           "frequencies_hz": s.frequencies_hz.tolist(),
                           "damping": s.damping.tolist(),
                           "participation": s.participation.tolist()} for s in self.modes],
                "modes_that_matter": [int(k + 1) for k in np.flatnonzero(self.matters)],
                "warning": self.warning}

    def to_xarray(self, frequency_hz: np.ndarray | None = None):
        """Return the candidates' residual vibration curves as an xarray.Dataset.

        Parameters
        ----------
        frequency_hz : numpy.ndarray, optional
            Frequencies [Hz] of the curves (default 600 points up to 1.3 x the highest mode
            that matters).

        Returns
        -------
        xarray.Dataset
            Variables vibration (candidate, frequency_hz) [-] at mode 1's damping and
            mode_frequency (payload_kg, mode) [Hz]; units in the attrs.

        Examples
        --------
        Every pulse train passes a constant acceleration unchanged: V = 1 at 0 Hz.

        %(ms)s
        >>> from fcrm.shaping import design_shapers
        >>> ds = design_shapers([ms], types=("zv", "mzv")).to_xarray()
        >>> ds.vibration.sel(frequency_hz=0.0).values.round(12).tolist()
        [1.0, 1.0]
        """
        import xarray as xr

        if frequency_hz is None:
            fmax = 1.3 * max(float(s.frequencies_hz[self.matters].max()) for s in self.modes)
            frequency_hz = np.linspace(0.0, fmax, 600)
        z = float(self.modes[0].damping[0])
        names = [c.shaper.label() for c in self.candidates]
        v = np.array([c.shaper.vibration(frequency_hz, z) for c in self.candidates])
        pay = [np.nan if s.payload_kg is None else s.payload_kg for s in self.modes]
        fr = np.array([s.frequencies_hz for s in self.modes])
        return xr.Dataset(
            {"vibration": (("candidate", "frequency_hz"), v, {"units": "1"}),
             "mode_frequency": (("payload_kg", "mode"), fr, {"units": "Hz"})},
            coords={"candidate": names, "frequency_hz": ("frequency_hz", frequency_hz,
                                                         {"units": "Hz"}),
                    "payload_kg": ("payload_kg", pay, {"units": "kg"}),
                    "mode": np.arange(1, fr.shape[1] + 1)},
            attrs={"tolerance": self.tolerance, "damping_ratio": z})

    def plot(self, ax=None):
        """Plot residual vibration against frequency for the candidates, the modes marked.

        The modes' payload range is shaded.

        %(plot_ax)s

        Examples
        --------
        %(ms)s
        >>> from fcrm.shaping import design_shapers
        >>> design_shapers([ms], types=("zv", "mzv")).plot().get_ylabel()
        'residual vibration V [%]'
        """
        from fcrm.plots.shaping import plot_design

        return plot_design(self, ax)


def design_shapers(sets: Sequence[ModeSet], types: Sequence[str] = ALL_TYPES,
                   tolerance: float = 0.05, scv_mm_s: float = SCV_MM_S,
                   max_smoothing_mm: float = TARGET_SMOOTHING_MM,
                   threshold: float = PARTICIPATION_THRESHOLD,
                   fixed: Shaper | None = None) -> ShaperDesign:
    """Candidates, recommendation, robust shaper and schedule for the arm's modes.

    Parameters
    ----------
    sets : sequence of ModeSet
        One (one payload, or a record) or several (a payload range, increasing payload).
    types : sequence of str
        Shaper types to try (see ALL_TYPES).
    tolerance : float
        Largest residual vibration V [-] allowed on a mode that matters, in (0, 1).
    scv_mm_s, max_smoothing_mm : float
        Square-corner velocity [mm/s] and smoothing limit [mm] of the smoothing figures.
    threshold : float
        Tip participation [-] above which a mode matters.
    fixed : Shaper, optional
        One given shaper, evaluated and made the recommendation.

    Returns
    -------
    ShaperDesign
        Fields recommended, candidates, robust and payload_schedule (several sets only).

    Examples
    --------
    >>> import fcrm
    >>> from fcrm.shaping import design_shapers, model_modes
    >>> cfg = fcrm.load_config(overrides={"payload.mass": 0.05})
    >>> design_shapers([model_modes(cfg)], types=("zv", "zvd")).recommended.shaper.label()
    'zv @ 4.19 Hz'
    """
    tol = check_tolerance("tolerance", tolerance)
    if not sets:
        raise FcrmInputError("sets: need at least one set of modes")
    types = tuple(dict.fromkeys(check_type("types", t) for t in types))
    if not types and fixed is None:
        raise FcrmInputError("types: need at least one shaper type")
    matters = np.zeros(sets[0].modes, bool)
    for s in sets:
        matters |= s.mattering(threshold)
    if fixed is not None:
        rec = evaluate(fixed, sets, matters, tol, scv_mm_s, max_smoothing_mm)
        cands = (rec,)
    else:
        cands = tuple(candidate(t, sets, matters, tol, scv_mm_s, max_smoothing_mm)
                      for t in types)
        rec = choose(cands)
    robust = None
    schedule: tuple = ()
    if len(sets) > 1:
        robust = rec
        per = []
        for s in sets:
            one = [candidate(t, [s], matters, tol, scv_mm_s, max_smoothing_mm) for t in types
                   if t in STANDARD_TYPES or t == "si"] if fixed is None else [
                evaluate(fixed, [s], matters, tol, scv_mm_s, max_smoothing_mm)]
            per.append((float(s.payload_kg), choose(one)))
        schedule = tuple(per)
    warn = None
    if not rec.meets:
        warn = (f"no candidate keeps every mode that matters at V <= {tol:g}; the recommended "
                f"one leaves V = {rec.worst:.3g}")
    return ShaperDesign(rec, cands, robust, schedule, tuple(sets), matters, tol, warn)
