"""Figures of the multiple-scales results (duck-typed: no import of fcrm.perturbation):
branches stable solid / unstable dashed, backbone dash-dot, jumps and saddle nodes marked."""

from __future__ import annotations

from typing import Any

from fcrm.plots._axes import axes
from fcrm.plots.branches import draw_branch

FREQ_LABEL = "excitation frequency $\\Omega/2\\pi$ [Hz]"
A0_LABEL = "axial base acceleration amplitude $a_0$ [m/s$^2$]"


def _axes_color(ax: Any, color: str | None) -> tuple[Any, str]:
    """The Axes (a new one when None) and the colour (the Axes' next one when None)."""
    ax = axes(ax)
    return ax, (ax._get_lines.get_next_color() if color is None else color)


def _branches(ax: Any, branches: Any, color: str, label: str | None) -> None:
    """Every branch in one colour, stable solid / unstable dashed; label on the first only."""
    for b in branches:
        draw_branch(ax, b.x, b.tip_amplitude_mm, b.stable, color, label, lw=1.6)
        label = None


def draw_frequency_response(res: Any, ax: Any = None, color: str | None = None,
                            label: str | None = None, ymax_mm: float | None = None) -> Any:
    """Frequency response (parametric or primary) on ax: its branches, the backbone
    (dash-dot), saddle nodes (open circles) and jumps (arrows); returns the Axes."""
    ax, color = _axes_color(ax, color)
    _branches(ax, res.branches, color, label)
    ax.plot(res.backbone_frequency_hz, res.backbone_tip_amplitude_mm, color=color, ls="-.",
            lw=0.9, alpha=0.8)
    for f, a in res.saddle_nodes:
        ax.plot([f], [a], "o", mfc="none", color=color)
    for j in getattr(res, "jumps", ()):
        ax.annotate("", xy=(j["frequency_hz"], j["to_mm"]), xytext=(j["frequency_hz"],
                    j["from_mm"]), arrowprops={"arrowstyle": "->", "color": color, "lw": 0.9})
    kind = "parametric" if hasattr(res, "a0_m_s2") else "primary"
    ax.set_xlabel(FREQ_LABEL)
    ax.set_ylabel("tip amplitude [mm]")
    ax.set_ylim(0, ymax_mm) if ymax_mm is not None else ax.set_ylim(bottom=0)
    ax.set_title(f"mode {res.mode}, {kind} resonance (solid stable, dashed unstable, "
                 "dash-dot backbone)", fontsize=8)
    return ax


def draw_excitation_response(res: Any, ax: Any = None, color: str | None = None,
                             label: str | None = None) -> Any:
    """Excitation response (tip amplitude vs a0) on ax, its saddle node as an open circle."""
    ax, color = _axes_color(ax, color)
    _branches(ax, res.branches, color, label)
    if res.saddle_node is not None:
        ax.plot([res.saddle_node[0]], [res.saddle_node[1]], "o", mfc="none", color=color)
    ax.set_xlabel(A0_LABEL)
    ax.set_ylabel("tip amplitude [mm]")
    ax.set_ylim(bottom=0)
    ax.set_title(f"mode {res.mode}, excitation response at {res.frequency_hz:.4g} Hz",
                 fontsize=9)
    return ax


def draw_transition_curve(tc: Any, ax: Any = None, color: str | None = None,
                          label: str | None = None) -> Any:
    """Instability tongue of the trivial state in the (frequency, a0) plane, tip marked."""
    ax, color = _axes_color(ax, color)
    pts = tc.curve_points()
    ax.plot([q["frequency_hz"] for q in pts], [q["a0_m_s2"] for q in pts], color=color,
            label=label)
    ax.plot([tc.critical[0]], [tc.critical[1]], "v", color=color)
    ax.set_xlabel(FREQ_LABEL)
    ax.set_ylabel(A0_LABEL)
    ax.set_title(f"mode {tc.mode}: trivial state unstable above the curves", fontsize=9)
    return ax


def draw_perturbation_branch(b: Any, ax: Any = None, color: str | None = None,
                             label: str | None = None) -> Any:
    """One branch (stable solid, unstable dashed) over its swept variable."""
    ax = axes(ax)
    draw_branch(ax, b.x, b.tip_amplitude_mm, b.stable, color, label or b.name)
    ax.set_xlabel(FREQ_LABEL if b.x_name == "frequency_hz" else A0_LABEL)
    ax.set_ylabel("tip amplitude [mm]")
    return ax
