"""Brute-force frequency sweeps: step the excitation frequency up and / or down, continuing
the state from the previous frequency, so jumps and hysteresis show. Independent chains
(directions x amplitudes) run in parallel over cores (numba prange)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np
from numba import prange

from fcrm.errors import FcrmInputError
from fcrm.simulate.core import LARGE_AMPLITUDE_FRACTION
from fcrm.simulate.integrators import OK
from fcrm.simulate.rhs import model_tuple
from fcrm.simulate.steady import (
    NRES,
    R_AMP,
    R_CONV,
    R_H,
    R_MULT,
    R_QUASI,
    R_STATUS,
    _norm2,
    steady_kernel,
)


@numba.njit(cache=True, parallel=True)
def sweep_kernel(mdl: tuple, nharm: int, seg: np.ndarray, rip: np.ndarray, mv: np.ndarray,
                 freqs: np.ndarray, a0: np.ndarray, lat: float, y0: np.ndarray, use_rk4: bool,
                 spp: int, rtol: float, atol: float, tip_limit: float, min_periods: int,
                 max_periods: int, tol: float, atol_q: float, nmax: int, floor_q: float,
                 out: np.ndarray, yend: np.ndarray) -> None:
    """Chains c (rows of freqs [Hz], amplitude a0[c] [m/s^2], lateral lat [m/s^2] at the same
    frequency) in parallel; along a chain each frequency starts from the previous end state,
    re-seeded with y0 (scaled to floor_q) once the state has decayed below floor_q, restarted
    from y0 after a divergence. out (C, NF, NRES), yend (C, NF, 2N)."""
    nc, nf = freqs.shape
    n2 = y0.shape[0]
    n = n2 // 2
    for c in prange(nc):
        y = y0.copy()
        harm = np.zeros((nharm, 4))
        harm[0, 1] = a0[c]
        if nharm > 1:
            harm[1, 0] = 1.0
            harm[1, 1] = lat
        h = -1.0
        res = np.zeros(NRES)
        for i in range(nf):
            f = freqs[c, i]
            om = 2.0 * math.pi * f
            for r in range(nharm):
                harm[r, 2] = om
            exc = (harm, seg, rip, mv)
            nrm = math.sqrt(_norm2(y, n, om))
            if nrm < floor_q:
                y0n = math.sqrt(_norm2(y0, n, om))
                for j in range(n2):
                    y[j] = y0[j] * floor_q / y0n
            steady_kernel(mdl, exc, y, 1.0 / f, use_rk4, spp, rtol, atol, tip_limit,
                          min_periods, max_periods, tol, atol_q, nmax, h, res)
            for j in range(NRES):
                out[c, i, j] = res[j]
            for j in range(n2):
                yend[c, i, j] = y[j]
            if res[R_STATUS] != OK:
                for j in range(n2):
                    y[j] = y0[j]
                h = -1.0
            else:
                h = res[R_H]


@dataclass(frozen=True, eq=False)
class FrequencySweep:
    """Sweep result on the grid (direction, a0, frequency).

    frequencies_hz (NF,) in increasing order for every direction; a0_m_s2 (NA,);
    directions ("up"/"down"); tip_amplitude_mm (ND, NA, NF): half peak-to-peak tip deflection
    [mm], +inf where the run diverged (bounded False); converged, period_multiple,
    quasi_periodic likewise; warning set when amplitudes pass 0.2 L.
    """

    frequencies_hz: np.ndarray
    a0_m_s2: np.ndarray
    directions: tuple
    tip_amplitude_mm: np.ndarray
    bounded: np.ndarray
    converged: np.ndarray
    period_multiple: np.ndarray
    quasi_periodic: np.ndarray
    method: str
    elapsed_s: float
    warning: str | None = None

    def branch(self, direction: str, ia: int = 0) -> np.ndarray:
        """Amplitudes [mm] (NF,) of one direction at a0_m_s2[ia]."""
        if direction not in self.directions:
            raise FcrmInputError(f"direction: {direction!r} not swept")
        return self.tip_amplitude_mm[self.directions.index(direction), ia]

    def to_xarray(self):
        """xarray.Dataset over (direction, a0, frequency)."""
        import xarray as xr

        dims = ("direction", "a0", "frequency")
        return xr.Dataset(
            {"tip_amplitude_mm": (dims, self.tip_amplitude_mm, {"units": "mm"}),
             "bounded": (dims, self.bounded), "converged": (dims, self.converged),
             "period_multiple": (dims, self.period_multiple),
             "quasi_periodic": (dims, self.quasi_periodic)},
            coords={"direction": list(self.directions),
                    "a0": ("a0", self.a0_m_s2, {"units": "m/s^2"}),
                    "frequency": ("frequency", self.frequencies_hz, {"units": "Hz"})},
            attrs={"method": self.method, "warning": self.warning or ""})


def frequency_sweep(rom, frequencies_hz, a0_m_s2, direction: str = "both",
                    lateral_amplitude_m_s2: float = 0.0, mode: int = 1,
                    initial_tip_m: float = 1e-3, floor_tip_m: float = 1e-6,
                    method: str = "rk4", samples_per_period: int = 50, rtol: float = 1e-8,
                    atol: float | None = None, tol: float = 1e-5, atol_tip_m: float = 1e-8,
                    min_periods: int = 20, max_periods: int = 1500, max_multiple: int = 4,
                    tip_limit_m: float | None = None, threads: int | None = None
                    ) -> FrequencySweep:
    """Steady amplitude along a frequency sweep of Rx'' = a0 cos(2 pi f t) [m/s^2, Hz]
    (plus Ry'' = lateral_amplitude_m_s2 cos(2 pi f t)), continuing the state.

    direction "up", "down" or "both"; a0_m_s2 a number or a list (one chain per value and
    direction, all chains in parallel on `threads` cores). The first frequency starts from
    initial_tip_m [m] at the tip in mode `mode`'s shape; a state that decays below
    floor_tip_m [m] is re-seeded in that shape (a stand-in for ambient noise) so that a
    parametric instability can grow. method "rk4" (samples_per_period steps per period) or
    "dopri5" (rtol / atol).
    """
    f = np.asarray(frequencies_hz, dtype=float).ravel()
    if f.size < 1 or not np.all(np.isfinite(f)) or np.any(f <= 0):
        raise FcrmInputError("frequencies: need finite values > 0 Hz")
    f = np.sort(f)
    a0 = np.atleast_1d(np.asarray(a0_m_s2, dtype=float)).ravel()
    if a0.size < 1 or not np.all(np.isfinite(a0)) or np.any(a0 < 0):
        raise FcrmInputError("a0: need finite values >= 0 m/s^2")
    if direction not in ("up", "down", "both"):
        raise FcrmInputError(f"direction: must be 'up', 'down' or 'both' (got {direction!r})")
    if method not in ("dopri5", "rk4"):
        raise FcrmInputError(f"method: must be 'dopri5' or 'rk4' (got {method!r})")
    if not 1 <= mode <= rom.modes:
        raise FcrmInputError(f"mode: must be in 1..{rom.modes} (got {mode})")
    if not (math.isfinite(lateral_amplitude_m_s2) and lateral_amplitude_m_s2 >= 0):
        raise FcrmInputError("lateral_amplitude: must be finite and >= 0")
    if samples_per_period < 4 or not 1 <= min_periods <= max_periods:
        raise FcrmInputError("samples_per_period: must be >= 4; need min_periods <= max_periods")
    dirs = ("up", "down") if direction == "both" else (direction,)
    lim = rom.length if tip_limit_m is None else float(tip_limit_m)
    n = rom.modes
    y0 = np.zeros(2 * n)
    if rom.tip_shape[mode - 1] == 0:
        raise FcrmInputError(f"mode: mode {mode} has no tip deflection to seed")
    y0[mode - 1] = initial_tip_m / rom.tip_shape[mode - 1]
    tmax = np.max(np.abs(rom.tip_shape))
    qs = 1e-3 / tmax
    at = rtol * qs if atol is None else float(atol)
    chains = [(d, ia) for d in dirs for ia in range(a0.size)]
    freqs = np.array([f if d == "up" else f[::-1] for d, _ in chains])
    a0c = np.array([a0[ia] for _, ia in chains])
    out = np.zeros((len(chains), f.size, NRES))
    yend = np.zeros((len(chains), f.size, 2 * n))
    mdl = model_tuple(rom)
    nharm = 2 if lateral_amplitude_m_s2 > 0 else 1
    old = numba.get_num_threads()
    import time

    try:
        if threads is not None:
            numba.set_num_threads(max(1, min(int(threads), numba.config.NUMBA_NUM_THREADS)))
        t0 = time.perf_counter()
        sweep_kernel(mdl, nharm, np.zeros((0, 5)), np.zeros((0, 5)), np.array([0.0, 0.0, 1.0]),
                     freqs, a0c, float(lateral_amplitude_m_s2), y0, method == "rk4",
                     samples_per_period, rtol, at, lim, min_periods, max_periods, tol,
                     atol_tip_m / tmax, max_multiple, floor_tip_m / tmax, out, yend)
        elapsed = time.perf_counter() - t0
    finally:
        numba.set_num_threads(old)
    shape = (len(dirs), a0.size, f.size)
    amp = np.full(shape, np.inf)
    bounded = np.zeros(shape, bool)
    conv = np.zeros(shape, bool)
    mult = np.zeros(shape, int)
    quasi = np.zeros(shape, bool)
    for c, (d, ia) in enumerate(chains):
        idx = slice(None) if d == "up" else slice(None, None, -1)
        r = out[c][idx]
        di = dirs.index(d)
        ok = r[:, R_STATUS] == OK
        bounded[di, ia] = ok
        amp[di, ia] = np.where(ok, 1e3 * r[:, R_AMP], np.inf)
        conv[di, ia] = ok & (r[:, R_CONV] == 1.0)
        mult[di, ia] = np.where(conv[di, ia], r[:, R_MULT], 0).astype(int)
        quasi[di, ia] = ok & (r[:, R_QUASI] == 1.0)
    warn = None
    if np.any(amp[bounded] > 1e3 * LARGE_AMPLITUDE_FRACTION * rom.length):
        warn = "amplitudes above 0.2 L: the cubic model is past its range of validity"
    return FrequencySweep(f, a0, dirs, amp, bounded, conv, mult, quasi, method, elapsed, warn)
