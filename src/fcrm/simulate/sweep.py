"""Brute-force frequency sweeps: step the excitation frequency up and / or down, continuing
the state from the previous frequency, so jumps and hysteresis show.

Parallel over cores with exact results. A chain (one direction at one a0) is sequential, and
two chains on two cores balance badly (their costs differ by 10-30 %), so the frequencies of
a chain are also worked on speculatively: an idle thread starts a *lane* at the middle of
the largest stretch of points nobody is computing, from the state a chain takes after its
response decayed below the floor (the re-seeded state, a common case: everywhere outside the
instability tongues). When the lane behind it reaches a point whose start state (and step)
is bitwise equal to the lane's recorded one, the two lanes join; a lane that turns out not
to match is overtaken and dropped. Results are therefore identical to the sequential sweep
on any number of threads; only the idle time is spent on guesses. The per-point kernel runs
without the GIL (numba nogil) on Python threads.
"""

from __future__ import annotations

import math
import threading
import time
from typing import Any

import numba
import numpy as np

from fcrm._docfill import docfill
from fcrm.errors import FcrmInputError
from fcrm.exact._docs import SIMULATION_FRAGMENTS
from fcrm.runge_kutta import check_rk4_steps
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

# counters of the last sweep (for the benchmark): points computed, points whose speculative
# result was used, points computed and discarded, busy CPU seconds per thread
last_sweep_stats: dict = {}


@numba.njit(cache=True)
def start_state(prev: np.ndarray, prev_ok: bool, prev_h: float, y0: np.ndarray, om: float,
                floor_q: float, y: np.ndarray) -> float:
    """State y [q, q'] a chain starts a frequency (omega om [rad/s]) with, from the previous
    end state prev: y0 after a divergence, y0 scaled to floor_q (modal norm) once the state
    has decayed below floor_q. Returns the first dopri5 step (-1: choose)."""
    n2 = y0.shape[0]
    n = n2 // 2
    h = prev_h
    if prev_ok:
        for j in range(n2):
            y[j] = prev[j]
    else:
        for j in range(n2):
            y[j] = y0[j]
        h = -1.0
    if math.sqrt(_norm2(y, n, om)) < floor_q:
        y0n = math.sqrt(_norm2(y0, n, om))
        for j in range(n2):
            y[j] = y0[j] * floor_q / y0n
        h = -1.0  # a re-seeded point is a fresh start: history-free, so lanes can join there
    return h


@numba.njit(cache=True, nogil=True)
def sweep_point(mdl: tuple, nharm: int, seg: np.ndarray, rip: np.ndarray, mv: np.ndarray,
                f: float, a0: float, lat: float, y: np.ndarray, h: float, use_rk4: bool,
                spp: int, rtol: float, atol: float, tip_limit: float, min_periods: int,
                max_periods: int, tol: float, atol_q: float, nmax: int,
                res: np.ndarray) -> None:
    """Steady response at f [Hz] to Rx'' = a0 cos(2 pi f t) (+ Ry'' = lat cos(2 pi f t))
    [m/s^2] from the state y (overwritten with the end state); res as steady_kernel's."""
    harm = np.zeros((nharm, 4))
    harm[0, 1] = a0
    if nharm > 1:
        harm[1, 0] = 1.0
        harm[1, 1] = lat
    for r in range(nharm):
        harm[r, 2] = 2.0 * math.pi * f
    steady_kernel(mdl, (harm, seg, rip, mv), y, 1.0 / f, use_rk4, spp, rtol, atol, tip_limit,
                  min_periods, max_periods, tol, atol_q, nmax, h, res)


class _Lane:
    """Consecutive points [start, pos) of one chain computed from one start state."""

    __slots__ = ("chain", "first", "start", "pos", "busy", "abort", "ys", "hs", "res", "yend")

    def __init__(self, chain: int, first: int, nf: int, n2: int) -> None:
        self.chain, self.first, self.start, self.pos = chain, first, first, first
        self.busy, self.abort = False, False
        self.ys = np.zeros((nf, n2))  # start state of each point (after re-seeding)
        self.hs = np.zeros(nf)
        self.res = np.zeros((nf, NRES))
        self.yend = np.zeros((nf, n2))


def _run_chains(point, freqs: np.ndarray, y0: np.ndarray, floor_q: float,
                threads: int) -> tuple[np.ndarray, np.ndarray, dict]:
    """Run the chains (rows of freqs [Hz]) on `threads` threads; point(c, f, y, h, res)
    computes one frequency. Returns out (C, NF, NRES), yend (C, NF, 2N), stats."""
    nc, nf = freqs.shape
    n2 = y0.shape[0]
    cond = threading.Condition()
    lanes: list[list[_Lane]] = [[] for _ in range(nc)]
    started = [False] * nc
    stats = {"computed": 0, "discarded": 0, "lanes": 0, "busy_s": []}
    zero = np.zeros(n2)
    failed: list[BaseException] = []  # an exception in a worker stops all and is re-raised

    def init_state(c: int, i: int, prev: np.ndarray, ok: bool, h: float) -> tuple:
        y = np.empty(n2)
        h = start_state(prev, ok, h, y0, 2.0 * math.pi * freqs[c, i], floor_q, y)
        return y, h

    def done() -> bool:
        return all(started) and all(len(ls) == 1 and ls[0].start == 0 and ls[0].pos == nf
                                    for ls in lanes)

    def pick() -> tuple | None:
        for c in range(nc):
            if not started[c]:
                started[c] = True
                lane = _Lane(c, 0, nf, n2)
                lanes[c].append(lane)
                return lane, init_state(c, 0, y0, True, -1.0)
        best, where = 1, None  # speculate only on gaps of >= 2 points
        for c in range(nc):
            for k, lane in enumerate(lanes[c]):
                if lane.pos >= nf or not lane.busy:
                    continue
                nxt = lanes[c][k + 1].start if k + 1 < len(lanes[c]) else nf
                gap = nxt - (lane.pos + 1)
                if gap > best:
                    best, where = gap, (c, k, lane.pos + 1 + gap // 2)
        if where is None:
            return None
        c, k, m = where
        lane = _Lane(c, m, nf, n2)
        lanes[c].insert(k + 1, lane)
        stats["lanes"] += 1
        return lane, init_state(c, m, zero, True, -1.0)

    def run(lane: _Lane, y: np.ndarray, h: float) -> None:
        c = lane.chain
        while True:
            with cond:
                while True:
                    j = lane.pos
                    ls = lanes[c]
                    if j >= nf and not lane.abort:
                        # the end: any lane still behind us covers nothing we need
                        k = ls.index(lane)
                        for nxt in ls[k + 1:]:
                            stats["discarded"] += max(0, nxt.pos - nxt.start)
                            nxt.abort = True
                        del ls[k + 1:]
                    if lane.abort or j >= nf or failed:
                        lane.busy = False
                        cond.notify_all()
                        return
                    if j > lane.first:
                        prev = lane.res[j - 1]
                        y, h = init_state(c, j, lane.yend[j - 1], prev[R_STATUS] == OK,
                                          prev[R_H])
                    k = ls.index(lane)
                    nxt = ls[k + 1] if k + 1 < len(ls) else None
                    if nxt is None or nxt.start > j:
                        break
                    if j < nxt.pos:
                        if np.array_equal(y, nxt.ys[j]) and h == nxt.hs[j]:
                            # join: our points [start, j) then the next lane's from j on
                            sl = slice(lane.start, j)
                            nxt.ys[sl], nxt.hs[sl] = lane.ys[sl], lane.hs[sl]
                            nxt.res[sl], nxt.yend[sl] = lane.res[sl], lane.yend[sl]
                            stats["discarded"] += j - nxt.start
                            nxt.start = lane.start
                            ls.pop(k)
                            lane.busy = False
                            cond.notify_all()
                            return
                        stats["discarded"] += 1
                        nxt.start = j + 1  # its result at j came from another history
                        if nxt.start >= nxt.pos and not nxt.busy:
                            ls.pop(k + 1)  # finished, and nothing of it is left to use
                            cond.notify_all()
                        break
                    if nxt.busy and nxt.pos == j:
                        cond.wait()  # it is computing this very point: wait and compare
                        continue
                    # the next lane is behind us: drop it
                    stats["discarded"] += nxt.pos - nxt.start
                    nxt.abort = True
                    ls.pop(k + 1)
                    cond.notify_all()
                lane.ys[j], lane.hs[j] = y, h
            yy = y.copy()
            res = np.zeros(NRES)
            point(c, freqs[c, j], yy, h, res)
            with cond:
                stats["computed"] += 1
                lane.res[j], lane.yend[j] = res, yy
                lane.pos = j + 1
                cond.notify_all()

    def worker() -> None:
        t0 = time.thread_time()
        try:
            while True:
                with cond:
                    got = None if failed else pick()
                    while got is None and not done() and not failed:
                        cond.wait()
                        got = pick()
                    if got is None:
                        break
                    lane, (y, h) = got
                    lane.busy = True
                run(lane, y, h)
        except BaseException as e:  # noqa: BLE001  (re-raised in the calling thread)
            with cond:
                failed.append(e)
        with cond:
            stats["busy_s"].append(time.thread_time() - t0)
            cond.notify_all()

    if threads <= 1:
        worker()
    else:
        pool = [threading.Thread(target=worker, daemon=True) for _ in range(threads)]
        for th in pool:
            th.start()
        for th in pool:
            th.join()
    if failed:
        raise failed[0]
    out = np.stack([ls[0].res for ls in lanes])
    yend = np.stack([ls[0].yend for ls in lanes])
    return out, yend, stats


# Examples setups: a two-frequency up-sweep of the one-mode ROM; for the members a 2 x 1 x 3
# sweep built by hand (a sweep is costly)
doc = docfill(**SIMULATION_FRAGMENTS, upsweep=(
    '>>> import fcrm\n'
    '>>> from fcrm.simulate import frequency_sweep\n'
    '>>> rom = fcrm.build_rom(fcrm.load_config(), modes=1)\n'
    '>>> fs = frequency_sweep(rom, [13.5, 14.17], 25.0, direction="up")'), grid=(
    '>>> import numpy as np\n'
    '>>> from fcrm.simulate import FrequencySweep\n'
    '>>> fs = FrequencySweep(np.array([13.5, 14.0, 14.5]), np.array([25.0]), ("up", "down"),\n'
    '...                     np.array([[[0.0, 150.0, np.nan]], [[0.0, 160.0, 90.0]]]),\n'
    '...                     np.array([[[True, True, False]], [[True, True, True]]]),\n'
    '...                     np.ones((2, 1, 3), bool), np.full((2, 1, 3), 2),\n'
    '...                     np.zeros((2, 1, 3), bool), "dop853", 1.0)'))


@doc.result
class FrequencySweep:
    """Sweep result on the grid (direction, a0, frequency).

    Parameters
    ----------
    frequencies_hz : numpy.ndarray
        Excitation frequencies (NF,) [Hz], in increasing order for every direction.
    a0_m_s2 : numpy.ndarray
        Excitation amplitudes (NA,) [m/s^2].
    directions : tuple of str
        ``"up"`` / ``"down"`` (ND,).
    tip_amplitude_mm : numpy.ndarray
        (ND, NA, NF): half peak-to-peak tip deflection [mm], NaN where the run diverged.
    bounded : numpy.ndarray of bool
        (ND, NA, NF): the run stayed bounded.
    converged : numpy.ndarray of bool
        (ND, NA, NF): a periodic orbit was found.
    period_multiple : numpy.ndarray of int
        (ND, NA, NF): response period in excitation periods.
    quasi_periodic : numpy.ndarray of bool
        (ND, NA, NF): stationary envelope but not periodic.
    method : str
        The integrator.
    elapsed_s : float
        Wall time of the sweep [s].
    warning : str, optional
        Set when amplitudes pass 0.2 L.

    Examples
    --------
    %(upsweep)s
    >>> fs.tip_amplitude_mm.shape
    (1, 1, 2)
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
        """Return the amplitudes [mm] (NF,) of one direction at a0_m_s2[ia].

        Parameters
        ----------
        direction : str
            ``"up"`` or ``"down"``.
        ia : int
            Index into a0_m_s2.

        Returns
        -------
        numpy.ndarray
            Tip amplitude [mm] per frequency, NaN where unbounded.

        Examples
        --------
        %(grid)s
        >>> fs.branch("down").tolist(), bool(np.isnan(fs.branch("up")[-1]))
        ([0.0, 160.0, 90.0], True)
        """
        if direction not in self.directions:
            raise FcrmInputError(f"direction: {direction!r} not swept")
        return self.tip_amplitude_mm[self.directions.index(direction), ia]

    def to_dict(self) -> dict:
        """JSON-ready dict (arrays (ND, NA, NF); unbounded amplitudes NaN, null in JSON).

        Returns
        -------
        dict
            The grid and results; keys carry the SI units.

        Examples
        --------
        %(grid)s
        >>> d = fs.to_dict()
        >>> d["directions"], np.shape(d["tip_amplitude_mm"])
        (['up', 'down'], (2, 1, 3))
        """
        return {"frequency_hz": self.frequencies_hz, "a0_m_s2": self.a0_m_s2,
                "directions": list(self.directions), "tip_amplitude_mm": self.tip_amplitude_mm,
                "bounded": self.bounded, "converged": self.converged,
                "period_multiple": self.period_multiple, "quasi_periodic": self.quasi_periodic,
                "method": self.method, "elapsed_s": self.elapsed_s, "warning": self.warning}

    def plot(self, ax: Any = None, ia: int = 0) -> Any:
        """Plot tip amplitude [mm] vs frequency [Hz] at a0_m_s2[ia], one marker per direction.

        Unbounded points are drawn as red crosses.

        Parameters
        ----------
        %(ax)s
        ia : int
            Index into a0_m_s2.

        %(returns_axes)s

        Examples
        --------
        %(grid)s
        >>> [line.get_label() for line in fs.plot().lines]  # the up-sweep's NaN: a cross
        ['simulation, sweep up', 'unbounded (up)', 'simulation, sweep down']
        """
        from fcrm.plots.series import draw_sweep

        return draw_sweep(self, ax, ia)

    def to_xarray(self) -> Any:
        """Return the sweep as an xarray.Dataset over (direction, a0_m_s2, frequency_hz).

        Returns
        -------
        xarray.Dataset
            Variables tip_amplitude_mm and the flags bounded, converged, period_multiple,
            quasi_periodic over (direction, a0_m_s2, frequency_hz); units in the attrs.

        Examples
        --------
        %(grid)s
        >>> ds = fs.to_xarray()
        >>> ds.tip_amplitude_mm.dims, ds.frequency_hz.attrs["units"]
        (('direction', 'a0_m_s2', 'frequency_hz'), 'Hz')
        """
        import xarray as xr

        dims = ("direction", "a0_m_s2", "frequency_hz")
        return xr.Dataset(
            {"tip_amplitude_mm": (dims, self.tip_amplitude_mm, {"units": "mm"}),
             "bounded": (dims, self.bounded), "converged": (dims, self.converged),
             "period_multiple": (dims, self.period_multiple),
             "quasi_periodic": (dims, self.quasi_periodic)},
            coords={"direction": list(self.directions),
                    "a0_m_s2": ("a0_m_s2", self.a0_m_s2, {"units": "m/s^2"}),
                    "frequency_hz": ("frequency_hz", self.frequencies_hz, {"units": "Hz"})},
            attrs={"method": self.method, "warning": self.warning or ""})


def check_sweep_arguments(modes: int, frequencies_hz, a0_m_s2, direction: str, method: str,
                          mode: int, lateral_amplitude_m_s2: float, samples_per_period: int,
                          min_periods: int, max_periods: int) -> tuple[np.ndarray, np.ndarray]:
    """Validate a frequency sweep's arguments (raises FcrmInputError); returns the sorted
    frequencies [Hz] and the a0 values [m/s^2] as arrays."""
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
    if not 1 <= mode <= modes:
        raise FcrmInputError(f"mode: must be in 1..{modes} (got {mode})")
    if not (math.isfinite(lateral_amplitude_m_s2) and lateral_amplitude_m_s2 >= 0):
        raise FcrmInputError("lateral_amplitude: must be finite and >= 0")
    if samples_per_period < 4 or not 1 <= min_periods <= max_periods:
        raise FcrmInputError("samples_per_period: must be >= 4; need min_periods <= max_periods")
    return f, a0


@doc
def frequency_sweep(rom, frequencies_hz, a0_m_s2, direction: str = "both",
                    lateral_amplitude_m_s2: float = 0.0, mode: int = 1,
                    initial_tip_m: float = 1e-3, floor_tip_m: float = 1e-6,
                    method: str = "rk4", samples_per_period: int = 50, rtol: float = 1e-8,
                    atol: float | None = None, tol: float = 1e-5, atol_tip_m: float = 1e-8,
                    min_periods: int = 20, max_periods: int = 1500, max_multiple: int = 4,
                    tip_limit_m: float | None = None, threads: int | None = None
                    ) -> FrequencySweep:
    """Steady amplitude along a frequency sweep of Rx'' = a0 cos(2 pi f t) [m/s^2, Hz].

    Plus Ry'' = lateral_amplitude_m_s2 cos(2 pi f t), continuing the state from one
    frequency to the next. The chains (one per a0 and direction) and, speculatively,
    stretches of each chain run in parallel, with results identical to a sequential sweep.

    Parameters
    ----------
    %(arm_model)s
    frequencies_hz : array_like
        Excitation frequencies [Hz].
    a0_m_s2 : float or array_like
        Axial amplitude(s) a0 [m/s^2]: one chain per value and direction.
    direction : str
        ``"up"``, ``"down"`` or ``"both"``.
    lateral_amplitude_m_s2 : float
        Lateral amplitude [m/s^2] at the same frequency.
    mode : int
        Mode whose shape seeds the first frequency and re-seeds decayed states.
    initial_tip_m : float
        Tip deflection [m] of the first frequency's initial state.
    floor_tip_m : float
        A state that decays below this tip deflection [m] is re-seeded (a stand-in for
        ambient noise) so that a parametric instability can grow.
    method : str
        ``"rk4"`` (samples_per_period steps per period) or ``"dopri5"`` (rtol / atol).
    samples_per_period : int
        Steps (or samples) per excitation period.
    rtol : float
        Relative tolerance of ``"dopri5"``.
    atol : float, optional
        Absolute tolerance of ``"dopri5"``.
    tol : float
        Relative tolerance of the Poincare test.
    atol_tip_m : float
        Absolute floor of the Poincare test, tip-equivalent [m].
    min_periods : int
        Periods simulated before testing, per frequency.
    max_periods : int
        Periods simulated at most, per frequency.
    max_multiple : int
        Largest response period tested, in excitation periods.
    tip_limit_m : float, optional
        Tip deflection [m] reported as unbounded (default the arm's length).
    threads : int, optional
        Threads (default numba's thread count).

    Returns
    -------
    FrequencySweep
        Tip amplitude [mm] over (direction, a0, frequency) and the flags.

    Examples
    --------
    %(upsweep)s
    >>> fs.directions, fs.frequencies_hz.tolist()
    (('up',), [13.5, 14.17])
    """
    f, a0 = sweep_arguments(rom, frequencies_hz, a0_m_s2, direction, method, mode,
                            lateral_amplitude_m_s2, initial_tip_m, floor_tip_m,
                            samples_per_period, min_periods, max_periods, threads)
    dirs = ("up", "down") if direction == "both" else (direction,)
    lim = rom.length if tip_limit_m is None else float(tip_limit_m)
    n = rom.modes
    y0 = np.zeros(2 * n)
    y0[mode - 1] = initial_tip_m / rom.tip_shape[mode - 1]
    tmax = np.max(np.abs(rom.tip_shape))
    qs = 1e-3 / tmax
    at = rtol * qs if atol is None else float(atol)
    chains = [(d, ia) for d in dirs for ia in range(a0.size)]
    freqs = np.array([f if d == "up" else f[::-1] for d, _ in chains])
    a0c = np.array([a0[ia] for _, ia in chains])
    mdl = model_tuple(rom)
    nharm = 2 if lateral_amplitude_m_s2 > 0 else 1
    seg, rip, mv = np.zeros((0, 5)), np.zeros((0, 5)), np.array([0.0, 0.0, 1.0])
    lat = float(lateral_amplitude_m_s2)
    use_rk4 = method == "rk4"
    aq = atol_tip_m / tmax

    def point(c: int, fc: float, y: np.ndarray, h: float, res: np.ndarray) -> None:
        sweep_point(mdl, nharm, seg, rip, mv, fc, a0c[c], lat, y, h, use_rk4,
                    samples_per_period, rtol, at, lim, min_periods, max_periods, tol, aq,
                    max_multiple, res)

    nthreads = numba.get_num_threads() if threads is None else int(threads)
    nthreads = max(1, min(nthreads, numba.config.NUMBA_NUM_THREADS))
    t0 = time.perf_counter()
    out, yend, stats = _run_chains(point, freqs, y0, floor_tip_m / tmax, nthreads)
    elapsed = time.perf_counter() - t0
    last_sweep_stats.clear()
    last_sweep_stats.update(stats, threads=nthreads, elapsed_s=elapsed)
    grid = np.zeros((len(dirs), a0.size, f.size, NRES))
    for c, (d, ia) in enumerate(chains):
        grid[dirs.index(d), ia] = out[c][slice(None) if d == "up" else slice(None, None, -1)]
    return sweep_result(f, a0, dirs, grid, method, elapsed, rom.length)


def sweep_arguments(model, frequencies_hz, a0_m_s2, direction: str, method: str, mode: int,
                    lateral_amplitude_m_s2: float, initial_tip_m: float, floor_tip_m: float,
                    samples_per_period: int, min_periods: int, max_periods: int,
                    threads: int | None) -> tuple[np.ndarray, np.ndarray]:
    """Validate a frequency sweep of either model (raises FcrmInputError, naming the
    argument); returns the sorted frequencies [Hz] and the a0 values [m/s^2]."""
    from fcrm.simulate.core import static_of

    if static_of(model) is not None:
        raise FcrmInputError("gravity: frequency_sweep does not run about the static "
                             "equilibrium yet; use steady_state per frequency")
    f, a0 = check_sweep_arguments(model.modes, frequencies_hz, a0_m_s2, direction, method,
                                  mode, lateral_amplitude_m_s2, samples_per_period,
                                  min_periods, max_periods)
    if method == "rk4":  # at the lowest frequency: the longest step
        check_rk4_steps(float(np.max(model.natural_frequencies)), 1.0 / f[0],
                        samples_per_period)
    if not (math.isfinite(initial_tip_m) and initial_tip_m > 0):
        raise FcrmInputError(f"initial_tip: must be > 0 m (got {initial_tip_m})")
    if not (math.isfinite(floor_tip_m) and floor_tip_m >= 0):
        raise FcrmInputError(f"floor_tip: must be >= 0 m (got {floor_tip_m})")
    if threads is not None and int(threads) < 1:
        raise FcrmInputError(f"threads: must be >= 1 (got {threads})")
    if model.tip_shape[mode - 1] == 0:
        raise FcrmInputError(f"mode: mode {mode} has no tip deflection to seed")
    return f, a0


def sweep_result(f: np.ndarray, a0: np.ndarray, dirs: tuple, out: np.ndarray, method: str,
                 elapsed_s: float, length_m: float | None = None) -> FrequencySweep:
    """The FrequencySweep of the steady-state kernels' results out (ND, NA, NF, NRES);
    unbounded points NaN with bounded False (README convention); length_m [m]: the cubic
    model's, for its range-of-validity warning."""
    ok = out[..., R_STATUS] == OK
    conv = ok & (out[..., R_CONV] == 1.0)
    amp = np.where(ok, 1e3 * out[..., R_AMP], np.nan)
    mult = np.where(conv, out[..., R_MULT], 0).astype(int)
    quasi = ok & (out[..., R_QUASI] == 1.0)
    warn = None
    if length_m is not None and np.any(amp[ok] > 1e3 * LARGE_AMPLITUDE_FRACTION * length_m):
        warn = "amplitudes above 0.2 L: the cubic model is past its range of validity"
    return FrequencySweep(f, a0, dirs, amp, ok, conv, mult, quasi, method, elapsed_s, warn)
