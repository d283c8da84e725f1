"""Branches of steady states: the one function that draws stable solid / unstable dashed,
its legend key, the cubic model's validity line and panel letters."""

from __future__ import annotations

from typing import Any

import numpy as np

VALIDITY_FRACTION = 0.2  # |w_tip| / L up to which the cubic model is trusted
UNSTABLE_LS = (0, (4.0, 2.5))  # dashes of unstable states, everywhere in fcrm


def segments(x: Any, y: Any, stable: Any):
    """Runs of equal stability as (x, y, stable); neighbouring runs share their boundary
    point, so the drawn curve has no gaps."""
    x, y, stable = np.asarray(x), np.asarray(y), np.asarray(stable, bool)
    start = 0
    for k in range(1, x.size + 1):
        if k == x.size or stable[k] != stable[start]:
            end = min(k + 1, x.size)
            yield x[start:end], y[start:end], bool(stable[start])
            start = k


def draw_branch(ax: Any, x: Any, y: Any, stable: Any, color: str | None = None,
                label: str | None = None, lw: float = 1.6, shift: float = 0.0) -> None:
    """Draw one branch on ax: solid where stable, dashed where unstable.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Target axes.
    x, y : array_like
        Abscissa (any unit) and ordinate, e.g. tip amplitude [mm].
    stable : array_like of bool
        Stability of each point.
    color : str, optional
        Line colour (default: the axes' next colour).
    label : str, optional
        Legend label, given to the first stable run.
    lw : float
        Line width of stable runs (unstable ones: 0.9 lw).
    shift : float
        Subtracted from x (e.g. to draw detuning instead of frequency).
    """
    if color is None:
        color = ax._get_lines.get_next_color()
    for xs, ys, st in segments(np.asarray(x, float) - shift, y, stable):
        ax.plot(xs, ys, color=color, ls="-" if st else UNSTABLE_LS, lw=lw if st else 0.9 * lw,
                label=label if (label and st) else None)
        if st:
            label = None


def style_legend(ax: Any, backbone: bool = True, **kw: Any) -> None:
    """Legend with the line-style key (stable solid, unstable dashed, backbone dash-dot)."""
    from matplotlib.lines import Line2D

    h, lab = ax.get_legend_handles_labels()
    h += [Line2D([], [], color="k", ls="-"), Line2D([], [], color="k", ls=UNSTABLE_LS)]
    lab += ["stable", "unstable"]
    if backbone:
        h.append(Line2D([], [], color="k", ls="-.", lw=0.9))
        lab.append("backbone")
    ax.legend(h, lab, fontsize=kw.pop("fontsize", 7), **kw)


def validity_line(ax: Any, length_m: float) -> None:
    """Horizontal line at 0.2 L tip deflection [mm] (length_m [m]), the cubic model's range."""
    y = 1e3 * VALIDITY_FRACTION * length_m
    ax.axhline(y, color="0.45", lw=0.8, ls=":")
    t = ax.annotate("0.2 L: cubic model's limit", (0.99, y), xycoords=("axes fraction", "data"),
                    ha="right", va="bottom", fontsize=7, color="0.35", annotation_clip=True)
    t.set_in_layout(False)


def panel(ax: Any, letter: str, title: str) -> None:
    """Panel title "(a) title", left-aligned."""
    ax.set_title(f"({letter}) {title}", fontsize=9, loc="left")
