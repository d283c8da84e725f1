"""Output-only identification (chirp, ambient, move records): stabilised SSI-cov modes
(ssi), each with standard deviations from the scatter of its estimates on four consecutive
blocks of the record (batch means) and across the stable model orders. A lightly damped,
isolated mode on the full-record periodogram
(resolution 1 / duration) is taken from the modal PSD fit of psdfit where it finds one, the
SSI estimate elsewhere (heavy damping, overlapping peaks)."""

from __future__ import annotations

import numpy as np

from fcrm.measure.psdfit import identify_spectrum, model_psd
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


def identify_output_only(y: np.ndarray, good: np.ndarray, rate_hz: float,
                         f_range: tuple[float, float], principal: np.ndarray
                         ) -> tuple[list[dict], dict]:
    """Modes of an output-only record y (channels, samples; trend removed) in f_range [Hz].

    Returns one dict per mode (frequency_hz, frequency_sd_hz, damping_ratio, damping_sd,
    ascending) and the details (stabilisation bands, periodogram, model_psd). `good`: the
    good-sample mask or the bad-run lengths [s] (ssi.bad_run_lengths)."""
    bands = band_plan(f_range[0], f_range[1], rate_hz)
    results = [r for b in bands if (r := ssi_band(y, good, b, blocks=BLOCKS)) is not None]
    modes = merge_modes(results)
    f, p = periodogram(np.where(good == 0, principal, 0.0), rate_hz)
    ssi = []
    for m in modes:
        fk, zk = m["frequency_hz"], m["damping_ratio"]
        nb = len(m.get("block_frequency_hz", []))
        res = {"frequency_hz": fk, "damping_ratio": zk,
               "frequency_sd_hz": _sd(m.get("block_frequency_hz", []),
                                      m["frequency_spread_hz"], 0.5 * zk * fk),
               "damping_sd": _sd(m.get("block_damping", []), m["damping_spread"], 0.5 * zk),
               "source": "ssi", "blocks": nb}
        # an estimate that scatters over the blocks by more than 2 % in frequency or by more
        # than its own damping ratio, or seen in fewer than two blocks, is no resolved mode
        # (e.g. the end of a chirp's band)
        if res["frequency_sd_hz"] < MAX_REL_SD_F * fk and res["damping_sd"] < zk and nb >= 2:
            ssi.append(res)
    # the periodogram's resolved peaks (lightly damped, isolated modes: resolution
    # 1 / duration); where SSI has the same mode heavily damped, SSI's estimate stands
    out = []
    for res in identify_spectrum(f, p, f_range):
        twin = [m for m in ssi if abs(m["frequency_hz"] / res["frequency_hz"] - 1) < 0.02]
        if twin and twin[0]["damping_ratio"] >= REFINE_MAX_ZETA:
            continue
        res["source"] = "periodogram"
        out.append(res)
        for m in twin:
            ssi.remove(m)
    out = sorted(out + ssi, key=lambda m: m["frequency_hz"])
    return out, {"bands": results, "frequency_hz": f, "psd": p, "model_psd": model_psd}
