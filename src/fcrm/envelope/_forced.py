"""Forced tip response to the drive's lateral ripple (linear, with the nonlinear primary
resonance near a mode)."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from fcrm.config import Config
from fcrm.envelope._spectrum import drive_spectrum, harmonic_multiples
from fcrm.errors import FcrmInputError
from fcrm.excitation import BaseMotion, common_period
from fcrm.rom_types import ReducedOrderModel

NL_WINDOW = 10.0  # nonlinear primary resonance within this many half-power bandwidths


def _half_peak_to_peak(w: np.ndarray, mult: np.ndarray) -> np.ndarray:
    """Half peak-to-peak over one period of s(theta) = Re sum_j w[..., j] exp(i m_j theta):
    sampled extrema (64 samples per period of the highest harmonic) polished by Newton steps on
    s'(theta) = 0 with the analytic derivatives (converged to round-off)."""
    if w.shape[-1] == 1:
        return np.abs(w[..., 0])
    m = mult.astype(float)
    ns = int(64 * max(int(mult.max()), 1))
    th = 2 * np.pi * np.arange(ns) / ns
    sig = np.real(w @ np.exp(1j * np.outer(m, th)))  # (..., ns)

    def extreme(sign):
        t = th[np.argmax(sign * sig, axis=-1)]
        for _ in range(6):
            e = np.exp(1j * t[..., None] * m)
            d1 = np.real(np.sum(1j * m * w * e, axis=-1))
            d2 = np.real(np.sum(-(m**2) * w * e, axis=-1))
            t = t - np.where(d2 != 0, d1 / np.where(d2 == 0, 1.0, d2), 0.0)
        return sign * np.real(np.sum(w * np.exp(1j * t[..., None] * m), axis=-1))

    return 0.5 * (extreme(1.0) + extreme(-1.0))


def lateral_tip_response(rom: ReducedOrderModel, config: Config | None = None,
                         speeds_m_s: np.ndarray | None = None, nonlinear: bool = True,
                         direct_axial: np.ndarray | None = None, *,
                         excitation: Sequence[BaseMotion] | None = None
                         ) -> tuple[np.ndarray, ...]:
    """Forced tip response [mm] to the drive's lateral ripple at each traverse speed.

    Parameters
    ----------
    rom : ReducedOrderModel
        The arm's reduced-order model.
    config : Config
        The drive (lead, pole pairs, ripple harmonics) whose lateral harmonics force the arm.
    speeds_m_s : numpy.ndarray
        Traverse speeds [m/s], > 0.
    nonlinear : bool
        Near a mode (within NL_WINDOW half-power bandwidths) correct the linear amplitude by
        the multiple-scales primary resonance.
    direct_axial : numpy.ndarray, optional
        The sag's G q0 [kg^1/2] (fcrm.gravity.sag): the axial harmonics then force the arm
        directly with a G q0 as well.
    excitation : sequence of BaseMotion, optional
        Instead of (config, speeds_m_s): one harmonic base motion per point (e.g.
        `drive_motion` at each speed); every motion has its harmonics' directions in the same
        order (no move), and the lateral ones (with `direct_axial` all of them) are
        commensurate. The same numbers as the drive form for `drive_motion` (to round-off
        where the forcing harmonics' fundamental differs from the drive's).

    Returns
    -------
    linear : numpy.ndarray
        Linear tip response, half peak-to-peak [mm], per speed.
    bound : numpy.ndarray
        Sum of the harmonic amplitudes [mm] (upper bound of `linear`).
    best : numpy.ndarray
        Best estimate [mm]: `linear` with the nonlinear correction near resonance.
    nonlinear : numpy.ndarray of bool
        Whether the nonlinear correction was used at that speed.

    Examples
    --------
    >>> import fcrm
    >>> from fcrm.envelope import lateral_tip_response
    >>> cfg = fcrm.load_config()
    >>> linear, bound, best, flag = lateral_tip_response(fcrm.build_rom(cfg), cfg, [0.5])
    >>> print(f"{best[0]:.4f} mm")
    0.0053 mm
    """
    if excitation is not None:
        if config is not None or speeds_m_s is not None:
            raise FcrmInputError("excitation: give either excitation (BaseMotions) or config "
                                 "and speeds_m_s, not both")
        return _response(rom, *_motion_harmonics(excitation, direct_axial is not None),
                         nonlinear, direct_axial)
    if config is None or speeds_m_s is None:
        raise FcrmInputError("config, speeds_m_s: both required (or excitation=...)")
    den, mult = harmonic_multiples(config)
    speeds = np.asarray(speeds_m_s, float)
    lat = [i for i, h in enumerate(config.drive.harmonics) if h.direction == "lateral"
           or direct_axial is not None]
    nv = speeds.size
    if not lat:
        return _response(rom, np.zeros((nv, 0)), None, [], [], nonlinear, direct_axial)
    spec = [drive_spectrum(config, v) for v in speeds]
    f = np.array([[spec[k][i].frequency_hz for i in lat] for k in range(nv)])
    b = np.array([[spec[k][i].amplitude_m_s2 * np.exp(1j * spec[k][i].phase) for i in lat]
                  for k in range(nv)])
    is_lat = [config.drive.harmonics[i].direction == "lateral" for i in lat]
    return _response(rom, f, b, is_lat, [mult[lat]] * nv, nonlinear, direct_axial)


def _motion_harmonics(excitation, with_axial: bool) -> tuple:
    """(f (K, H) [Hz], b (K, H) complex [m/s^2], is_lateral (H,), multiples per point) of
    the forcing harmonics (lateral; with_axial: all) of K motions of one layout."""
    motions = [excitation] if isinstance(excitation, BaseMotion) else list(excitation)
    if not motions or not all(isinstance(m, BaseMotion) for m in motions):
        raise FcrmInputError("excitation: expected a sequence of fcrm.excitation.BaseMotion")
    if any(m.move is not None for m in motions):
        raise FcrmInputError("excitation: a point-to-point move has no steady tip response; "
                             "lateral_tip_response takes harmonic components only")
    sel = [[h for h in m.harmonics if h[0] == "lateral" or with_axial] for m in motions]
    layout = [h[0] for h in sel[0]]
    if any([h[0] for h in hs] != layout for hs in sel):
        raise FcrmInputError("excitation: every motion needs the same harmonics' directions "
                             "in the same order")
    nv = len(motions)
    if not layout:
        return np.zeros((nv, 0)), None, [], []
    f = np.array([[float(h[2]) for h in hs] for hs in sel])
    b = np.array([[float(h[1]) * np.exp(1j * float(h[3])) for h in hs] for hs in sel])
    mult = [np.array(common_period(fk)[1], dtype=np.int64) for fk in f]
    return f, b, [d == "lateral" for d in layout], mult


def _response(rom: ReducedOrderModel, f: np.ndarray, b: np.ndarray | None, is_lat: list,
              mult: list, nonlinear: bool, direct_axial: np.ndarray | None
              ) -> tuple[np.ndarray, ...]:
    """Tip response (linear, bound, best, nonlinear flag) to forcing harmonics of frequency
    f (K, H) [Hz] and complex amplitude b (K, H) [m/s^2] (integer multiples mult[k])."""
    nv = f.shape[0]
    zero = np.zeros(nv)
    if f.shape[1] == 0:
        return zero, zero.copy(), zero.copy(), np.zeros(nv, bool)
    w = 2 * np.pi * f
    dyn = (rom.stiffness[None, None] - (w**2)[..., None, None] * rom.mass[None, None]
           + 1j * w[..., None, None] * rom.damping[None, None])
    force = np.array([-rom.forcing if lat_i else np.asarray(direct_axial) for lat_i in is_lat],
                     dtype=complex)  # (H, N)
    rhs = np.broadcast_to(force[None, :, :, None], dyn.shape[:-1] + (1,))
    q = np.linalg.solve(dyn, rhs)[..., 0]
    wtip = 1e3 * (q @ rom.tip_shape) * b  # complex tip amplitude [mm]
    if all(np.array_equal(m, mult[0]) for m in mult):
        linear = _half_peak_to_peak(wtip, mult[0])
    else:  # a different harmonic layout per point
        linear = np.array([_half_peak_to_peak(wtip[k:k + 1], mult[k])[0] for k in range(nv)])
    bound = np.abs(wtip).sum(axis=-1)
    best = linear.copy()
    flag = np.zeros(nv, bool)
    if nonlinear:
        from fcrm.perturbation import mode_coefficients, primary_resonance

        for p in range(rom.modes):
            c = mode_coefficients(rom, p + 1)
            if c.mu <= 0 or c.forcing_gain == 0:
                continue
            near = (np.abs(w - c.omega) <= NL_WINDOW * c.mu) & (np.abs(b) > 0)
            near &= np.array(is_lat, bool)[None, :]
            for k, j in zip(*np.nonzero(near), strict=True):
                ay = float(abs(b[k, j]))
                pr = primary_resonance(rom, p + 1, ay, [float(f[k, j])])
                a_nl = max(float(np.max(br.tip_amplitude_mm)) for br in pr.branches)
                F = abs(c.forcing_gain * ay) / (2 * c.omega)
                a_lin = float(c.tip_mm(F / math.hypot(w[k, j] - c.omega, c.mu)))
                best[k] += a_nl - a_lin
                flag[k] = True
    return linear, bound, best, flag

