"""Frozen result types of the continuation: branches, special points, and their exports."""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np

SPECIAL_TYPES = ("fold", "branch_point", "period_doubling", "neimark_sacker")
# continuation parameter -> (dimension name shared by all fcrm results, unit)
PARAMETER_DIMS = {"excitation.axial_frequency": ("frequency_hz", "Hz"),
                  "excitation.lateral_frequency": ("frequency_hz", "Hz"),
                  "excitation.axial_amplitude": ("a0_m_s2", "m/s^2"),
                  "excitation.lateral_amplitude": ("lateral_m_s2", "m/s^2"),
                  "payload.mass": ("payload_kg", "kg")}


def _alias(obj) -> dict:
    warnings.warn("to_json_dict() is deprecated, use to_dict()", DeprecationWarning,
                  stacklevel=3)
    return obj.to_dict()


def _xlabel(name: str) -> str:
    return f"{name} [{PARAMETER_DIMS.get(name, (name, '-'))[1]}]"


@dataclass(frozen=True)
class SpecialPoint:
    """A located bifurcation: type (fold | branch_point | period_doubling | neimark_sacker),
    parameter value (Hz, m/s^2 or kg), tip amplitude [mm], branch index, critical multiplier."""

    type: str
    parameter: float
    tip_amplitude_mm: float
    branch: int = 0
    multiplier: complex | None = None

    def to_json_dict(self) -> dict:
        """Deprecated alias of to_dict()."""
        return _alias(self)

    def to_dict(self) -> dict:
        """JSON-ready dict (the multiplier as [real, imag])."""
        d = {"type": self.type, "parameter": self.parameter,
             "tip_amplitude_mm": self.tip_amplitude_mm, "branch": self.branch}
        if self.multiplier is not None:
            d["multiplier"] = [self.multiplier.real, self.multiplier.imag]
        return d


def _ro(a, dtype=float) -> np.ndarray:
    a = np.array(a, dtype=dtype)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class Branch:
    """One continued branch of periodic solutions.

    parameter (K,) in the unit of `parameter_name` (Hz, m/s^2, kg); tip_amplitude_mm (K,):
    half the peak-to-peak tip deflection over the response period [mm]; stable (K,) bool;
    multipliers (K, 2N) complex Floquet multipliers over the response period period_s (K,) [s];
    coefficients (K, 2H+1, N) harmonic coefficients [m kg^0.5] (HB) or (K, 2N) initial states
    (shooting); kind "trivial" | "periodic"; stop the reason the continuation ended.
    """

    parameter_name: str
    parameter: np.ndarray
    tip_amplitude_mm: np.ndarray
    stable: np.ndarray
    multipliers: np.ndarray
    period_s: np.ndarray
    coefficients: np.ndarray
    special_points: tuple[SpecialPoint, ...] = ()
    kind: str = "periodic"
    method: str = "harmonic_balance"
    stop: str = ""
    meta: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        for name, dt in (("parameter", float), ("tip_amplitude_mm", float), ("stable", bool),
                         ("multipliers", complex), ("period_s", float),
                         ("coefficients", float)):
            object.__setattr__(self, name, _ro(getattr(self, name), dt))

    def __len__(self) -> int:
        return len(self.parameter)

    def to_json_dict(self) -> dict:
        """Deprecated alias of to_dict()."""
        return _alias(self)

    def plot(self, ax: Any = None) -> Any:
        """Tip amplitude [mm] over the parameter, stable solid / unstable dashed, special
        points marked; returns the matplotlib Axes."""
        from fcrm.plots.series import draw_continuation

        return draw_continuation(self, ax, _xlabel(self.parameter_name))

    def to_dict(self) -> dict:
        """JSON-ready dict (arrays as numpy; fcrm.jsonable.to_jsonable makes them lists)."""
        return {"kind": self.kind, "method": self.method, "parameter_name": self.parameter_name,
                "parameter": self.parameter, "tip_amplitude_mm": self.tip_amplitude_mm,
                "stable": self.stable, "max_multiplier": np.abs(self.multipliers).max(axis=1)
                if len(self) else [], "stop": self.stop,
                "special_points": [s.to_dict() for s in self.special_points]}

    def to_xarray(self) -> Any:
        """xarray.Dataset over dimension `point` (multipliers split into real/imag); the
        parameter also as the coordinate of its shared name (frequency_hz, a0_m_s2, ...)."""
        import xarray as xr
        nm = self.multipliers.shape[1] if self.multipliers.ndim == 2 else 0
        dim, unit = PARAMETER_DIMS.get(self.parameter_name, ("parameter_value", "1"))
        ds = xr.Dataset(
            {"tip_amplitude_mm": ("point", self.tip_amplitude_mm),
             "stable": ("point", self.stable.astype(np.int8)),
             "period_s": ("point", self.period_s),
             "multiplier_real": (("point", "multiplier"), self.multipliers.real.reshape(-1, nm)),
             "multiplier_imag": (("point", "multiplier"), self.multipliers.imag.reshape(-1, nm))},
            coords={"parameter": ("point", self.parameter, {"units": unit}),
                    dim: ("point", self.parameter, {"units": unit})},
            attrs={"parameter_name": self.parameter_name, "kind": self.kind,
                   "method": self.method, "stop": self.stop})
        ds["tip_amplitude_mm"].attrs["units"] = "mm"
        ds["period_s"].attrs["units"] = "s"
        ds["multiplier_real"].attrs["units"] = ds["multiplier_imag"].attrs["units"] = "1"
        return ds


@dataclass(frozen=True, eq=False)
class ContinuationResult:
    """All branches of one analysis (the trivial branch first where there is one) and the
    special points on them."""

    parameter_name: str
    branches: tuple[Branch, ...]
    special_points: tuple[SpecialPoint, ...]
    meta: dict = field(default_factory=dict)

    def to_json_dict(self) -> dict:
        """Deprecated alias of to_dict()."""
        return _alias(self)

    def to_dict(self) -> dict:
        """JSON-ready dict: branches, special points, meta."""
        return {"parameter_name": self.parameter_name,
                "branches": [b.to_dict() for b in self.branches],
                "special_points": [s.to_dict() for s in self.special_points],
                "meta": self.meta}

    def plot(self, ax: Any = None) -> Any:
        """All branches (one colour each, stable solid, unstable dashed) and the special
        points; returns the matplotlib Axes."""
        from fcrm.plots.series import draw_continuation

        return draw_continuation(self, ax, _xlabel(self.parameter_name))

    def to_xarray(self) -> Any:
        """One Dataset: all branches concatenated along `point`, with a `branch` index."""
        import xarray as xr
        parts = []
        for i, b in enumerate(self.branches):
            d = b.to_xarray()
            d["branch"] = ("point", np.full(len(b), i, dtype=np.int32))
            d.attrs = {}  # per-branch attrs differ (kind, stop); variables keep their units
            parts.append(d)
        ds = xr.concat(parts, dim="point") if parts else xr.Dataset()
        ds.attrs = {"parameter_name": self.parameter_name,
                    "special_points": str([s.to_dict() for s in self.special_points])}
        return ds
