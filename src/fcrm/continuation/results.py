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
    """A located bifurcation on a branch.

    Parameters
    ----------
    type : str
        ``"fold"``, ``"branch_point"``, ``"period_doubling"`` or ``"neimark_sacker"``.
    parameter : float
        Parameter value (Hz, m/s^2 or kg, as the continuation parameter).
    tip_amplitude_mm : float
        Tip amplitude [mm] there.
    branch : int
        Index of the branch.
    multiplier : complex, optional
        The critical Floquet multiplier.

    Examples
    --------
    >>> import fcrm
    >>> from fcrm.continuation import HarmonicBalance, continuation_diagram
    >>> rom = fcrm.build_rom(fcrm.load_config(overrides={"payload.mass": 0.05}), modes=2)
    >>> res = continuation_diagram(rom, HarmonicBalance(harmonics=3),
    ...                            "excitation.axial_frequency", (8.2, 8.6),
    ...                            amplitude_m_s2=12.6, n_scan=41, max_tip_mm=20.0)
    >>> p = res.special_points[0]
    >>> print(p.type, f"{p.parameter:.3f} Hz, {p.tip_amplitude_mm:.1f} mm")
    branch_point 8.284 Hz, 0.0 mm
    """

    type: str
    parameter: float
    tip_amplitude_mm: float
    branch: int = 0
    multiplier: complex | None = None

    def to_json_dict(self) -> dict:
        """Deprecated alias of to_dict().

        Returns
        -------
        dict
            As `to_dict`.
        """
        return _alias(self)

    def to_dict(self) -> dict:
        """JSON-ready dict (the multiplier as [real, imag]).

        Returns
        -------
        dict
            type, parameter, tip_amplitude_mm [mm], branch (and multiplier).
        """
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

    Parameters
    ----------
    parameter_name : str
        The continuation parameter (a config key).
    parameter : numpy.ndarray
        (K,) in the unit of `parameter_name` (Hz, m/s^2, kg).
    tip_amplitude_mm : numpy.ndarray
        (K,): half the peak-to-peak tip deflection over the response period [mm].
    stable : numpy.ndarray of bool
        (K,): Floquet stability.
    multipliers : numpy.ndarray of complex
        (K, 2N) Floquet multipliers over the response period.
    period_s : numpy.ndarray
        (K,) response period [s].
    coefficients : numpy.ndarray
        (K, 2H+1, N) harmonic coefficients [m kg^0.5] (HB) or (K, 2N) initial states
        (shooting).
    special_points : tuple of SpecialPoint
        Bifurcations located on the branch.
    kind : str
        ``"trivial"`` or ``"periodic"``.
    method : str
        ``"harmonic_balance"`` or ``"shooting"``.
    stop : str
        The reason the continuation ended.
    meta : dict
        Settings of the run.

    Examples
    --------
    >>> import fcrm
    >>> from fcrm.continuation import HarmonicBalance, continue_branch
    >>> rom = fcrm.build_rom(fcrm.load_config(overrides={"payload.mass": 0.05}), modes=2)
    >>> br = continue_branch(rom, HarmonicBalance(harmonics=3), "excitation.axial_frequency",
    ...                      (8.2, 8.6), amplitude_m_s2=12.6, n_scan=41, max_tip_mm=20.0)
    >>> print(br.kind, bool(br.stable[0]))
    periodic True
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
        """Deprecated alias of to_dict().

        Returns
        -------
        dict
            As `to_dict`.
        """
        return _alias(self)

    def plot(self, ax: Any = None) -> Any:
        """Plot tip amplitude [mm] over the parameter, stable solid / unstable dashed.

        Special points are marked.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw on (default: a new figure).

        Returns
        -------
        matplotlib.axes.Axes
            The Axes drawn on.
        """
        from fcrm.plots.series import draw_continuation

        return draw_continuation(self, ax, _xlabel(self.parameter_name))

    def to_dict(self) -> dict:
        """JSON-ready dict (arrays as numpy; fcrm.jsonable.to_jsonable makes them lists).

        Returns
        -------
        dict
            The branch's fields; tip amplitude in [mm], period in [s].
        """
        return {"kind": self.kind, "method": self.method, "parameter_name": self.parameter_name,
                "parameter": self.parameter, "tip_amplitude_mm": self.tip_amplitude_mm,
                "stable": self.stable, "max_multiplier": np.abs(self.multipliers).max(axis=1)
                if len(self) else [], "stop": self.stop,
                "special_points": [s.to_dict() for s in self.special_points]}

    def to_xarray(self) -> Any:
        """Return the branch as an xarray.Dataset over dimension `point`.

        Multipliers are split into real/imag; the parameter is also the coordinate of its
        shared name (frequency_hz, a0_m_s2, ...).

        Returns
        -------
        xarray.Dataset
            Units in the attrs.
        """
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
    """All branches of one analysis and the special points on them.

    Parameters
    ----------
    parameter_name : str
        The continuation parameter (a config key).
    branches : tuple of Branch
        The branches, the trivial one first where there is one.
    special_points : tuple of SpecialPoint
        Bifurcations located on them.
    meta : dict
        Method, excitation and settings of the run.

    Examples
    --------
    >>> import fcrm
    >>> from fcrm.continuation import HarmonicBalance, continuation_diagram
    >>> rom = fcrm.build_rom(fcrm.load_config(overrides={"payload.mass": 0.05}), modes=2)
    >>> res = continuation_diagram(rom, HarmonicBalance(harmonics=3),
    ...                            "excitation.axial_frequency", (8.2, 8.6),
    ...                            amplitude_m_s2=12.6, n_scan=41, max_tip_mm=20.0)
    >>> len(res.branches), res.parameter_name
    (3, 'excitation.axial_frequency')
    """

    parameter_name: str
    branches: tuple[Branch, ...]
    special_points: tuple[SpecialPoint, ...]
    meta: dict = field(default_factory=dict)

    def to_json_dict(self) -> dict:
        """Deprecated alias of to_dict().

        Returns
        -------
        dict
            As `to_dict`.
        """
        return _alias(self)

    def to_dict(self) -> dict:
        """JSON-ready dict: branches, special points, meta.

        Returns
        -------
        dict
            Keys parameter_name, branches, special_points, meta.
        """
        return {"parameter_name": self.parameter_name,
                "branches": [b.to_dict() for b in self.branches],
                "special_points": [s.to_dict() for s in self.special_points],
                "meta": self.meta}

    def plot(self, ax: Any = None) -> Any:
        """Plot all branches (one colour each, stable solid, unstable dashed), special points.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw on (default: a new figure).

        Returns
        -------
        matplotlib.axes.Axes
            The Axes drawn on.
        """
        from fcrm.plots.series import draw_continuation

        return draw_continuation(self, ax, _xlabel(self.parameter_name))

    def to_xarray(self) -> Any:
        """Return one Dataset: all branches concatenated along `point`, with a `branch` index.

        Returns
        -------
        xarray.Dataset
            Units in the attrs.
        """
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
