"""Exports shared by the multiple-scales result types: branches as one xarray Dataset, the
deprecated JSON alias, the docstring fragments (`doc`) their Examples and parameters share."""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from typing import Any

import numpy as np

from fcrm._docfill import docfill

_ROM = ('>>> import fcrm\n>>> from fcrm import perturbation\n'
        '>>> rom = fcrm.build_rom(fcrm.load_config(overrides={"payload.mass": 0.05}), modes=1)')
_PLOT = ("Parameters\n----------\nax : matplotlib.axes.Axes, optional\n"
         "    Axes to draw on; a new figure when None.\ncolor : str, optional\n    Line colour.\n"
         "label : str, optional\n    Legend label.{}\n\nReturns\n-------\nmatplotlib.axes.Axes\n"
         "    The Axes drawn on.")
# one wording for what many docstrings of the package repeat (setup of the Examples, ...)
_SETUPS = {
    "c": _ROM + "\n>>> c = perturbation.mode_coefficients(rom, 1)",
    "frc": _ROM + "\n>>> frc = perturbation.frequency_response(rom, 1, a0_m_s2=12.0)",
    "resp": _ROM + "\n>>> resp = perturbation.excitation_response(rom, 1, frequency_hz=8.2)",
    "primary": _ROM + "\n>>> resp = perturbation.primary_resonance(rom, 1, 0.5)",
    "tongue": _ROM + "\n>>> tongue = perturbation.transition_curve(rom, 1)",
    "rom": _ROM,
}
doc = docfill(
    **_SETUPS, **{f"ex_{k}": "Examples\n--------\n" + v for k, v in _SETUPS.items()},
    # a plot method's Parameters and Returns
    plot_doc=_PLOT.format(""),
    plot_doc_ymax=_PLOT.format("\nymax_mm : float, optional\n"
                               "    Upper limit of the tip-amplitude axis [mm]."),
    returns_axes="Returns\n-------\nmatplotlib.axes.Axes\n    The Axes drawn on.",
    averaged_params=("Parameters\n----------\nc : ModeCoefficients\n"
                     "    The mode (`mode_coefficients`).\n"
                     "uv : numpy.ndarray\n    (..., 2) slow amplitudes (u, v) [m kg^0.5].\n"
                     "frequency_hz : float or numpy.ndarray\n    Excitation frequency f [Hz].\n"
                     "a0_m_s2 : float or numpy.ndarray\n"
                     "    Axial base acceleration amplitude [m/s^2]."),
    cuv="c : ModeCoefficients\n    The mode (`mode_coefficients`).\n"
        "uv : numpy.ndarray\n    (..., 2) slow amplitudes (u, v) [m kg^0.5].",
    mode_c="c : ModeCoefficients\n    The mode (`mode_coefficients`).",
    f_a0="frequency_hz : float or numpy.ndarray\n    Excitation frequency f [Hz].\n"
         "a0_m_s2 : float or numpy.ndarray\n    Axial base acceleration amplitude [m/s^2].",
    f="frequency_hz : float or numpy.ndarray\n    Excitation frequency f [Hz].",
    rom_mode="rom : ReducedOrderModel\n    The N-mode model (`fcrm.rom.build_rom`).\n"
             "mode : int\n    Mode number p, 1-based.",
)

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


def backbone_response_dict(res: Any) -> dict:
    """The to_dict() entries a frequency response with a backbone shares (parametric and
    primary): character, kappa, branches, backbone (frequency [Hz], tip amplitude [mm]) and
    saddle nodes."""
    return {"character": res.coefficients.character, "kappa": res.coefficients.kappa,
            "branches": [b.to_dict() for b in res.branches],
            "backbone": {"frequency_hz": np.asarray(res.backbone_frequency_hz).tolist(),
                         "tip_amplitude_mm": np.asarray(res.backbone_tip_amplitude_mm).tolist()},
            "saddle_nodes": [{"frequency_hz": f, "tip_amplitude_mm": a}
                             for f, a in res.saddle_nodes]}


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
