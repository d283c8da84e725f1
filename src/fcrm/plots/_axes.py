"""The axes a result's plot() draws on: the caller's, or a new one in the fcrm style."""

from __future__ import annotations

from typing import Any


def axes(ax: Any = None, **figure_kw: Any) -> Any:
    """ax itself, or the Axes of a new fcrm-style figure (fcrm.plots.new_figure)."""
    if ax is not None:
        return ax
    from fcrm.plots.style import new_figure

    return new_figure(**figure_kw)[1]
