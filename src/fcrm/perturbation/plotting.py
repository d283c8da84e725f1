"""Figures of the multiple-scales results: stable solid, unstable dashed, backbone dash-dot,
jumps and saddle nodes marked; overlays for several payloads."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from fcrm.perturbation.parametric import (
    Branch,
    ExcitationResponse,
    FrequencyResponse,
    TransitionCurve,
)
from fcrm.perturbation.primary import PrimaryResponse


def _segments(x: np.ndarray, y: np.ndarray, stable: np.ndarray):
    """Runs of equal stability; neighbouring runs share their boundary point."""
    if x.size == 0:
        return
    start = 0
    for k in range(1, x.size + 1):
        if k == x.size or stable[k] != stable[start]:
            end = min(k + 1, x.size)
            yield x[start:end], y[start:end], bool(stable[start])
            start = k


def _draw_branch(ax, b: Branch, color: str, label: str | None) -> None:
    for xs, ys, st in _segments(b.x, b.tip_amplitude_mm, b.stable):
        ax.plot(xs, ys, color=color, ls="-" if st else "--", lw=1.6 if st else 1.1,
                label=label if st and label else None)
        if st and label:
            label = None


def _frc_like(ax, res, color: str, label: str) -> None:
    for b in res.branches:
        _draw_branch(ax, b, color, label)
        label = None
    ax.plot(res.backbone_frequency_hz, res.backbone_tip_amplitude_mm, color=color, ls="-.",
            lw=0.9, alpha=0.8)
    for f, a in res.saddle_nodes:
        ax.plot([f], [a], "o", mfc="none", color=color)
    for j in getattr(res, "jumps", ()):
        ax.annotate("", xy=(j["frequency_hz"], j["to_mm"]), xytext=(j["frequency_hz"],
                    j["from_mm"]), arrowprops={"arrowstyle": "->", "color": color, "lw": 0.9})


def plot_frequency_responses(results: Sequence[FrequencyResponse | PrimaryResponse],
                             labels: Sequence[str], path: str | Path,
                             ymax_mm: float | None = None) -> None:
    """Overlay frequency-response curves (one colour per result) and save to path."""
    from fcrm.plots.style import COLORS, new_figure, save_figure

    fig, ax = new_figure()
    for k, (res, lab) in enumerate(zip(results, labels, strict=True)):
        _frc_like(ax, res, COLORS[k % len(COLORS)], lab)
    first = results[0]
    kind = "primary" if isinstance(first, PrimaryResponse) else "parametric"
    ax.set_xlabel("excitation frequency $\\Omega/2\\pi$ [Hz]")
    ax.set_ylabel("tip amplitude [mm]")
    if ymax_mm is not None:
        ax.set_ylim(0, ymax_mm)
    else:
        ax.set_ylim(bottom=0)
    ax.set_title(f"mode {first.mode}, {kind} resonance (solid stable, dashed unstable, "
                 "dash-dot backbone)", fontsize=8)
    ax.legend(fontsize=8)
    save_figure(fig, path)


def plot_excitation_responses(results: Sequence[ExcitationResponse], labels: Sequence[str],
                              path: str | Path) -> None:
    """Overlay excitation-response curves, saddle nodes as open circles."""
    from fcrm.plots.style import COLORS, new_figure, save_figure

    fig, ax = new_figure()
    for k, (res, lab) in enumerate(zip(results, labels, strict=True)):
        color, label = COLORS[k % len(COLORS)], lab
        for b in res.branches:
            _draw_branch(ax, b, color, label)
            label = None
        if res.saddle_node is not None:
            ax.plot([res.saddle_node[0]], [res.saddle_node[1]], "o", mfc="none", color=color)
    ax.set_xlabel("axial base acceleration amplitude $a_0$ [m/s$^2$]")
    ax.set_ylabel("tip amplitude [mm]")
    ax.set_ylim(bottom=0)
    ax.set_title(f"mode {results[0].mode}, excitation response at "
                 f"{results[0].frequency_hz:.4g} Hz", fontsize=9)
    ax.legend(fontsize=8)
    save_figure(fig, path)


def plot_transition_curves(curves: Sequence[TransitionCurve], labels: Sequence[str],
                           path: str | Path) -> None:
    """Overlay instability tongues of the trivial state in the (frequency, a0) plane."""
    from fcrm.plots.style import COLORS, new_figure, save_figure

    fig, ax = new_figure()
    for k, (tc, lab) in enumerate(zip(curves, labels, strict=True)):
        pts = tc.curve_points()
        ax.plot([q["frequency_hz"] for q in pts], [q["a0_m_s2"] for q in pts],
                color=COLORS[k % len(COLORS)], label=lab)
        ax.plot([tc.critical[0]], [tc.critical[1]], "v", color=COLORS[k % len(COLORS)])
    ax.set_xlabel("excitation frequency $\\Omega/2\\pi$ [Hz]")
    ax.set_ylabel("axial base acceleration amplitude $a_0$ [m/s$^2$]")
    ax.set_title(f"mode {curves[0].mode}: trivial state unstable above the curves", fontsize=9)
    ax.legend(fontsize=8)
    save_figure(fig, path)
