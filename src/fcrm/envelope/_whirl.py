"""Whirling over the operating envelope: at every (speed, payload) where an axial ripple
harmonic drives a bending plane into its principal parametric resonance (its planar response
exists), is that planar response unstable to out-of-plane motion?

Per payload and mode k the modulation equations of the k-th modes' principal resonance in
both planes (`fcrm.whirl.one_to_one`, first-order multiple scales) are taken at each axial
harmonic (f, a) of the drive alone (the other harmonics are not resonant with the same mode:
they enter at the next order). Where a plane's planar fixed point exists with a tip amplitude
within `TIP_RANGE` L (the cubic model's range), the largest real part lambda [1/s] of its
eigenvalues in the other plane's directions is the whirl exponent (the neutral 0 of the
rotated orbit removed for an isotropic arm); lambda > 0: that planar response whirls. Its
multiplier over one response period 2/f is exp(2 lambda / f).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from fcrm._docfill import docfill
from fcrm.config import Config
from fcrm.envelope._spectrum import drive_spectrum
from fcrm.errors import FcrmInputError

TIP_RANGE = 0.4  # tip amplitude / L up to which the cubic model holds (docs/spatial.md: 3 %)
METHOD = ("multiple scales of the principal parametric resonance of each mode in both planes, "
          "one axial harmonic at a time (fcrm.whirl.one_to_one)")

# the setup the Examples of WhirlVerdict's members share: a verdict built by hand
_doc = docfill(verdict="""\
Three speeds [m/s], one payload [kg]: the in-plane response whirls at 0.2 and 0.3 m/s.

>>> import numpy as np
>>> from fcrm.envelope import WhirlVerdict
>>> e = np.array([[[-0.5], [0.3], [0.2]], [[np.nan], [np.nan], [-1.0]]])  # [1/s]
>>> v = WhirlVerdict(True, None, e, points=({"whirls": True},),
...                  speeds=np.array([0.1, 0.2, 0.3]), payloads=np.array([0.05]))""")


@_doc
@dataclass(frozen=True, eq=False)
class WhirlVerdict:
    """Whether the arm whirls anywhere in the envelope's range (SI).

    Parameters
    ----------
    assessed : bool
        False where the arm's out-of-plane motion is outside the model (``reason``).
    reason : str or None
        Why whirling was not assessed.
    exponent_by_plane : numpy.ndarray
        (2, NV, NM) largest whirl exponent [1/s] of the plane's planar responses at each point
        (NaN: no planar response there).
    points : tuple of dict
        Every planar response found: payload_kg, speed_m_s, plane, mode, harmonic (1-based
        index into drive.harmonics), frequency_hz, a0_m_s2, planar_tip_amplitude_mm,
        whirl_exponent_1_s, multiplier, whirls.
    beyond_range : int
        Planar responses discarded because their tip amplitude exceeds `TIP_RANGE` L.
    speeds, payloads : numpy.ndarray
        The grid [m/s], [kg].

    Examples
    --------
    A square tube driven at twice its first frequency: planar responses in both planes,
    none whirls (isotropic: the exponent is -2 zeta omega1).

    >>> import fcrm
    >>> from fcrm.envelope import operating_envelope_planes
    >>> cfg = fcrm.load_config(overrides={"model.planes": 2, "beam.section": "rect_tube",
    ...     "beam.width": 0.02, "beam.height": 0.02, "beam.wall": 0.0015, "beam.length": 0.8,
    ...     "beam.material": "aluminium_6061", "payload.mass": 0.1, "damping.ratio": 0.003,
    ...     "drive.harmonics": [{"order": 1, "acceleration": 150.0}]})
    >>> w = operating_envelope_planes(cfg, [0.4074], [0.1], modes=1).whirl
    >>> w.whirls, sorted({p["plane"] for p in w.points})
    (False, ['in_plane', 'out_of_plane'])
    """

    assessed: bool
    reason: str | None
    exponent_by_plane: np.ndarray
    points: tuple[dict, ...] = ()
    beyond_range: int = 0
    speeds: np.ndarray = field(default_factory=lambda: np.zeros(0))
    payloads: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @property
    def whirls(self) -> bool | None:
        """True where some planar response whirls, None where not assessed.

        Examples
        --------
        %(verdict)s
        >>> v.whirls
        True
        """
        return None if not self.assessed else any(p["whirls"] for p in self.points)

    @property
    def exponent(self) -> np.ndarray:
        """(NV, NM) largest whirl exponent [1/s] over both planes (NaN: no planar response).

        Examples
        --------
        %(verdict)s
        >>> v.exponent.ravel().tolist()
        [-0.5, 0.3, 0.2]
        """
        e = self.exponent_by_plane
        out = np.full(e.shape[1:], np.nan)
        have = np.isfinite(e).any(axis=0)
        out[have] = np.nanmax(e[:, have], axis=0)
        return out

    def bands(self) -> list[dict]:
        """Contiguous runs of grid speeds per payload and plane where the response whirls.

        Returns
        -------
        list of dict
            Each run's payload_kg [kg], plane, speed_min_m_s and speed_max_m_s [m/s] (grid
            points, not refined).

        Examples
        --------
        %(verdict)s
        >>> v.bands()
        [{'payload_kg': 0.05, 'plane': 'in_plane', 'speed_min_m_s': 0.2, 'speed_max_m_s': 0.3}]
        """
        from fcrm.whirl import PLANES

        out = []
        e = self.exponent_by_plane
        for p, plane in enumerate(PLANES):
            for j, m in enumerate(self.payloads):
                hot = np.isfinite(e[p, :, j]) & (np.nan_to_num(e[p, :, j], nan=-1.0) > 0)
                i = 0
                while i < hot.size:
                    if hot[i]:
                        k = i
                        while k + 1 < hot.size and hot[k + 1]:
                            k += 1
                        out.append({"payload_kg": float(m), "plane": plane,
                                    "speed_min_m_s": float(self.speeds[i]),
                                    "speed_max_m_s": float(self.speeds[k])})
                        i = k + 1
                    else:
                        i += 1
        return out

    def to_dict(self) -> dict:
        """JSON-ready dict of the verdict.

        Returns
        -------
        dict
            The keys ``whirls`` (the verdict: true, false, or null if not assessed),
            ``assessed``, ``reason``, ``method``, ``exponent_1_s`` (NV, NM),
            ``exponent_by_plane_1_s`` (2, NV, NM) [1/s] (null: no planar response),
            ``bands``, ``points``, ``beyond_range``, ``tip_range_per_length``.

        Examples
        --------
        %(verdict)s
        >>> d = v.to_dict()
        >>> d["whirls"], d["exponent_by_plane_1_s"][1][0]
        (True, [None])
        """
        def grid(a):
            return [[None if not np.isfinite(x) else float(x) for x in row] for row in a]

        return {"whirls": self.whirls, "assessed": self.assessed, "reason": self.reason,
                "method": METHOD, "exponent_1_s": grid(self.exponent),
                "exponent_by_plane_1_s": [grid(a) for a in self.exponent_by_plane],
                "bands": self.bands(), "points": [dict(p) for p in self.points],
                "beyond_range": self.beyond_range, "tip_range_per_length": TIP_RANGE}

    def summary(self) -> str:
        """One line for the text output.

        Returns
        -------
        str
            The verdict and where the arm whirls.

        Examples
        --------
        %(verdict)s
        >>> v.summary()
        'WHIRLS: m_t = 0.05 kg, in-plane response, v = 0.2 .. 0.3 m/s'
        """
        if self.assessed and self.beyond_range:
            return (self._summary() + f" ({self.beyond_range} planar responses above "
                    f"{TIP_RANGE:g} L, beyond the cubic model, not assessed)")
        return self._summary()

    def _summary(self) -> str:
        if not self.assessed:
            return f"whirl: not assessed ({self.reason})"
        if not self.points:
            return ("whirl: no planar parametric response in the range (no axial harmonic "
                    "reaches a principal tongue): no whirl")
        hot = [p for p in self.points if p["whirls"]]
        if not hot:
            worst = max(self.points, key=lambda p: p["whirl_exponent_1_s"])
            return (f"whirl: no whirl ({len(self.points)} planar responses, largest whirl "
                    f"exponent {worst['whirl_exponent_1_s']:.3g} 1/s)")
        where = "; ".join(f"m_t = {b['payload_kg']:g} kg, {b['plane'].replace('_', '-')} "
                          f"response, v = {b['speed_min_m_s']:.4g} .. {b['speed_max_m_s']:.4g} "
                          "m/s" for b in self.bands())
        return f"WHIRLS: {where}"


def _exponent(eq: Any, frequency_hz: float, a0: float, plane: int) -> tuple[float, complex]:
    """(whirl exponent [1/s], amplitude) of the larger planar fixed point of `plane`."""
    amps = eq.planar_amplitudes(frequency_hz, a0, plane)
    a = max(amps, key=abs)
    if plane == 0:
        return float(eq.whirl_exponent(frequency_hz, a0)), a
    state = np.array([0.0, 0.0, a.real, a.imag])
    jac = eq.jacobian(state, frequency_hz, a0, abs(a))
    lam = np.linalg.eigvals(jac[:2, :2])  # perturbations along the other (in-plane) plane
    if eq.meta.get("isotropic"):
        lam = np.delete(lam, np.argmin(np.abs(lam)))  # the rotated orbit's neutral 0
    return float(np.max(lam.real)), a


def assess_whirl(config: Config, speeds: np.ndarray, payloads: np.ndarray, modes: int
                 ) -> WhirlVerdict:
    """Whirl verdict of `config`'s arm on the (speed [m/s], payload [kg]) grid (module doc).

    Parameters
    ----------
    config : Config
        The arm (the nonlinear model in both planes takes it) and its drive.
    speeds : numpy.ndarray
        Traverse speeds [m/s], (NV,).
    payloads : numpy.ndarray
        Payload masses [kg], (NM,).
    modes : int
        Modes per plane N of the model the modulation equations come from.

    Returns
    -------
    WhirlVerdict
        Not assessed (with the reason) where the model in both planes refuses the arm's
        out-of-plane motion (a twist too low: a strip).

    Examples
    --------
    >>> import numpy as np
    >>> import fcrm
    >>> from fcrm.envelope._whirl import assess_whirl
    >>> v = assess_whirl(fcrm.load_config(), np.array([0.1]), np.array([0.05]), 3)
    >>> v.assessed, v.reason[:13]
    (False, 'beam.section:')
    """
    from fcrm.whirl import one_to_one

    nv, nm = speeds.size, payloads.size
    expo = np.full((2, nv, nm), np.nan)
    spectra = [drive_spectrum(config, float(v)) for v in speeds]
    length = config.beam.length
    points, beyond = [], 0
    for j, m in enumerate(payloads):
        cfg = config.with_overrides({"payload.mass": float(m)})
        try:
            eqs = [one_to_one(cfg, k, modes) for k in range(1, modes + 1)]
        except FcrmInputError as exc:
            return WhirlVerdict(False, str(exc), expo, speeds=speeds, payloads=payloads)
        for i, spec in enumerate(spectra):
            for h, harm in enumerate(spec):
                a = abs(harm.amplitude_m_s2)
                if harm.direction != "axial" or a == 0.0:
                    continue
                for eq in eqs:
                    for plane in (0, 1):
                        if not eq.planar_amplitudes(harm.frequency_hz, a, plane):
                            continue
                        lam, amp = _exponent(eq, harm.frequency_hz, a, plane)
                        tip = abs(amp * eq.tip_shape[plane])
                        if tip > TIP_RANGE * length:
                            beyond += 1
                            continue
                        expo[plane, i, j] = np.fmax(expo[plane, i, j], lam)
                        points.append({
                            "payload_kg": float(m), "speed_m_s": float(speeds[i]),
                            "plane": ("in_plane", "out_of_plane")[plane], "mode": eq.mode,
                            "harmonic": h + 1, "frequency_hz": float(harm.frequency_hz),
                            "a0_m_s2": a, "planar_tip_amplitude_mm": 1e3 * tip,
                            "whirl_exponent_1_s": lam,
                            "multiplier": float(np.exp(min(2.0 * lam / harm.frequency_hz, 700.0))),
                            "whirls": bool(lam > 0.0)})
    return WhirlVerdict(True, None, expo, tuple(points), beyond, speeds, payloads)
