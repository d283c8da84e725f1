"""Exports shared by the multiple-scales result types: branches as one xarray Dataset, the
deprecated JSON alias."""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from typing import Any

import numpy as np

UNITS = {"frequency_hz": "Hz", "a0_m_s2": "m/s^2", "tip_amplitude_mm": "mm"}


def deprecated_json(obj: Any) -> dict:
    """obj.to_dict(), with a DeprecationWarning for the old name to_json_dict()."""
    warnings.warn("to_json_dict() is deprecated, use to_dict()", DeprecationWarning,
                  stacklevel=3)
    return obj.to_dict()


class JsonAlias:
    """Mixin: the deprecated to_json_dict() name of to_dict() (scripts still call it)."""

    def to_json_dict(self) -> dict:
        """Deprecated alias of to_dict()."""
        return deprecated_json(self)


def branches_dataset(branches: Sequence[Any], attrs: dict, backbone: tuple | None = None
                     ) -> Any:
    """xarray.Dataset of branches concatenated along ``point``: coordinate named after the
    swept variable (frequency_hz [Hz] or a0_m_s2 [m/s^2]), tip_amplitude_mm [mm], stable,
    branch (index into attrs["branch_names"]); the backbone on ``backbone_point``."""
    import xarray as xr

    x_name = branches[0].x_name if branches else "frequency_hz"
    def cat(f, dt=float):
        return (np.concatenate([np.asarray(getattr(b, f), dt) for b in branches])
               if branches else np.zeros(0, dt))
    idx = (np.concatenate([np.full(len(b.x), i, np.int32) for i, b in enumerate(branches)])
           if branches else np.zeros(0, np.int32))
    data = {"tip_amplitude_mm": ("point", cat("tip_amplitude_mm"), {"units": "mm"}),
            "stable": ("point", cat("stable", bool)),
            "branch": ("point", idx)}
    coords = {x_name: ("point", cat("x"), {"units": UNITS[x_name]})}
    if backbone is not None:
        data["backbone_tip_amplitude_mm"] = ("backbone_point", np.asarray(backbone[1], float),
                                             {"units": "mm"})
        coords["backbone_frequency_hz"] = ("backbone_point", np.asarray(backbone[0], float),
                                           {"units": "Hz"})
    a = dict(attrs)
    a["branch_names"] = [b.name for b in branches]
    a["branch_kinds"] = [b.kind for b in branches]
    return xr.Dataset(data, coords=coords, attrs=a)
