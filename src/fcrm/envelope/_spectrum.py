"""Drive ripple spectrum: from traverse speed v [m/s] to base-acceleration harmonics.

Motor rotation frequency f_rot = v / lead [Hz]; electrical frequency = pole_pairs * f_rot.
Harmonic of order n and reference r has frequency f = n * f_r; its acceleration amplitude is
the given one [m/s^2] or, for a speed-ripple fraction eps, a = eps * v * 2 pi f (velocity
ripple eps * v at frequency f). All harmonics are integer multiples m of the fundamental
f0 = f_rot / D, where D is the least common denominator of the (rational) orders; the common
period of the base acceleration is T = 1 / f0 = D / f_rot.
"""

from __future__ import annotations

import math
from fractions import Fraction
from typing import NamedTuple

import numpy as np

from fcrm._docfill import docfill
from fcrm.config import Config, Drive
from fcrm.errors import FcrmInputError
from fcrm.excitation import BaseMotion

MAX_DENOMINATOR = 48  # longer common periods are not a useful "periodic ripple"


class DriveHarmonic(NamedTuple):
    """One base-acceleration harmonic of the drive at a traverse speed.

    Parameters
    ----------
    frequency_hz : float
        Frequency f = order x f_ref [Hz].
    amplitude_m_s2 : float
        Base-acceleration amplitude [m/s^2].
    direction : str
        ``"axial"`` or ``"lateral"``.
    phase : float
        Phase [rad].
    order : float
        Order [-] relative to the reference frequency, as configured.
    reference : str
        ``"mechanical"`` (motor rotation) or ``"electrical"`` (pole_pairs x rotation).

    Examples
    --------
    >>> import fcrm
    >>> from fcrm.envelope import drive_spectrum
    >>> first = drive_spectrum(fcrm.load_config(), 0.5)[0]
    >>> print(f"{first.frequency_hz:.1f} Hz, {first.amplitude_m_s2:.3f} m/s^2")
    50.0 Hz, 1.571 m/s^2
    """

    frequency_hz: float
    amplitude_m_s2: float
    direction: str
    phase: float
    order: float
    reference: str

# the Parameters of a drive at a traverse speed
doc = docfill(drive_speed="""\
Parameters
----------
config : Config or Drive
    The drive: screw lead [m/rev], pole pairs and ripple harmonics.
speed_m_s : float
    Traverse speed v [m/s], > 0.""")


def _drive(config: Config | Drive) -> Drive:
    return config.drive if isinstance(config, Config) else config


def harmonic_multiples(config: Config | Drive) -> tuple[int, np.ndarray]:
    """Common denominator D and integer multiples m of the drive harmonics.

    The common period of the ripple is D / f_rot [s]; harmonic i has frequency m_i f_rot / D.

    Parameters
    ----------
    config : Config or Drive
        The drive and its ripple harmonics.

    Returns
    -------
    D : int
        Least common denominator of the (effective, mechanical) orders.
    m : numpy.ndarray of int64
        Multiple of the fundamental f_rot / D of every harmonic, in config order.

    Raises
    ------
    FcrmInputError
        For an order that is not a ratio of integers with denominator <= MAX_DENOMINATOR
        (no common period of useful length).

    Examples
    --------
    >>> import fcrm
    >>> from fcrm.envelope import harmonic_multiples
    >>> den, m = harmonic_multiples(fcrm.load_config())
    >>> den, m.tolist()
    (1, [1, 8, 1])
    """
    drive = _drive(config)
    fracs = []
    for i, h in enumerate(drive.harmonics):
        eff = h.order * (drive.pole_pairs if h.reference == "electrical" else 1)
        fr = Fraction(eff).limit_denominator(MAX_DENOMINATOR)
        if abs(float(fr) - eff) > 1e-9 * eff:
            raise FcrmInputError(
                f"drive.harmonics[{i}].order: {h.order} x f_{h.reference[:4]} is not a ratio of "
                f"integers with denominator <= {MAX_DENOMINATOR}; the ripple has no common "
                "period")
        fracs.append(fr)
    den = 1
    for fr in fracs:
        den = den * fr.denominator // math.gcd(den, fr.denominator)
    return den, np.array([int(fr * den) for fr in fracs], dtype=np.int64)


def _check_speed(speed_m_s: float) -> float:
    v = float(speed_m_s)
    if not math.isfinite(v) or v <= 0:
        raise FcrmInputError(f"speed_m_s: traverse speed must be finite and > 0 m/s (got {v})")
    return v


def rotation_frequency_hz(config: Config | Drive, speed_m_s: float) -> float:
    """Motor rotation frequency f_rot = v / screw_lead [Hz] at traverse speed v [m/s].

    Parameters
    ----------
    config : Config or Drive
        The drive (``screw_lead`` [m/rev]).
    speed_m_s : float
        Traverse speed v [m/s], > 0.

    Returns
    -------
    float
        Rotation frequency [Hz].

    Examples
    --------
    >>> import fcrm
    >>> from fcrm.envelope import rotation_frequency_hz
    >>> print(f"{rotation_frequency_hz(fcrm.load_config(), 0.5):.1f} Hz")
    50.0 Hz
    """
    return _check_speed(speed_m_s) / _drive(config).screw_lead


@doc
def common_period_s(config: Config | Drive, speed_m_s: float) -> float:
    """Common period T [s] of all drive harmonics at traverse speed v [m/s].

    %(drive_speed)s

    Returns
    -------
    float
        T = D / f_rot [s] (see `harmonic_multiples`).

    Examples
    --------
    >>> import fcrm
    >>> from fcrm.envelope import common_period_s, rotation_frequency_hz
    >>> cfg = fcrm.load_config()
    >>> period = common_period_s(cfg, 0.5)  # D = 1 motor turn for the paper's drive
    >>> print(f"{period:.3f} s = {period * rotation_frequency_hz(cfg, 0.5):.0f} turn(s)")
    0.020 s = 1 turn(s)
    """
    den, _ = harmonic_multiples(config)
    return den / rotation_frequency_hz(config, speed_m_s)


def drive_spectrum(config: Config | Drive, speed_m_s: float) -> tuple[DriveHarmonic, ...]:
    """The drive's base-acceleration harmonics at traverse speed v [m/s], in config order.

    Parameters
    ----------
    config : Config or Drive
        The drive: screw lead [m/rev], pole pairs and ripple harmonics.
    speed_m_s : float
        Traverse speed v [m/s], > 0 (the motor turns at v / lead).

    Returns
    -------
    tuple of DriveHarmonic
        Frequency [Hz], amplitude [m/s^2], direction, phase [rad], order and reference of
        each harmonic.

    Examples
    --------
    >>> import fcrm
    >>> from fcrm.envelope import drive_spectrum
    >>> harmonics = drive_spectrum(fcrm.load_config(), 0.5)
    >>> frequencies_hz = [h.frequency_hz for h in harmonics]
    """
    drive = _drive(config)
    v = _check_speed(speed_m_s)
    f_rot = v / drive.screw_lead
    out = []
    for h in drive.harmonics:
        f = h.order * f_rot * (drive.pole_pairs if h.reference == "electrical" else 1)
        a = h.acceleration if h.acceleration is not None else h.speed_ripple * v * 2 * math.pi * f
        out.append(DriveHarmonic(f, float(a), h.direction, float(h.phase), float(h.order),
                                 h.reference))
    return tuple(out)


@doc
def drive_motion(config: Config | Drive, speed_m_s: float) -> BaseMotion:
    """The drive's ripple at traverse speed v [m/s] as a base motion (harmonics only).

    The steady-traverse ripple of `drive_spectrum` as a `fcrm.excitation.BaseMotion`: the
    form every analysis takes (e.g. ``fcrm.floquet.max_multiplier(rom, excitation=...)``,
    `max_multipliers`, `ripple_margin`). The traverse itself (constant speed) adds no base
    acceleration.

    %(drive_speed)s

    Returns
    -------
    BaseMotion
        One harmonic (direction, amplitude [m/s^2], frequency [Hz], phase [rad]) per drive
        harmonic, in config order.

    Examples
    --------
    >>> import fcrm
    >>> from fcrm.envelope import drive_motion
    >>> motion = drive_motion(fcrm.load_config(), 0.5)
    >>> print(f"{len(motion.harmonics)} harmonics, period {motion.period_s * 1e3:.0f} ms")
    3 harmonics, period 20 ms
    """
    v = _check_speed(speed_m_s)
    harms = tuple((h.direction, h.amplitude_m_s2, h.frequency_hz, h.phase)
                  for h in drive_spectrum(config, v))
    return BaseMotion(harms, label=f"drive ripple at {v:g} m/s")


def harmonic_label(config: Config | Drive, index: int) -> str:
    """Short readable name of drive harmonic `index` (1-based), e.g. "elec x2 (axial)"."""
    h = _drive(config).harmonics[index - 1]
    return f"{'mech' if h.reference == 'mechanical' else 'elec'} x{h.order:g} ({h.direction})"


def axial_specs(config: Config | Drive, speeds_m_s: np.ndarray
                ) -> tuple[np.ndarray, list[np.ndarray]]:
    """(periods [s], specs): for each speed the common period and the axial harmonics as rows
    (multiple m, amplitude [m/s^2], phase [rad]) for fcrm.floquet.periodic_max_multiplier.

    With no axial harmonic the spec is one zero-amplitude row (pure damped decay)."""
    den, mult = harmonic_multiples(config)
    periods, specs = [], []
    for v in np.asarray(speeds_m_s, float):
        spec = drive_spectrum(config, v)
        rows = [(float(m), h.amplitude_m_s2, h.phase) for m, h in zip(mult, spec, strict=True)
                if h.direction == "axial"]
        periods.append(den / rotation_frequency_hz(config, v))
        specs.append(np.array(rows if rows else [(1.0, 0.0, 0.0)], float))
    return np.array(periods), specs
