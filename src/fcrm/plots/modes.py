"""Mode-shape figures (the paper's Figs. 2 and 3)."""

from __future__ import annotations

import numpy as np

from fcrm.plots.style import COLORS, new_figure


def plot_mode_shapes(results: list, labels: list[str], modes: int = 3, fem: list | None = None):
    """First `modes` mass-normalised shapes, one panel per mode, one curve per payload.

    results: ModalResult per payload; fem: optional FemModes per payload (drawn as markers).
    Shapes are mass-normalised (tip mass included) and made dimensionless with sqrt(rho A L),
    so the drop of the first mode's amplitude with payload (the paper's Fig. 2) is visible.
    """
    fig, axes = new_figure(1, modes, width=3.4 * modes, height=3.2)
    axes = axes[0]
    for k in range(1, modes + 1):
        ax = axes[k - 1]
        for i, (res, lab) in enumerate(zip(results, labels, strict=True)):
            x = np.linspace(0, res.length, 301)
            phi = res.mode_shape(k, x)
            s = 1.0 / np.sqrt(res.mass_per_length * res.length)
            ax.plot(x * 1e3, phi / s, color=COLORS[i % len(COLORS)], label=lab)
            for xn in res.nodes_m(k):
                ax.plot(xn * 1e3, 0, "o", ms=4, color=COLORS[i % len(COLORS)])
            if fem is not None:
                fm = fem[i]
                xs = np.linspace(0, res.length, 21)
                w = fm.shape(xs, k)
                w = w * np.sign(w[-1] * phi[-1]) / s
                ax.plot(xs * 1e3, w, "x", ms=4, color=COLORS[i % len(COLORS)])
        ax.set_xlabel("x [mm]")
        ax.set_title(f"mode {k}")
    axes[0].set_ylabel("phi sqrt(rho A L) [-]")
    axes[0].legend(fontsize=8)
    return fig
