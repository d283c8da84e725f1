"""Frozen result types of the continuation: branches, special points, and their exports."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from fcrm._docfill import docfill
from fcrm.jsonable import JsonAlias

# Examples setups; the members' build a small result by hand (a continuation run is costly)
doc = docfill(
    # the 50 g arm's 2 f1 tongue edge by harmonic balance (the classes' own Examples)
    diagram=(
        '>>> import fcrm\n'
        '>>> from fcrm.continuation import HarmonicBalance, continuation_diagram\n'
        '>>> rom = fcrm.build_rom(fcrm.load_config(overrides={"payload.mass": 0.05}), modes=2)\n'
        '>>> res = continuation_diagram(rom, HarmonicBalance(harmonics=3),\n'
        '...                            "excitation.axial_frequency", (8.2, 8.6),\n'
        '...                            amplitude_m_s2=12.6, n_scan=41, max_tip_mm=20.0)'),
    continued=(
        '>>> import fcrm\n'
        '>>> from fcrm.continuation import HarmonicBalance, continue_branch\n'
        '>>> rom = fcrm.build_rom(fcrm.load_config(overrides={"payload.mass": 0.05}), modes=2)\n'
        '>>> br = continue_branch(rom, HarmonicBalance(harmonics=3),\n'
        '...                      "excitation.axial_frequency", (8.2, 8.6), amplitude_m_s2=12.6,\n'
        '...                      n_scan=41, max_tip_mm=20.0)'),
    branch=(
        '>>> import numpy as np\n'
        '>>> from fcrm.continuation import Branch\n'
        '>>> br = Branch("excitation.axial_frequency", parameter=[8.2, 8.3, 8.4],\n'
        '...             tip_amplitude_mm=[0.0, 0.0, 0.0], stable=[True, False, True],\n'
        '...             multipliers=[[0.95, 0.9], [1.1, 0.8], [0.96, 0.9]],\n'
        '...             period_s=[0.24, 0.24, 0.24], coefficients=np.zeros((3, 2)),\n'
        '...             kind="trivial")'),
    parameter_name=("Parameters\n----------\nparameter_name : str\n"
                    "    The continuation parameter (a config key)."),
    result=(
        '>>> from fcrm.continuation import ContinuationResult, SpecialPoint\n'
        '>>> bp = SpecialPoint("branch_point", 8.25, 0.0, multiplier=1.0 + 0.0j)\n'
        '>>> res = ContinuationResult("excitation.axial_frequency", (br,), (bp,))'),
)

SPECIAL_TYPES = ("fold", "branch_point", "period_doubling", "neimark_sacker")
# continuation parameter -> (dimension name shared by all fcrm results, unit)
PARAMETER_DIMS = {"excitation.axial_frequency": ("frequency_hz", "Hz"),
                  "excitation.lateral_frequency": ("frequency_hz", "Hz"),
                  "excitation.axial_amplitude": ("a0_m_s2", "m/s^2"),
                  "excitation.lateral_amplitude": ("lateral_m_s2", "m/s^2"),
                  "payload.mass": ("payload_kg", "kg")}


def _plot(result, ax):
    """A Branch or ContinuationResult drawn over its parameter, labelled with its unit."""
    from fcrm.plots.series import draw_continuation

    name = result.parameter_name
    return draw_continuation(result, ax, f"{name} [{PARAMETER_DIMS.get(name, (name, '-'))[1]}]")


@dataclass(frozen=True)
@doc
class SpecialPoint(JsonAlias):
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
    %(diagram)s
    >>> p = res.special_points[0]
    >>> print(p.type, f"{p.parameter:.3f} Hz, {p.tip_amplitude_mm:.1f} mm")
    branch_point 8.284 Hz, 0.0 mm
    """

    type: str
    parameter: float
    tip_amplitude_mm: float
    branch: int = 0
    multiplier: complex | None = None

    def to_dict(self) -> dict:
        """JSON-ready dict (the multiplier as [real, imag]).

        Returns
        -------
        dict
            Keys type, parameter, tip_amplitude_mm [mm], branch (and multiplier).

        Examples
        --------
        >>> from fcrm.continuation import SpecialPoint
        >>> bp = SpecialPoint("branch_point", 8.284, 0.0, multiplier=1.0 + 0.0j)
        >>> bp.to_dict()  # doctest: +NORMALIZE_WHITESPACE
        {'type': 'branch_point', 'parameter': 8.284, 'tip_amplitude_mm': 0.0, 'branch': 0,
         'multiplier': [1.0, 0.0]}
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


@doc.result
class Branch(JsonAlias):
    """One continued branch of periodic solutions.

    %(parameter_name)s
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
    %(continued)s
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

    def plot(self, ax: Any = None) -> Any:
        """Plot tip amplitude [mm] over the parameter, stable solid / unstable dashed.

        Special points are marked.

        %(plot_ax)s

        Examples
        --------
        %(branch)s
        >>> br.plot().get_xlabel()
        'excitation.axial_frequency [Hz]'
        """
        return _plot(self, ax)

    def to_dict(self) -> dict:
        """JSON-ready dict (arrays as numpy; fcrm.jsonable.to_jsonable makes them lists).

        Returns
        -------
        dict
            The branch's fields; tip amplitude in [mm], period in [s].

        Examples
        --------
        max_multiplier is the largest multiplier modulus per point:

        %(branch)s
        >>> br.to_dict()["max_multiplier"].tolist()
        [0.95, 1.1, 0.96]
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
            Variables tip_amplitude_mm [mm], stable (0/1), period_s [s] and multiplier_real /
            multiplier_imag [-] over ``point`` (and ``multiplier``); units in the attrs.

        Examples
        --------
        %(branch)s
        >>> ds = br.to_xarray()
        >>> ds.frequency_hz.values.tolist(), ds.frequency_hz.attrs["units"], ds.sizes["multiplier"]
        ([8.2, 8.3, 8.4], 'Hz', 2)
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


@doc.result
class ContinuationResult(JsonAlias):
    """All branches of one analysis and the special points on them.

    %(parameter_name)s
    branches : tuple of Branch
        The branches, the trivial one first where there is one.
    special_points : tuple of SpecialPoint
        Bifurcations located on them.
    meta : dict
        Method, excitation and settings of the run.

    Examples
    --------
    %(diagram)s
    >>> len(res.branches), res.parameter_name
    (3, 'excitation.axial_frequency')
    """

    parameter_name: str
    branches: tuple[Branch, ...]
    special_points: tuple[SpecialPoint, ...]
    meta: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        """JSON-ready dict: branches, special points, meta.

        Returns
        -------
        dict
            Keys parameter_name, branches, special_points, meta.

        Examples
        --------
        %(branch, result)s
        >>> d = res.to_dict()
        >>> len(d["branches"]), d["special_points"][0]["type"]
        (1, 'branch_point')
        """
        return {"parameter_name": self.parameter_name,
                "branches": [b.to_dict() for b in self.branches],
                "special_points": [s.to_dict() for s in self.special_points],
                "meta": self.meta}

    def plot(self, ax: Any = None) -> Any:
        """Plot all branches (one colour each, stable solid, unstable dashed), special points.

        %(plot_ax)s

        Examples
        --------
        %(branch, result)s
        >>> ax = res.plot()
        >>> ax.get_ylabel()
        'tip amplitude (half peak-to-peak) [mm]'
        """
        return _plot(self, ax)

    def to_xarray(self) -> Any:
        """Return one Dataset: all branches concatenated along `point`, with a `branch` index.

        Returns
        -------
        xarray.Dataset
            The variables of `Branch.to_xarray` and ``branch`` (index into `branches`) along
            ``point``; units in the attrs, special points in the attrs as text.

        Examples
        --------
        %(branch, result)s
        >>> ds = res.to_xarray()
        >>> ds.sizes["point"], ds.branch.values.tolist()
        (3, [0, 0, 0])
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
