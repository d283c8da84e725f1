"""The envelope over (speed, payload): grids checked, per payload a ROM, then multipliers,
margins, tip response and labelled bands (see fcrm.envelope for the method)."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from fcrm.config import Config
from fcrm.envelope._bands import bands_for, candidates
from fcrm.envelope._forced import lateral_tip_response
from fcrm.envelope._margin import max_multipliers, ripple_margin
from fcrm.envelope._result import UNSTABLE, Envelope
from fcrm.envelope._spectrum import axial_specs, harmonic_label, harmonic_multiples
from fcrm.errors import FcrmInputError


def _grid(name: str, values, positive: bool, min_size: int) -> np.ndarray:
    a = np.asarray(values, float).ravel()
    if a.size < min_size:
        raise FcrmInputError(f"{name}: need at least {min_size} values (got {a.size})")
    if not np.all(np.isfinite(a)):
        raise FcrmInputError(f"{name}: values must be finite")
    if positive and np.any(a <= 0):
        raise FcrmInputError(f"{name}: values must be > 0 (got {a.min()})")
    if not positive and np.any(a < 0):
        raise FcrmInputError(f"{name}: values must be >= 0 (got {a.min()})")
    if a.size > 1 and np.any(np.diff(a) <= 0):
        raise FcrmInputError(f"{name}: values must be strictly increasing")
    return a



def operating_envelope(config: Config, speeds_m_s: Sequence[float],
                       payloads_kg: Sequence[float], *, modes: int | None = None,
                       margin_cap: float = 1e3, refine_bands: bool = True,
                       nonlinear: bool = True, rom_builder=None) -> Envelope:
    """Operating envelope of `config`'s arm and drive over traverse speed and payload.

    Parameters
    ----------
    config : Config
        The arm and its drive (``drive.screw_lead`` [m/rev], ``drive.pole_pairs``,
        ``drive.harmonics``: the ripple spectrum).
    speeds_m_s : sequence of float
        Traverse speeds [m/s], strictly increasing, > 0.
    payloads_kg : sequence of float
        Payload masses [kg], strictly increasing, >= 0.
    modes : int, optional
        Number of modes (default ``config.model.modes``).
    margin_cap : float
        Ripple margins above this factor [-] are reported as inf.
    refine_bands : bool
        Refine the edges of the forbidden speed bands (regula falsi in v).
    nonlinear : bool
        Near a lateral resonance, use the multiple-scales primary resonance for the tip.
    rom_builder : callable, optional
        ``rom_builder(config) -> ReducedOrderModel`` replaces fcrm.rom.build_rom (used for
        hand-built models); it receives the config with payload.mass set.

    Returns
    -------
    Envelope
        ``max_multiplier``, ``margin``, ``tip_amplitude_mm`` [mm] on the (speed, payload)
        grid and the labelled ``forbidden_bands``.

    Examples
    --------
    >>> import fcrm
    >>> from fcrm.envelope import operating_envelope
    >>> env = operating_envelope(fcrm.load_config(), [0.1, 0.15], [0.05])
    >>> bands = env.forbidden_bands
    """
    speeds = _grid("speeds_m_s", speeds_m_s, True, 1)
    payloads = _grid("payloads_kg", payloads_kg, False, 1)
    if not (math.isfinite(margin_cap) and margin_cap > 1):
        raise FcrmInputError(f"margin_cap: must be finite and > 1 (got {margin_cap})")
    gravity = rom_builder is None and config.gravity.active
    if rom_builder is None:
        from fcrm.rom import build_rom

        def rom_builder(c):
            return build_rom(c, modes=modes)
    den, mult = harmonic_multiples(config)
    periods, specs = axial_specs(config, speeds)
    axial = [i for i, h in enumerate(config.drive.harmonics) if h.direction == "axial"]
    names = [harmonic_label(config, i + 1) for i in range(len(config.drive.harmonics))]
    nv, nm = speeds.size, payloads.size
    mu = np.empty((nv, nm))
    margin = np.empty((nv, nm))
    lin, bound, best = (np.empty((nv, nm)) for _ in range(3))
    flag = np.zeros((nv, nm), bool)
    freqs, bands, primary = [], [], []
    for j, m in enumerate(payloads):
        cfg = config.with_overrides({"payload.mass": float(m)})
        direct = None
        if gravity:
            # about the static equilibrium: prestressed, sagged arm (fcrm.gravity)
            from fcrm.envelope._primary import primary_speed_bands
            from fcrm.gravity.sag import sag_model

            sm = sag_model(cfg, modes)
            rom, direct = sm.linear_rom(), sm.direct_axial
            primary += primary_speed_bands(sm, cfg, speeds, float(m))
        else:
            rom = rom_builder(cfg)
        freqs.append(np.asarray(rom.natural_frequencies_hz, float))
        mu[:, j] = max_multipliers(rom, periods, specs)
        margin[:, j] = ripple_margin(rom, periods, specs, mu[:, j], margin_cap)
        lin[:, j], bound[:, j], best[:, j], flag[:, j] = lateral_tip_response(
            rom, cfg, speeds, nonlinear, direct_axial=direct)
        cands = candidates(freqs[-1], mult, axial, den, config.drive.screw_lead)
        bands += bands_for(rom, cfg, speeds, mu[:, j], m, cands, names, refine_bands)
    tip = np.where(mu > UNSTABLE, np.nan, best)  # unbounded: NaN (README convention)
    harms = tuple({"index": i + 1, "label": names[i], "order": h.order,
                   "reference": h.reference, "direction": h.direction,
                   "acceleration_m_s2": h.acceleration, "speed_ripple": h.speed_ripple,
                   "phase_rad": h.phase, "multiple": int(mult[i]), "denominator": den}
                  for i, h in enumerate(config.drive.harmonics))
    nmax = max(len(f) for f in freqs)
    fr = np.full((nm, nmax), np.nan)
    for j, f in enumerate(freqs):
        fr[j, :len(f)] = f
    for a in (mu, margin, tip, lin, bound, flag, fr):
        a.setflags(write=False)
    return Envelope(speeds, payloads, mu, margin, tip, lin, bound, flag, fr, tuple(bands),
                    float(config.drive.screw_lead), int(config.drive.pole_pairs), harms,
                    float(margin_cap), tuple(primary))
