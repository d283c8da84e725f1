"""A periodic axial base acceleration as (common period, harmonic rows): the form of the
Floquet analyses (fcrm.floquet, fcrm.envelope).

Only the axial components enter: in the linearised equations about the trivial (or static)
solution the lateral base acceleration Ry'' is an additive force, which leaves the variational
equation, hence the Floquet multipliers, unchanged.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from fractions import Fraction

import numpy as np

from fcrm.errors import FcrmInputError
from fcrm.excitation.motion import BaseMotion

# frequency ratios must be p/q with q <= this (the drive ripple's orders allow the same)
MAX_DENOMINATOR = 48
RATIO_RTOL = 1e-9


def periodic_axial(motion: BaseMotion, max_denominator: int = MAX_DENOMINATOR
                   ) -> tuple[float, np.ndarray]:
    """Split a periodic axial base acceleration into its common period and harmonic rows.

    Rx''(t) = sum_i a_i cos(2 pi f_i t + phase_i) with commensurate f_i becomes
    sum_i a_i cos(2 pi k_i t / T + phase_i), T the common (fundamental) period of the axial
    components and k_i >= 1 integers. Lateral components are ignored (see the module).

    Parameters
    ----------
    motion : BaseMotion
        Axial harmonics with frequencies f_i > 0 [Hz] whose ratios are fractions with
        denominator <= `max_denominator` (to 1e-9 relative); no point-to-point move.
    max_denominator : int, default 48
        Largest denominator of a frequency ratio accepted as commensurate.

    Returns
    -------
    period_s : float
        Common period T [s]; exactly 1 / f for one harmonic.
    rows : numpy.ndarray
        (H, 3) rows (k [-], a_k [m/s^2], phase_k [rad]) in the motion's order.

    Raises
    ------
    FcrmInputError
        Naming `excitation`, for a move, no axial harmonic, a zero frequency or
        incommensurate frequencies (no common period).

    Examples
    --------
    >>> from fcrm.excitation import axial, lateral, periodic_axial
    >>> period, rows = periodic_axial(axial(20.0, 10.0) + axial(5.0, 15.0) + lateral(1.0, 3.0))
    >>> print(f"{period:.3f} s", rows[:, 0].tolist())
    0.200 s [2.0, 3.0]
    """
    if not isinstance(motion, BaseMotion):
        raise FcrmInputError(f"excitation: expected a fcrm.excitation.BaseMotion "
                             f"(got {type(motion).__name__})")
    if motion.move is not None:
        raise FcrmInputError("excitation: a point-to-point move is not periodic; the Floquet "
                             "analyses take harmonic axial components only")
    ax = [h for h in motion.harmonics if h[0] == "axial"]
    if not ax:
        raise FcrmInputError("excitation: needs at least one axial harmonic (lateral "
                             "components do not change the multipliers and set no period)")
    freqs = [float(h[2]) for h in ax]
    if min(freqs) <= 0.0:
        raise FcrmInputError("excitation: axial frequencies must be > 0 Hz (a constant axial "
                             "acceleration is a static load: gravity.*)")
    period, ks = common_period(freqs, max_denominator)
    rows = np.array([(k, float(h[1]), float(h[3])) for k, h in zip(ks, ax, strict=True)],
                    dtype=float)
    return period, rows


def common_period(frequencies_hz: Sequence[float], max_denominator: int = MAX_DENOMINATOR
                  ) -> tuple[float, list[int]]:
    """Common (fundamental) period of commensurate frequencies and their integer multiples.

    Parameters
    ----------
    frequencies_hz : sequence of float
        Frequencies f_i > 0 [Hz] whose ratios are fractions with denominator
        <= `max_denominator` (to 1e-9 relative).
    max_denominator : int, default 48
        Largest denominator of a frequency ratio accepted as commensurate.

    Returns
    -------
    period_s : float
        The period T [s] with f_i = k_i / T; exactly 1 / f when all f_i are integer
        multiples of the lowest f.
    multiples : list of int
        The multiples k_i >= 1, in the given order.

    Raises
    ------
    FcrmInputError
        Naming `excitation`, for a frequency <= 0 or incommensurate frequencies.

    Examples
    --------
    >>> from fcrm.excitation import common_period
    >>> common_period([10.0, 15.0])
    (0.2, [2, 3])
    """
    freqs = [float(f) for f in frequencies_hz]
    if not freqs or min(freqs) <= 0.0 or not all(math.isfinite(f) for f in freqs):
        raise FcrmInputError(f"excitation: frequencies must be finite and > 0 Hz (got {freqs})")
    f_min = min(freqs)
    fracs = []
    for f in freqs:
        r = f / f_min
        fr = Fraction(r).limit_denominator(max_denominator)
        if abs(float(fr) - r) > RATIO_RTOL * r:
            raise FcrmInputError(f"excitation: frequencies {f_min:g} and {f:g} Hz are "
                                 f"not commensurate (ratio not p/q with q <= "
                                 f"{max_denominator}): the motion has no common period")
        fracs.append(fr)
    den = 1
    for fr in fracs:
        den = den * fr.denominator // math.gcd(den, fr.denominator)
    nums = [int(fr * den) for fr in fracs]
    g = 0
    for n in nums:
        g = math.gcd(g, n)
    # f_i = f_min n_i / den: fundamental f_min g / den, k_i = n_i / g (one harmonic: T = 1/f)
    period = 1.0 / f_min if den == g else den / (g * f_min)
    return period, [n // g for n in nums]


def single_axial(motion: BaseMotion) -> tuple[float, float] | None:
    """Return (frequency, amplitude) of an axial motion of one zero-phase harmonic.

    The form the single-harmonic Floquet functions take.

    Parameters
    ----------
    motion : BaseMotion
        The base motion.

    Returns
    -------
    tuple of float or None
        (frequency_hz [Hz], a0_m_s2 [m/s^2]) when the axial part is one harmonic
        a0 cos(2 pi f t) and there is no move, else None.

    Examples
    --------
    >>> from fcrm.excitation import axial, single_axial
    >>> single_axial(axial(a0_m_s2=25.0, frequency_hz=14.1))
    (14.1, 25.0)
    """
    if not isinstance(motion, BaseMotion) or motion.move is not None:
        return None
    ax = [h for h in motion.harmonics if h[0] == "axial"]
    if len(ax) != 1 or ax[0][3] != 0.0:
        return None
    return float(ax[0][2]), float(ax[0][1])
