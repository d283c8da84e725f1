"""The arm's modes as a shaper sees them: frequencies [Hz], damping ratios and the tip
participation of each mode, from the model (any payload) or from a measured record."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from fcrm.config import Config
from fcrm.errors import FcrmInputError
from fcrm.shaping._docs import doc

PARTICIPATION_THRESHOLD = 0.01  # a mode matters when its tip participation exceeds 1 %


@doc.result
class ModeSet:
    """Modes 1..N of the arm at one payload, as a shaper sees them.

    Made by `model_modes`, `record_modes` or `calibrated_modes`.

    Parameters
    ----------
    frequencies_hz : numpy.ndarray
        Natural frequencies (N,) [Hz].
    damping : numpy.ndarray
        Damping ratios (N,) [-].
    participation : numpy.ndarray
        Tip participation (N,) [-]: share of the quasi-static tip deflection under a lateral
        base acceleration, ``|phi_k(L) f_k| / omega_k^2`` normalised to sum 1.
    frequency_sd_hz : numpy.ndarray
        Standard deviation of each frequency (N,) [Hz] (0 for the model).
    payload_kg : float or None
        Payload [kg] (None for a record alone).
    source : str
        ``"model"``, ``"record"`` or ``"record+model"``.

    Examples
    --------
    >>> import fcrm
    >>> cfg = fcrm.load_config(overrides={"payload.mass": 0.05})
    >>> from fcrm.shaping import model_modes
    >>> ms = model_modes(cfg)
    >>> print(f"f1 = {ms.frequencies_hz[0]:.3f} Hz, tip share {ms.participation[0]:.4f}")
    f1 = 4.190 Hz, tip share 0.9965
    """

    frequencies_hz: np.ndarray
    damping: np.ndarray
    participation: np.ndarray
    frequency_sd_hz: np.ndarray
    payload_kg: float | None
    source: str

    @property
    def modes(self) -> int:
        """Number of modes N in the set.

        Returns
        -------
        int
            The length of `frequencies_hz`.

        Examples
        --------
        %(ms)s
        >>> ms.modes  # the config's three modes
        3
        """
        return int(self.frequencies_hz.size)

    def mattering(self, threshold: float = PARTICIPATION_THRESHOLD) -> np.ndarray:
        """Boolean mask (N,): tip participation above threshold.

        Parameters
        ----------
        threshold : float
            Tip participation [-] above which a mode matters.

        Returns
        -------
        numpy.ndarray of bool
            Shape (N,).

        Examples
        --------
        Mode 1 carries 99.7 % of the tip's quasi-static deflection, mode 2 0.3 %:

        %(ms)s
        >>> ms.mattering().tolist(), ms.mattering(threshold=0.001).tolist()
        ([True, False, False], [True, True, False])
        """
        return self.participation > threshold


def static_tip_shares(rom) -> np.ndarray:
    """|phi_k(L) f_k| / omega_k^2 [m per m/s^2]: each mode's quasi-static tip deflection under
    a unit lateral base acceleration (mass-normalised modes; `ModeSet.participation` is this
    normalised to sum 1)."""
    return np.abs(np.asarray(rom.tip_shape) * np.asarray(rom.forcing)) / rom.natural_frequencies**2


def _participation(rom) -> np.ndarray:
    p = static_tip_shares(rom)
    return p / p.sum()


def merge_mode_sets(sets: Sequence[ModeSet], weights: Sequence[float]) -> ModeSet:
    """One ModeSet holding the modes of several (e.g. the two bending planes of an arm).

    Parameters
    ----------
    sets : sequence of ModeSet
        The sets, each with participations summing to 1.
    weights : sequence of float
        Each set's weight [-], >= 0: its participations are scaled by it, then all are
        normalised to sum 1.

    Returns
    -------
    ModeSet
        The modes in the order given; payload and source of the first set.

    Examples
    --------
    >>> import fcrm
    >>> from fcrm.shaping import merge_mode_sets, model_modes
    >>> ms = model_modes(fcrm.load_config())
    >>> both = merge_mode_sets([ms, ms], [3.0, 1.0])
    >>> both.modes, float(both.participation[:3].sum())
    (6, 0.75)
    """
    w = np.concatenate([s.participation * float(k) for s, k in zip(sets, weights, strict=True)])
    return ModeSet(np.concatenate([s.frequencies_hz for s in sets]),
                   np.concatenate([s.damping for s in sets]), w / w.sum(),
                   np.concatenate([s.frequency_sd_hz for s in sets]), sets[0].payload_kg,
                   sets[0].source)


def model_modes(config: Config, payload_kg: float | None = None,
                modes: int | None = None) -> ModeSet:
    """Compute the modes of the config's arm from the reduced-order model's linear part.

    Modal frequencies of fcrm.modal and the config's damping ratios (fcrm.rom.build_rom).

    Parameters
    ----------
    config : Config
        The arm.
    payload_kg : float, optional
        Payload [kg], >= 0, replacing ``payload.mass`` when given.
    modes : int, optional
        Number of modes (default ``config.model.modes``).

    Returns
    -------
    ModeSet
        Frequencies [Hz], damping ratios and tip participation, source ``"model"``.

    Examples
    --------
    >>> import fcrm
    >>> cfg = fcrm.load_config(overrides={"payload.mass": 0.05})
    >>> from fcrm.shaping import model_modes
    >>> print(model_modes(cfg, payload_kg=0.0).frequencies_hz.round(3).tolist())
    [7.086, 44.408, 124.345]
    """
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
    """Linear frequencies [Hz] of the arm under a constant axial base acceleration.

    Eigenvalues of (K - Rx'' G, M0) of the model with Rx'' = acceleration_m_s2: the axial
    inertia load softens the arm for Rx'' > 0 and stiffens it for Rx'' < 0.

    Parameters
    ----------
    config : Config
        The arm.
    acceleration_m_s2 : float
        Constant axial base acceleration Rx'' [m/s^2], finite.
    payload_kg : float, optional
        Payload [kg] replacing ``payload.mass`` when given.
    modes : int, optional
        Number of modes (default ``config.model.modes``).

    Returns
    -------
    numpy.ndarray
        Frequencies [Hz], ascending; NaN for a mode that buckles (negative stiffness).

    Examples
    --------
    >>> import fcrm
    >>> cfg = fcrm.load_config(overrides={"payload.mass": 0.05})
    >>> from fcrm.shaping import axial_frequencies
    >>> print(f"{axial_frequencies(cfg, 20.0)[0]:.3f} Hz")  # 4.190 Hz at rest
    3.985 Hz
    """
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


@doc
def identify_record(record_path, **identify_kw):
    """Read and identify a measured record (fcrm.measure.read_record, identify_modes).

    Parameters
    ----------
    record_path : str or Path
        The record (Klipper CSV, ...; see fcrm.measure.read_record).
    **identify_kw
        Keywords of fcrm.measure.identify_modes (``n_modes``, ...).

    Returns
    -------
    ModeIdentification
        ``.modes`` (frequencies [Hz], damping ratios, standard deviations) and
        ``.details["band_hz"]``.

    Raises
    ------
    FcrmInputError
        When no mode is identified.

    %(ex_tap_ident)s
    >>> print(f"{ident.modes[0].frequency_hz:.2f} Hz")
    104.49 Hz
    """
    from fcrm import measure

    rec = measure.read_record(record_path)
    ident = measure.identify_modes(rec, **identify_kw)
    if not ident.modes:
        raise FcrmInputError(f"record: no mode identified in {record_path}")
    return ident


@doc
def record_band_hz(ident) -> tuple[float, float]:
    """The frequency band [Hz] the identification searched.

    %(ident_param)s

    Returns
    -------
    tuple of float
        (lowest, highest) frequency [Hz].

    %(ex_tap_ident)s
    >>> from fcrm.shaping import record_band_hz
    >>> print("%.1f to %.0f Hz" % record_band_hz(ident))
    1.0 to 160 Hz
    """
    lo, hi = ident.details.get("band_hz", (0.0, math.inf))
    return float(lo), float(hi)


@doc
def record_modes(ident) -> ModeSet:
    """Return the modes of the record alone, as a ModeSet.

    With no model there is no participation to weigh them: every identified mode counts as
    one that matters (equal shares).

    %(ident_param)s

    Returns
    -------
    ModeSet
        Identified frequencies [Hz], damping ratios and their SDs [Hz], source ``"record"``.

    %(ex_tap_ident)s
    >>> from fcrm.shaping import record_modes
    >>> print(f"{record_modes(ident).frequencies_hz[0]:.2f} Hz")
    104.49 Hz
    """
    found = sorted(ident.modes, key=lambda m: m.index)
    f = np.array([m.frequency_hz for m in found], float)
    return ModeSet(f, np.array([m.damping_ratio for m in found], float),
                   np.full(f.size, 1.0 / f.size),
                   np.array([m.frequency_sd_hz for m in found], float), None, "record")


@doc
def calibrated_modes(config: Config, ident, payloads_kg=None,
                     modes: int | None = None) -> list[ModeSet]:
    """Calibrate the model's modes by the record, keeping the model's payload dependence.

    Each identified mode is matched to the model mode nearest in log-frequency at the
    config's payload (the one the record was taken with; within a factor 1.5), which gets the
    ratio f_record / f_model applied at every payload, the record's damping and its relative
    standard deviation. Model modes without a match keep the model's values.

    Parameters
    ----------
    config : Config
        The arm, with the payload the record was taken with.
    ident : ModeIdentification
        The result of `identify_record`.
    payloads_kg : sequence of float, optional
        Payload masses [kg] (default: the config's payload).
    modes : int, optional
        Number of model modes (default ``config.model.modes``).

    Returns
    -------
    list of ModeSet
        One per payload, source ``"record+model"``.

    Raises
    ------
    FcrmInputError
        When no identified mode is within a factor 1.5 of a model mode.

    %(ex_tap_ident)s
    >>> from fcrm.shaping import calibrated_modes
    >>> sets = calibrated_modes(cfg, ident, [0.0, 0.1])
    >>> print([f"{s.frequencies_hz[0]:.3f} Hz" for s in sets])
    ['7.086 Hz', '3.256 Hz']
    """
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
