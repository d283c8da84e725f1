"""Drawing helpers shared by the report's figures: branches with stable solid / unstable
dashed, the cubic model's validity level, panel letters."""

from __future__ import annotations

import numpy as np

VALIDITY_FRACTION = 0.2  # |w_tip| / L up to which the cubic model is trusted


def segments(x: np.ndarray, y: np.ndarray, stable: np.ndarray):
    """Runs of equal stability (neighbouring runs share their boundary point)."""
    x, y, stable = np.asarray(x), np.asarray(y), np.asarray(stable, bool)
    start = 0
    for k in range(1, x.size + 1):
        if k == x.size or stable[k] != stable[start]:
            end = min(k + 1, x.size)
            yield x[start:end], y[start:end], bool(stable[start])
            start = k


def draw_branch(ax, x, y, stable, color: str, label: str | None = None, lw: float = 1.6,
                shift: float = 0.0) -> None:
    """A branch: solid where stable, dashed where unstable; label on the first stable run."""
    for xs, ys, st in segments(np.asarray(x) - shift, y, stable):
        ax.plot(xs, ys, color=color, ls="-" if st else (0, (4.0, 2.5)), lw=lw if st else 0.9 * lw,
                label=label if (label and st) else None)
        if st:
            label = None


def validity_line(ax, length_m: float) -> None:
    """Horizontal line at 0.2 L tip deflection [mm], the cubic model's range."""
    y = 1e3 * VALIDITY_FRACTION * length_m
    ax.axhline(y, color="0.45", lw=0.8, ls=":")
    t = ax.annotate("0.2 L: cubic model's limit", (0.99, y), xycoords=("axes fraction", "data"),
                    ha="right", va="bottom", fontsize=7, color="0.35", annotation_clip=True)
    t.set_in_layout(False)


def style_legend(ax, **kw) -> None:
    """Legend with the line-style key (stable solid, unstable dashed, backbone dash-dot)."""
    from matplotlib.lines import Line2D

    h, lab = ax.get_legend_handles_labels()
    h += [Line2D([], [], color="k", ls="-"), Line2D([], [], color="k", ls="--"),
          Line2D([], [], color="k", ls="-.", lw=0.9)]
    lab += ["stable", "unstable", "backbone"]
    ax.legend(h, lab, fontsize=7, **kw)


def panel(ax, letter: str, title: str) -> None:
    ax.set_title(f"({letter}) {title}", fontsize=9, loc="left")
