"""The operating-envelope result type: grids over (speed, payload), bands, exports."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from fcrm.errors import FcrmInputError
from fcrm.jsonable import JsonAlias

UNSTABLE = 1.0 + 1e-9  # as fcrm.floquet charts: round-off of neutral multipliers is not growth


@dataclass(frozen=True, eq=False)
class Envelope(JsonAlias):
    """Operating envelope on the grid speed_m_s (NV,) [m/s] x payload_kg (NM,) [kg].

    Parameters
    ----------
    speed_m_s : numpy.ndarray
        Traverse speeds (NV,) [m/s].
    payload_kg : numpy.ndarray
        Payload masses (NM,) [kg].
    max_multiplier : numpy.ndarray
        Largest Floquet multiplier (NV, NM) [-] under the axial ripple.
    margin : numpy.ndarray
        Ripple margin (NV, NM) [-], inf above margin_cap.
    tip_amplitude_mm : numpy.ndarray
        Tip amplitude (NV, NM) [mm], NaN where unstable (``bounded`` False: no bounded
        forced response).
    tip_linear_mm : numpy.ndarray
        Linear forced response (half peak-to-peak) (NV, NM) [mm], everywhere.
    tip_bound_mm : numpy.ndarray
        Sum of the harmonic amplitudes (NV, NM) [mm] (upper bound of the linear one).
    nonlinear : numpy.ndarray of bool
        (NV, NM): the near-resonance nonlinear correction was used.
    natural_frequencies_hz : numpy.ndarray
        Natural frequencies (NM, N) [Hz] per payload.
    forbidden_bands : tuple of dict
        Forbidden speed bands: payload_kg, speed_min_m_s, speed_max_m_s, mode, harmonic,
        kind, order, label, ...
    screw_lead_m : float
        Screw lead [m/rev].
    pole_pairs : int
        Motor pole pairs.
    harmonics : tuple of dict
        The drive harmonics as configured, with their multiple and common denominator.
    margin_cap : float
        Margins above this factor [-] are inf.
    primary_bands : tuple of dict
        Sag-driven primary resonances (gravity only).

    Examples
    --------
    >>> import fcrm
    >>> from fcrm.envelope import operating_envelope
    >>> env = operating_envelope(fcrm.load_config(), [0.1, 0.15], [0.05])
    >>> env.max_multiplier.shape
    (2, 1)
    """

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
        """Where the straight arm is stable, so that the forced response is bounded.

        Returns
        -------
        numpy.ndarray of bool
            (NV, NM): the largest Floquet multiplier is at most 1.

        Examples
        --------
        Away from the tongues the default drive's small ripple leaves the damped arm's
        multiplier over one screw revolution, exp(-zeta omega1 lead / v): 0.9691 at
        0.0838 m/s and 0.9826 at 0.15 m/s (0.05 kg: omega1 = 26.325 rad/s, zeta = 0.01).

        >>> import fcrm
        >>> from fcrm.envelope import operating_envelope
        >>> slow = operating_envelope(fcrm.load_config(), [0.0838, 0.15], [0.05], modes=1)
        >>> slow.bounded.ravel().tolist(), slow.max_multiplier.ravel().round(4).tolist()
        ([True, True], [0.9691, 0.9826])
        """
        return ~(self.max_multiplier > UNSTABLE)

    def plot(self, ax: Any = None, panel: str = "stability", title: str | None = None) -> Any:
        """Map over (speed [m/s], payload [kg]) of one panel or of all three.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw on (default: a new figure).
        panel : str
            ``"stability"`` (largest multiplier, forbidden bands), ``"margin"``, ``"tip"``
            [mm], or ``"all"`` (the three side by side on a new figure, ax ignored).
        title : str, optional
            Title of the stability panel.

        Returns
        -------
        matplotlib.axes.Axes
            The Axes drawn on (the first one for ``"all"``).

        Examples
        --------
        >>> import fcrm
        >>> from fcrm.envelope import operating_envelope
        >>> env = operating_envelope(fcrm.load_config(), [0.1, 0.2], [0.0, 0.05], modes=1)
        >>> env.plot(panel="margin").get_xlabel()
        'traverse speed v [m/s]'
        """
        from fcrm.plots import envelope as pe

        if panel == "all":
            return pe.plot_envelope(self, None, title).axes[0]
        draw = {"stability": lambda a: pe.draw_stability(self, a, title),
                "margin": lambda a: pe.draw_margin(self, a),
                "tip": lambda a: pe.draw_tip(self, a)}
        if panel not in draw:
            raise FcrmInputError(f"panel: must be one of all, {', '.join(draw)} (got {panel!r})")
        return draw[panel](ax)

    def to_dict(self) -> dict:
        """Plain dict for JSON (non-finite values become null through fcrm.jsonable).

        Returns
        -------
        dict
            The grids as nested lists, the bands and the drive; keys carry the SI units.

        Examples
        --------
        >>> import fcrm
        >>> from fcrm.envelope import operating_envelope
        >>> drive = operating_envelope(fcrm.load_config(), [0.3], [0.1], modes=1).to_dict()["drive"]
        >>> drive["screw_lead_m"], drive["pole_pairs"], len(drive["harmonics"])
        (0.01, 4, 3)
        """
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
        """Return the envelope as an xarray.Dataset over (speed_m_s, payload_kg).

        Returns
        -------
        xarray.Dataset
            Units in each variable's attrs; the forbidden bands in ``attrs`` (JSON string).

        Examples
        --------
        >>> import fcrm
        >>> from fcrm.envelope import operating_envelope
        >>> ds = operating_envelope(fcrm.load_config(), [0.1, 0.3], [0.05], modes=1).to_xarray()
        >>> ds.max_multiplier.dims, ds.speed_m_s.attrs["units"], ds.payload_kg.attrs["units"]
        (('speed_m_s', 'payload_kg'), 'm/s', 'kg')
        """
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

