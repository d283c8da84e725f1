"""Overlays: several results of one kind drawn by their own plot() on one Axes, saved."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from fcrm.plots.style import COLORS, new_figure, save_figure


def overlay(results: Sequence[Any], labels: Sequence[str], path: str | Path | None = None,
            legend: bool = True, **kw: Any) -> Any:
    """Call ``res.plot(ax=ax, color=..., label=...)`` for each result (one colour each) on
    one new Axes; save to path when given (the figure is then closed). Returns the Axes."""
    fig, ax = new_figure()
    for k, (res, lab) in enumerate(zip(results, labels, strict=True)):
        res.plot(ax=ax, color=COLORS[k % len(COLORS)], label=lab, **kw)
    if legend:
        ax.legend(fontsize=8)
    if path is not None:
        save_figure(fig, path)
    return ax
