"""Floquet under the ripple spectrum: the largest multiplier and the ripple margin ladder."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from fcrm._docfill import docfill
from fcrm.envelope._roots import _illinois, _log_mu
from fcrm.errors import FcrmInputError
from fcrm.excitation import BaseMotion, periodic_axial
from fcrm.rom_types import ReducedOrderModel

# the ripple Parameters; Examples: the one-mode paper arm, 0.5 m/s^2 axial ripple at 2 f1
doc = docfill(ripples="""\
Parameters
----------
rom : ReducedOrderModel
    The arm's reduced-order model.
periods_s : numpy.ndarray
    Common period T [s] of each ripple, shape (K,).
specs : sequence of numpy.ndarray
    Per period, the axial harmonics as rows (multiple m [-], amplitude a [m/s^2],
    phase [rad]) of the base acceleration sum a cos(2 pi m t / T + phase).""",
              one_mode=(">>> import numpy as np\n"
                        ">>> import fcrm\n"
                        ">>> rom = fcrm.build_rom(fcrm.load_config(), modes=1)\n"
                        ">>> f1 = rom.natural_frequencies_hz[0]\n"
                        ">>> ripple = [np.array([[1.0, 0.5, 0.0]])]  # (multiple, a, phase)"))


def _periods_specs(periods_s, specs, excitation) -> tuple[np.ndarray, list[np.ndarray]]:
    """(periods [s], rows) from the (periods_s, specs) form or a sequence of BaseMotions."""
    if excitation is None:
        if periods_s is None or specs is None:
            raise FcrmInputError("periods_s, specs: both required (or excitation=...)")
        return np.asarray(periods_s, float), specs
    if periods_s is not None or specs is not None:
        raise FcrmInputError("excitation: give either excitation (BaseMotions) or periods_s "
                             "and specs, not both")
    motions = [excitation] if isinstance(excitation, BaseMotion) else list(excitation)
    if not motions:
        raise FcrmInputError("excitation: need at least one BaseMotion")
    split = [periodic_axial(m) for m in motions]
    return np.array([t for t, _ in split]), [r for _, r in split]


@doc
def max_multipliers(rom: ReducedOrderModel, periods_s: np.ndarray | None = None,
                    specs: Sequence[np.ndarray] | None = None,
                    scale: np.ndarray | float = 1.0, *,
                    excitation: Sequence[BaseMotion] | None = None) -> np.ndarray:
    """Largest Floquet multiplier [-] of the arm under each periodic axial ripple.

    %(ripples)s
    scale : numpy.ndarray or float
        Factor [-] on all amplitudes (scalar or shape (K,)).
    excitation : sequence of BaseMotion, optional
        Instead of (periods_s, specs): one periodic axial motion per point, e.g.
        `drive_motion` at each speed; period and rows from `fcrm.excitation.periodic_axial`
        (the axial harmonics' common period; lateral parts ignored). The same numbers as
        the (periods_s, specs) form where that period is the drive's common period.

    Returns
    -------
    numpy.ndarray
        Largest multiplier modulus [-], shape (K,); overflow within one period gives inf.

    Examples
    --------
    %(one_mode)s
    >>> from fcrm.envelope import max_multipliers
    >>> mu = max_multipliers(rom, np.array([1 / (2 * f1)]), ripple)
    >>> bool(mu[0] < 1)  # below the threshold
    True
    """
    from fcrm.floquet import periodic_max_multiplier_batch

    periods_s, specs = _periods_specs(periods_s, specs, excitation)
    sc = np.broadcast_to(np.asarray(scale, float), periods_s.shape)
    scaled = []
    for s, sp in zip(sc, specs, strict=True):
        sp = np.array(sp, float)
        sp[:, 1] *= s
        scaled.append(sp)
    mu = np.asarray(periodic_max_multiplier_batch(rom, periods_s, scaled), float)
    return np.where(np.isfinite(mu), mu, np.inf)



@doc
def ripple_margin(rom: ReducedOrderModel, periods_s: np.ndarray | None = None,
                  specs: Sequence[np.ndarray] | None = None, mu1: np.ndarray | None = None,
                  cap: float = 1e3, *,
                  excitation: Sequence[BaseMotion] | None = None) -> np.ndarray:
    """Factor [-] by which all axial ripple amplitudes can grow before the arm goes unstable.

    The first crossing of multiplier 1 on the ladder 2^j (stable points climb, unstable ones
    descend), refined by regula falsi in log(scale) to rtol 1e-7.

    %(ripples)s
    mu1 : numpy.ndarray, optional
        Largest multipliers at scale 1 if already computed (`max_multipliers`).
    cap : float
        Margins above this factor [-] are reported as inf.
    excitation : sequence of BaseMotion, optional
        Instead of (periods_s, specs): one periodic axial motion per point (as
        `max_multipliers`); the margin does not depend on which multiple of the period is
        used (``|mu|`` over n periods is ``|mu|^n``, crossing 1 at the same scale).

    Returns
    -------
    numpy.ndarray
        Margin [-], shape (K,): < 1 where the ripple already destabilises the arm; inf
        above `cap` or with no axial ripple.

    Examples
    --------
    %(one_mode)s
    >>> from fcrm.envelope import ripple_margin
    >>> margin = ripple_margin(rom, np.array([1 / (2 * f1)]), ripple)
    >>> bool(1 < margin[0] < np.inf)
    True
    """
    periods_s, specs = _periods_specs(periods_s, specs, excitation)
    n = periods_s.size
    mu1 = max_multipliers(rom, periods_s, specs) if mu1 is None else np.asarray(mu1, float)
    out = np.full(n, np.inf)
    has = np.array([np.any(np.asarray(s, float)[:, 1] != 0) for s in specs], bool)
    y1 = _log_mu(mu1)
    lo, hi = np.full(n, np.nan), np.full(n, np.nan)
    ylo, yhi = np.full(n, np.nan), np.full(n, np.nan)
    # stable points: climb s = 2, 4, ... ; unstable: descend s = 1/2, 1/4, ...
    up = np.flatnonzero(has & (y1 < 0))
    lo[up], ylo[up] = 0.0, y1[up]
    for j in range(1, int(math.ceil(math.log2(cap))) + 1):
        if up.size == 0:
            break
        y = _log_mu(max_multipliers(rom, periods_s[up], [specs[i] for i in up], 2.0**j))
        hit = y >= 0
        hi[up[hit]], yhi[up[hit]] = j * math.log(2), y[hit]
        lo[up[~hit]], ylo[up[~hit]] = j * math.log(2), y[~hit]
        up = up[~hit]
    down = np.flatnonzero(has & (y1 >= 0))
    hi[down], yhi[down] = 0.0, y1[down]
    for j in range(1, 60):
        if down.size == 0:
            break
        y = _log_mu(max_multipliers(rom, periods_s[down], [specs[i] for i in down], 2.0**-j))
        hit = y < 0
        lo[down[hit]], ylo[down[hit]] = -j * math.log(2), y[hit]
        hi[down[~hit]], yhi[down[~hit]] = -j * math.log(2), y[~hit]
        down = down[~hit]
    br = np.flatnonzero(np.isfinite(lo) & np.isfinite(hi))
    if br.size:
        def fun(x, idx):
            rows = br[idx]
            return _log_mu(max_multipliers(rom, periods_s[rows], [specs[i] for i in rows],
                                           np.exp(x)))
        out[br] = np.exp(_illinois(fun, lo[br], hi[br], ylo[br], yhi[br], rtol=1e-7))
    out[out > cap] = np.inf
    return out

