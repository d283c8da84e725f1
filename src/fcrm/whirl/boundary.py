"""Whirling of an isotropic arm: stability of its planar periodic orbits against out-of-plane
perturbations (docs/spatial.md, "Whirling").

`whirl_multipliers`: one (f, a0) point; `whirl_boundary`: a grid, as a `WhirlBoundary`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from fcrm._docfill import docfill
from fcrm.config import Config
from fcrm.errors import FcrmInputError
from fcrm.rom import build_rom
from fcrm.simulate import steady_state
from fcrm.whirl._floquet import blocks, deflate, monodromy
from fcrm.whirl.rom3d import build_spatial_rom, check_out_of_plane

EXCITATIONS = ("axial", "lateral")
STEP_PHASE = 0.08  # RK4 step: omega_max h <= 0.08 rad (relative error ~1e-7 per period)
MIN_STEPS = 240  # per excitation period at least
CLOSURE_TOL = 1e-8  # relative closure of the refined planar orbit after one period
TRIVIAL_TIP = 1e-6  # tip amplitude / L below which the planar orbit is the rest state


def _steps(rom3, period_s: float, multiple: int) -> int:
    w = float(np.max(rom3.natural_frequencies))
    return int(max(MIN_STEPS * multiple, np.ceil(w * period_s / STEP_PHASE)))


def whirl_multipliers(config: Config, frequency_hz: float, a0_m_s2: float,
                      excitation: str = "axial", modes: int | None = None,
                      initial_tip_m: float = 1e-3) -> dict:
    """Out-of-plane Floquet multipliers of the steady planar orbit at one (f, a0).

    Parameters
    ----------
    config : Config
        An isotropic arm (`fcrm.whirl.check_isotropic`).
    frequency_hz : float
        Excitation frequency f [Hz].
    a0_m_s2 : float
        Base acceleration amplitude [m/s^2]: axial Rx'' = a0 cos(2 pi f t), or with
        ``excitation="lateral"`` the in-plane lateral Rz'' = a0 cos(2 pi f t).
    excitation : {"axial", "lateral"}
        Which base acceleration drives the planar orbit.
    modes : int, optional
        Modes per plane N (default ``config.model.modes``).
    initial_tip_m : float
        In-plane tip deflection [m] the search for the planar orbit starts from (a large one
        finds the upper branch of a hardening response).

    Returns
    -------
    dict
        ``planar_tip_amplitude_mm`` [mm], ``period_multiple`` [-], ``multipliers`` (complex
        (2N,), out-of-plane), ``max_multiplier`` abs(mu) [-] (for axial excitation without the
        multiplier 1 of the rotated orbit), ``neutral_multiplier`` (that one, None for lateral
        excitation or the rest state), ``in_plane_max_multiplier`` [-], ``whirls`` (bool),
        ``closure`` [-] (relative periodicity error of the orbit), ``status``; None where
        there is no bounded periodic planar orbit.

    Examples
    --------
    >>> from fcrm import load_config
    >>> from fcrm.whirl import whirl_multipliers
    >>> cfg = load_config(overrides={"beam.section": "rect_tube", "beam.width": 0.02,
    ...     "beam.height": 0.02, "beam.wall": 0.0015, "payload.mass": 0.1})
    >>> r = whirl_multipliers(cfg, 20.0, 0.5, excitation="lateral", modes=1)
    >>> r["status"], r["whirls"]
    ('ok', False)
    """
    if excitation not in EXCITATIONS:
        raise FcrmInputError(f"excitation: must be one of {', '.join(EXCITATIONS)} "
                             f"(got {excitation!r})")
    rom3 = build_spatial_rom(config, modes)
    check_out_of_plane(rom3)
    return _point(rom3, build_rom(config, rom3.modes // 2), frequency_hz, a0_m_s2, excitation,
                  initial_tip_m)


def _point(rom3, rom, frequency_hz: float, a0: float, excitation: str,
           initial_tip_m: float = 1e-3) -> dict:
    n = rom.modes
    ax, ay = (a0, 0.0) if excitation == "axial" else (0.0, a0)
    out = {"frequency_hz": float(frequency_hz), "a0_m_s2": float(a0),
           "planar_tip_amplitude_mm": None, "period_multiple": None, "multipliers": None,
           "max_multiplier": None, "neutral_multiplier": None, "in_plane_max_multiplier": None,
           "whirls": None, "closure": None, "status": ""}
    st = steady_state(rom, frequency_hz, ax, lateral_amplitude_m_s2=ay,
                      initial_tip_m=initial_tip_m)
    if not st.bounded or not st.converged:
        out["status"] = "no bounded periodic planar orbit: " + st.status
        return out
    mult = int(st.period_multiple)
    period = mult / frequency_hz
    steps = _steps(rom3, period, mult)
    i_in, i_out = blocks(n)
    y0 = np.zeros(4 * n)
    y0[i_in] = st.final_state
    scale = float(np.linalg.norm(st.final_state))
    trivial = st.tip_amplitude_mm * 1e-3 < TRIVIAL_TIP * rom.length
    if trivial:
        y0[:] = 0.0
    for _ in range(5):  # Newton on the planar orbit's closure (in-plane block)
        y1, p = monodromy(rom3, y0, period, frequency_hz, ax, ay, steps)
        r = (y1 - y0)[i_in]
        closure = float(np.linalg.norm(r) / max(scale, 1e-300)) if not trivial else 0.0
        if trivial or closure < CLOSURE_TOL:
            break
        y0[i_in] -= np.linalg.solve(p[np.ix_(i_in, i_in)] - np.eye(2 * n), r)
        scale = float(np.linalg.norm(y0))
    p_out = p[np.ix_(i_out, i_out)]
    mu = np.linalg.eigvals(p_out)
    rest, neutral = mu, None
    isotropic = abs(rom3.meta.get("out_of_plane_stiffness_ratio", 1.0) - 1.0) <= 1e-9
    if excitation == "axial" and not trivial and isotropic:
        rest, neutral = deflate(p_out, y0[i_in])
    out.update(planar_tip_amplitude_mm=float(st.tip_amplitude_mm) if not trivial else 0.0,
               period_multiple=mult, multipliers=mu, max_multiplier=float(np.abs(rest).max()),
               neutral_multiplier=neutral, closure=closure,
               in_plane_max_multiplier=float(np.abs(np.linalg.eigvals(
                   p[np.ix_(i_in, i_in)])).max()), status="ok")
    out["whirls"] = bool(out["max_multiplier"] > 1.0)
    if closure > 1e3 * CLOSURE_TOL:
        out["status"] = f"planar orbit closes only to {closure:.1e} (relative)"
    return out


def _none(v: float) -> float | None:
    return None if v is None or not np.isfinite(v) else float(v)


# the setup the Examples of WhirlBoundary's members share: a grid built by hand
_doc = docfill(grid="""\
Two frequencies [Hz] by three amplitudes [m/s^2], built by hand (`whirl_boundary`
computes one); NaN: no planar orbit there.

>>> import numpy as np
>>> from fcrm.whirl import WhirlBoundary
>>> mu = np.array([[0.9, np.nan], [1.2, 0.95], [1.5, 1.1]])
>>> res = WhirlBoundary(np.array([40.0, 40.4]), np.array([200.0, 250.0, 300.0]), mu,
...                     np.full((3, 2), 50.0), "axial", 1)""")


@_doc
@dataclass(frozen=True, eq=False)
class WhirlBoundary:
    """Out-of-plane stability of the planar orbits over an (f, a0) grid (`whirl_boundary`).

    Parameters
    ----------
    frequencies_hz : numpy.ndarray
        (nf,) excitation frequencies [Hz].
    a0_m_s2 : numpy.ndarray
        (na,) excitation amplitudes [m/s^2].
    max_multiplier : numpy.ndarray
        (na, nf) largest out-of-plane abs(mu) [-] (NaN: no bounded periodic planar orbit).
    planar_tip_amplitude_mm : numpy.ndarray
        (na, nf) the planar orbit's tip amplitude [mm] (NaN likewise).
    excitation : str
        "axial" or "lateral".
    modes_per_plane : int
        N.
    method : str
        "floquet" (the integrated orbit) or "multiple-scales" (`one_to_one`: multipliers
        exp(lambda 2 pi / nu) of the slow flow's exponents lambda).

    Examples
    --------
    >>> from fcrm import load_config
    >>> from fcrm.whirl import whirl_boundary
    >>> cfg = load_config(overrides={"beam.section": "round_bar", "beam.diameter": 0.01,
    ...                              "model.modes": 1})
    >>> res = whirl_boundary(cfg, [5.0], [0.1], excitation="lateral")
    >>> res.to_dict()["onset_a0_m_s2"]
    [None]
    """

    frequencies_hz: np.ndarray
    a0_m_s2: np.ndarray
    max_multiplier: np.ndarray
    planar_tip_amplitude_mm: np.ndarray
    excitation: str
    modes_per_plane: int
    method: str = "floquet"

    @property
    def whirls(self) -> np.ndarray:
        """(na, nf) True where the planar orbit is unstable to whirling (max abs(mu) > 1).

        Examples
        --------
        %(grid)s
        >>> res.whirls[:, 1].tolist()
        [False, False, True]
        """
        return np.nan_to_num(self.max_multiplier, nan=0.0) > 1.0

    def onset(self) -> list[float | None]:
        """Per frequency the smallest a0 [m/s^2] of the grid that whirls (None: none).

        Returns
        -------
        list of float or None
            One onset amplitude [m/s^2] per frequency.

        Examples
        --------
        %(grid)s
        >>> res.onset()
        [250.0, 300.0]
        """
        out = []
        for j in range(len(self.frequencies_hz)):
            k = np.flatnonzero(self.whirls[:, j])
            out.append(float(self.a0_m_s2[k[0]]) if k.size else None)
        return out

    def to_dict(self) -> dict:
        """JSON-ready dict; None where no bounded periodic planar orbit was found.

        Returns
        -------
        dict
            The keys excitation, modes_per_plane, method, frequencies_hz [Hz], a0_m_s2
            [m/s^2], max_multiplier [-] and planar_tip_amplitude_mm [mm] (na, nf), whirls
            (na, nf) and onset_a0_m_s2 [m/s^2] per frequency.

        Examples
        --------
        %(grid)s
        >>> res.to_dict()["whirls"][0]
        [False, None]
        """
        def grid(a):
            return [[_none(v) for v in row] for row in a]
        return {"excitation": self.excitation, "modes_per_plane": self.modes_per_plane,
                "method": self.method,
                "frequencies_hz": self.frequencies_hz.tolist(),
                "a0_m_s2": self.a0_m_s2.tolist(), "max_multiplier": grid(self.max_multiplier),
                "planar_tip_amplitude_mm": grid(self.planar_tip_amplitude_mm),
                "whirls": [[None if not np.isfinite(m) else bool(m > 1.0) for m in row]
                           for row in self.max_multiplier],
                "onset_a0_m_s2": self.onset()}

    def to_xarray(self) -> Any:
        """The grid as an xarray.Dataset (dims a0, frequency).

        Returns
        -------
        xarray.Dataset
            Variables max_multiplier [-] and planar_tip_amplitude [mm] over a0 [m/s^2] and
            frequency [Hz].

        Examples
        --------
        %(grid)s
        >>> res.to_xarray().max_multiplier.dims
        ('a0', 'frequency')
        """
        import xarray as xr

        coords = {"a0": ("a0", self.a0_m_s2, {"units": "m/s^2"}),
                  "frequency": ("frequency", self.frequencies_hz, {"units": "Hz"})}
        return xr.Dataset({"max_multiplier": (("a0", "frequency"), self.max_multiplier),
                           "planar_tip_amplitude": (("a0", "frequency"),
                                                    self.planar_tip_amplitude_mm,
                                                    {"units": "mm"})},
                          coords=coords, attrs={"excitation": self.excitation,
                                                "modes_per_plane": self.modes_per_plane,
                                                "method": self.method})

    def plot(self, ax: Any = None) -> Any:
        """Draw the largest abs(mu) over (f, a0) and the whirling boundary abs(mu) = 1.

        %(plot_ax)s

        Examples
        --------
        %(grid)s
        >>> res.plot().get_xlabel()
        'excitation frequency [Hz]'
        """
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots()
        m = np.ma.masked_invalid(self.max_multiplier)
        pc = ax.pcolormesh(self.frequencies_hz, self.a0_m_s2, m, shading="nearest")
        ax.figure.colorbar(pc, ax=ax, label="largest out-of-plane |multiplier|")
        if len(self.frequencies_hz) > 1 and len(self.a0_m_s2) > 1 and m.count() \
                and m.min() < 1.0 < m.max():
            ax.contour(self.frequencies_hz, self.a0_m_s2, m.filled(0.0), levels=[1.0],
                       colors="w")
        ax.set_xlabel("excitation frequency [Hz]")
        ax.set_ylabel(f"{self.excitation} base acceleration amplitude [m/s^2]")
        ax.set_title("whirling of the planar orbit (|mu| > 1)")
        return ax


def whirl_boundary(config: Config, frequencies_hz, a0_m_s2, excitation: str = "axial",
                   modes: int | None = None, initial_tip_m: float = 1e-3) -> WhirlBoundary:
    """The whirling boundary of an isotropic arm over an (f, a0) grid.

    Parameters
    ----------
    config : Config
        An isotropic arm (`fcrm.whirl.check_isotropic`).
    frequencies_hz : array_like
        Excitation frequencies [Hz], > 0.
    a0_m_s2 : array_like
        Amplitudes [m/s^2], > 0 (axial, or in-plane lateral with ``excitation="lateral"``).
    excitation : {"axial", "lateral"}
        Which base acceleration drives the planar orbit.
    modes : int, optional
        Modes per plane N (default ``config.model.modes``).
    initial_tip_m : float
        In-plane tip deflection [m] each planar orbit search starts from.

    Returns
    -------
    WhirlBoundary
        The largest abs(mu) and the planar amplitude per grid point.

    Examples
    --------
    >>> from fcrm import load_config
    >>> from fcrm.whirl import whirl_boundary
    >>> cfg = load_config(overrides={"beam.section": "round_bar", "beam.diameter": 0.01,
    ...                              "model.modes": 1})
    >>> bool(whirl_boundary(cfg, [5.0], [0.1], excitation="lateral").whirls.any())
    False
    """
    if excitation not in EXCITATIONS:
        raise FcrmInputError(f"excitation: must be one of {', '.join(EXCITATIONS)} "
                             f"(got {excitation!r})")
    f = np.atleast_1d(np.asarray(frequencies_hz, dtype=float))
    a = np.atleast_1d(np.asarray(a0_m_s2, dtype=float))
    if not (np.all(np.isfinite(f)) and np.all(f > 0)):
        raise FcrmInputError("omega: frequencies must be finite and > 0 Hz")
    if not (np.all(np.isfinite(a)) and np.all(a > 0)):
        raise FcrmInputError("a0: amplitudes must be finite and > 0 m/s^2")
    rom3 = build_spatial_rom(config, modes)
    check_out_of_plane(rom3)
    rom = build_rom(config, rom3.modes // 2)
    mu = np.full((a.size, f.size), np.nan)
    amp = np.full((a.size, f.size), np.nan)
    for i, ai in enumerate(a):
        for j, fj in enumerate(f):
            r = _point(rom3, rom, fj, ai, excitation, initial_tip_m)
            if r["max_multiplier"] is not None:
                mu[i, j], amp[i, j] = r["max_multiplier"], r["planar_tip_amplitude_mm"]
    return WhirlBoundary(f, a, mu, amp, excitation, rom.modes)
