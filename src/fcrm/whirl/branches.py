"""Continuation of the nonplanar periodic orbits of an arm in both planes (docs/spatial.md,
"Nonplanar branches").

The branch starts from a nonplanar fixed point of the one-to-one modulation equations
(`one_to_one`), is converged on the full 2N-coordinate model by shooting and continued in the
axial excitation frequency by `fcrm.continuation` (pseudo-arclength, Floquet stability from
the monodromy matrix). A nonplanar branch leaves the planar one at a pitchfork, where its
out-of-plane amplitude vanishes: that point is the whirl onset on the full model.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from fcrm._docfill import docfill
from fcrm.config import Config
from fcrm.continuation import Branch, HarmonicBalance, Shooting, continue_branch
from fcrm.errors import FcrmInputError
from fcrm.simulate import simulate
from fcrm.whirl.modulation import one_to_one
from fcrm.whirl.rom3d import build_spatial_rom, plane_split

SAMPLES_PER_PERIOD = 200  # per response period, for the tip amplitudes of each orbit

# the setup the Examples share: a branch of three orbits built by hand
_BRANCH = """\
>>> import numpy as np
>>> from fcrm.continuation import Branch
>>> from fcrm.whirl import NonplanarBranch
>>> f = np.array([40.20, 40.16, 40.14])  # [Hz]
>>> b = Branch("frequency_hz", f, np.array([104.0, 97.0, 95.0]), np.zeros(3, bool),
...            np.full((3, 4), 1.2 + 0j), 2.0 / f, np.zeros((3, 4)), method="shooting")
>>> s = np.array([[0.1, 0.04, 0.0, 1.0], [0.1, 0.01, 0.0, 0.2], [0.1, -0.02, 0.0, -0.5]])
>>> br = NonplanarBranch(b, np.array([40.0, 10.0, 20.0]), 300.0, s)"""
_doc = docfill(branch=_BRANCH, orbits="""\
Three orbits of a one-mode-per-plane arm; the out-of-plane state (v, v') turns over
between the last two:

""" + _BRANCH)


@_doc
@dataclass(frozen=True, eq=False)
class NonplanarBranch:
    """A continued nonplanar branch and both planes' tip amplitudes along it.

    Parameters
    ----------
    branch : fcrm.continuation.Branch
        The continuation result (parameter: axial frequency [Hz]; its tip amplitude is the
        in-plane one [mm]; stability from the 2N-coordinate monodromy matrix (shooting) or
        Hill's method (harmonic balance)).
    out_of_plane_tip_amplitude_mm : numpy.ndarray
        Half the peak-to-peak out-of-plane tip deflection v(L) over the response period [mm].
    a0_m_s2 : float
        The axial base acceleration amplitude [m/s^2].
    states : numpy.ndarray, optional
        (points, 2 (2N)) the orbits' states (q, q') at t = 0 [m kg^0.5, m kg^0.5 / s] where
        the branch's coefficients are not states (harmonic balance).

    Examples
    --------
    A branch built by hand (`nonplanar_branch` continues one):

    %(branch)s
    >>> br.to_xarray().tip_amplitude.sel(plane="out_of_plane").values.tolist()
    [40.0, 10.0, 20.0]
    """

    branch: Branch
    out_of_plane_tip_amplitude_mm: np.ndarray
    a0_m_s2: float
    states: np.ndarray | None = None

    def pitchfork_frequency_hz(self) -> float | None:
        """Frequency [Hz] where the out-of-plane amplitude vanishes (the branch meets the planar).

        By linear interpolation of the signed out-of-plane coordinate between the two points
        where it changes sign.

        Returns
        -------
        float or None
            The pitchfork's frequency [Hz] (None if the branch does not reach it).

        Examples
        --------
        %(orbits)s

        The signed amplitudes 10 and -20 mm put the pitchfork a third of the way from 40.16 to
        40.14 Hz:

        >>> print(f"{br.pitchfork_frequency_hz():.4f} Hz")
        40.1533 Hz
        """
        b = self.branch
        signed = self._signed()
        idx = np.flatnonzero(np.diff(np.sign(signed)) != 0)
        if not idx.size:
            return None
        i = int(idx[0])
        f0, f1, s0, s1 = b.parameter[i], b.parameter[i + 1], signed[i], signed[i + 1]
        return float(f0 - s0 * (f1 - f0) / (s1 - s0))

    def _signed(self) -> np.ndarray:
        """The out-of-plane amplitude with the sign of the phase-locked out-of-plane state
        (its projection on the first point's), so the mirrored half counts negative."""
        c = self.branch.coefficients if self.states is None else self.states
        n = c.shape[1] // 2
        half = n // 2
        out = np.concatenate([c[:, half:n], c[:, n + half:]], axis=1)
        ref = out[0] / max(np.linalg.norm(out[0]), 1e-300)
        return np.sign(out @ ref) * self.out_of_plane_tip_amplitude_mm

    def to_dict(self) -> dict:
        """JSON-ready dict: the branch's dict, the out-of-plane amplitudes, the pitchfork.

        Returns
        -------
        dict
            `fcrm.continuation.Branch.to_dict`'s keys, a0_m_s2 [m/s^2],
            out_of_plane_tip_amplitude_mm [mm] and pitchfork_frequency_hz [Hz] (None if
            not reached).

        Examples
        --------
        %(orbits)s
        >>> br.to_dict()["out_of_plane_tip_amplitude_mm"]
        [40.0, 10.0, 20.0]
        """
        d = self.branch.to_dict()
        d.update(a0_m_s2=self.a0_m_s2,
                 out_of_plane_tip_amplitude_mm=self.out_of_plane_tip_amplitude_mm.tolist(),
                 pitchfork_frequency_hz=self.pitchfork_frequency_hz())
        return d

    def to_xarray(self) -> Any:
        """The branch as an xarray.Dataset (dims point, plane).

        Returns
        -------
        xarray.Dataset
            Variables tip_amplitude [mm] (point, plane), frequency [Hz] and stable (point).

        Examples
        --------
        %(orbits)s
        >>> br.to_xarray().tip_amplitude.dims
        ('point', 'plane')
        """
        import xarray as xr

        b = self.branch
        amp = np.column_stack([b.tip_amplitude_mm, self.out_of_plane_tip_amplitude_mm])
        return xr.Dataset(
            {"tip_amplitude": (("point", "plane"), amp, {"units": "mm"}),
             "frequency": ("point", b.parameter, {"units": "Hz"}),
             "stable": ("point", b.stable)},
            coords={"plane": ["in_plane", "out_of_plane"]},
            attrs={"a0_m_s2": self.a0_m_s2, "method": b.method})

    def plot(self, ax: Any = None) -> Any:
        """Both planes' tip amplitudes [mm] against the frequency [Hz] (solid: stable).

        %(plot_ax)s

        Examples
        --------
        %(orbits)s
        >>> br.plot().get_ylabel()
        'tip amplitude [mm]'
        """
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots()
        b = self.branch
        for amp, label in ((b.tip_amplitude_mm, "in-plane"),
                           (self.out_of_plane_tip_amplitude_mm, "out-of-plane")):
            ax.plot(b.parameter, np.where(b.stable, amp, np.nan), "-", label=label + " (stable)")
            ax.plot(b.parameter, np.where(b.stable, np.nan, amp), "--",
                    label=label + " (unstable)")
        ax.set_xlabel("axial excitation frequency [Hz]")
        ax.set_ylabel("tip amplitude [mm]")
        ax.legend()
        return ax


def nonplanar_branch(config: Config, a0_m_s2: float, frequency_range_hz: tuple[float, float],
                     start_frequency_hz: float, mode: int = 1, modes: int = 1,
                     direction: int = -1, max_tip_mm: float | None = None,
                     method: Shooting | HarmonicBalance | None = None) -> NonplanarBranch:
    """Continue the nonplanar orbits under Rx'' = a0 cos(2 pi f t) in f.

    Parameters
    ----------
    config : Config
        An arm the nonlinear model in both planes takes, with out-of-plane motion
        (`fcrm.whirl.check_out_of_plane`).
    a0_m_s2 : float
        Axial base acceleration amplitude [m/s^2].
    frequency_range_hz : (float, float)
        The continuation's range [Hz].
    start_frequency_hz : float
        Where the start is taken from the modulation equations' nonplanar fixed point of the
        mode's resonance (the one of the least out-of-plane amplitude) [Hz].
    mode : int
        The mode k (1-based), near Omega = 2 f_k.
    modes : int
        Modes per plane N of the model continued.
    direction : int
        -1: continue downwards in f first, +1 upwards.
    max_tip_mm : float, optional
        Stop at this in-plane tip amplitude [mm] (default L / 2).
    method : Shooting or HarmonicBalance, optional
        The continuation's method (default ``Shooting()``); harmonic balance starts from the
        first harmonic of the multiple-scales orbit.

    Returns
    -------
    NonplanarBranch
        The continued branch and both planes' tip amplitudes.

    Examples
    --------
    >>> from fcrm import load_config
    >>> from fcrm.whirl import nonplanar_branch
    >>> cfg = load_config(overrides={"beam.section": "rect_tube", "beam.width": 0.0195,
    ...     "beam.height": 0.02, "beam.wall": 0.0015, "beam.material": "aluminium_6061",
    ...     "beam.length": 0.8, "payload.mass": 0.1, "damping.ratio": 0.003})
    >>> br = nonplanar_branch(cfg, 300.0, (40.14, 40.2), start_frequency_hz=40.2)
    >>> print(f"pitchfork at {br.pitchfork_frequency_hz():.2f} Hz")
    pitchfork at 40.15 Hz
    """
    eq = one_to_one(config, mode, modes)
    pts = [p for p in eq.fixed_points(start_frequency_hz, a0_m_s2) if p["kind"] == "nonplanar"]
    if not pts:
        raise FcrmInputError(f"start_frequency_hz: no nonplanar orbit of mode {mode} at "
                             f"{start_frequency_hz:g} Hz and a0 = {a0_m_s2:g} m/s^2 by "
                             "multiple scales (fcrm whirl --method multiple-scales charts "
                             "where the planar one whirls)")
    a = min(pts, key=lambda p: p["tip_amplitude_mm"][1])["amplitudes"]
    rom3 = build_spatial_rom(config, modes)
    n = rom3.modes // 2
    nu = np.pi * start_frequency_hz
    method = Shooting() if method is None else method
    idx = [mode - 1, n + mode - 1]
    if isinstance(method, HarmonicBalance):  # q = Re(A) cos(nu t) - Im(A) sin(nu t)
        start = np.zeros((2 * method.harmonics + 1, rom3.modes))
        start[1, idx], start[2, idx] = a.real, -a.imag
    else:
        start = np.zeros(2 * rom3.modes)
        start[idx] = a.real
        start[rom3.modes + np.array(idx)] = -nu * a.imag
    br = continue_branch(rom3, method, "excitation.axial_frequency",
                         tuple(frequency_range_hz), amplitude_m_s2=float(a0_m_s2),
                         start=start, start_parameter=float(start_frequency_hz),
                         direction=direction, max_tip_mm=max_tip_mm)
    states = None
    if isinstance(method, HarmonicBalance):  # the state at t = 0 of each orbit
        k = np.arange(1, method.harmonics + 1)
        c = np.asarray(br.coefficients)
        q0 = c[:, 0] + c[:, 1::2].sum(axis=1)
        nu_b = np.pi * np.asarray(br.parameter)
        qd0 = nu_b[:, None] * np.einsum("k,pkn->pn", k, c[:, 2::2])
        states = np.concatenate([q0, qd0], axis=1)
    out = np.empty(len(br.parameter))
    for i, (f, s) in enumerate(zip(br.parameter, br.coefficients if states is None else states,
                                   strict=True)):
        period = float(br.period_s[i])
        sim = simulate(rom3, period, axial=(a0_m_s2, f), q0=s[: rom3.modes],
                       qd0=s[rom3.modes:], rtol=1e-10, dt_s=period / SAMPLES_PER_PERIOD)
        _, v = plane_split(rom3, sim.q)
        out[i] = 0.5e3 * float(v.max() - v.min())
    return NonplanarBranch(br, out, float(a0_m_s2), states)
