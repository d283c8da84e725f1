"""Modes from a Klipper resonance PSD file (Welch bins of ~1.56 Hz, no time history).

The three channels are fitted together through their sum psd_xyz, the squared length of the
sensor's acceleration vector: a turned sensor or cross-axis leakage neither creates nor hides
a mode in it. The sum is fitted on a log scale by the modal model of a base-driven tool head
(fcrm.measure._psdmodel: a smooth excitation spectrum times |d + sum_k c_k g_k(f)|^2 plus a
noise floor), seen through the Welch window's kernel, over the excitation band (the sweep's
start and end cliffs found in the data and left out). Modes are added one at a time where the
misfit is largest; the order is chosen by an information criterion, and a mode is reported
only where it is physical (damping ratio at most 0.3, both flanks inside the band), stable
(found again when one more mode is allowed) and significant (fcrm.measure._psdorder).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from fcrm.measure._psdmodel import kaiser_kernel
from fcrm.measure._psdorder import excitation_bottom, excitation_top, fit_orders, select

if TYPE_CHECKING:
    from fcrm.measure.modes import ModeIdentification
    from fcrm.measure.record import Record

# model-error floor of the frequency: a chirp is not stationary within a 0.64 s segment
# and the excitation's spectrum is smooth only to a few per cent (docs/measure.md)
F_FLOOR_BINS = 0.1


def model_psd(res: dict, f: np.ndarray) -> np.ndarray | None:
    """The fitted model of the channel sum on f [Hz] (within the fitted band), for plots."""
    if not res.get("draw"):
        return None
    model, th, k = res["model"], res["theta"], res["k"]
    return np.interp(f, model.fb, model.psd(th, k))


def identify_psd_record(record: Record, *, n_modes: int | None = None,
                        axis: str | None = None, min_frequency_hz: float | None = None,
                        max_frequency_hz: float | None = None) -> ModeIdentification:
    """identify_modes for a PSD record (see fcrm.measure.modes.identify_modes): the modes
    of the three channels' sum; frequencies [Hz] and damping ratios with SDs (the fit's
    covariance inflated by the residuals' correlation, widened by the spread over model
    orders)."""
    from fcrm.measure.modes import ModeIdentification, modes_found
    from fcrm.measure.record import RecordError

    ax = record.axis if axis is None else axis
    if ax not in record.channels:
        raise RecordError(f"{record.path}: axis {ax!r} not in the record", "axis")
    f = record.frequency_hz
    s = sum(record.channels[c] for c in ("x", "y", "z") if c in record.channels)
    df = float((f[-1] - f[0]) / (f.size - 1))  # Klipper prints the bins rounded to 0.1 Hz
    top, bottom = excitation_top(f, s), excitation_bottom(f, s)
    # bins within 2 of a cliff are smeared by the kernel's main lobe
    lo = max(1.5 * df, -np.inf if bottom is None else bottom + 2 * df)
    hi = f[-1] - 2 * df if top is None else top - 2 * df
    if min_frequency_hz is not None:
        lo = max(lo, min_frequency_hz)
    if max_frequency_hz is not None:
        hi = min(hi, max_frequency_hz)
    sel = (f >= lo) & (f <= hi) & (s > 0)
    if sel.sum() < 12:
        raise RecordError(f"{record.path}: {int(sel.sum())} frequency bins with excitation "
                          f"between {lo:g} and {hi:g} Hz; at least 12 are needed",
                          "min_frequency_hz")
    fb, pb = f[sel], s[sel]
    span = (float(fb[0]), float(fb[-1]))
    orders = fit_orders(fb, pb, df, kaiser_kernel(), span)
    k, found = select(orders, span, df, np.log(pb))
    for m in found:
        m["frequency_sd_hz"] = float(np.hypot(m["frequency_sd_hz"], F_FLOOR_BINS * df))
        m["band_hz"] = span
    chosen = next(o for o in orders if o["k"] == k)
    if found:
        found[0].update(draw=True, model=chosen["model"], theta=chosen["sol"].x, k=k)
    modes = modes_found(record, found, n_modes, span)
    summary = dict(record.summary(), axis=ax)
    stab = [{"order": o["k"], "bic": o.get("bic"),
             "frequency_hz": [m["frequency_hz"] for m in o["modes"]],
             "damping_ratio": [m["damping_ratio"] for m in o["modes"]]}
            for o in orders if o["sol"] is not None]
    return ModeIdentification(modes, "psd", summary,
                              {"frequency_hz": f, "psd": s, "found": found, "band_hz": span,
                               "model_psd": model_psd, "stabilisation": stab,
                               "excitation_band_hz": (bottom, top), "order": k,
                               "without_mode_psd": chosen.get("without", [])})
