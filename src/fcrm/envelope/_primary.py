"""Sag-driven primary resonances of an arm under gravity in drive terms: traverse-speed bands.

The frequency bands are fcrm.gravity.charts.primary_bands (half-power bands of the modes about
the static equilibrium that the sag lets the axial ripple drive directly); here they are
mapped through the screw drive's axial harmonics (fcrm.envelope._spectrum) to speed bands.
"""

from __future__ import annotations

import numpy as np

from fcrm.config import Config
from fcrm.envelope._spectrum import drive_spectrum, harmonic_label, harmonic_multiples
from fcrm.gravity.charts import primary_bands
from fcrm.statics.expansion import SagModel


def primary_speed_bands(model: SagModel, config: Config, speeds_m_s: np.ndarray,
                        payload_kg: float) -> list[dict]:
    """Traverse-speed bands [m/s] where an axial drive harmonic m f_rot / D falls in the
    half-power band of a sag-driven primary resonance (fcrm.envelope's grid and labels):
    dicts (payload_kg, speed_min_m_s, speed_max_m_s, speed_resonance_m_s, mode, harmonic,
    kind "primary", label, tip_at_resonance_mm [mm], the linear resonant tip response)."""
    den, mult = harmonic_multiples(config)
    lead = config.drive.screw_lead
    v = np.asarray(speeds_m_s, float)
    out = []
    for band in primary_bands(model):
        for i, h in enumerate(config.drive.harmonics):
            if h.direction != "axial":
                continue
            per_hz = lead * den / mult[i]  # speed [m/s] per Hz of this harmonic
            lo, hi = band["frequency_min_hz"] * per_hz, band["frequency_max_hz"] * per_hz
            if hi < v.min() or lo > v.max():
                continue
            vr = band["resonance_hz"] * per_hz
            amp = drive_spectrum(config, vr)[i].amplitude_m_s2
            out.append({"payload_kg": payload_kg, "speed_min_m_s": float(lo),
                        "speed_max_m_s": float(hi), "speed_resonance_m_s": float(vr),
                        "mode": [band["mode"]], "harmonic": [i + 1], "kind": "primary",
                        "resonance_hz": band["resonance_hz"],
                        "label": f"{band['label']} by {harmonic_label(config, i + 1)}",
                        "tip_at_resonance_mm": 1e3 * amp * band["tip_per_ripple_m_s2"]})
    return out
