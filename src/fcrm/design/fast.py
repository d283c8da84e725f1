"""Fast forms the design loop evaluates: the reduced-order models of one design cached per
payload, and the linear residual of a move in closed form over the arm's eigenvalues.

`modal_move_residual` is the same quantity as `fcrm.shaping.verify.linear_move_residual`
(the linear part of the cubic model, M0 q'' + C q' + K q = -f Ry'', integrated exactly
between the breakpoints of the move, the half peak-to-peak tip deflection over the residual
window), computed without stepping: the move's acceleration is linear on each segment, so
each complex modal coordinate of the first-order system has a closed-form response, summed
over the segments at once; after the move the free response is sampled over the window.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from fcrm._docfill import docfill
from fcrm.config import Config
from fcrm.errors import FcrmInputError

# the Examples' setup: the paper arm with 50 g and a lateral 0.1 m move at 0.5 m/s, 5 m/s^2
_MOVE = (">>> import fcrm\n"
         ">>> from fcrm.design.fast import {name}\n"
         ">>> from fcrm.excitation import point_to_point\n"
         ">>> from fcrm.rom import build_rom\n"
         '>>> rom = build_rom(fcrm.load_config(overrides={{"payload.mass": 0.05}}))\n'
         '>>> move = point_to_point(0.1, 0.5, 5.0, direction="lateral").move')
_doc = docfill(**{f"move_{n}": _MOVE.format(name=n)
                  for n in ("modal_move_residual", "modal_settling_time")})

RESIDUAL_PERIODS = 5      # residual window: mode-1 periods after the move (as fcrm.shaping)
SAMPLES_PER_PERIOD = 80   # samples of the highest mode's period in the window
_SERIES = 1e-4            # |lambda h| below which phi1, phi2 use their series


class RomCache:
    """The reduced-order models of one design, built once per payload.

    Parameters
    ----------
    cfg : Config
        The design's arm.

    Examples
    --------
    >>> import fcrm
    >>> from fcrm.design.fast import RomCache
    >>> cache = RomCache(fcrm.load_config())
    >>> cache.rom(0.05) is cache.rom(0.05)
    True
    """

    def __init__(self, cfg: Config) -> None:
        self.cfg = cfg
        self._roms: dict[tuple[str, float], Any] = {}

    def config(self, payload_kg: float) -> Config:
        """The design's arm with payload.mass = payload_kg [kg] (cached)."""
        key = ("cfg", float(payload_kg))
        if key not in self._roms:
            self._roms[key] = self.cfg.with_overrides({"payload.mass": float(payload_kg)})
        return self._roms[key]

    def rom(self, payload_kg: float) -> Any:
        """fcrm.rom.build_rom of the design at payload_kg [kg] (cached)."""
        key = ("rom", float(payload_kg))
        if key not in self._roms:
            from fcrm.rom import build_rom

            self._roms[key] = build_rom(self.config(payload_kg))
        return self._roms[key]

    def ripple_rom(self, payload_kg: float) -> Any:
        """The linearised arm of the envelope at payload_kg [kg] (cached; see
        fcrm.design.ripple.ripple_rom)."""
        key = ("ripple", float(payload_kg))
        if key not in self._roms:
            from fcrm.design.ripple import ripple_rom

            cp = self.config(payload_kg)
            self._roms[key] = self.rom(payload_kg) if not cp.gravity.active else \
                ripple_rom(cp)
        return self._roms[key]


def mode_set(rom: Any, payload_kg: float) -> Any:
    """fcrm.shaping's ModeSet of a built model (the same as model_modes without a rebuild)."""
    from fcrm.shaping.modes import ModeSet

    p = np.abs(np.asarray(rom.tip_shape) * np.asarray(rom.forcing)) / np.asarray(
        rom.natural_frequencies) ** 2
    return ModeSet(np.asarray(rom.natural_frequencies_hz, float),
                   np.asarray(rom.damping_ratios, float), p / p.sum(), np.zeros(rom.modes),
                   float(payload_kg), "model")


def _phi(lam: np.ndarray, h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """phi1 = int_0^h e^{lam s} ds and phi2 = int_0^h s e^{lam (h - s)} ds, (ns, m)."""
    z = lam[None, :] * h[:, None]
    hh = h[:, None]
    small = np.abs(z) < _SERIES
    zs = np.where(small, 1.0, z)
    em1 = np.expm1(zs)
    phi1 = np.where(small, hh * (1 + z / 2 + z * z / 6), em1 / zs * hh)
    phi2 = np.where(small, hh * hh * (0.5 + z / 6 + z * z / 24), (em1 - zs) / (zs * zs) * hh * hh)
    return phi1, phi2


@_doc
def modal_move_residual(rom: Any, segments: np.ndarray, periods: int = RESIDUAL_PERIODS,
                        samples_per_period: int = SAMPLES_PER_PERIOD) -> float:
    """Linear residual tip vibration [mm] after a lateral move, in closed form.

    Parameters
    ----------
    rom : ReducedOrderModel
        The arm (its linear part: mass, damping, stiffness, forcing, tip shape).
    segments : numpy.ndarray
        The move's (ns, 5) rows (t_start [s], x [m], v [m/s], a [m/s^2], jerk [m/s^3]),
        the last row the rest state at the end (``Move.segments``, shaped or not).
    periods : int
        Mode-1 periods of the residual window after the move's end.
    samples_per_period : int
        Samples per period of the highest mode inside the window.

    Returns
    -------
    float
        Half the peak-to-peak tip deflection [mm] in the window.

    Examples
    --------
    %(move_modal_move_residual)s
    >>> print(f"{modal_move_residual(rom, move.segments):.2f} mm")
    15.15 mm
    """
    lam, w, f = _free_response(rom, segments)
    span = periods / f[0]
    tau = np.linspace(0.0, span, int(math.ceil(span * f[-1] * samples_per_period)) + 1)
    tip = np.real(np.exp(np.outer(tau, lam)) @ w)
    if not np.all(np.isfinite(tip)):
        raise FcrmInputError("motion: linear prediction is not finite")
    return 0.5e3 * float(np.ptp(tip))


def _free_response(rom: Any, segments: np.ndarray) -> tuple[np.ndarray, np.ndarray,
                                                            np.ndarray]:
    """(eigenvalues [1/s], tip weights [m], natural frequencies [Hz]): after the move the
    tip deflection is Re sum_j w_j exp(lambda_j tau), tau [s] from the move's end."""
    seg = np.asarray(segments, float)
    n = rom.modes
    minv = np.linalg.inv(np.asarray(rom.mass, float))
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    a[n:, :n] = -minv @ np.asarray(rom.stiffness, float)
    a[n:, n:] = -minv @ np.asarray(rom.damping, float)
    b = np.concatenate([np.zeros(n), -minv @ np.asarray(rom.forcing, float)])
    lam, vec = np.linalg.eig(a)
    beta = np.linalg.solve(vec, b.astype(complex))
    t = seg[:, 0]
    h = np.diff(t)
    keep = h > 0
    phi1, phi2 = _phi(lam, h[keep])
    drive = seg[:-1][keep, 3][:, None] * phi1 + seg[:-1][keep, 4][:, None] * phi2
    lag = (t[-1] - t[1:][keep])[:, None] * lam[None, :]
    z_end = beta * np.sum(np.exp(lag) * drive, axis=0)
    w = (np.asarray(rom.tip_shape, float) @ vec[:n]) * z_end
    return lam, w, np.asarray(rom.natural_frequencies_hz, float)


def last_exit(t: np.ndarray, tip: np.ndarray, band: float) -> float:
    """The last time [s] |tip| is above band (linear between samples; t[0] if never)."""
    out = np.flatnonzero(np.abs(tip) > band)
    if out.size == 0:
        return float(t[0])
    i = int(out[-1])
    if i + 1 >= t.size:
        return float(t[-1])
    a, b = abs(tip[i]), abs(tip[i + 1])
    return float(t[i] + (t[i + 1] - t[i]) * (a - band) / (a - b)) if a > b else float(t[i])


@_doc
def modal_settling_time(rom: Any, segments: np.ndarray, band_m: float) -> float:
    """Settling time [s] after a lateral move: from the move's end until the envelope of the
    linear tip response, sum_k A_k exp(-zeta_k omega_k tau), falls to band_m [m].

    The envelope bounds the tip deflection (each mode's free vibration is at most its
    amplitude A_k times its decay), so from then on the tip stays within +-band_m; unlike the
    last exit of the oscillating tip itself it is continuous in the design (the peaks leave
    the band one by one). 0 when the envelope starts inside the band.

    Parameters
    ----------
    rom : ReducedOrderModel
        The arm.
    segments : numpy.ndarray
        The move's rows (as `modal_move_residual`).
    band_m : float
        Half width of the band [m], > 0.

    Returns
    -------
    float
        Settling time [s].

    Examples
    --------
    A 1 mm band after a move that leaves 15 mm (ζ = 0.01, f1 = 4.19 Hz: the envelope decays
    as exp(-0.263 t)):

    %(move_modal_settling_time)s
    >>> print(f"{modal_settling_time(rom, move.segments, 1e-3):.2f} s")
    10.47 s
    """
    from scipy.optimize import brentq

    lam, w, _ = _free_response(rom, segments)
    amp, rate = np.abs(w), -np.real(lam)
    if not (np.all(np.isfinite(amp)) and np.all(rate > 0)):
        raise FcrmInputError("motion: the arm's free response does not decay (no damping)")
    keep = amp > 0
    amp, rate = amp[keep], rate[keep]
    if amp.sum() <= band_m:
        return 0.0

    def excess(tau: float) -> float:
        return math.log(float(np.sum(amp * np.exp(-rate * tau)))) - math.log(band_m)

    # every term below band / n there (a little beyond: the sum is not exactly at the band)
    hi = 1.01 * float(np.max(np.log(amp.size * amp / band_m) / rate)) + 1e-9
    return float(brentq(excess, 0.0, hi, xtol=1e-12, rtol=1e-12))
