"""Envelope figure: max Floquet multiplier and forced tip amplitude over (speed, payload)."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def _edges(x: np.ndarray) -> np.ndarray:
    if x.size == 1:
        d = max(abs(x[0]) * 0.05, 1e-3)
        return np.array([x[0] - d, x[0] + d])
    mid = 0.5 * (x[1:] + x[:-1])
    return np.concatenate([[2 * x[0] - mid[0]], mid, [2 * x[-1] - mid[-1]]])


def plot_envelope(env, path: str | Path | None = None, title: str | None = None):
    """Three panels over traverse speed [m/s] (x) and payload [kg] (y): left, the largest Floquet
    multiplier over one ripple period (log colour scale centred on 1, forbidden bands outlined in
    black with their resonance labels); middle, the ripple margin (contours 2x and 10x); right, the
    tip amplitude [mm] with unstable points hatched grey. Returns the figure (saved and closed
    when path is given)."""
    import matplotlib.colors as mcolors
    from matplotlib.patches import Rectangle

    from fcrm.plots.style import new_figure, save_figure

    v, m = env.speed_m_s, env.payload_kg
    ve, me = _edges(v), _edges(m)
    fig, axes = new_figure(1, 3, width=15.0, height=4.2)
    ax0, axm, ax1 = axes[0, 0], axes[0, 1], axes[0, 2]
    mu = np.where(np.isfinite(env.max_multiplier), env.max_multiplier, 1e6).T
    lo = min(float(np.min(mu)), 0.999)
    hi = max(float(np.max(mu)), 1.001)
    norm = mcolors.TwoSlopeNorm(vcenter=0.0, vmin=np.log10(lo), vmax=np.log10(hi))
    pc = ax0.pcolormesh(ve, me, np.log10(mu), cmap="RdBu_r", norm=norm, shading="flat")
    fig.colorbar(pc, ax=ax0, label="log10 max |Floquet multiplier| (per period)")
    marg = np.where(np.isfinite(env.margin), env.margin, env.margin_cap).T
    mnorm = mcolors.TwoSlopeNorm(vcenter=0.0, vmin=min(np.log10(marg.min()), -0.01),
                                 vmax=max(np.log10(env.margin_cap), 0.01))
    pcm = axm.pcolormesh(ve, me, np.log10(marg), cmap="RdYlGn", norm=mnorm, shading="flat")
    fig.colorbar(pcm, ax=axm, label=f"log10 ripple margin (capped at {env.margin_cap:g})")
    if v.size > 1 and m.size > 1:
        cs = axm.contour(v, m, marg, levels=[2.0, 10.0], colors="k", linewidths=0.8,
                         linestyles="--")
        axm.clabel(cs, fmt=lambda x: f"{x:g}x", fontsize=7)
    axm.set_xlabel("traverse speed v [m/s]")
    axm.set_ylabel("payload m_t [kg]")
    axm.set_title("margin: ripple growth factor to instability", fontsize=10)
    dm = np.diff(me)
    for b in env.forbidden_bands:
        j = int(np.argmin(np.abs(m - b["payload_kg"])))
        ax0.add_patch(Rectangle(
            (b["speed_min_m_s"], me[j]), b["speed_max_m_s"] - b["speed_min_m_s"], dm[j],
            fill=False, edgecolor="k", linewidth=1.2))
        if m.size <= 6:
            ax0.annotate(b["label"].split(" by ")[0], (b["speed_min_m_s"], me[j] + 0.8 * dm[j]),
                         fontsize=6, rotation=90, va="top")
    ax0.set_xlabel("traverse speed v [m/s]")
    ax0.set_ylabel("payload m_t [kg]")
    ax0.set_title("stability (red: forbidden)" if title is None else title, fontsize=10)
    tip = env.tip_amplitude_mm.T
    fin = np.isfinite(tip)
    pos = tip[fin & (tip > 0)]
    if pos.size:
        tnorm = mcolors.LogNorm(vmin=max(pos.min(), pos.max() * 1e-4), vmax=pos.max())
        pc1 = ax1.pcolormesh(ve, me, np.ma.masked_invalid(np.where(fin, tip, np.nan)),
                             cmap="viridis", norm=tnorm, shading="flat")
        fig.colorbar(pc1, ax=ax1, label="tip amplitude [mm] (lateral ripple)")
    if (~fin).any():
        ax1.pcolor(ve, me, np.ma.masked_where(fin, np.ones_like(tip)), hatch="///",
                   cmap=mcolors.ListedColormap(["0.85"]), shading="flat")
    ax1.set_xlabel("traverse speed v [m/s]")
    ax1.set_ylabel("payload m_t [kg]")
    ax1.set_title("forced tip response (hatched: unstable)", fontsize=10)
    if path is not None:
        save_figure(fig, path)
    return fig
