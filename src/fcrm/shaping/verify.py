"""Shaped moves on the arm: the residual tip vibration after a point-to-point move, from a
simulation (cubic or exact model) and from the linear modal prediction.

residual_tip_mm: half the peak-to-peak tip deflection over `periods` mode-1 periods after
the move (shaped: including the shaper's delay) has ended.
"""

from __future__ import annotations

import math

import numpy as np

from fcrm.errors import FcrmInputError
from fcrm.excitation import BaseMotion, shaped_move
from fcrm.shaping.shapers import Shaper

RESIDUAL_PERIODS = 5


def apply_shaper(motion: BaseMotion, shaper: Shaper | None) -> BaseMotion:
    """The move with its commanded acceleration convolved with the shaper (None: as is)."""
    return motion if shaper is None else shaped_move(motion, shaper.t_s, shaper.a)


def move_end_s(motion: BaseMotion) -> float:
    """Time [s] at which the (shaped) move comes to rest."""
    if motion.move is None:
        raise FcrmInputError("motion: needs a point-to-point move")
    return float(motion.move.segments[-1, 0])


def residual_window(motion: BaseMotion, f1_hz: float,
                    periods: int = RESIDUAL_PERIODS) -> tuple[float, float]:
    """(start, stop) [s] of the residual window: `periods` mode-1 periods (f1_hz [Hz])
    after the move ends."""
    t0 = move_end_s(motion)
    return t0, t0 + periods / float(f1_hz)


def residual_from_history(t: np.ndarray, tip_m: np.ndarray, window: tuple[float, float]
                          ) -> float | None:
    """Half peak-to-peak tip deflection [mm] inside window [s], or None when the history
    does not cover it or is not finite."""
    t = np.asarray(t)
    if t.size == 0 or t[-1] < window[1] * (1 - 1e-9):
        return None
    sel = (t >= window[0]) & (t <= window[1] * (1 + 1e-12))
    w = np.asarray(tip_m)[sel]
    if w.size < 2 or not np.all(np.isfinite(w)):
        return None
    return 0.5e3 * float(np.ptp(w))


def simulate_move(model, motion: BaseMotion, shaper: Shaper | None = None,
                  periods: int = RESIDUAL_PERIODS, method: str = "dopri5",
                  rtol: float = 1e-9) -> dict:
    """Simulate the (shaped) move on `model` (cubic ReducedOrderModel or exact model), from
    rest, up to `periods` mode-1 periods after it ends; residual_tip_mm [mm] or None if the
    run was unbounded. Returns dict(residual_tip_mm, bounded, window_s, result)."""
    from fcrm.simulate import simulate

    mot = apply_shaper(motion, shaper)
    f1 = float(model.natural_frequencies_hz[0])
    win = residual_window(mot, f1, periods)
    dt = 1.0 / (40.0 * float(np.max(model.natural_frequencies_hz)))
    res = simulate(model, win[1], motion=mot, initial_tip_m=0.0, method=method, rtol=rtol,
                   dt_s=dt)
    r = residual_from_history(res.t, res.tip_deflection_m, win) if res.bounded else None
    return {"residual_tip_mm": r, "bounded": res.bounded, "window_s": win, "result": res}


def linear_move_residual(rom, motion: BaseMotion, shaper: Shaper | None = None,
                         periods: int = RESIDUAL_PERIODS, samples_per_period: int = 40
                         ) -> float:
    """Linear prediction of residual_tip_mm [mm]: M0 q'' + C q' + K q = -f Ry'' (the
    linear part of the cubic model; an axial move only loads the straight arm
    parametrically and leaves it at rest, prediction 0), integrated exactly between the
    breakpoints of the move (its acceleration is linear on each interval: the state is
    advanced by the matrix exponential of the system augmented with the input and its
    slope). Exact for moves without servo ripple (with ripple: a piecewise-linear fit)."""
    from scipy.linalg import expm

    mot = apply_shaper(motion, shaper)
    if mot.move.direction != "lateral":
        return 0.0
    f1 = float(rom.natural_frequencies_hz[0])
    win = residual_window(mot, f1, periods)
    dt = 1.0 / (samples_per_period * float(np.max(rom.natural_frequencies_hz)))
    brk = mot.move.segments[:, 0]
    grid = np.unique(np.concatenate([np.arange(0.0, win[1], dt), brk[brk < win[1]],
                                     [win[1]]]))
    grid = grid[np.concatenate([[True], np.diff(grid) > 1e-12])]
    h = np.diff(grid)
    # the input on each interval from two interior samples (exact for a linear piece; the
    # ends may be jumps of a trapezoidal profile)
    ua = mot.evaluate(grid[:-1] + 0.25 * h)["lateral_acceleration_m_s2"]
    ub = mot.evaluate(grid[:-1] + 0.75 * h)["lateral_acceleration_m_s2"]
    u0 = 1.5 * ua - 0.5 * ub
    slope = (ub - ua) / (0.5 * h)
    n = rom.modes
    minv = np.linalg.inv(np.asarray(rom.mass))
    m = np.zeros((2 * n + 2, 2 * n + 2))
    m[:n, n:2 * n] = np.eye(n)
    m[n:2 * n, :n] = -minv @ rom.stiffness
    m[n:2 * n, n:2 * n] = -minv @ rom.damping
    m[n:2 * n, 2 * n] = -minv @ rom.forcing
    m[2 * n, 2 * n + 1] = 1.0
    cache: dict[float, np.ndarray] = {}
    x = np.zeros(2 * n)
    tip = np.empty(grid.size)
    tip[0] = 0.0
    for i, hi in enumerate(h):
        key = round(float(hi), 15)
        e = cache.get(key)
        if e is None:
            e = cache[key] = expm(m * hi)[:2 * n]
        x = e @ np.concatenate([x, [u0[i], slope[i]]])
        tip[i + 1] = x[:n] @ rom.tip_shape
    r = residual_from_history(grid, tip, win)
    if r is None or not math.isfinite(r):
        raise FcrmInputError("motion: linear prediction is not finite")
    return r
