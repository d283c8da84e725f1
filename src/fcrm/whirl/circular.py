"""The circular whirl of an isotropic arm under a rotating lateral base acceleration
(docs/spatial.md, "The circular whirl").

The base moves on a circle in the y-z plane: Rz'' = a cos(Omega t), Ry'' = a sin(Omega t).
The nonlinear model in both planes (`build_spatial_rom`) is invariant under rotations about
the arm's axis and the load rotates rigidly, so its steady response is a circular whirl: with
q = [q_w; q_v] and the complex per-mode amplitudes A (N,)

    q_w(t) = Re(A e^{i Omega t}),   q_v(t) = Im(A e^{i Omega t})

(q_v a quarter period behind q_w). Every product the cubic forces need is constant on it:
q_a . q_b = Re(A_a conj A_b), q_a' . q_b' = Omega^2 Re(A_a conj A_b) = -q_a . q_b'', so the
inertia terms E[q, q, q''] + E[q, q', q'] cancel (the foreshortening does not change: no
axial motion), and K3[q, q, q] is a constant matrix times q. One harmonic is exact; the
amplitude solves N complex algebraic equations

    (K - Omega^2 M0 + i Omega C) A + T(A) = -a f,
    T_m(A) = sum_bcd T_mbcd Re(A_c conj A_d) A_b,
    T_mbcd = 1/2 (S_mbcd + S_bmcd + S_cdmb + S_cdbm),

S_abcd = int EI phi_a' phi_b'' phi_c' phi_d'' (the quartic bending energy
1/2 sum S_abcd (q_a.q_b)(q_c.q_d) of an isotropic arm). They are solved here from the
model's own tensors (the residual of the equations of motion at t = 0, which vanishes at
every t when it vanishes at t = 0), along the branch parametrised by the tip's whirl radius
rho: the forcing's complex amplitude F enters linearly, |F|(rho) = a gives every root.
Stability: in the frame rotating with Omega the whirl is an equilibrium of an autonomous
system; its Jacobian's eigenvalues lambda are the Floquet exponents (multipliers exp(lambda T)).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from fcrm._docfill import docfill
from fcrm.config import Config
from fcrm.errors import FcrmInputError
from fcrm.rom_types import ReducedOrderModel
from fcrm.whirl._circular_solve import (
    BACKBONE_POINTS,
    GROWTH_RTOL,
    _backbone,
    _exponents,
    _roots,
    whirl_residual,
)
from fcrm.whirl.rom3d import ISOTROPY_RTOL, build_spatial_rom, out_of_plane_forcing

__all__ = ["CircularWhirl", "circular_whirl", "whirl_residual"]



def _nan(v: float) -> float | None:
    return None if v is None or not np.isfinite(v) else float(v)


# the setup the Examples of CircularWhirl's members share: a 20 x 20 tube at 15 Hz, 5 m/s^2
_doc = docfill(tube_whirl="""\
>>> from fcrm import load_config
>>> from fcrm.whirl.circular import circular_whirl
>>> cfg = load_config(overrides={"beam.section": "rect_tube", "beam.width": 0.02,
...     "beam.height": 0.02, "beam.wall": 0.0015, "payload.mass": 0.1})
>>> res = circular_whirl(cfg, 15.0, 5.0, modes=1)  # well below the 39.5 Hz mode""")


@_doc
@dataclass(frozen=True, eq=False)
class CircularWhirl:
    """Circular whirls of an isotropic arm under a rotating lateral base acceleration.

    Every root of the harmonic equations at each frequency, the tip whirl radius ascending;
    arrays (nf, nr) are padded with NaN where a frequency has fewer roots.

    Parameters
    ----------
    frequencies_hz : numpy.ndarray
        (nf,) base (and whirl) frequencies Omega / 2 pi [Hz].
    accel_m_s2 : float
        Magnitude a of the rotating base acceleration [m/s^2].
    tip_radius_m : numpy.ndarray
        (nf, nr) the tip's whirl radius [m].
    lag_deg : numpy.ndarray
        (nf, nr) how far the tip's direction lags the inertial load's direction -R''(t)
        [deg] (0 below resonance, 90 at resonance, 180 far above).
    growth_rate : numpy.ndarray
        (nf, nr) largest real part of the Floquet exponents [1/s] (> 0: unstable).
    amplitudes : numpy.ndarray
        (nf, nr, N) complex modal amplitudes A [m kg^0.5] (phase of the base acceleration 0).
    backbone_tip_radius_m : numpy.ndarray
        (nb,) tip radii [m] of the free undamped whirl.
    backbone_frequency_hz : numpy.ndarray
        (nb,) its frequency [Hz] (NaN where not found).
    searched_to_m : numpy.ndarray
        (nf,) the tip radius [m] up to which roots were searched.
    modes_per_plane : int
        N.
    length_m : float
        Arm length L [m].

    Examples
    --------
    >>> from fcrm import load_config
    >>> from fcrm.whirl.circular import circular_whirl
    >>> cfg = load_config(overrides={"beam.section": "rect_tube", "beam.width": 0.02,
    ...     "beam.height": 0.02, "beam.wall": 0.0015, "payload.mass": 0.1})
    >>> res = circular_whirl(cfg, 15.0, 5.0, modes=1)
    >>> res.to_dict()["stable"]
    [[True]]
    """

    frequencies_hz: np.ndarray
    accel_m_s2: float
    tip_radius_m: np.ndarray
    lag_deg: np.ndarray
    growth_rate: np.ndarray
    amplitudes: np.ndarray
    backbone_tip_radius_m: np.ndarray
    backbone_frequency_hz: np.ndarray
    searched_to_m: np.ndarray
    modes_per_plane: int
    length_m: float

    @property
    def stable(self) -> np.ndarray:
        """(nf, nr) 1.0 stable, 0.0 unstable, NaN no root.

        An undamped centre counts as stable: no exponent grows.

        Examples
        --------
        %(tube_whirl)s
        >>> res.stable.tolist()
        [[1.0]]
        """
        scale = np.nanmax(np.abs(self.growth_rate)) if np.isfinite(self.growth_rate).any() \
            else 1.0
        out = np.where(self.growth_rate <= GROWTH_RTOL * max(scale, 1.0), 1.0, 0.0)
        return np.where(np.isfinite(self.growth_rate), out, np.nan)

    def to_dict(self) -> dict:
        """JSON-ready dict (radii in mm); None where a frequency has fewer roots.

        Returns
        -------
        dict
            The grids tip_radius_mm [mm], lag_deg [deg], growth_rate_1_s [1/s] and stable
            (nf, nr), frequencies_hz [Hz], searched_to_mm [mm], the backbone's
            tip_radius_mm [mm] and frequency_hz [Hz], accel_m_s2 [m/s^2], modes_per_plane,
            length_m [m].

        Examples
        --------
        %(tube_whirl)s
        >>> print(f"{res.to_dict()['tip_radius_mm'][0][0]:.3f} mm")
        0.105 mm
        """
        def grid(a, f=1.0):
            return [[_nan(f * v) for v in row] for row in a]
        return {"modes_per_plane": self.modes_per_plane, "length_m": self.length_m,
                "accel_m_s2": self.accel_m_s2, "frequencies_hz": self.frequencies_hz.tolist(),
                "tip_radius_mm": grid(self.tip_radius_m, 1e3), "lag_deg": grid(self.lag_deg),
                "growth_rate_1_s": grid(self.growth_rate),
                "stable": [[None if not np.isfinite(v) else bool(v) for v in row]
                           for row in self.stable],
                "searched_to_mm": [float(1e3 * v) for v in self.searched_to_m],
                "backbone": {"tip_radius_mm": [float(1e3 * v)
                                               for v in self.backbone_tip_radius_m],
                             "frequency_hz": [_nan(v) for v in self.backbone_frequency_hz]}}

    def to_xarray(self) -> Any:
        """An xarray.Dataset (dims frequency, root; the backbone on dim backbone_radius).

        Returns
        -------
        xarray.Dataset
            Variables tip_radius [mm], lag [deg], growth_rate [1/s] over (frequency, root),
            backbone_frequency [Hz] over backbone_radius [mm].

        Examples
        --------
        %(tube_whirl)s
        >>> res.to_xarray().tip_radius.dims
        ('frequency', 'root')
        """
        import xarray as xr

        return xr.Dataset(
            {"tip_radius": (("frequency", "root"), 1e3 * self.tip_radius_m, {"units": "mm"}),
             "lag": (("frequency", "root"), self.lag_deg, {"units": "deg"}),
             "growth_rate": (("frequency", "root"), self.growth_rate, {"units": "1/s"}),
             "backbone_frequency": ("backbone_radius", self.backbone_frequency_hz,
                                    {"units": "Hz"})},
            coords={"frequency": ("frequency", self.frequencies_hz, {"units": "Hz"}),
                    "root": np.arange(self.tip_radius_m.shape[1]),
                    "backbone_radius": ("backbone_radius", 1e3 * self.backbone_tip_radius_m,
                                        {"units": "mm"})},
            attrs={"accel_m_s2": self.accel_m_s2, "modes_per_plane": self.modes_per_plane})

    def plot(self, ax: Any = None) -> Any:
        """Draw the tip whirl radius [mm] over frequency [Hz] and the backbone.

        Filled markers: stable, open: unstable; the backbone dashed.

        %(plot_ax)s

        Examples
        --------
        %(tube_whirl)s
        >>> res.plot().get_ylabel()
        'tip whirl radius [mm]'
        """
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots()
        f = np.broadcast_to(self.frequencies_hz[:, None], self.tip_radius_m.shape)
        st = self.stable == 1.0
        ax.plot(f[st], 1e3 * self.tip_radius_m[st], "o", ms=3, color="C0", label="stable")
        un = self.stable == 0.0
        ax.plot(f[un], 1e3 * self.tip_radius_m[un], "o", ms=3, mfc="none", color="C3",
                label="unstable")
        ax.plot(self.backbone_frequency_hz, 1e3 * self.backbone_tip_radius_m, "k--", lw=0.8,
                label="backbone")
        ax.set_xlabel("base rotation frequency [Hz]")
        ax.set_ylabel("tip whirl radius [mm]")
        ax.set_title(f"circular whirl, a = {self.accel_m_s2:g} m/s^2")
        ax.legend()
        return ax


def _check_rotational(rom: ReducedOrderModel) -> None:
    n = rom.modes // 2
    ratio = rom.meta.get("out_of_plane_stiffness_ratio", 1.0)
    if abs(ratio - 1.0) > ISOTROPY_RTOL:
        raise FcrmInputError(
            f"beam.section: a circular whirl needs an isotropic section (equal second moments "
            f"in both planes; their ratio is {ratio:.6g})")
    z = np.asarray(rom.damping_ratios)
    if not np.allclose(z[:n], z[n:], rtol=1e-12, atol=0.0):
        raise FcrmInputError("damping.ratio: a circular whirl needs the same damping in both "
                             "planes")


def _check_number(name: str, value, lower_open: bool) -> float:
    v = float(value)
    if not np.isfinite(v) or (v <= 0.0 if lower_open else v < 0.0):
        rel = "> 0" if lower_open else ">= 0"
        raise FcrmInputError(f"{name}: must be finite and {rel} (got {value!r})")
    return v


def circular_whirl(config: Config, frequency_hz, accel_m_s2: float, modes: int | None = None,
                   max_tip_radius_m: float | None = None) -> CircularWhirl:
    """Every circular whirl of an isotropic arm whose base moves on a circle.

    The base acceleration Rz'' = a cos(2 pi f t), Ry'' = a sin(2 pi f t) (a rotating lateral
    acceleration of constant magnitude a) drives the arm into a whirl that keeps one shape
    and turns rigidly about the x axis at 2 pi f; the nonlinear model in both planes
    (`build_spatial_rom`) gives it exactly with one harmonic. Roots are searched along the
    branch parametrised by the tip radius up to ``max_tip_radius_m``.

    Parameters
    ----------
    config : Config
        An isotropic arm (square or round section, payload on the axis with
        inertia_zz = rotary_inertia, no inertia_xx), its damping and ``model.modes``.
    frequency_hz : float or sequence of float
        Base rotation frequency f [Hz], > 0.
    accel_m_s2 : float
        Magnitude a of the base acceleration [m/s^2], >= 0.
    modes : int, optional
        Modes per plane N (default ``config.model.modes``).
    max_tip_radius_m : float, optional
        Largest tip radius [m] searched (default: the arm's length; the cubic model's
        accuracy at large radii is in docs/spatial.md).

    Returns
    -------
    CircularWhirl
        Tip radii, lags, Floquet growth rates and modal amplitudes of every root, and the
        backbone (free undamped whirl frequency over tip radius).

    Raises
    ------
    FcrmInputError
        An anisotropic section, unequal damping in the two planes, a frequency <= 0 or a
        negative acceleration.

    Examples
    --------
    >>> from fcrm import load_config
    >>> from fcrm.whirl.circular import circular_whirl
    >>> cfg = load_config(overrides={"beam.section": "rect_tube", "beam.width": 0.02,
    ...     "beam.height": 0.02, "beam.wall": 0.0015, "beam.length": 0.8, "payload.mass": 0.1})
    >>> res = circular_whirl(cfg, [12.0, 25.0], 5.0, modes=1)  # first bending mode 20.4 Hz
    >>> [round(float(1e3 * r), 2) for r in res.tip_radius_m[:, 0]]  # tip whirl radius [mm]
    [6.85, 0.32]
    """
    freqs = np.atleast_1d(np.asarray(frequency_hz, dtype=float))
    if freqs.ndim != 1 or freqs.size == 0:
        raise FcrmInputError("frequency_hz: give one frequency [Hz] or a sequence of them")
    for f in freqs:
        _check_number("frequency_hz", f, True)
    accel = _check_number("accel_m_s2", accel_m_s2, False)
    rom = build_spatial_rom(config, modes)
    _check_rotational(rom)
    length = float(rom.length)
    rmax = length if max_tip_radius_m is None else _check_number("max_tip_radius_m",
                                                                 max_tip_radius_m, True)
    n = rom.modes // 2
    fy = out_of_plane_forcing(rom)
    rows, searched = [], []
    for f in freqs:
        roots, top = _roots(rom, 2 * np.pi * f, accel, rmax)
        rows.append([(rho, x, _exponents(rom, fy, x[:2 * n], 2 * np.pi * f,
                                        x[2 * n] + 1j * x[2 * n + 1]))
                     for rho, x in roots])
        searched.append(top)
    nr = max([len(r) for r in rows] + [1])
    shape = (len(freqs), nr)
    radius, lag, growth = np.full(shape, np.nan), np.full(shape, np.nan), np.full(shape, np.nan)
    amps = np.full(shape + (n,), np.nan, dtype=complex)
    for i, row in enumerate(rows):
        for j, (rho, x, lam) in enumerate(row):
            force = x[2 * n] + 1j * x[2 * n + 1]
            # physical phase: the base acceleration real (F = a); tip = rho e^{-i arg F}
            ph = np.exp(-1j * np.angle(force)) if abs(force) > 0 else 1.0
            amps[i, j] = (x[:n] + 1j * x[n:2 * n]) * ph
            radius[i, j] = rho
            # the inertial load -R'' has the phase of -F; the tip's phase is 0 (reference)
            lag[i, j] = np.degrees(np.angle(-force)) % 360.0 if abs(force) > 0 else 90.0
            if lag[i, j] > 180.0 + 1e-9:
                lag[i, j] -= 360.0
            growth[i, j] = float(np.max(lam.real))
    radii = np.linspace(rmax / BACKBONE_POINTS, rmax, BACKBONE_POINTS)
    bb = _backbone(rom, radii, 2 * np.pi * float(np.mean(freqs)))
    return CircularWhirl(frequencies_hz=freqs, accel_m_s2=accel, tip_radius_m=radius,
                         lag_deg=lag, growth_rate=growth, amplitudes=amps,
                         backbone_tip_radius_m=radii, backbone_frequency_hz=bb / (2 * np.pi),
                         searched_to_m=np.asarray(searched), modes_per_plane=n,
                         length_m=length)

