"""Input shapers: pulse trains (amplitudes a_i, times t_i) that the commanded acceleration is
convolved with, their residual vibration and the printer tools' smoothing figures.

Definitions (times in s, frequencies in Hz, damping ratio zeta dimensionless):

* ZV, ZVD (Singer & Seering 1990) and MZV: closed forms with K = exp(-zeta pi / sqrt(1-zeta^2))
  (MZV: exponent 3/4 of it) and the damped period t_d = 1 / (f sqrt(1 - zeta^2)).
* EI, 2-hump EI, 3-hump EI: the damping-dependent polynomial fits of Singhose, Seering &
  Singer (1997) at 5 % tolerable vibration, as Klipper's shaper_defs.py uses them, so the
  numbers compare one to one with the printer tools.
* Residual vibration V(f, zeta) (Singer & Seering's percentage vibration): the amplitude of
  the vibration a unit-gain pulse train leaves in a mode of frequency f and damping zeta,
  relative to one unit impulse (1 = unshaped, 0 = none).
* Smoothing [mm] at acceleration 5000 mm/s^2 and square-corner velocity 5 mm/s and the
  maximum acceleration whose smoothing stays <= 0.12 mm: Klipper's shaper_calibrate.py
  definitions (90-degree and 180-degree corner offsets about the shaper's centre of time).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from fcrm.errors import FcrmInputError
from fcrm.shaping._docs import doc

STANDARD_TYPES = ("zv", "mzv", "zvd", "ei", "2hump_ei", "3hump_ei")
KLIPPER_TYPES = STANDARD_TYPES
ALL_TYPES = STANDARD_TYPES + ("si",)
SMOOTHING_ACCEL_MM_S2 = 5000.0  # Klipper's reference acceleration for the smoothing figure
SCV_MM_S = 5.0                  # Klipper's default square-corner velocity
TARGET_SMOOTHING_MM = 0.12      # Klipper's smoothing limit for the recommended max_accel
EI_TOLERANCE = 0.05             # tolerable vibration of the published EI fits

# Singhose et al. (1997) damping fits: rows per pulse, coefficients of 1, zeta, zeta^2, zeta^3
_HUMP2_T = ((0.0, 0.0, 0.0, 0.0), (0.49890, 0.16270, -0.54262, 6.16180),
            (0.99748, 0.18382, -1.58270, 8.17120), (1.49920, -0.09297, -0.28338, 1.85710))
_HUMP2_A = ((0.16054, 0.76699, 2.26560, -1.22750), (0.33911, 0.45081, -2.58080, 1.73650),
            (0.34089, -0.61533, -0.68765, 0.42261), (0.15997, -0.60246, 1.00280, -0.93145))
_HUMP3_T = ((0.0, 0.0, 0.0, 0.0), (0.49974, 0.23834, 0.44559, 12.4720),
            (0.99849, 0.29808, -2.36460, 23.3990), (1.49870, 0.10306, -2.01390, 17.0320),
            (1.99960, -0.28231, 0.61536, 5.40450))
_HUMP3_A = ((0.11275, 0.76632, 3.29160, -1.44380), (0.23698, 0.61164, -2.57850, 4.85220),
            (0.30008, -0.19062, -2.14560, 0.13744), (0.23775, -0.73297, 0.46885, -2.08650),
            (0.11244, -0.45439, 0.96382, -1.46000))


def check_type(name: str, shaper_type: str, allowed: Sequence[str] = ALL_TYPES) -> str:
    """Validate a shaper type name (raises FcrmInputError naming `name`)."""
    if shaper_type not in allowed:
        raise FcrmInputError(f"{name}: unknown shaper type {shaper_type!r} (choose from "
                             f"{', '.join(allowed)})")
    return shaper_type


def check_frequency(name: str, f: float) -> float:
    """A design frequency [Hz]: finite and > 0."""
    f = float(f)
    if not (math.isfinite(f) and f > 0):
        raise FcrmInputError(f"{name}: must be a frequency > 0 Hz (got {f})")
    return f


def check_damping(name: str, z: float) -> float:
    """A damping ratio in [0, 1)."""
    z = float(z)
    if not (math.isfinite(z) and 0.0 <= z < 1.0):
        raise FcrmInputError(f"{name}: damping ratio must be in [0, 1) (got {z})")
    return z


def check_tolerance(name: str, v: float) -> float:
    """A vibration tolerance in (0, 1)."""
    v = float(v)
    if not (math.isfinite(v) and 0.0 < v < 1.0):
        raise FcrmInputError(f"{name}: must be in (0, 1) (got {v})")
    return v


@doc.result
class Shaper:
    """A positive pulse train: amplitudes a (sum 1), times t_s [s] (t_s[0] = 0, increasing).

    Made by `standard_shaper`, `fcrm.shaping.si_shaper` or `convolve`.

    Parameters
    ----------
    type : str
        ``"zv"``, ..., ``"si"`` (or ``"custom"``; ``"zv*mzv"`` for a convolution).
    t_s : numpy.ndarray
        Pulse times [s], increasing (shifted to start at 0).
    a : numpy.ndarray
        Pulse amplitudes [-] (normalised to sum 1).
    frequencies_hz : tuple of float
        Design frequency [Hz] of each factor (several for a multi-mode shaper made by
        convolution).
    damping : tuple of float
        Design damping ratio [-] of each factor.

    Examples
    --------
    >>> from fcrm.shaping import standard_shaper
    >>> s = standard_shaper("mzv", 10.0)
    >>> print(f"{s.label()}: {s.duration_s:.4f} s, {s.max_accel():.0f} mm/s^2")
    mzv @ 10 Hz: 0.0750 s, 145 mm/s^2
    """

    type: str
    t_s: np.ndarray
    a: np.ndarray
    frequencies_hz: tuple[float, ...]
    damping: tuple[float, ...]

    def __post_init__(self) -> None:
        t = np.asarray(self.t_s, float).ravel()
        a = np.asarray(self.a, float).ravel()
        if t.size == 0 or t.shape != a.shape or not (np.all(np.isfinite(t))
                                                     and np.all(np.isfinite(a))):
            raise FcrmInputError("shaper: need as many finite times as amplitudes")
        if np.any(np.diff(t) < 0) or a.sum() <= 0:
            raise FcrmInputError("shaper: times must increase and amplitudes sum to > 0")
        t = t - t[0]
        a = a / a.sum()
        t.setflags(write=False)
        a.setflags(write=False)
        object.__setattr__(self, "t_s", t)
        object.__setattr__(self, "a", a)
        object.__setattr__(self, "frequencies_hz", tuple(float(f) for f in self.frequencies_hz))
        object.__setattr__(self, "damping", tuple(float(z) for z in self.damping))

    @property
    def duration_s(self) -> float:
        """Time from the first to the last pulse [s] (the delay the shaper adds to a move).

        Returns
        -------
        float
            t_s[-1] [s].

        Examples
        --------
        An undamped ZV shaper lasts half the period, 1 / (2 f):

        >>> from fcrm.shaping import standard_shaper
        >>> standard_shaper("zv", 10.0).duration_s
        0.05
        """
        return float(self.t_s[-1])

    @property
    def is_standard(self) -> bool:
        """One standard (single-mode) shaper, expressible in a printer firmware config.

        Returns
        -------
        bool
            True for one of the standard types at one design frequency.

        Examples
        --------
        >>> from fcrm.shaping import standard_shaper
        >>> zv = standard_shaper("zv", 10.0)
        >>> zv.is_standard, zv.convolve(standard_shaper("zv", 30.0)).is_standard
        (True, False)
        """
        return self.type in STANDARD_TYPES and len(self.frequencies_hz) == 1

    def vibration(self, frequency_hz, damping: float | Sequence[float] = 0.0) -> np.ndarray:
        """Residual vibration V [-] of this pulse train; see `residual_vibration`.

        Parameters
        ----------
        frequency_hz : array_like
            Mode frequencies [Hz].
        damping : float or sequence of float
            Mode damping ratios [-] (scalar or of the shape of `frequency_hz`).

        Returns
        -------
        numpy.ndarray
            V [-] (1: unshaped, 0: none).

        Examples
        --------
        An undamped ZV shaper designed at f0 leaves V = abs(cos(pi f / (2 f0))): none at f0,
        one half at 2 f0 / 3.

        >>> from fcrm.shaping import standard_shaper
        >>> v = standard_shaper("zv", 10.0).vibration([10.0, 20.0 / 3.0])
        >>> print(f"{v[0]:.6f} {v[1]:.6f}")
        0.000000 0.500000
        """
        return residual_vibration(self.t_s, self.a, frequency_hz, damping)

    def convolve(self, other: Shaper) -> Shaper:
        """The multi-mode shaper self * other (pulse times add, amplitudes multiply).

        Parameters
        ----------
        other : Shaper
            The second factor.

        Returns
        -------
        Shaper
            The convolution (coincident pulses merged).

        Examples
        --------
        ZV * ZV at one frequency is ZVD: pulses 1/4, 1/2, 1/4 half a period apart.

        >>> from fcrm.shaping import standard_shaper
        >>> zvd = standard_shaper("zv", 10.0).convolve(standard_shaper("zv", 10.0))
        >>> zvd.t_s.tolist(), zvd.a.tolist()
        ([0.0, 0.05, 0.1], [0.25, 0.5, 0.25])
        """
        t = (self.t_s[:, None] + other.t_s[None, :]).ravel()
        a = (self.a[:, None] * other.a[None, :]).ravel()
        order = np.argsort(t, kind="stable")
        t, a = t[order], a[order]
        # merge pulses closer than 1e-12 of the duration (ZV * ZV at the same frequency)
        keep_t, keep_a = [t[0]], [a[0]]
        tol = 1e-12 * max(float(t[-1]), 1e-300)
        for ti, ai in zip(t[1:], a[1:], strict=True):
            if ti - keep_t[-1] <= tol:
                keep_a[-1] += ai
            else:
                keep_t.append(ti)
                keep_a.append(ai)
        kind = self.type if self.type == other.type else f"{self.type}*{other.type}"
        return Shaper(kind, np.array(keep_t), np.array(keep_a),
                      self.frequencies_hz + other.frequencies_hz, self.damping + other.damping)

    def smoothing(self, accel_mm_s2: float = SMOOTHING_ACCEL_MM_S2,
                  scv_mm_s: float = SCV_MM_S) -> float:
        """Compute Klipper's smoothing [mm] of this shaper; see `shaper_smoothing`.

        Parameters
        ----------
        accel_mm_s2 : float
            Acceleration A of the move [mm/s^2].
        scv_mm_s : float
            Square-corner velocity [mm/s] (Klipper's ``square_corner_velocity``).

        Returns
        -------
        float
            Smoothing [mm] (see `shaper_smoothing`).

        Examples
        --------
        For a two-pulse ZV of duration T the 180-degree offset A T^2 / 8 dominates at
        A = 5000 mm/s^2: 5000 * 0.05^2 / 8 = 1.5625 mm.

        >>> from fcrm.shaping import standard_shaper
        >>> print(f"{standard_shaper('zv', 10.0).smoothing(5000.0):.4f} mm")
        1.5625 mm
        """
        return shaper_smoothing(self.t_s, self.a, accel_mm_s2, scv_mm_s)

    def max_accel(self, scv_mm_s: float = SCV_MM_S,
                  max_smoothing_mm: float = TARGET_SMOOTHING_MM) -> float:
        """Largest acceleration [mm/s^2] whose smoothing stays <= max_smoothing_mm [mm].

        Parameters
        ----------
        %(smoothing_params)s

        Returns
        -------
        float
            Acceleration [mm/s^2] (see `max_acceleration`).

        Examples
        --------
        For a ZV of duration T the 90-degree offset sqrt(2) / 2 (scv + A T / 4) T / 2 sets
        the limit: 0.12 mm at scv = 5 mm/s and T = 0.05 s gives A = 143.06 mm/s^2.

        >>> from fcrm.shaping import standard_shaper
        >>> print(f"{standard_shaper('zv', 10.0).max_accel(5.0, 0.12):.2f} mm/s^2")
        143.06 mm/s^2
        """
        return max_acceleration(self.t_s, self.a, scv_mm_s, max_smoothing_mm)

    def label(self) -> str:
        """Short text, e.g. 'mzv @ 4.19 Hz' or 'zv @ 4.19 Hz * zv @ 34.3 Hz'.

        Returns
        -------
        str
            Type and design frequency [Hz] of each factor.

        Examples
        --------
        >>> from fcrm.shaping import standard_shaper
        >>> standard_shaper("ei", 4.19).label()
        'ei @ 4.19 Hz'
        """
        if self.type == "si":
            return "si @ " + ", ".join(f"{f:.4g}" for f in self.frequencies_hz) + " Hz"
        parts = self.type.split("*")
        if len(parts) != len(self.frequencies_hz):
            parts = [self.type] * len(self.frequencies_hz)
        return " * ".join(f"{p} @ {f:.4g} Hz" for p, f in zip(parts, self.frequencies_hz,
                                                                strict=True))

    def to_dict(self) -> dict:
        """JSON-ready: type, frequencies_hz, damping, pulses {t_s, a}, duration_s.

        Returns
        -------
        dict
            The shaper, times in [s] and frequencies in [Hz].

        Examples
        --------
        >>> from fcrm.shaping import standard_shaper
        >>> standard_shaper("zv", 10.0).to_dict()["pulses"]
        {'t_s': [0.0, 0.05], 'a': [0.5, 0.5]}
        """
        return {"type": self.type, "frequencies_hz": list(self.frequencies_hz),
                "damping": list(self.damping),
                "pulses": {"t_s": self.t_s.tolist(), "a": self.a.tolist()},
                "duration_s": self.duration_s}


def residual_vibration(t_s: ArrayLike, a: ArrayLike, frequency_hz: ArrayLike,
                       damping: ArrayLike = 0.0) -> np.ndarray:
    """Percentage vibration V of a pulse train (Singer & Seering 1990).

    ::

        V = exp(-zeta w t_n) |sum_i a_i exp(zeta w t_i) exp(i w_d t_i)| / sum_i a_i,

    w = 2 pi f, w_d = w sqrt(1 - zeta^2), t_n the last pulse.

    Parameters
    ----------
    t_s, a : array_like
        Pulse times [s] and amplitudes [-].
    frequency_hz : array_like
        Mode frequencies [Hz].
    damping : array_like
        Mode damping ratios [-], broadcast with frequency_hz.

    Returns
    -------
    numpy.ndarray
        V [-] (1: unshaped, 0: no residual vibration), of the broadcast shape.

    Examples
    --------
    >>> from fcrm.shaping import residual_vibration
    >>> v = residual_vibration([0.0, 0.05], [0.5, 0.5], [10.0, 12.0])  # ZV at 10 Hz
    >>> print(f"{v[0]:.1e} at 10 Hz, {v[1]:.3f} at 12 Hz")
    6.1e-17 at 10 Hz, 0.309 at 12 Hz
    """
    t = np.asarray(t_s, float)
    a = np.asarray(a, float)
    f, z = np.broadcast_arrays(np.asarray(frequency_hz, float), np.asarray(damping, float))
    w = 2.0 * np.pi * f[..., None]
    zz = z[..., None]
    wd = w * np.sqrt(1.0 - zz * zz)
    decay = np.exp(-zz * w * (t[-1] - t))
    s = np.sum(a * decay * np.sin(wd * t), axis=-1)
    c = np.sum(a * decay * np.cos(wd * t), axis=-1)
    return np.hypot(s, c) / a.sum()


@doc
def shaper_smoothing(t_s, a, accel_mm_s2: float = SMOOTHING_ACCEL_MM_S2,
                     scv_mm_s: float = SCV_MM_S) -> float:
    """Compute Klipper's smoothing [mm] of a pulse train.

    The max of the 180-degree offset sum a_i (A/2)(t_i - ts)^2 and the 90-degree offset
    sqrt(2) sum_{t_i >= ts} a_i (scv + (A/2)(t_i - ts))(t_i - ts), ts = sum a_i t_i the
    centre of time (amplitudes normalised to sum 1).

    %(pulses)s
    accel_mm_s2 : float
        Acceleration A [mm/s^2].
    scv_mm_s : float
        Square-corner velocity scv [mm/s].

    Returns
    -------
    float
        Smoothing [mm].

    Examples
    --------
    >>> from fcrm.shaping import shaper_smoothing, standard_shaper
    >>> s = standard_shaper("mzv", 10.0)
    >>> print(f"{shaper_smoothing(s.t_s, s.a):.4f} mm")
    2.0594 mm
    """
    t = np.asarray(t_s, float)
    w = np.asarray(a, float) / np.sum(a)
    dt = t - float(np.sum(w * t))
    half = 0.5 * accel_mm_s2
    late = dt >= 0
    off90 = math.sqrt(2.0) * float(np.sum(w[late] * (scv_mm_s + half * dt[late]) * dt[late]))
    off180 = float(np.sum(w * half * dt * dt))
    return max(off90, off180)


@doc
def max_acceleration(t_s, a, scv_mm_s: float = SCV_MM_S,
                     max_smoothing_mm: float = TARGET_SMOOTHING_MM) -> float:
    """Largest acceleration A [mm/s^2] with shaper_smoothing(A, scv) <= max_smoothing_mm.

    Both offsets are affine in A, so A follows in closed form (Klipper bisects the same
    function).

    %(pulses)s
    %(smoothing_params)s

    Returns
    -------
    float
        A [mm/s^2]; 0 when the square-corner term alone exceeds the limit, inf for one pulse.

    Examples
    --------
    >>> from fcrm.shaping import max_acceleration, standard_shaper
    >>> s = standard_shaper("mzv", 10.0)
    >>> print(f"{max_acceleration(s.t_s, s.a):.0f} mm/s^2")
    145 mm/s^2
    """
    if not (math.isfinite(max_smoothing_mm) and max_smoothing_mm > 0):
        raise FcrmInputError(f"max_smoothing: must be > 0 mm (got {max_smoothing_mm})")
    t = np.asarray(t_s, float)
    w = np.asarray(a, float) / np.sum(a)
    dt = t - float(np.sum(w * t))
    late = dt >= 0
    c180 = 0.5 * float(np.sum(w * dt * dt))
    c90 = math.sqrt(2.0) * 0.5 * float(np.sum(w[late] * dt[late] ** 2))
    s90 = math.sqrt(2.0) * scv_mm_s * float(np.sum(w[late] * dt[late]))
    lim = [max_smoothing_mm / c180 if c180 > 0 else math.inf]
    if s90 >= max_smoothing_mm and c90 >= 0 and s90 > 0:
        return 0.0
    lim.append((max_smoothing_mm - s90) / c90 if c90 > 0 else math.inf)
    return float(min(lim))


def _damped(f: float, z: float) -> tuple[float, float]:
    """(K, t_d): the per-half-cycle decay exp(-zeta pi / sqrt(1-zeta^2)) and the damped
    period [s]."""
    df = math.sqrt(1.0 - z * z)
    return math.exp(-z * math.pi / df), 1.0 / (f * df)


def _poly(rows, z: float) -> np.ndarray:
    return np.array([c0 + z * (c1 + z * (c2 + z * c3)) for c0, c1, c2, c3 in rows])


def standard_shaper(shaper_type: str, frequency_hz: float, damping: float = 0.0) -> Shaper:
    """One standard input shaper.

    Parameters
    ----------
    shaper_type : {"zv", "mzv", "zvd", "ei", "2hump_ei", "3hump_ei"}
        ZV / MZV / ZVD in closed form; the EI family from the damping-dependent fits at 5 %
        tolerable vibration (Singhose, Seering & Singer 1997; Klipper's shaper_defs.py).
    frequency_hz : float
        Design frequency [Hz], > 0.
    damping : float
        Design damping ratio [-], in [0, 1).

    Returns
    -------
    Shaper
        Amplitudes normalised to sum 1, times [s] from 0.

    Examples
    --------
    >>> from fcrm.shaping import standard_shaper
    >>> s = standard_shaper("zv", 10.0)
    >>> s.t_s.tolist(), s.a.tolist()
    ([0.0, 0.05], [0.5, 0.5])
    """
    check_type("type", shaper_type, STANDARD_TYPES)
    f = check_frequency("frequency", frequency_hz)
    z = check_damping("damping", damping)
    k, td = _damped(f, z)
    if shaper_type == "zv":
        a, t = [1.0, k], [0.0, 0.5 * td]
    elif shaper_type == "zvd":
        a, t = [1.0, 2.0 * k, k * k], [0.0, 0.5 * td, td]
    elif shaper_type == "mzv":
        k = math.exp(-0.75 * z * math.pi / math.sqrt(1.0 - z * z))
        a1 = 1.0 - 1.0 / math.sqrt(2.0)
        a, t = [a1, (math.sqrt(2.0) - 1.0) * k, a1 * k * k], [0.0, 0.375 * td, 0.75 * td]
    elif shaper_type == "ei":
        v = EI_TOLERANCE
        a1 = (0.24968 + 0.24961 * v) + ((0.80008 + 1.23328 * v)
                                        + (0.49599 + 3.17316 * v) * z) * z
        a3 = (0.25149 + 0.21474 * v) + ((-0.83249 + 1.41498 * v)
                                        + (0.85181 - 4.90094 * v) * z) * z
        t2 = 0.4999 + (((0.46159 + 8.57843 * v) * v) + (((4.26169 - 108.644 * v) * v)
                                                        + ((1.75601 + 336.989 * v) * v) * z)
                       * z) * z
        a, t = [a1, 1.0 - a1 - a3, a3], [0.0, t2 * td, td]
    elif shaper_type == "2hump_ei":
        a, t = _poly(_HUMP2_A, z), _poly(_HUMP2_T, z) / f
    else:
        a, t = _poly(_HUMP3_A, z), _poly(_HUMP3_T, z) / f
    return Shaper(shaper_type, np.array(t, float), np.array(a, float), (f,), (z,))


def convolve(shapers: Sequence[Shaper]) -> Shaper:
    """Multi-mode shaper: the convolution of the given pulse trains (order irrelevant).

    Parameters
    ----------
    shapers : sequence of Shaper
        At least one shaper.

    Returns
    -------
    Shaper
        The convolution; its duration [s] is the sum of the factors'.

    Examples
    --------
    >>> from fcrm.shaping import convolve, standard_shaper
    >>> s = convolve([standard_shaper("zv", 4.0), standard_shaper("zv", 30.0)])
    >>> print(f"{s.label()}: {s.duration_s:.4f} s")
    zv @ 4 Hz * zv @ 30 Hz: 0.1417 s
    """
    if not shapers:
        raise FcrmInputError("shapers: need at least one shaper")
    out = shapers[0]
    for s in shapers[1:]:
        out = out.convolve(s)
    return out


def klipper_config(shaper: Shaper, axis: str = "x") -> str | None:
    """The [input_shaper] section for Klipper, or None unless one standard shaper.

    Parameters
    ----------
    shaper : Shaper
        The shaper.
    axis : str
        Printer axis of the keys (``"x"``, ``"y"``).

    Returns
    -------
    str or None
        The config text (frequency in [Hz]), None for a multi-mode or SI shaper.

    Examples
    --------
    >>> from fcrm.shaping import klipper_config, standard_shaper
    >>> print(klipper_config(standard_shaper("mzv", 10.0)))
    [input_shaper]
    shaper_type_x: mzv
    shaper_freq_x: 10.000
    damping_ratio_x: 0
    """
    if not shaper.is_standard:
        return None
    return (f"[input_shaper]\nshaper_type_{axis}: {shaper.type}\n"
            f"shaper_freq_{axis}: {shaper.frequencies_hz[0]:.3f}\n"
            f"damping_ratio_{axis}: {shaper.damping[0]:.4g}")
