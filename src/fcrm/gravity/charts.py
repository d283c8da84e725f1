"""Stability and response charts of the static equilibrium under gravity.

For Rx'' = Rx''_s + a0 cos(2 pi f t) about the equilibrium q0 (fcrm.gravity.sag):

* max_multiplier: Floquet chart of the variational equation M1 r'' + C r' +
  (Kt - a0 cos G) r = 0 (fcrm.floquet on SagModel.linear_rom()): the parametric tongues, now
  about the sagged, prestressed arm;
* tip_amplitude_mm: the forced periodic response to the sag-driven force a0 cos G q0 by
  harmonic balance of the linear periodic problem (inf where the equilibrium's periodic
  orbit is unstable, max_multiplier > 1);
* primary_bands: the frequency intervals |f - f_p| <= zeta_p f_p (half-power bands about the
  frequencies about the equilibrium) of the primary resonances Omega = omega_p that the
  sag drives, with their tip response per unit ripple at resonance; none without a lateral
  component (q0 = 0: no direct forcing), beside the parametric ones (2 f_p / n). In drive
  terms (traverse-speed bands of the screw's harmonics) they are fcrm.envelope's
  (fcrm.envelope._primary.primary_speed_bands), which builds on this module.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from fcrm.config import Config
from fcrm.gravity.sag import sag_model
from fcrm.statics.expansion import SagModel

UNSTABLE = 1.0 + 1e-9  # as fcrm.floquet


def primary_bands(model: SagModel, rel_gain: float = 1e-3) -> list[dict]:
    """Primary-resonance bands (dicts: mode, resonance_hz, frequency_min_hz,
    frequency_max_hz, tip_per_ripple_m_s2 [m per m/s^2 at resonance], label) of the modes
    whose resonant tip response exceeds rel_gain times the largest (none when q0 = 0)."""
    gains = np.abs(model.direct_gains())
    zeta = np.asarray(model.rom.damping_ratios, float)
    peak = np.where(zeta > 0, gains / (2 * np.maximum(zeta, 1e-300)), np.where(gains > 0,
                                                                                math.inf, 0.0))
    if not np.any(peak > 0):
        return []
    f = model.natural_frequencies_hz
    out = []
    for p in np.nonzero(peak >= rel_gain * peak.max())[0]:
        z = float(zeta[p])
        out.append({"mode": int(p + 1), "kind": "primary", "resonance_hz": float(f[p]),
                    "frequency_min_hz": float(f[p] * (1 - z)),
                    "frequency_max_hz": float(f[p] * (1 + z)),
                    "tip_per_ripple_m_s2": float(peak[p]),
                    "label": f"primary f{p + 1} (sag-driven)"})
    return out


def hb_tip_amplitudes(model: SagModel, frequency_hz: float, a0_m_s2: np.ndarray,
                      harmonics: int = 8) -> np.ndarray:
    """Half peak-to-peak tip response [m] of the linear periodic problem (as
    fcrm.gravity.sag.linear_periodic_response) at one frequency [Hz] for every a0 [m/s^2],
    one batched solve; nan where the truncation indicator exceeds 1e-8."""
    h, n = int(harmonics), model.modes
    om = 2 * math.pi * float(frequency_hz)
    a = np.asarray(a0_m_s2, float)
    size = (2 * h + 1) * n
    base = np.zeros((size, size), dtype=complex)
    coup = np.zeros((size, size))
    rhs = np.zeros(size)
    for i, kk in enumerate(range(-h, h + 1)):
        s = slice(i * n, (i + 1) * n)
        base[s, s] = (-(kk * om) ** 2 * model.mass + 1j * kk * om * model.rom.damping
                      + model.stiffness)
        for j in (i - 1, i + 1):
            if 0 <= j <= 2 * h:
                coup[s, j * n:(j + 1) * n] = 0.5 * model.rom.parametric
        if abs(kk) == 1:
            rhs[s] = 0.5 * model.direct_axial
    mats = base[None] - a[:, None, None] * coup[None]
    x = np.linalg.solve(mats, (a[:, None] * rhs[None])[..., None])[..., 0]
    tipc = x.reshape(a.size, 2 * h + 1, n) @ model.rom.tip_shape  # (NA, 2H+1)
    trunc = (np.abs(tipc[:, 0]) + np.abs(tipc[:, -1])) / np.maximum(
        np.abs(tipc).max(axis=1), 1e-300)
    t = np.linspace(0.0, 2 * math.pi, 2049)
    w = (tipc @ np.exp(1j * np.outer(np.arange(-h, h + 1), t))).real
    amp = 0.5 * (w.max(axis=1) - w.min(axis=1))
    return np.where(trunc <= 1e-8, amp, np.nan)


@dataclass(frozen=True, eq=False)
class EquilibriumChart:
    """Chart over frequency_hz (NF,) [Hz] x a0_m_s2 (NA,) [m/s^2]: max_multiplier (NF, NA),
    tip_amplitude_mm (NF, NA) [mm] (sag-driven, about the equilibrium; inf where unstable),
    critical_a0 (NF,) [m/s^2] (nan: stable on the grid), natural_frequencies_hz about the
    equilibrium, static_tip_mm, parametric regions (fcrm.floquet labels) and primary_bands."""

    frequency_hz: np.ndarray
    a0_m_s2: np.ndarray
    max_multiplier: np.ndarray
    tip_amplitude_mm: np.ndarray
    critical_a0: np.ndarray
    natural_frequencies_hz: np.ndarray
    static_tip_mm: float
    regions: tuple
    primary_bands: tuple

    def to_dict(self) -> dict:
        """JSON-ready summary (grids as lists)."""
        return {"frequency_hz": self.frequency_hz.tolist(), "a0_m_s2": self.a0_m_s2.tolist(),
                "max_multiplier": self.max_multiplier.tolist(),
                "tip_amplitude_mm": self.tip_amplitude_mm.tolist(),
                "critical_a0": self.critical_a0.tolist(),
                "natural_frequencies_hz": self.natural_frequencies_hz.tolist(),
                "static_tip_mm": self.static_tip_mm,
                "regions": [dataclasses.asdict(r) for r in self.regions],
                "primary_bands": list(self.primary_bands)}

    def to_xarray(self) -> Any:
        """xarray.Dataset over (frequency_hz, a0_m_s2), units as attrs."""
        import xarray as xr

        return xr.Dataset(
            {"max_multiplier": (("frequency_hz", "a0_m_s2"), self.max_multiplier,
                                {"units": "1"}),
             "tip_amplitude": (("frequency_hz", "a0_m_s2"), self.tip_amplitude_mm,
                               {"units": "mm"}),
             "critical_a0": (("frequency_hz",), self.critical_a0, {"units": "m/s^2"})},
            coords={"frequency_hz": ("frequency_hz", self.frequency_hz, {"units": "Hz"}),
                    "a0_m_s2": ("a0_m_s2", self.a0_m_s2, {"units": "m/s^2"})},
            attrs={"static_tip_mm": self.static_tip_mm})

    def plot(self, ax: Any = None, tip_limit_mm: float = 1.0) -> Any:
        """Unstable region (Floquet) shaded, the sag-driven response contour at
        tip_limit_mm [mm], and the primary bands; returns the Axes."""
        import matplotlib.pyplot as plt

        ax = ax or plt.figure().add_subplot()
        f, a = self.frequency_hz, self.a0_m_s2
        uns = (self.max_multiplier > UNSTABLE).T.astype(float)
        ax.contourf(f, a, uns, levels=[0.5, 1.5], colors=["tab:red"], alpha=0.4)
        tip = np.where(np.isfinite(self.tip_amplitude_mm), self.tip_amplitude_mm, np.nan).T
        if np.nanmax(tip, initial=0.0) > tip_limit_mm:
            ax.contour(f, a, tip, levels=[tip_limit_mm], colors=["tab:blue"])
        for b in self.primary_bands:
            lo, hi = max(b["frequency_min_hz"], f[0]), min(b["frequency_max_hz"], f[-1])
            if lo < hi:
                ax.axvspan(lo, hi, color="tab:blue", alpha=0.2)
        ax.set_xlabel("axial ripple frequency [Hz]")
        ax.set_ylabel("a0 [m/s$^2$]")
        ax.set_title(f"about the equilibrium (static tip {self.static_tip_mm:.1f} mm): "
                     f"red unstable, blue tip > {tip_limit_mm:g} mm", fontsize=9)
        return ax


def equilibrium_chart(config: Config, frequencies_hz: Sequence[float],
                      a0_m_s2: Sequence[float], modes: int | None = None,
                      harmonics: int = 8, base_axial_m_s2: float = 0.0,
                      base_lateral_m_s2: float = 0.0) -> EquilibriumChart:
    """Floquet and sag-driven response chart of the configured arm's static equilibrium
    (gravity plus constant base acceleration [m/s^2]) over frequencies_hz [Hz] x
    a0_m_s2 [m/s^2] (both increasing; frequencies > 0, a0 >= 0)."""
    from fcrm.floquet import stability_chart  # compiled kernels: loaded on use

    sm = sag_model(config, modes, base_axial_m_s2, base_lateral_m_s2)
    chart = stability_chart(sm.linear_rom(), frequencies_hz, a0_m_s2)
    f, a = chart.frequency_hz, chart.a0_m_s2
    tip = np.zeros((f.size, a.size))
    forced = np.any(sm.direct_axial != 0)
    if forced:
        for i, fi in enumerate(f):
            tip[i] = 1e3 * hb_tip_amplitudes(sm, fi, a, harmonics)
    tip[chart.max_multiplier > UNSTABLE] = math.inf
    return EquilibriumChart(f, a, chart.max_multiplier, tip, chart.critical_a0,
                            sm.natural_frequencies_hz, 1e3 * sm.static_tip_m,
                            tuple(chart.regions), tuple(primary_bands(sm)))
