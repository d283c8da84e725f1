"""The whirling chart of an arm in both planes from the one-to-one modulation equations
(`fcrm.whirl.one_to_one`): fast, axial excitation near 2 f_k (docs/spatial.md)."""

from __future__ import annotations

import numpy as np

from fcrm.config import Config
from fcrm.errors import FcrmInputError
from fcrm.whirl.boundary import WhirlBoundary
from fcrm.whirl.modulation import one_to_one


def whirl_boundary_multiple_scales(config: Config, frequencies_hz, a0_m_s2, mode: int = 1,
                                   modes: int | None = 1) -> WhirlBoundary:
    """The whirling chart over an (f, a0) grid from the modulation equations.

    Axial excitation near 2 f_k: the planar orbit of the larger amplitude and exp(lambda 2 pi /
    nu) of the largest out-of-plane exponent lambda as its multiplier (NaN: no in-plane
    response).

    Parameters
    ----------
    config : Config
        An arm the nonlinear model in both planes takes (`fcrm.whirl.check_isotropic`).
    frequencies_hz : float or array_like
        Axial excitation frequencies [Hz], > 0.
    a0_m_s2 : float or array_like
        Amplitudes of the axial base acceleration [m/s^2], > 0.
    mode : int, default 1
        The mode k, 1-based, resonant in both planes.
    modes : int, optional
        Modes per plane N of the model the coefficients come from (default 1).

    Returns
    -------
    WhirlBoundary
        The multipliers (a0, f) and the planar tip amplitudes [mm], method
        ``multiple-scales``.

    Examples
    --------
    >>> from fcrm import load_config
    >>> from fcrm.whirl import whirl_boundary_multiple_scales
    >>> cfg = load_config(overrides={"beam.section": "rect_tube", "beam.width": 0.0195,
    ...     "beam.height": 0.02, "beam.wall": 0.0015, "beam.length": 0.8, "beam.material":
    ...     "aluminium_6061",
    ...     "payload.mass": 0.1, "damping.ratio": 0.003})
    >>> res = whirl_boundary_multiple_scales(cfg, [40.2], [250.0, 300.0])
    >>> res.whirls[:, 0].tolist()
    [False, True]
    """
    eq = one_to_one(config, mode, modes)
    f = np.atleast_1d(np.asarray(frequencies_hz, dtype=float))
    a = np.atleast_1d(np.asarray(a0_m_s2, dtype=float))
    if not (np.all(np.isfinite(f)) and np.all(f > 0)):
        raise FcrmInputError("omega: frequencies must be finite and > 0 Hz")
    if not (np.all(np.isfinite(a)) and np.all(a > 0)):
        raise FcrmInputError("a0: amplitudes must be finite and > 0 m/s^2")
    mu = np.full((a.size, f.size), np.nan)
    amp = np.full((a.size, f.size), np.nan)
    for i, ai in enumerate(a):
        for j, fj in enumerate(f):
            lam = eq.whirl_exponent(fj, ai)
            if lam is None:
                continue
            big = max(eq.planar_amplitudes(fj, ai, 0), key=abs)
            mu[i, j] = np.exp(lam * 2.0 / fj)  # response period 2 / f
            amp[i, j] = 1e3 * abs(big * eq.tip_shape[0])
    return WhirlBoundary(f, a, mu, amp, "axial", int(eq.meta["modes_per_plane"]),
                         method="multiple-scales")
