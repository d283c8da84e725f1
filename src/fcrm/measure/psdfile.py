"""Modes from a Klipper resonance PSD file (Welch bins of ~1.56 Hz, no time history).

A Welch PSD is the true PSD seen through the window's spectral kernel |W(f)|^2 (Kaiser
beta = 6 over one segment: a main lobe ~ +-2.5 bins wide). Each peak is fitted with the local
modal PSD model of psdfit, convolved with that kernel on a grid of 1/32 bin and sampled at
the bins, so the frequency is found to a fraction of a bin. A damping ratio whose half-power
width is below a bin is barely constrained: its SD says so (and such modes are still
reported: the frequency is what the payload fit needs). Raw records are the way to measure
damping: their periodogram has a 1 / duration resolution.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from scipy.optimize import least_squares

from fcrm.measure._stats import correlation_inflation
from fcrm.measure.psdfit import _model, find_modal_peaks

if TYPE_CHECKING:
    from fcrm.measure.modes import ModeIdentification
    from fcrm.measure.record import Record

_SUB = 32  # kernel grid points per bin
_NOMINAL_SEGMENT = 2048  # the kernel in bin units barely depends on the segment length


def welch_kernel(beta: float = 6.0, half_width_bins: int = 6) -> tuple[np.ndarray, np.ndarray]:
    """Spectral kernel |W(d)|^2 of a Kaiser window, d in bins on a 1/_SUB grid, unit sum."""
    n = _NOMINAL_SEGMENT
    w = np.kaiser(n, beta)
    d = np.arange(-half_width_bins * _SUB, half_width_bins * _SUB + 1) / _SUB
    ph = np.exp(-2j * np.pi * np.outer(d, np.arange(n)) / n)
    k = np.abs(ph @ w) ** 2
    return d, k / k.sum()


def _fit_smeared(fb: np.ndarray, pb: np.ndarray, df: float, f0: float, zeta0: float,
                 kernel: np.ndarray) -> dict | None:
    half = (kernel.size - 1) // 2
    fine = fb[0] - half / _SUB * df + np.arange((fb.size - 1) * _SUB + 2 * half + 1) * df / _SUB
    idx = half + _SUB * np.arange(fb.size)
    scale = float(np.median(pb))
    lp = np.log(pb / scale)

    def model(th):
        return np.convolve(_model(th, fine, 1.0), kernel, mode="same")[idx]

    best = None
    edge = float(np.sqrt(np.min(pb) / scale))
    for sign in (1.0, -1.0):
        th0 = np.array([f0, np.log(zeta0), sign * edge, 0.0,
                        2 * zeta0 * np.sqrt(np.max(pb) / scale), 0.0, np.log(1e-3 * edge**2)])
        with np.errstate(all="ignore"):
            try:
                sol = least_squares(lambda th: np.log(np.maximum(model(th), 1e-300)) - lp, th0,
                                    method="lm", xtol=1e-10, ftol=1e-10, max_nfev=600)
            except ValueError:
                continue
        if np.isfinite(sol.cost) and (best is None or sol.cost < best.cost):
            best = sol
    if best is None or fb.size <= best.x.size:
        return None
    s2 = 2 * best.cost / (fb.size - best.x.size)
    cov = s2 * np.linalg.pinv(best.jac.T @ best.jac) * correlation_inflation(best.fun)
    fk, zeta = float(best.x[0]), float(np.exp(best.x[1]))
    if not (fb[0] < fk < fb[-1]) or zeta > 0.3:
        return None
    return {"frequency_hz": fk, "frequency_sd_hz": float(np.sqrt(max(cov[0, 0], 0.0))),
            "damping_ratio": zeta, "damping_sd": zeta * float(np.sqrt(max(cov[1, 1], 0.0))),
            "band_hz": (float(fb[0]), float(fb[-1])), "theta": best.x, "scale": scale}


def _band_end(f: np.ndarray, p: np.ndarray, f0: float, df: float) -> bool:
    """True if the peak at f0 is the end of the excitation band rather than a resonance: the
    PSD falls by more than 20 dB within 4 bins on one side and by less than a third of that
    on the other (a resonance, smeared by the kernel, falls on both sides)."""
    i = int(np.argmin(np.abs(f - f0)))
    lg = 10 * np.log10(np.maximum(p, 1e-300))
    left = lg[i] - lg[max(0, i - 4)]
    right = lg[i] - lg[min(p.size - 1, i + 4)]
    big, small = max(left, right), min(left, right)
    return bool(big > 20.0 and small < big / 3)


def identify_psd_record(record: Record, *, n_modes: int | None = None,
                        axis: str | None = None, min_frequency_hz: float | None = None,
                        max_frequency_hz: float | None = None) -> ModeIdentification:
    """identify_modes for a PSD record (see fcrm.measure.modes.identify_modes); frequencies
    [Hz] with SDs, damping ratios with SDs at least their value (unresolved)."""
    from fcrm.measure.modes import ModeIdentification, modes_found
    from fcrm.measure.record import RecordError

    ax = record.axis if axis is None else axis
    if ax not in record.channels:
        raise RecordError(f"{record.path}: axis {ax!r} not in the record", "axis")
    f, p = record.frequency_hz, record.channels[ax]
    df = float((f[-1] - f[0]) / (f.size - 1))  # Klipper prints the bins rounded to 0.1 Hz
    lo = 1.5 * df if min_frequency_hz is None else min_frequency_hz
    hi = f[-1] - 3 * df if max_frequency_hz is None else max_frequency_hz
    _, kernel = welch_kernel()
    found: list[dict] = []
    # Welch bins are already wider than a mode: no smoothing before peak picking
    for f0, z0 in find_modal_peaks(f, p, (lo, hi), min_half=0):
        if found and f0 - found[-1]["frequency_hz"] < 3 * df:
            continue  # one kernel main lobe holds one peak
        if _band_end(f, p, f0, df):
            continue
        sel = (f >= f0 - 6 * df) & (f <= f0 + 6 * df) & (f > 0.5 * df)
        res = _fit_smeared(f[sel], p[sel], df, f0, max(z0, 0.5 * df / f0), kernel)
        if res is None or res["frequency_sd_hz"] > 0.05 * res["frequency_hz"]:
            continue
        # model-error floors measured on synthetic chirps (docs/measure.md): a chirp is not
        # stationary within a 0.64 s segment, so the smeared model is good to ~1/4 bin, and
        # the damping of a peak narrower than the kernel is an order of magnitude at best
        res["frequency_sd_hz"] = float(np.hypot(res["frequency_sd_hz"], 0.25 * df))
        res["damping_sd"] = float(max(res["damping_sd"], res["damping_ratio"]))
        found.append(res)
    modes = modes_found(record, found, n_modes, (lo, hi))
    summary = dict(record.summary(), axis=ax)
    return ModeIdentification(modes, "psd", summary,
                              {"frequency_hz": f, "psd": p, "found": found, "band_hz": (lo, hi),
                               "model_psd": None})
