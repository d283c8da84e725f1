"""One figure style for the CLI and the report: labelled axes with units, readable sizes."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

STYLE = {
    "figure.dpi": 110,
    "savefig.dpi": 130,
    "font.size": 10,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "legend.frameon": False,
    "lines.linewidth": 1.6,
}
COLORS = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"]


def new_figure(nrows: int = 1, ncols: int = 1, width: float = 6.4, height: float = 4.0,
               **kw):
    """A (fig, axes) pair in the fcrm style."""
    with plt.rc_context(STYLE):
        fig, axes = plt.subplots(nrows, ncols, figsize=(width, height), squeeze=False,
                                 constrained_layout=True, **kw)
    for ax in axes.flat:
        ax.grid(True, alpha=0.3)
        ax.spines[["top", "right"]].set_visible(False)
    return fig, (axes[0, 0] if nrows == ncols == 1 else axes)


def save_figure(fig, path: str | Path, formats: tuple[str, ...] | None = None) -> list[Path]:
    """Save fig to path (and to each extra format with the same stem); close it."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    out = [path]
    fig.savefig(path)
    for ext in formats or ():
        p = path.with_suffix("." + ext)
        if p != path:
            fig.savefig(p)
            out.append(p)
    plt.close(fig)
    return out
