"""Output-only identification (chirp, ambient, move records): stabilised SSI-cov modes
(ssi), each with standard deviations from the scatter of its estimates on four consecutive
blocks of the record (batch means) and across the stable model orders. A lightly damped,
isolated mode is then refined by the modal PSD fit of psdfit on the full-record periodogram
(resolution 1 / duration), kept where it agrees with the SSI estimate."""

from __future__ import annotations

import numpy as np

from fcrm.measure.psdfit import MAX_INFLATION, MIN_WIDTH_BINS, fit_peak, model_psd
from fcrm.measure.spectra import periodogram
from fcrm.measure.ssi import band_plan, merge_modes, ssi_band

BLOCKS = 4
MAX_REL_SD_F = 0.02
REFINE_MAX_ZETA = 0.05  # heavier damping: overlapping peaks, SSI's estimate stands


def _sd(block: list[float], spread: float, fallback: float) -> float:
    b = np.asarray(block, dtype=float)
    if b.size >= 2:
        return float(np.hypot(np.std(b, ddof=1) / np.sqrt(b.size), spread))
    return float(max(spread, fallback))


def _refine(f: np.ndarray, p: np.ndarray, m: dict, lo: float, hi: float) -> dict | None:
    """The periodogram fit of one isolated, lightly damped mode, or None."""
    f0, z0 = m["frequency_hz"], m["damping_ratio"]
    w = max(10 * z0 * f0, 15 * (f[1] - f[0]))
    res = fit_peak(f, p, f0, z0, max(f0 - w, lo, f[1]), min(f0 + w, hi))
    if res is None:
        return None
    agree = (abs(res["frequency_hz"] / f0 - 1) < max(0.01, 3 * m["frequency_sd_hz"] / f0)
             and 0.6 < res["damping_ratio"] / z0 < 1.6)
    good = (res["inflation"] < MAX_INFLATION and res["damping_sd"] < 0.5 * res["damping_ratio"]
            and 2 * res["damping_ratio"] * res["frequency_hz"] >= MIN_WIDTH_BINS * (f[1] - f[0]))
    return res if agree and good else None


def identify_output_only(y: np.ndarray, good: np.ndarray, rate_hz: float,
                         f_range: tuple[float, float], principal: np.ndarray
                         ) -> tuple[list[dict], dict]:
    """Modes of an output-only record y (channels, samples; trend removed) in f_range [Hz].

    Returns one dict per mode (frequency_hz, frequency_sd_hz, damping_ratio, damping_sd,
    ascending) and the details (stabilisation bands, periodogram, model_psd)."""
    bands = band_plan(f_range[0], f_range[1], rate_hz)
    results = [r for b in bands if (r := ssi_band(y, good, b, blocks=BLOCKS)) is not None]
    modes = merge_modes(results)
    f, p = periodogram(np.where(good, principal, 0.0), rate_hz)
    out = []
    for i, m in enumerate(modes):
        fk, zk = m["frequency_hz"], m["damping_ratio"]
        res = {"frequency_hz": fk, "damping_ratio": zk,
               "frequency_sd_hz": _sd(m.get("block_frequency_hz", []),
                                      m["frequency_spread_hz"], 0.5 * zk * fk),
               "damping_sd": _sd(m.get("block_damping", []), m["damping_spread"], 0.5 * zk),
               "source": "ssi"}
        if zk < REFINE_MAX_ZETA:
            lo = 0.5 * (fk + modes[i - 1]["frequency_hz"]) if i > 0 else f_range[0]
            hi = 0.5 * (fk + modes[i + 1]["frequency_hz"]) if i + 1 < len(modes) else f_range[1]
            ref = _refine(f, p, dict(m, frequency_sd_hz=res["frequency_sd_hz"]), lo, hi)
            if ref is not None:
                ref["source"] = "periodogram"
                res = ref
        # an estimate that scatters over the blocks by more than 2 % in frequency or by more
        # than its own damping ratio is no resolved mode (e.g. the end of a chirp's band)
        if res["frequency_sd_hz"] < MAX_REL_SD_F * res["frequency_hz"] \
                and res["damping_sd"] < res["damping_ratio"]:
            out.append(res)
    return out, {"bands": results, "frequency_hz": f, "psd": p, "model_psd": model_psd}
