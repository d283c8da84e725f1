"""Floquet stability chart figure (duck-typed on fcrm.floquet.StabilityChart): log10 max|mu|,
the mu = 1 contour, critical a0, tongue labels and given tongue boundaries."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from fcrm.plots._axes import axes


def draw_stability_chart(chart: Any, ax: Any = None,
                         boundaries: Sequence[tuple[Any, Any, Any, str]] = ()) -> Any:
    """Draw the chart on ax; boundaries: (a0 [m/s^2], lower [Hz], upper [Hz], kind) curves
    (e.g. the multiple-scales transition curves), dashed green. Returns the Axes."""
    ax = axes(ax, width=7.5, height=4.8)
    f, a = chart.frequency_hz, chart.a0_m_s2
    with np.errstate(divide="ignore"):
        z = np.log10(np.clip(np.nan_to_num(chart.max_multiplier, posinf=1e300), 1e-300, None))
    lim = max(float(np.nanmax(np.abs(z))), 1e-6)
    mesh = ax.pcolormesh(f, a, z.T, cmap="RdBu_r", vmin=-lim, vmax=lim, shading="auto")
    ax.figure.colorbar(mesh, ax=ax, label=r"$\log_{10}\max|\mu|$")
    if f.size > 1 and a.size > 1:
        ax.contour(f, a, chart.max_multiplier.T, levels=[1.0], colors="k", linewidths=1.0)
    ax.plot(f, chart.critical_a0, "k.", ms=3, label="critical $a_0$ (Floquet, refined)")
    for i, (ta, lo, hi, kind) in enumerate(boundaries):
        ax.plot(lo, ta, "--", color="tab:green", lw=1.2,
                label=f"{kind} boundary" if i == 0 else None)
        ax.plot(hi, ta, "--", color="tab:green", lw=1.2)
    for r in chart.regions:
        ax.annotate(r.label, (r.frequency_hz, r.a0_min_m_s2), textcoords="offset points",
                    xytext=(0, -10), ha="center", fontsize=8)
    ax.set_xlim(f[0], f[-1])
    ax.set_ylim(a[0], a[-1])
    ax.set_xlabel("axial excitation frequency $\\Omega/2\\pi$ [Hz]")
    ax.set_ylabel("axial amplitude $a_0$ [m/s$^2$]")
    ax.set_title("Floquet stability chart of the trivial solution")
    ax.legend(loc="upper right", fontsize=8)
    return ax
