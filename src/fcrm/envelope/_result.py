"""The operating-envelope result type: grids over (speed, payload), bands, exports."""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np

from fcrm.errors import FcrmInputError

UNSTABLE = 1.0 + 1e-9  # as fcrm.floquet charts: round-off of neutral multipliers is not growth


@dataclass(frozen=True, eq=False)
class Envelope:
    """Operating envelope on the grid speed_m_s (NV,) [m/s] x payload_kg (NM,) [kg].

    max_multiplier (NV, NM) [-]; margin (NV, NM) [-], inf above margin_cap; tip_amplitude_mm
    (NV, NM) [mm], NaN where unstable (``bounded`` False: no bounded forced response);
    tip_linear_mm (NV, NM) [mm] linear forced response
    (half peak-to-peak) everywhere; tip_bound_mm (NV, NM) [mm] sum of the harmonic amplitudes
    (upper bound of the linear one); nonlinear (NV, NM) bool, near-resonance correction used;
    natural_frequencies_hz (NM, N) [Hz]; forbidden_bands: dicts (payload_kg, speed_min_m_s,
    speed_max_m_s, mode, harmonic, kind, order, label, ...)."""

    speed_m_s: np.ndarray
    payload_kg: np.ndarray
    max_multiplier: np.ndarray
    margin: np.ndarray
    tip_amplitude_mm: np.ndarray
    tip_linear_mm: np.ndarray
    tip_bound_mm: np.ndarray
    nonlinear: np.ndarray
    natural_frequencies_hz: np.ndarray
    forbidden_bands: tuple[dict, ...]
    screw_lead_m: float
    pole_pairs: int
    harmonics: tuple[dict, ...]
    margin_cap: float
    primary_bands: tuple[dict, ...] = ()  # sag-driven primary resonances (gravity only)

    @property
    def bounded(self) -> np.ndarray:
        """(NV, NM) bool: the straight arm is stable, so the forced response is bounded."""
        return ~(self.max_multiplier > UNSTABLE)

    def plot(self, ax: Any = None, panel: str = "stability", title: str | None = None) -> Any:
        """Map over (speed [m/s], payload [kg]): panel "stability" (largest multiplier,
        forbidden bands), "margin", "tip" [mm], or "all" (the three side by side on a new
        figure, ax ignored). Returns the matplotlib Axes (the first one for "all")."""
        from fcrm.plots import envelope as pe

        if panel == "all":
            return pe.plot_envelope(self, None, title).axes[0]
        draw = {"stability": lambda a: pe.draw_stability(self, a, title),
                "margin": lambda a: pe.draw_margin(self, a),
                "tip": lambda a: pe.draw_tip(self, a)}
        if panel not in draw:
            raise FcrmInputError(f"panel: must be one of all, {', '.join(draw)} (got {panel!r})")
        return draw[panel](ax)

    def to_json_dict(self) -> dict:
        """Deprecated alias of to_dict()."""
        warnings.warn("to_json_dict() is deprecated, use to_dict()", DeprecationWarning,
                      stacklevel=2)
        return self.to_dict()

    def to_dict(self) -> dict:
        """Plain dict for JSON (non-finite values become null through fcrm.jsonable)."""
        return {
            "speed_m_s": self.speed_m_s.tolist(), "payload_kg": self.payload_kg.tolist(),
            "max_multiplier": self.max_multiplier.tolist(),
            "tip_amplitude_mm": self.tip_amplitude_mm.tolist(),
            "tip_linear_mm": self.tip_linear_mm.tolist(),
            "margin": self.margin.tolist(), "margin_cap": self.margin_cap,
            "nonlinear": self.nonlinear.tolist(),
            "natural_frequencies_hz": self.natural_frequencies_hz.tolist(),
            "forbidden_bands": [dict(b) for b in self.forbidden_bands],
            "primary_bands": [dict(b) for b in self.primary_bands],
            "drive": {"screw_lead_m": self.screw_lead_m, "pole_pairs": self.pole_pairs,
                      "harmonics": [dict(h) for h in self.harmonics]},
        }

    def to_xarray(self) -> Any:
        """xarray.Dataset over (speed_m_s, payload_kg); units in the attrs, bands in attrs
        (JSON string)."""
        import json

        import xarray as xr

        dims = ("speed_m_s", "payload_kg")
        ds = xr.Dataset(
            {"max_multiplier": (dims, self.max_multiplier), "margin": (dims, self.margin),
             "tip_amplitude_mm": (dims, self.tip_amplitude_mm),
             "tip_linear_mm": (dims, self.tip_linear_mm),
             "tip_bound_mm": (dims, self.tip_bound_mm), "nonlinear": (dims, self.nonlinear),
             "natural_frequencies_hz": (("payload_kg", "mode"), self.natural_frequencies_hz)},
            coords={"speed_m_s": self.speed_m_s, "payload_kg": self.payload_kg,
                    "mode": np.arange(1, self.natural_frequencies_hz.shape[1] + 1)})
        for k, u in (("max_multiplier", "1"), ("margin", "1"), ("tip_amplitude_mm", "mm"),
                     ("tip_linear_mm", "mm"), ("tip_bound_mm", "mm"),
                     ("natural_frequencies_hz", "Hz"), ("speed_m_s", "m/s"),
                     ("payload_kg", "kg")):
            ds[k].attrs["units"] = u
        ds.attrs.update(screw_lead_m=self.screw_lead_m, pole_pairs=self.pole_pairs,
                        margin_cap=self.margin_cap,
                        forbidden_bands=json.dumps([_jsonable(b) for b in self.forbidden_bands]))
        return ds


def _jsonable(b: dict) -> dict:
    return {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
            for k, v in b.items()}

