"""The arm's modes as a shaper sees them: frequencies [Hz], damping ratios and the tip
participation of each mode, from the model (any payload) or from a measured record."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fcrm.config import Config
from fcrm.errors import FcrmInputError

PARTICIPATION_THRESHOLD = 0.01  # a mode matters when its tip participation exceeds 1 %


@dataclass(frozen=True, eq=False)
class ModeSet:
    """Modes 1..N at one payload: frequencies_hz (N,) [Hz], damping (N,) [-], participation
    (N,) [-] (share of the quasi-static tip deflection under a lateral base acceleration,
    ``|phi_k(L) f_k| / omega_k^2`` normalised to sum 1), frequency_sd_hz (N,) [Hz] (0 for the
    model), payload_kg [kg] or None, source ("model", "record", "record+model")."""

    frequencies_hz: np.ndarray
    damping: np.ndarray
    participation: np.ndarray
    frequency_sd_hz: np.ndarray
    payload_kg: float | None
    source: str

    @property
    def modes(self) -> int:
        """Number of modes N."""
        return int(self.frequencies_hz.size)

    def mattering(self, threshold: float = PARTICIPATION_THRESHOLD) -> np.ndarray:
        """Boolean mask (N,): tip participation above threshold."""
        return self.participation > threshold


def _participation(rom) -> np.ndarray:
    # lateral base acceleration a excites mode k with the static modal deflection
    # f_k a / omega_k^2 (mass-normalised modes); at the tip it is scaled by phi_k(L)
    p = np.abs(np.asarray(rom.tip_shape) * np.asarray(rom.forcing)) / rom.natural_frequencies**2
    return p / p.sum()


def model_modes(config: Config, payload_kg: float | None = None,
                modes: int | None = None) -> ModeSet:
    """Modes of the config's arm (payload_kg [kg] replaces payload.mass when given), from the
    reduced-order model's linear part (fcrm.rom.build_rom: modal frequencies of fcrm.modal,
    damping ratios of the config)."""
    from fcrm.rom import build_rom

    cfg = config
    if payload_kg is not None:
        m = float(payload_kg)
        if not (math.isfinite(m) and m >= 0):
            raise FcrmInputError(f"payloads: masses must be >= 0 kg (got {payload_kg})")
        cfg = config.with_overrides({"payload.mass": m})
    rom = build_rom(cfg, modes=modes or cfg.model.modes)
    n = rom.modes
    return ModeSet(np.asarray(rom.natural_frequencies_hz, float),
                   np.asarray(rom.damping_ratios, float), _participation(rom), np.zeros(n),
                   float(cfg.payload.mass), "model")


def axial_frequencies(config: Config, acceleration_m_s2: float, payload_kg: float | None = None,
                      modes: int | None = None) -> np.ndarray:
    """Linear frequencies [Hz] of the arm under a constant axial base acceleration
    Rx'' = acceleration_m_s2 [m/s^2]: eigenvalues of (K - Rx'' G, M0) of the model (the axial
    inertia load softens the arm for Rx'' > 0 and stiffens it for Rx'' < 0). NaN for a mode
    that buckles (negative stiffness)."""
    from fcrm.rom import build_rom

    cfg = config if payload_kg is None else config.with_overrides(
        {"payload.mass": float(payload_kg)})
    rom = build_rom(cfg, modes=modes or cfg.model.modes)
    a = float(acceleration_m_s2)
    if not math.isfinite(a):
        raise FcrmInputError(f"acceleration: must be finite (got {acceleration_m_s2})")
    k = np.asarray(rom.stiffness) - a * np.asarray(rom.parametric)
    w2 = np.sort(np.linalg.eigvals(np.linalg.solve(rom.mass, k)).real)
    return np.where(w2 > 0, np.sqrt(np.abs(w2)), np.nan) / (2 * np.pi)


def identify_record(record_path, **identify_kw):
    """Read and identify a measured record (fcrm.measure.read_record, identify_modes);
    returns the ModeIdentification (.modes, .details["band_hz"])."""
    from fcrm import measure

    rec = measure.read_record(record_path)
    ident = measure.identify_modes(rec, **identify_kw)
    if not ident.modes:
        raise FcrmInputError(f"record: no mode identified in {record_path}")
    return ident


def record_band_hz(ident) -> tuple[float, float]:
    """The frequency band [Hz] the identification searched."""
    lo, hi = ident.details.get("band_hz", (0.0, math.inf))
    return float(lo), float(hi)


def record_modes(ident) -> ModeSet:
    """Modes of the record alone. With no model there is no participation to weigh them:
    every identified mode counts as one that matters (equal shares)."""
    found = sorted(ident.modes, key=lambda m: m.index)
    f = np.array([m.frequency_hz for m in found], float)
    return ModeSet(f, np.array([m.damping_ratio for m in found], float),
                   np.full(f.size, 1.0 / f.size),
                   np.array([m.frequency_sd_hz for m in found], float), None, "record")


def calibrated_modes(config: Config, ident, payloads_kg=None,
                     modes: int | None = None) -> list[ModeSet]:
    """The record calibrates, the model carries the payload dependence: each identified mode
    is matched to the model mode nearest in log-frequency at the config's payload (the one
    the record was taken with; within a factor 1.5), which gets the ratio f_record / f_model
    applied at every payload, the record's damping and its relative standard deviation.
    Model modes without a match keep the model's values. payloads_kg: masses [kg] (default:
    the config's payload)."""
    base = model_modes(config, None, modes)
    ratio = np.ones(base.modes)
    damping = base.damping.copy()
    rel_sd = np.zeros(base.modes)
    matched = 0
    for m in ident.modes:
        k = int(np.argmin(np.abs(np.log(base.frequencies_hz / m.frequency_hz))))
        if abs(math.log(base.frequencies_hz[k] / m.frequency_hz)) <= math.log(1.5):
            ratio[k] = m.frequency_hz / base.frequencies_hz[k]
            damping[k] = m.damping_ratio
            rel_sd[k] = m.frequency_sd_hz / m.frequency_hz
            matched += 1
    if matched == 0:
        raise FcrmInputError("record: none of its modes is within a factor 1.5 of a mode of "
                             "the model at payload.mass; check the config or the record")
    out = []
    for mass in ([None] if payloads_kg is None else payloads_kg):
        s = base if mass is None else model_modes(config, mass, modes)
        f = s.frequencies_hz * ratio
        out.append(ModeSet(f, damping, s.participation, f * rel_sd, s.payload_kg,
                           "record+model"))
    return out
