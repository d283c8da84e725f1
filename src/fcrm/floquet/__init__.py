"""Floquet stability of the trivial solution of the linearised N-mode model.

    M0 q'' + C q' + (K - a(t) G) q = 0,   a(t) = Rx''(t) = a0 cos(Omega t)  [m/s^2]

(cubic and inertia terms vanish on linearisation; lateral forcing does not change the stability
of the trivial solution). The monodromy matrix over one excitation period is computed by a
compiled fixed-step Taylor series of order 32 in unit-mass coordinates, with the step count set
by the fastest rate of the system (highest mode) and the period. Wide grids (>= 32 a0 lanes per
Omega row) use amplitude-polynomial propagators instead: within a row every lane sees the same
excitation shape, so the propagator over a sub-interval is a polynomial in a0 whose
coefficients are computed once per row (a-posteriori tail check), and each lane costs a Horner
evaluation and a compiled Hessenberg-QR for ``max |mu|``. An excitation that is odd under a
half-period shift (cos, or only odd harmonics of the period) needs the coefficients over half
the period only: the second half is the first at the opposite amplitude. Multipliers mu: the
trivial solution is asymptotically stable iff ``max |mu| < 1``. Method, accuracy and speed:
docs/floquet.md.

Every function takes the excitation as a `fcrm.excitation.BaseMotion` (``excitation=``, or
in place of the frequency / amplitude positionals), e.g.
``max_multiplier(rom, excitation=fcrm.excitation.axial(a0_m_s2=25.0, frequency_hz=8.38))``: one
axial harmonic or a sum of axial harmonics with commensurate frequencies (a drive ripple
spectrum); the Floquet period is their common period (`fcrm.excitation.periodic_axial`).
Lateral components are ignored: in the linearised equations they are an additive force, which
leaves the variational equation and hence the multipliers unchanged. A point-to-point move or
incommensurate frequencies (no common period) are refused. The older forms (frequency_hz,
a0_m_s2) and (period_s, (k, a_k, phase_k) rows) give the same numbers bit for bit.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from fcrm.errors import FcrmInputError
from fcrm.excitation import BaseMotion, periodic_axial, single_axial
from fcrm.floquet._chart import StabilityChart, UnstableRegion, label_regions, stability_chart
from fcrm.floquet._core import DEFAULT_ORDER, evaluate, prepare
from fcrm.floquet._docs import doc
from fcrm.rom_types import ReducedOrderModel

__all__ = [
    "StabilityChart", "UnstableRegion", "monodromy", "floquet_multipliers", "max_multiplier",
    "max_exponent", "max_multiplier_grid", "stability_chart", "periodic_max_multiplier",
    "periodic_max_multiplier_batch", "label_regions",
]


def _check_pos(name: str, v: float) -> float:
    v = float(v)
    if not math.isfinite(v) or v <= 0:
        raise FcrmInputError(f"{name}: must be finite and > 0 (got {v})")
    return v


def _check_nonneg(name: str, v: float) -> float:
    v = float(v)
    if not math.isfinite(v) or v < 0:
        raise FcrmInputError(f"{name}: must be finite and >= 0 (got {v})")
    return v


def _harm_cos(frequency_hz: float) -> np.ndarray:
    return np.array([[2 * np.pi * frequency_hz, 1.0, 0.0]])


def _either(first, second, excitation, motion_first: bool, both: str):
    """(first, excitation): a motion passed in place of the first positional (motion_first)
    moves to excitation; excitation together with either positional raises `both`."""
    if motion_first:
        first, excitation = (None, first) if excitation is None else (first, excitation)
    if excitation is not None and (first is not None or second is not None):
        raise FcrmInputError(both)
    return first, excitation


def _resolve(frequency_hz, a0_m_s2, excitation):
    """(period [s], harmonic rows (omega, a, phase), lane amplitude, frequency or None) from
    the positional (frequency_hz, a0_m_s2) or a BaseMotion (in their place or excitation=)."""
    frequency_hz, excitation = _either(
        frequency_hz, a0_m_s2, excitation, isinstance(frequency_hz, BaseMotion),
        "excitation: give either excitation (a BaseMotion) or frequency_hz and a0_m_s2, not both")
    if excitation is not None:
        period, rows = periodic_axial(excitation)  # validates: naming excitation
        one = single_axial(excitation)
        if one is None:
            return period, _harmonics(period, rows), 1.0, None
        frequency_hz, a0_m_s2 = one  # one zero-phase harmonic: exactly the positional form
    elif frequency_hz is None or a0_m_s2 is None:
        raise FcrmInputError("frequency_hz, a0_m_s2: both required (or excitation=BaseMotion)")
    f = _check_pos("frequency_hz", frequency_hz)
    a = _check_nonneg("a0_m_s2", a0_m_s2)
    return 1.0 / f, _harm_cos(f), a, f


@doc
def monodromy(rom: ReducedOrderModel, frequency_hz: float | BaseMotion | None = None,
              a0_m_s2: float | None = None, *, excitation: BaseMotion | None = None,
              order: int = DEFAULT_ORDER, step_factor: float = 1.0) -> np.ndarray:
    """Compute the monodromy matrix over one excitation period T = 1/frequency_hz [s].

    The state is x = [q, q'] (q in m kg^0.5, q' in m kg^0.5 / s) for
    Rx'' = a0_m_s2 cos(2 pi f t) [m/s^2].

    %(params, rom, excitation)s
    %(steps)s

    Returns
    -------
    numpy.ndarray
        (2N, 2N) monodromy matrix [-] mapping x(0) to x(T); non-finite on overflow.

    Examples
    --------
    >>> import numpy as np
    %(arm)s
    >>> phi = floquet.monodromy(rom, 8.38, 0.0)  # unexcited: det = exp(-2 zeta w T)
    >>> w, z = rom.natural_frequencies[0], rom.damping_ratios[0]
    >>> bool(np.isclose(np.linalg.det(phi), np.exp(-2 * z * w / 8.38)))
    True
    """
    period, harm, a, _ = _resolve(frequency_hz, a0_m_s2, excitation)
    p = prepare(rom)
    _, mono, _ = evaluate(p, np.array([period]), [harm], np.array([[a]]), order=order,
                          keep=True, step_factor=step_factor, lanes=1)
    n = p.n
    t = np.zeros((2 * n, 2 * n))
    t[:n, :n] = t[n:, n:] = p.v
    ti = np.zeros_like(t)
    ti[:n, :n] = ti[n:, n:] = p.vinv
    return t @ mono[0, 0] @ ti


@doc
def floquet_multipliers(rom: ReducedOrderModel, frequency_hz: float | BaseMotion | None = None,
                        a0_m_s2: float | None = None, *,
                        excitation: BaseMotion | None = None, **kw) -> np.ndarray:
    """Floquet multipliers (2N, complex, dimensionless), sorted by decreasing modulus.

    %(params, rom, excitation)s
    **kw
        ``order`` and ``step_factor`` of `monodromy`.

    Returns
    -------
    numpy.ndarray
        The 2N complex multipliers over one period 1/f [-]; all inf when the solution
        overflows within the period (unbounded, as `max_multiplier`).

    Examples
    --------
    >>> import fcrm
    >>> from fcrm import floquet
    >>> rom = fcrm.build_rom(fcrm.load_config(overrides={"payload.mass": 0.05}), modes=2)
    >>> mu = floquet.floquet_multipliers(rom, 8.38, 25.0)
    >>> print(f"max |mu| = {abs(mu[0]):.4f}")
    max |mu| = 1.0642
    """
    mono = monodromy(rom, frequency_hz, a0_m_s2, excitation=excitation, **kw)
    if not np.all(np.isfinite(mono)):
        # overflow within one period: unbounded, reported as |mu| = inf as by max_multiplier
        # (README: an unbounded result is never an exception)
        return np.full(mono.shape[0], complex(np.inf, 0.0))
    mu = np.linalg.eigvals(mono)
    return mu[np.argsort(-np.abs(mu), kind="stable")]


@doc
def max_multiplier(rom: ReducedOrderModel, frequency_hz: float | BaseMotion | None = None,
                   a0_m_s2: float | None = None, *,
                   excitation: BaseMotion | None = None) -> float:
    """Largest Floquet multiplier modulus [-] (inf if the solution overflows in one period).

    %(params, rom, excitation)s

    Returns
    -------
    float
        The largest ``|mu|`` over one period 1/f: > 1 means the straight arm is unstable.

    Examples
    --------
    %(arm_all)s
    >>> mu = floquet.max_multiplier(rom, 8.38, 20.0)
    >>> bool(mu > 1)  # inside the 2 f1 tongue: unstable
    True
    >>> motion = fcrm.excitation.axial(a0_m_s2=20.0, frequency_hz=8.38)
    >>> floquet.max_multiplier(rom, excitation=motion) == mu  # the same computation
    True
    """
    period, harm, a, _ = _resolve(frequency_hz, a0_m_s2, excitation)
    res, _ = evaluate(prepare(rom), np.array([period]), [harm], np.array([[a]]), lanes=1)
    return float(res[0, 0])


@doc
def max_exponent(rom: ReducedOrderModel, frequency_hz: float | BaseMotion | None = None,
                 a0_m_s2: float | None = None, *,
                 excitation: BaseMotion | None = None) -> float:
    """Largest characteristic (Floquet) exponent Re(lambda) = f ln max|mu| [1/s].

    (ln max|mu| / T for a multi-harmonic excitation of common period T [s].)

    %(params, rom, excitation)s

    Returns
    -------
    float
        The growth rate [1/s] of the fastest-growing solution (< 0: it decays).

    Examples
    --------
    %(arm_all)s
    >>> rate = floquet.max_exponent(rom, 8.38, 25.0)
    >>> print(f"growth rate {rate:.3f} 1/s")
    growth rate 0.522 1/s
    """
    period, _, _, f = _resolve(frequency_hz, a0_m_s2, excitation)
    mu = max_multiplier(rom, frequency_hz, a0_m_s2, excitation=excitation)
    return f * math.log(mu) if f is not None else math.log(mu) / period


@doc
def max_multiplier_grid(rom: ReducedOrderModel,
                        frequencies_hz: Sequence[float] | Sequence[Sequence[BaseMotion]]
                        | None = None, a0_m_s2: Sequence[float] | None = None, *,
                        excitation: Sequence[Sequence[BaseMotion]] | None = None,
                        order: int = DEFAULT_ORDER, step_factor: float = 1.0) -> np.ndarray:
    """Compute the largest ``|multiplier|`` on a grid of frequencies x amplitudes.

    Parameters
    ----------
    %(rom)s
    frequencies_hz : sequence of float, optional
        Excitation frequencies f [Hz], > 0.
    a0_m_s2 : sequence of float, optional
        Axial base acceleration amplitudes [m/s^2], >= 0.
    excitation : sequence of sequence of BaseMotion, optional
        Instead of the two axes: an (NF, NA) grid of one-harmonic axial motions,
        ``[[axial(a0_m_s2=a, frequency_hz=f) for a in amplitudes] for f in frequencies]``
        (one frequency per row, one amplitude per column); may be passed in place of
        frequencies_hz.
    %(steps)s

    Returns
    -------
    numpy.ndarray
        (NF, NA) largest ``|mu|`` [-]; > 1 is unstable, inf unbounded within one period.

    Examples
    --------
    >>> import numpy as np
    %(arm)s
    >>> mu = floquet.max_multiplier_grid(rom, [8.0, 8.38], [0.0, 25.0])
    >>> w, z = rom.natural_frequencies[0], rom.damping_ratios[0]
    >>> bool(np.isclose(mu[0, 0], np.exp(-z * w / 8.0)))  # a0 = 0: free decay over 1/f
    True
    """
    frequencies_hz, excitation = _either(
        frequencies_hz, a0_m_s2, excitation, _has_motion(frequencies_hz),
        "excitation: give either excitation (a grid of BaseMotions) or frequencies_hz and "
        "a0_m_s2, not both")
    if excitation is not None:
        frequencies_hz, a0_m_s2 = _motion_grid(excitation)
    elif frequencies_hz is None or a0_m_s2 is None:
        raise FcrmInputError("frequencies_hz, a0_m_s2: both required (or excitation=...)")
    f = np.asarray(frequencies_hz, float).ravel()
    a = np.asarray(a0_m_s2, float).ravel()
    for v in f:
        _check_pos("frequencies_hz", v)
    for v in a:
        _check_nonneg("a0_m_s2", v)
    if f.size == 0 or a.size == 0:
        raise FcrmInputError("frequencies_hz, a0_m_s2: need at least one value each")
    res, _ = evaluate(prepare(rom), 1.0 / f, [_harm_cos(x) for x in f],
                      np.broadcast_to(a, (f.size, a.size)), order=order, step_factor=step_factor)
    return res


def _has_motion(x) -> bool:
    """Whether x is a BaseMotion or a (nested) list / tuple holding one."""
    if isinstance(x, BaseMotion):
        return True
    return isinstance(x, list | tuple) and len(x) > 0 and any(_has_motion(v) for v in x)


def _motion_grid(excitation) -> tuple[list[float], list[float]]:
    """(frequencies [Hz], amplitudes [m/s^2]) of an (NF, NA) nested sequence of one-harmonic
    axial motions that form a frequency x amplitude grid."""
    msg = ("excitation: max_multiplier_grid takes an (NF, NA) nested sequence of one "
           "zero-phase axial harmonic each (fcrm.excitation.axial), one frequency per row and "
           "one amplitude per column")
    if not (isinstance(excitation, list | tuple) and excitation
            and all(isinstance(r, list | tuple) and r for r in excitation)):
        raise FcrmInputError(msg)
    cells = [[single_axial(m) for m in r] for r in excitation]
    if any(c is None for r in cells for c in r) or len({len(r) for r in cells}) != 1:
        raise FcrmInputError(msg)
    f = [r[0][0] for r in cells]
    a = [c[1] for c in cells[0]]
    if any(c != (fi, aj) for r, fi in zip(cells, f, strict=True)
           for c, aj in zip(r, a, strict=True)):
        raise FcrmInputError(msg)
    return f, a


def _harmonics(period: float, axial_harmonics) -> np.ndarray:
    h = np.asarray(axial_harmonics, float)
    if h.ndim != 2 or h.shape[1] != 3 or h.shape[0] == 0:
        raise FcrmInputError("axial_harmonics: expected a sequence of (k, amplitude, phase)")
    if not np.all(np.isfinite(h)):
        raise FcrmInputError("axial_harmonics: values must be finite")
    k = h[:, 0]
    if np.any(k <= 0) or np.any(np.abs(k - np.round(k)) > 1e-12):
        raise FcrmInputError("axial_harmonics: harmonic orders k must be positive integers")
    return np.column_stack([2 * np.pi * np.round(k) / period, h[:, 1], h[:, 2]])


@doc
def periodic_max_multiplier(rom: ReducedOrderModel, period_s: float | BaseMotion | None = None,
                            axial_harmonics: Sequence[tuple[float, float, float]] | None = None,
                            *, excitation: BaseMotion | None = None) -> float:
    """Compute the largest ``|multiplier|`` for a periodic axial base acceleration.

    Rx''(t) = sum_k a_k cos(2 pi k t / period_s + phase_k); one Floquet computation over the
    common period.

    Parameters
    ----------
    %(rom)s
    period_s : float or BaseMotion, optional
        Common period [s], > 0.
    axial_harmonics : sequence of (float, float, float), optional
        (k, a_k [m/s^2], phase_k [rad]) with integer k >= 1.
    excitation : BaseMotion, optional
        Instead of (period_s, axial_harmonics): a sum of axial harmonics with commensurate
        frequencies, e.g. ``axial(20.0, 10.0) + axial(5.0, 20.0)``; the period is their common
        period and k_i = f_i T (`fcrm.excitation.periodic_axial`). Lateral parts are
        ignored; a move or incommensurate frequencies are refused. May be passed in place of
        period_s.

    Returns
    -------
    float
        Largest ``|mu|`` over one period [-]; > 1 is unstable.

    Examples
    --------
    %(arm)s
    >>> mu = floquet.periodic_max_multiplier(rom, 1 / 8.38, [(1, 25.0, 0.0)])
    >>> bool(abs(mu - floquet.max_multiplier(rom, 8.38, 25.0)) < 1e-9)  # one harmonic: same
    True
    >>> from fcrm.excitation import axial
    >>> two = axial(a0_m_s2=25.0, frequency_hz=8.38) + axial(a0_m_s2=5.0, frequency_hz=16.76)
    >>> mu2 = floquet.periodic_max_multiplier(rom, excitation=two)  # period 1 / 8.38 s
    >>> mu2 == floquet.periodic_max_multiplier(rom, 1 / 8.38, [(1, 25.0, 0.0), (2, 5.0, 0.0)])
    True
    """
    period_s, excitation = _either(
        period_s, axial_harmonics, excitation, isinstance(period_s, BaseMotion),
        "excitation: give either excitation (a BaseMotion) or period_s and axial_harmonics, "
        "not both")
    if excitation is not None:
        return float(periodic_max_multiplier_batch(rom, excitation=[excitation])[0])
    if period_s is None or axial_harmonics is None:
        raise FcrmInputError("period_s, axial_harmonics: both required (or excitation=...)")
    return float(periodic_max_multiplier_batch(rom, [period_s], [axial_harmonics])[0])


@doc
def periodic_max_multiplier_batch(rom: ReducedOrderModel,
                                  periods_s: Sequence[float] | Sequence[BaseMotion]
                                  | None = None, axial_harmonics=None, *,
                                  excitation: Sequence[BaseMotion] | None = None
                                  ) -> np.ndarray:
    """Compute `periodic_max_multiplier` for many periods at once (parallel over cores).

    Parameters
    ----------
    %(rom)s
    periods_s : sequence of float, optional
        Periods [s], > 0.
    axial_harmonics : sequence, optional
        One (H, 3) spec of (k, a_k [m/s^2], phase_k [rad]) shared by all periods, or a list
        of one spec per period.

    excitation : sequence of BaseMotion, optional
        Instead of (periods_s, axial_harmonics): one periodic axial motion per point, each
        with its own common period (as `periodic_max_multiplier`); may be passed in place
        of periods_s.

    Returns
    -------
    numpy.ndarray
        (len(periods_s),) largest ``|mu|`` [-].

    Examples
    --------
    %(arm)s
    >>> mu = floquet.periodic_max_multiplier_batch(rom, [1 / 8.38, 1 / 8.0], [(1, 25.0, 0.0)])
    >>> (mu > 1).tolist()
    [True, False]
    """
    periods_s, excitation = _either(
        periods_s, axial_harmonics, excitation, _has_motion(periods_s),
        "excitation: give either excitation (BaseMotions) or periods_s and axial_harmonics, "
        "not both")
    if excitation is not None:
        motions = [excitation] if isinstance(excitation, BaseMotion) else list(excitation)
        if not motions:
            raise FcrmInputError("excitation: need at least one BaseMotion")
        split = [periodic_axial(m) for m in motions]
        periods_s, axial_harmonics = [t for t, _ in split], [r for _, r in split]
    elif periods_s is None or axial_harmonics is None:
        raise FcrmInputError("periods_s, axial_harmonics: both required (or excitation=...)")
    per = np.asarray(periods_s, float).ravel()
    for v in per:
        _check_pos("period_s", v)
    h = np.asarray(axial_harmonics, dtype=object if _ragged(axial_harmonics) else float)
    specs = [axial_harmonics] * per.size if (h.dtype != object and h.ndim == 2) \
        else list(axial_harmonics)
    if len(specs) != per.size:
        raise FcrmInputError("axial_harmonics: need one spec per period or one shared spec")
    harms = [_harmonics(t, s) for t, s in zip(per, specs, strict=True)]
    res, _ = evaluate(prepare(rom), per, harms, np.ones((per.size, 1)), lanes=1)
    return res[:, 0]


def _ragged(x) -> bool:
    try:
        np.asarray(x, float)
        return False
    except ValueError:
        return True
