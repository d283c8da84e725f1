"""Result types of the principal parametric resonance: branches, the tongue, the responses.

`fcrm.perturbation.parametric` computes them (and re-exports them); `Branch` also holds the
branches of the primary resonance (`fcrm.perturbation.primary`). Amplitudes are tip deflections
[mm], frequencies excitation frequencies [Hz], accelerations [m/s^2].
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from fcrm.perturbation._core import ModeCoefficients
from fcrm.perturbation._export import JsonAlias, backbone_response_dict, branches_dataset, doc


def _tolist(x: np.ndarray) -> list:
    return np.asarray(x).tolist()


@dataclass(frozen=True)
@doc
class Branch(JsonAlias):
    """One steady-state branch of a frequency or excitation response.

    The responses (FrequencyResponse, ExcitationResponse, PrimaryResponse) hold them in
    their `branches`.

    Parameters
    ----------
    kind : str
        "trivial" or "nontrivial".
    name : str
        "trivial", "upper", "lower", ...
    x_name : str
        Name of the swept variable: "frequency_hz" or "a0_m_s2".
    x : numpy.ndarray
        The swept variable: excitation frequency [Hz] for a frequency response, axial
        amplitude [m/s^2] for an excitation response.
    tip_amplitude_mm : numpy.ndarray
        Tip amplitude along the branch [mm].
    stable : numpy.ndarray
        Stability of each point, bool (Jacobian eigenvalues).

    Attributes
    ----------
    frequency_hz : numpy.ndarray
        `x` of a frequency response [Hz].
    a0_m_s2 : numpy.ndarray
        `x` of an excitation response [m/s^2].

    %(ex_frc)s
    >>> upper = frc.branches[1]
    >>> print(upper.name, upper.kind, upper.x_name)
    upper nontrivial frequency_hz
    """

    kind: str
    name: str
    x_name: str
    x: np.ndarray
    tip_amplitude_mm: np.ndarray
    stable: np.ndarray

    @property
    def frequency_hz(self) -> np.ndarray:
        """Excitation frequency [Hz] (frequency responses).

        %(ex_frc)s
        >>> print(f"{frc.branches[0].frequency_hz[0]:.3f} Hz")
        7.541 Hz
        """
        if self.x_name != "frequency_hz":
            raise AttributeError("this branch is swept over a0_m_s2")
        return self.x

    @property
    def a0_m_s2(self) -> np.ndarray:
        """Axial acceleration amplitude [m/s^2] (excitation responses).

        %(ex_resp)s
        >>> print(f"{resp.branches[0].a0_m_s2[0]:.1f} m/s^2")
        0.0 m/s^2
        """
        if self.x_name != "a0_m_s2":
            raise AttributeError("this branch is swept over frequency_hz")
        return self.x

    def to_dict(self) -> dict:
        """Return the branch as a JSON-ready dict (the swept variable under its own name).

        Returns
        -------
        dict
            Keys kind, name, the swept variable, tip_amplitude_mm [mm], stable.

        %(ex_frc)s
        >>> "frequency_hz" in frc.branches[1].to_dict()
        True
        """
        return {"kind": self.kind, "name": self.name, self.x_name: _tolist(self.x),
                "tip_amplitude_mm": _tolist(self.tip_amplitude_mm),
                "stable": [bool(s) for s in self.stable]}

    def to_xarray(self) -> Any:
        """Return the branch as an xarray Dataset over ``point``.

        Returns
        -------
        xarray.Dataset
            Variables tip_amplitude_mm [mm] and stable, the swept variable as coordinate.

        %(ex_frc)s
        >>> frc.branches[1].to_xarray()["tip_amplitude_mm"].dims
        ('point',)
        """
        return branches_dataset([self], {"kind": self.kind, "name": self.name})

    def plot(self, ax: Any = None, color: str | None = None, label: str | None = None) -> Any:
        """Plot the branch, stable solid and unstable dashed, over the swept variable.

        %(plot_doc)s

        %(ex_frc)s
        >>> ax = frc.branches[1].plot()
        """
        from fcrm.plots.perturbation import draw_perturbation_branch

        return draw_perturbation_branch(self, ax, color, label)


@dataclass(frozen=True)
@doc
class TransitionCurve(JsonAlias):
    """Boundary of the instability tongue of the trivial state in the (Omega, a0) plane.

    Returned by `transition_curve`; `width_hz` gives its width at any a0.

    Parameters
    ----------
    mode : int
        Mode number p, 1-based.
    coefficients : ModeCoefficients
        The mode's averaged-equation coefficients.
    a0_m_s2 : numpy.ndarray
        Axial amplitude grid [m/s^2].
    frequency_lower_hz, frequency_upper_hz : numpy.ndarray
        Lower/upper boundary excitation frequencies [Hz] (NaN below the critical a0).
    critical : tuple of float
        (frequency_hz [Hz], a0_m_s2 [m/s^2]) of the tongue's tip.

    %(ex_tongue)s
    >>> f_tip, a0_tip = tongue.critical
    >>> print(f"tip at {f_tip:.3f} Hz, {a0_tip:.2f} m/s^2")
    tip at 8.379 Hz, 8.38 m/s^2
    """

    mode: int
    coefficients: ModeCoefficients
    a0_m_s2: np.ndarray
    frequency_lower_hz: np.ndarray
    frequency_upper_hz: np.ndarray
    critical: tuple[float, float]

    def width_hz(self, a0_m_s2: float | np.ndarray) -> float | np.ndarray:
        """Compute the tongue width in excitation frequency, 4 sqrt(p^2 - mu^2)/(2 pi).

        Parameters
        ----------
        a0_m_s2 : float or numpy.ndarray
            Axial amplitude [m/s^2].

        Returns
        -------
        float or numpy.ndarray
            Width [Hz]; 0 below the critical a0.

        %(ex_tongue)s
        >>> print(f"{tongue.width_hz(20.0):.4f} Hz")
        0.3632 Hz
        """
        c = self.coefficients
        p = np.abs(c.p_of_a0(a0_m_s2))
        w = 4.0 * np.sqrt(np.maximum(p * p - c.mu**2, 0.0)) / (2 * math.pi)
        return float(w) if np.ndim(w) == 0 else w

    def to_xarray(self):
        """Return the boundary frequencies as an xarray Dataset.

        Returns
        -------
        xarray.Dataset
            Lower and upper boundary frequencies [Hz] over the a0 grid [m/s^2].

        %(ex_tongue)s
        >>> sorted(tongue.to_xarray().sizes)
        ['a0_m_s2']
        """
        import xarray as xr

        return xr.Dataset(
            {"frequency_lower_hz": ("a0_m_s2", self.frequency_lower_hz, {"units": "Hz"}),
             "frequency_upper_hz": ("a0_m_s2", self.frequency_upper_hz, {"units": "Hz"})},
            coords={"a0_m_s2": ("a0_m_s2", self.a0_m_s2, {"units": "m/s^2"})},
            attrs={"mode": self.mode, "critical_frequency_hz": self.critical[0],
                   "critical_a0_m_s2": self.critical[1]})

    def curve_points(self) -> list[dict]:
        """Return the tongue as a closed V of points.

        The lower boundary from the largest a0 down to the tip, then the upper one.

        Returns
        -------
        list of dict
            Points {frequency_hz [Hz], a0_m_s2 [m/s^2]}.

        %(ex_tongue)s
        >>> len(tongue.curve_points()) > 2
        True
        """
        ok = np.isfinite(self.frequency_lower_hz)
        a, lo, up = self.a0_m_s2[ok], self.frequency_lower_hz[ok], self.frequency_upper_hz[ok]
        order = np.argsort(a)
        pts = [{"frequency_hz": float(lo[k]), "a0_m_s2": float(a[k])} for k in order[::-1]]
        pts += [{"frequency_hz": float(up[k]), "a0_m_s2": float(a[k])} for k in order]
        return pts

    def plot(self, ax: Any = None, color: str | None = None, label: str | None = None) -> Any:
        """Plot the tongue in the (frequency [Hz], a0 [m/s^2]) plane.

        %(plot_doc)s

        %(ex_tongue)s
        >>> ax = tongue.plot(label="mode 1")
        """
        from fcrm.plots.perturbation import draw_transition_curve

        return draw_transition_curve(self, ax, color, label)

    def to_dict(self) -> dict:
        """Return the tongue as a JSON-ready dict.

        Returns
        -------
        dict
            Closed curve, boundaries [Hz] over a0 [m/s^2], coefficients.

        %(ex_tongue)s
        >>> isinstance(tongue.to_dict(), dict)
        True
        """
        return {"mode": self.mode, "frequency_hz_p": self.coefficients.frequency_hz,
                "critical": {"frequency_hz": self.critical[0], "a0_m_s2": self.critical[1]},
                "curve": self.curve_points(),
                "a0_m_s2": _tolist(self.a0_m_s2),
                "frequency_lower_hz": _tolist(self.frequency_lower_hz),
                "frequency_upper_hz": _tolist(self.frequency_upper_hz),
                "coefficients": self.coefficients.to_dict()}


@dataclass(frozen=True)
@doc
class FrequencyResponse(JsonAlias):
    """Parametric frequency response of `mode` at axial amplitude a0_m_s2 [m/s^2].

    branches: trivial + nontrivial ("upper", "lower"), each over excitation frequency [Hz] with
    the exact bifurcation points inserted; backbone: excitation frequency [Hz] 2 f_NL(w_tip) vs
    tip amplitude [mm]; saddle_nodes: folds in frequency (none exist at first order for the
    parametric resonance: both nontrivial branches are monotone in Omega); bifurcations:
    (frequency_hz, "subcritical" | "supercritical") pitchforks of the trivial state; jumps:
    dicts {frequency_hz, from_mm, to_mm, sweep} where a slow sweep leaves the trivial state.

    Parameters
    ----------
    mode : int
        Mode number p, 1-based.
    a0_m_s2 : float
        Axial amplitude [m/s^2].
    critical_a0_m_s2 : float
        The mode's threshold a0_c [m/s^2].
    coefficients : ModeCoefficients
        The mode's averaged-equation coefficients.
    branches : tuple of Branch
        Trivial and nontrivial branches over excitation frequency [Hz].
    backbone_frequency_hz, backbone_tip_amplitude_mm : numpy.ndarray
        The backbone: excitation frequency [Hz] vs tip amplitude [mm].
    saddle_nodes : tuple
        Folds in frequency (frequency_hz, tip_amplitude_mm).
    bifurcations : tuple
        (frequency_hz, character) pitchforks of the trivial state.
    jumps : tuple of dict
        Where a slow sweep leaves the trivial state.

    %(ex_frc)s
    >>> [f"{f:.3f} Hz {kind}" for f, kind in frc.bifurcations]
    ['8.294 Hz supercritical', '8.465 Hz subcritical']
    """

    mode: int
    a0_m_s2: float
    critical_a0_m_s2: float
    coefficients: ModeCoefficients
    branches: tuple[Branch, ...]
    backbone_frequency_hz: np.ndarray
    backbone_tip_amplitude_mm: np.ndarray
    saddle_nodes: tuple[tuple[float, float], ...]
    bifurcations: tuple[tuple[float, str], ...]
    jumps: tuple[dict, ...]

    @property
    def above_threshold(self) -> bool:
        return self.a0_m_s2 > self.critical_a0_m_s2

    def to_xarray(self) -> Any:
        """Return the branches and the backbone as an xarray Dataset.

        Returns
        -------
        xarray.Dataset
            Branches along ``point`` (coordinate frequency_hz [Hz]) and the backbone.

        %(ex_frc)s
        >>> frc.to_xarray()["backbone_frequency_hz"].attrs["units"]
        'Hz'
        """
        return branches_dataset(
            self.branches, {"mode": self.mode, "a0_m_s2": self.a0_m_s2,
                            "critical_a0_m_s2": self.critical_a0_m_s2},
            (self.backbone_frequency_hz, self.backbone_tip_amplitude_mm))

    def plot(self, ax: Any = None, color: str | None = None, label: str | None = None,
             ymax_mm: float | None = None) -> Any:
        """Plot the branches (stable solid, unstable dashed), the backbone and the jumps.

        %(plot_doc_ymax)s

        %(ex_frc)s
        >>> ax = frc.plot(ymax_mm=300.0)
        """
        from fcrm.plots.perturbation import draw_frequency_response

        return draw_frequency_response(self, ax, color, label, ymax_mm)

    def to_dict(self) -> dict:
        """Return the response as a JSON-ready dict.

        Returns
        -------
        dict
            Branches, backbone, bifurcations, jumps (SI; tip amplitudes in mm).

        %(ex_frc)s
        >>> isinstance(frc.to_dict(), dict)
        True
        """
        return {"mode": self.mode, "a0_m_s2": self.a0_m_s2,
                "critical_a0_m_s2": self.critical_a0_m_s2,
                "above_threshold": self.above_threshold, **backbone_response_dict(self),
                "bifurcations": [{"frequency_hz": f, "tip_amplitude_mm": 0.0, "character": k}
                                 for f, k in self.bifurcations],
                "jumps": list(self.jumps)}


@dataclass(frozen=True)
@doc
class ExcitationResponse(JsonAlias):
    """Parametric response of `mode` against axial amplitude a0 [m/s^2] at a fixed frequency.

    The excitation frequency is frequency_hz [Hz]. saddle_node: (a0_m_s2, tip_amplitude_mm)
    of the fold where the upper and lower branches meet (at a0 = critical a0, lam r^2 = nu),
    or None; bifurcation_a0_m_s2: where the trivial state loses stability; character:
    "subcritical" (nu lam > 0, hysteresis) or "supercritical".

    Parameters
    ----------
    mode : int
        Mode number p, 1-based.
    frequency_hz : float
        Excitation frequency [Hz].
    coefficients : ModeCoefficients
        The mode's averaged-equation coefficients.
    branches : tuple of Branch
        Trivial and nontrivial branches over a0 [m/s^2].
    saddle_node : tuple of float or None
        (a0_m_s2, tip_amplitude_mm) of the fold.
    bifurcation_a0_m_s2 : float
        The a0 [m/s^2] where the trivial state loses stability.
    character : str
        "subcritical" or "supercritical".

    %(ex_resp)s
    >>> print(f"{resp.character} at {resp.bifurcation_a0_m_s2:.2f} m/s^2")
    supercritical at 19.80 m/s^2
    """

    mode: int
    frequency_hz: float
    coefficients: ModeCoefficients
    branches: tuple[Branch, ...]
    saddle_node: tuple[float, float] | None
    bifurcation_a0_m_s2: float
    character: str

    def to_xarray(self) -> Any:
        """Return the branches as an xarray Dataset.

        Returns
        -------
        xarray.Dataset
            Branches along ``point`` (coordinate a0_m_s2 [m/s^2]).

        %(ex_resp)s
        >>> ds = resp.to_xarray()
        """
        return branches_dataset(
            self.branches, {"mode": self.mode, "frequency_hz": self.frequency_hz,
                            "bifurcation_a0_m_s2": self.bifurcation_a0_m_s2,
                            "character": self.character})

    def plot(self, ax: Any = None, color: str | None = None, label: str | None = None) -> Any:
        """Plot the tip amplitude [mm] vs a0 [m/s^2] (stable solid, unstable dashed).

        %(plot_doc)s

        %(ex_resp)s
        >>> ax = resp.plot()
        """
        from fcrm.plots.perturbation import draw_excitation_response

        return draw_excitation_response(self, ax, color, label)

    def to_dict(self) -> dict:
        """Return the response as a JSON-ready dict.

        Returns
        -------
        dict
            Branches, saddle node, bifurcation (SI; tip amplitudes in mm).

        %(ex_resp)s
        >>> isinstance(resp.to_dict(), dict)
        True
        """
        sn = None if self.saddle_node is None else {
            "a0_m_s2": self.saddle_node[0], "tip_amplitude_mm": self.saddle_node[1]}
        return {"mode": self.mode, "frequency_hz": self.frequency_hz,
                "branches": [b.to_dict() for b in self.branches], "saddle_node": sn,
                "bifurcation_a0_m_s2": self.bifurcation_a0_m_s2, "character": self.character}

