"""Specified-insensitivity (SI) shapers by linear programming (scipy.optimize.linprog).

For pulses on a fixed time grid t_i = T i / (n - 1), the residual vibration is the modulus of
a complex number linear in the amplitudes a_i >= 0. |z| <= V_tol is imposed through
half-planes Re(z e^{-i theta}) <= b tangent to the circle |z| = b, b = 0.999 V_tol / (1 + 1e-4),
added as cutting planes at the violating phase until |z| <= 0.999 V_tol at every frequency of a
grid over each band; z = 0 at each mode's nominal frequency. The least duration T with a
feasible programme is found by a scan and bisection; the solution is then checked on a 12x
denser frequency grid, and any frequency there that exceeds the tolerance joins the design grid
for a further search.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from scipy.optimize import linprog

from fcrm.errors import FcrmInputError
from fcrm.shaping.shapers import Shaper, check_damping, check_frequency, check_tolerance

_DIRECTIONS = 4  # initial half-planes per frequency


def _rows(t: np.ndarray, f: np.ndarray, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Real and imaginary parts (nf, n) of the vibration vector of each pulse."""
    w = 2.0 * np.pi * f[:, None]
    wd = w * np.sqrt(1.0 - z[:, None] ** 2)
    decay = np.exp(-z[:, None] * w * (t[-1] - t[None, :]))
    return decay * np.cos(wd * t[None, :]), decay * np.sin(wd * t[None, :])


def _solve(duration: float, n: int, fb: np.ndarray, zb: np.ndarray, f0: np.ndarray,
           z0: np.ndarray, bound: float, cuts: list) -> np.ndarray | None:
    """Amplitudes (n,) meeting the constraints for pulses on [0, duration], or None.

    Cutting planes: every tangent half-plane Re(z e^{-i theta}) <= bound contains the disc
    |z| <= bound, so a programme with a subset of them is a relaxation (infeasible means
    infeasible); half-planes tangent at the violating phase are added until every design
    frequency meets |z| <= bound (1 + 1e-4). cuts: (frequency index, phase) pairs of earlier
    solves, reused as the starting set (the optimum moves little between durations) and
    extended in place."""
    t = np.linspace(0.0, duration, n)
    eq = [np.ones((1, n))]
    beq = [1.0]
    if f0.size:
        c0, s0 = _rows(t, f0, z0)
        eq += [c0, s0]
        beq += [0.0] * (2 * f0.size)
    a_eq, b_eq = np.vstack(eq), np.array(beq)
    c = t / max(duration, 1e-300)  # least centre of time: the most compact feasible train
    if not fb.size:
        res = linprog(c, A_eq=a_eq, b_eq=b_eq, bounds=(0, None), method="highs")
        return res.x if res.status == 0 else None
    cr, si = _rows(t, fb, zb)
    th = 2.0 * np.pi * np.arange(_DIRECTIONS) / _DIRECTIONS
    rows = [np.cos(x) * cr + np.sin(x) * si for x in th]
    if cuts:
        ix = np.array([i for i, _ in cuts])
        ph = np.array([p for _, p in cuts])
        rows.append(np.cos(ph)[:, None] * cr[ix] + np.sin(ph)[:, None] * si[ix])
    for _ in range(300):
        a_ub = np.vstack(rows)
        res = linprog(c, A_ub=a_ub, b_ub=np.full(a_ub.shape[0], bound), A_eq=a_eq, b_eq=b_eq,
                      bounds=(0, None), method="highs")
        if res.status != 0:
            return None
        x = res.x
        zr, zi = cr @ x, si @ x
        bad = np.hypot(zr, zi) > bound * (1.0 + 1e-4)
        if not np.any(bad):
            return x
        ph = np.arctan2(zi[bad], zr[bad])
        cuts.extend(zip(np.flatnonzero(bad).tolist(), ph.tolist(), strict=True))
        rows.append(np.cos(ph)[:, None] * cr[bad] + np.sin(ph)[:, None] * si[bad])
    return None


def si_shaper(bands: Sequence[tuple[float, float, float]], tolerance: float = 0.05,
              nominal: Sequence[tuple[float, float]] = (), pulses: int = 41,
              points_per_band: int = 40, rel_tol: float = 2e-3) -> Shaper:
    """Shortest positive shaper with residual vibration <= tolerance over every band.

    Parameters
    ----------
    bands : sequence of (f_lo, f_hi, damping)
        Frequency band [Hz] and damping ratio [-] per mode (f_lo == f_hi: one frequency).
    tolerance : float
        Largest residual vibration V [-] allowed, in (0, 1).
    nominal : sequence of (frequency, damping)
        Frequencies [Hz] (with damping ratios) where V is forced to zero; may be empty.
    pulses : int
        Size of the programme's uniform time grid.
    points_per_band : int
        Design frequencies per band (the result is checked on 12x as many).
    rel_tol : float
        Relative accuracy of the least duration.

    Returns
    -------
    Shaper
        Of type "si", frequencies_hz the band centres (or the nominal frequencies).

    Examples
    --------
    >>> from fcrm.shaping import si_shaper
    >>> s = si_shaper([(9.0, 11.0, 0.0)], 0.05, nominal=[(10.0, 0.0)])
    >>> bool(s.vibration(10.0, 0.0) < 1e-8), round(s.duration_s, 3)
    (True, 0.094)
    """
    tol = check_tolerance("tolerance", tolerance)
    if not bands and not nominal:
        raise FcrmInputError("bands: need at least one frequency band or nominal frequency")
    fb, zb = [], []
    centres, zs = [], []
    for lo, hi, z in bands:
        lo = check_frequency("bands", lo)
        hi = check_frequency("bands", hi)
        z = check_damping("bands", z)
        if hi < lo:
            raise FcrmInputError(f"bands: f_hi must be >= f_lo (got {lo} .. {hi})")
        m = points_per_band if hi > lo else 1
        fb.append(np.linspace(lo, hi, m))
        zb.append(np.full(m, z))
        centres.append(0.5 * (lo + hi))
        zs.append(z)
    f0 = np.array([check_frequency("nominal", f) for f, _ in nominal], float)
    z0 = np.array([check_damping("nominal", z) for _, z in nominal], float)
    if not centres:
        centres, zs = list(f0), list(z0)
    fb_a = np.concatenate(fb) if fb else np.zeros(0)
    zb_a = np.concatenate(zb) if zb else np.zeros(0)
    f_all = np.concatenate([fb_a, f0])
    dense_f = np.concatenate([np.linspace(lo, hi, 12 * points_per_band if hi > lo else 1)
                              for lo, hi, _ in bands] or [np.zeros(0)])
    dense_z = np.concatenate([np.full(12 * points_per_band if hi > lo else 1, z)
                              for lo, hi, z in bands] or [np.zeros(0)])
    # designed 0.1 % inside the tolerance, so that frequencies between the checked ones
    # (a payload's own frequency, say) stay within it too
    bound = tol * (1.0 - 1e-3) / (1.0 + 1e-4)
    # positive pulses within a phase arc w T < pi leave V >= cos(w T / 2) (undamped), so no
    # train shorter than 2 arccos(tol) / w meets the tolerance at the lowest frequency
    t_lo = 0.9 * 2.0 * math.acos(tol) / (2.0 * math.pi * float(np.min(f_all)))
    t_hi, t_max = t_lo, 40.0 / float(np.min(f_all))
    cuts: list = []
    for _attempt in range(6):
        sol = None
        while t_hi < t_max:
            sol = _solve(t_hi, pulses, fb_a, zb_a, f0, z0, bound, cuts)
            if sol is not None:
                break
            t_lo, t_hi = t_hi, t_hi * 1.1
        if sol is None:
            raise FcrmInputError(f"tolerance: no shaper found for vibration <= {tol} "
                                 "over these bands")
        while t_hi - t_lo > rel_tol * t_hi:
            mid = 0.5 * (t_lo + t_hi)
            s = _solve(mid, pulses, fb_a, zb_a, f0, z0, bound, cuts)
            if s is None:
                t_lo = mid
            else:
                t_hi, sol = mid, s
        t = np.linspace(0.0, t_hi, pulses)
        keep = sol > 1e-9
        shaper = Shaper("si", t[keep], sol[keep], tuple(centres), tuple(zs))
        if not dense_f.size:
            return shaper
        v = shaper.vibration(dense_f, dense_z)
        bad = v > tol * (1.0 + 1e-6)
        if not np.any(bad):
            return shaper
        # the dense grid found an excess between design frequencies: design there too and
        # search on from this duration (a larger grid only removes feasible trains)
        fb_a = np.concatenate([fb_a, dense_f[bad]])
        zb_a = np.concatenate([zb_a, dense_z[bad]])
        t_lo, t_hi = t_hi, t_hi * 1.02
    raise FcrmInputError(f"tolerance: the SI programme could not keep vibration <= {tol} "
                         "between its design frequencies; use more points_per_band")
