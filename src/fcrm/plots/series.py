"""Figures of simulations, steady states, frequency sweeps, continued branches and modes
(duck-typed on the result objects: fcrm.plots imports nothing above itself)."""

from __future__ import annotations

from typing import Any

import numpy as np

from fcrm.plots._axes import axes
from fcrm.plots.branches import draw_branch

SPECIAL_MARKS = {"fold": "o", "branch_point": "s", "period_doubling": "^",
                 "neimark_sacker": "D"}


def draw_time_series(res: Any, ax: Any = None, quantity: str = "tip") -> Any:
    """Time history: quantity "tip" (tip deflection [mm]) or "base" (base accelerations
    [m/s^2], axial and lateral where the result has them)."""
    ax = axes(ax)
    if quantity == "tip":
        ax.plot(res.t, res.tip_deflection_mm, lw=0.8)
        ax.set_ylabel("tip deflection [mm]")
        ax.set_title("bounded" if res.bounded else f"unbounded: {res.status}")
    else:
        ax.plot(res.t, res.base_axial_acceleration_m_s2, lw=0.8, label="axial Rx''")
        ax.plot(res.t, res.base_lateral_acceleration_m_s2, lw=0.8, label="lateral Ry''")
        ax.set_ylabel("base acceleration [m/s$^2$]")
        ax.legend(loc="upper right")
    ax.set_xlabel("time [s]")
    return ax


def draw_steady_point(frequency_hz: float, amplitude_mm: float | None, bounded: bool,
                      ax: Any = None, color: str | None = None, label: str | None = None
                      ) -> Any:
    """One steady state as a point (frequency [Hz], tip amplitude [mm]); an unbounded one as
    a red cross on the axis."""
    ax = axes(ax)
    if bounded and amplitude_mm is not None:
        ax.plot([frequency_hz], [amplitude_mm], "o", color=color, label=label)
    else:
        ax.plot([frequency_hz], [0.0], "rx", label=label or "unbounded")
    ax.set_xlabel("excitation frequency [Hz]")
    ax.set_ylabel("tip amplitude [mm]")
    return ax


def draw_sweep(sw: Any, ax: Any = None, ia: int = 0) -> Any:
    """Frequency sweep at a0_m_s2[ia]: one marker per direction (up ^, down v), unbounded
    points as red crosses at zero."""
    ax = axes(ax)
    f = np.asarray(sw.frequencies_hz)
    for d, mk in zip(sw.directions, ("^", "v"), strict=False):
        i = sw.directions.index(d)
        y = sw.tip_amplitude_mm[i, ia]
        ok = np.asarray(sw.bounded[i, ia], bool) & np.isfinite(y)
        ax.plot(f[ok], y[ok], mk, ms=4, label=f"simulation, sweep {d}")
        if np.any(~ok):
            ax.plot(f[~ok], np.zeros(np.sum(~ok)), "rx", label=f"unbounded ({d})")
    ax.set_xlabel("axial excitation frequency [Hz]")
    ax.set_ylabel("tip amplitude [mm]")
    return ax


def draw_continuation(res: Any, ax: Any = None, xlabel: str | None = None) -> Any:
    """Continued branches (one colour each, stable solid, unstable dashed) and their special
    points (fold o, branch point s, period doubling ^, Neimark-Sacker D)."""
    from fcrm.plots.style import COLORS

    ax = axes(ax)
    branches = getattr(res, "branches", (res,))
    for i, b in enumerate(branches):
        draw_branch(ax, b.parameter, b.tip_amplitude_mm, b.stable, COLORS[i % len(COLORS)])
    specials = res.special_points
    for t, m in SPECIAL_MARKS.items():
        pts = [sp for sp in specials if sp.type == t]
        if pts:
            ax.plot([sp.parameter for sp in pts], [sp.tip_amplitude_mm for sp in pts], m,
                    color="k", mfc="none", label=t.replace("_", " "))
    ax.set_xlabel(xlabel or res.parameter_name)
    ax.set_ylabel("tip amplitude (half peak-to-peak) [mm]")
    ax.set_title("continuation: solid stable, dashed unstable")
    if specials:
        ax.legend()
    return ax


def draw_mode_shapes(x_m: Any, shapes: Any, frequencies_hz: Any, ax: Any = None) -> Any:
    """Mode shapes (n, len(x)) over x [m] (drawn in mm), frequency in each label."""
    ax = axes(ax)
    for k, (phi, f) in enumerate(zip(shapes, frequencies_hz, strict=True)):
        ax.plot(1e3 * np.asarray(x_m), phi, label=f"mode {k + 1}, {f:.4g} Hz")
    ax.axhline(0.0, color="0.6", lw=0.6)
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("mass-normalised shape phi [kg$^{-1/2}$]")
    ax.legend(fontsize=8)
    return ax
