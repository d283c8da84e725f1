"""Envelope figures (duck-typed on fcrm.envelope.Envelope) over traverse speed [m/s] (x) and
payload [kg] (y): stability (largest Floquet multiplier, forbidden bands outlined), ripple
margin, forced tip amplitude (unstable points hatched)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from fcrm.plots._axes import axes

PANELS = ("stability", "margin", "tip")


def _edges(x: np.ndarray) -> np.ndarray:
    if x.size == 1:
        d = max(abs(x[0]) * 0.05, 1e-3)
        return np.array([x[0] - d, x[0] + d])
    mid = 0.5 * (x[1:] + x[:-1])
    return np.concatenate([[2 * x[0] - mid[0]], mid, [2 * x[-1] - mid[-1]]])


def _labels(ax: Any) -> None:
    ax.set_xlabel("traverse speed v [m/s]")
    ax.set_ylabel("payload m_t [kg]")


def draw_stability(env: Any, ax: Any = None, title: str | None = None) -> Any:
    """Largest Floquet multiplier over one ripple period (log colour scale centred on 1),
    forbidden bands outlined in black with their resonance labels."""
    import matplotlib.colors as mcolors
    from matplotlib.patches import Rectangle

    ax = axes(ax)
    v, m = env.speed_m_s, env.payload_kg
    ve, me = _edges(v), _edges(m)
    mu = np.where(np.isfinite(env.max_multiplier), env.max_multiplier, 1e6).T
    lo = min(float(np.min(mu)), 0.999)
    hi = max(float(np.max(mu)), 1.001)
    norm = mcolors.TwoSlopeNorm(vcenter=0.0, vmin=np.log10(lo), vmax=np.log10(hi))
    pc = ax.pcolormesh(ve, me, np.log10(mu), cmap="RdBu_r", norm=norm, shading="flat")
    ax.figure.colorbar(pc, ax=ax, label="log10 max |Floquet multiplier| (per period)")
    dm = np.diff(me)
    for b in env.forbidden_bands:
        j = int(np.argmin(np.abs(m - b["payload_kg"])))
        ax.add_patch(Rectangle(
            (b["speed_min_m_s"], me[j]), b["speed_max_m_s"] - b["speed_min_m_s"], dm[j],
            fill=False, edgecolor="k", linewidth=1.2))
        if m.size <= 6:
            ax.annotate(b["label"].split(" by ")[0], (b["speed_min_m_s"], me[j] + 0.8 * dm[j]),
                        fontsize=6, rotation=90, va="top")
    _labels(ax)
    ax.set_title("stability (red: forbidden)" if title is None else title, fontsize=10)
    return ax


def draw_margin(env: Any, ax: Any = None) -> Any:
    """Ripple margin (log colour scale, capped), contours at 2x and 10x."""
    import matplotlib.colors as mcolors

    ax = axes(ax)
    v, m = env.speed_m_s, env.payload_kg
    ve, me = _edges(v), _edges(m)
    marg = np.where(np.isfinite(env.margin), env.margin, env.margin_cap).T
    mnorm = mcolors.TwoSlopeNorm(vcenter=0.0, vmin=min(np.log10(marg.min()), -0.01),
                                 vmax=max(np.log10(env.margin_cap), 0.01))
    pcm = ax.pcolormesh(ve, me, np.log10(marg), cmap="RdYlGn", norm=mnorm, shading="flat")
    ax.figure.colorbar(pcm, ax=ax, label=f"log10 ripple margin (capped at {env.margin_cap:g})")
    if v.size > 1 and m.size > 1:
        cs = ax.contour(v, m, marg, levels=[2.0, 10.0], colors="k", linewidths=0.8,
                        linestyles="--")
        ax.clabel(cs, fmt=lambda x: f"{x:g}x", fontsize=7)
    _labels(ax)
    ax.set_title("margin: ripple growth factor to instability", fontsize=10)
    return ax


def draw_tip(env: Any, ax: Any = None) -> Any:
    """Forced tip amplitude [mm] (log colour scale); unbounded points hatched grey."""
    import matplotlib.colors as mcolors

    ax = axes(ax)
    ve, me = _edges(env.speed_m_s), _edges(env.payload_kg)
    tip = env.tip_amplitude_mm.T
    fin = np.isfinite(tip)
    pos = tip[fin & (tip > 0)]
    if pos.size:
        tnorm = mcolors.LogNorm(vmin=max(pos.min(), pos.max() * 1e-4), vmax=pos.max())
        pc1 = ax.pcolormesh(ve, me, np.ma.masked_invalid(np.where(fin, tip, np.nan)),
                            cmap="viridis", norm=tnorm, shading="flat")
        ax.figure.colorbar(pc1, ax=ax, label="tip amplitude [mm] (lateral ripple)")
    if (~fin).any():
        ax.pcolor(ve, me, np.ma.masked_where(fin, np.ones_like(tip)), hatch="///",
                  cmap=mcolors.ListedColormap(["0.85"]), shading="flat")
    _labels(ax)
    ax.set_title("forced tip response (hatched: unstable)", fontsize=10)
    return ax


def plot_envelope(env: Any, path: str | Path | None = None, title: str | None = None) -> Any:
    """The three panels side by side (stability, margin, tip); saved and closed when path is
    given. Returns the figure."""
    from fcrm.plots.style import new_figure, save_figure

    fig, ax = new_figure(1, 3, width=15.0, height=4.2)
    draw_stability(env, ax[0, 0], title)
    draw_margin(env, ax[0, 1])
    draw_tip(env, ax[0, 2])
    if path is not None:
        save_figure(fig, path)
    return fig
