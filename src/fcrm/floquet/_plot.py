"""Figure of a stability chart: log10 max|mu|, the mu = 1 contour, critical a0, tongue labels,
and the multiple-scales transition curves of the principal resonances."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from fcrm.floquet._chart import StabilityChart
from fcrm.rom_types import ReducedOrderModel


def _first_order_boundary(rom: ReducedOrderModel, mode: int, a0: np.ndarray):
    """Fallback: Omega = 2 w_p +- sqrt((a0 G_pp/(2 w_p M_pp))^2 - (2 zeta_p w_p)^2) [Hz]."""
    p = mode - 1
    w = float(rom.natural_frequencies[p])
    z = float(rom.damping_ratios[p])
    g = float(rom.parametric[p, p]) / float(rom.mass[p, p])
    with np.errstate(invalid="ignore"):
        s = np.sqrt((a0 * abs(g) / (2 * w)) ** 2 - (2 * z * w) ** 2)
    return a0, (2 * w - s) / (2 * np.pi), (2 * w + s) / (2 * np.pi)


def _transition(rom: ReducedOrderModel, mode: int, a0: np.ndarray):
    try:
        from fcrm.perturbation import transition_curve

        tc = transition_curve(rom, mode, a0)
        return (np.asarray(tc.a0_m_s2), np.asarray(tc.frequency_lower_hz),
                np.asarray(tc.frequency_upper_hz), "multiple scales")
    except Exception:  # not available or no coupling for this mode: use the closed form
        a, lo, hi = _first_order_boundary(rom, mode, a0)
        return a, lo, hi, "first order"


def plot_chart(chart: StabilityChart, rom: ReducedOrderModel, path: str | Path) -> Path:
    """Write the chart figure to path (PNG/SVG by suffix)."""
    from fcrm.plots.style import new_figure, save_figure

    f, a = chart.frequency_hz, chart.a0_m_s2
    fig, ax = new_figure(width=7.5, height=4.8)
    with np.errstate(divide="ignore"):
        z = np.log10(np.clip(np.nan_to_num(chart.max_multiplier, posinf=1e300), 1e-300, None))
    lim = max(float(np.nanmax(np.abs(z))), 1e-6)
    mesh = ax.pcolormesh(f, a, z.T, cmap="RdBu_r", vmin=-lim, vmax=lim, shading="auto")
    fig.colorbar(mesh, ax=ax, label=r"$\log_{10}\max|\mu|$")
    if f.size > 1 and a.size > 1:
        ax.contour(f, a, chart.max_multiplier.T, levels=[1.0], colors="k", linewidths=1.0)
    ax.plot(f, chart.critical_a0, "k.", ms=3, label="critical $a_0$ (Floquet, refined)")
    aa = np.linspace(0.0, float(a[-1]), 200)
    for p in range(1, rom.modes + 1):
        if 2 * rom.natural_frequencies_hz[p - 1] > 1.2 * f[-1]:
            continue
        ta, lo, hi, kind = _transition(rom, p, aa)
        ax.plot(lo, ta, "--", color="tab:green", lw=1.2,
                label=f"{kind} boundary" if p == 1 else None)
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
    save_figure(fig, path)
    return Path(path)
