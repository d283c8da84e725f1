"""Figures in one consistent style (matplotlib, Agg backend)."""

from fcrm.plots.style import new_figure, save_figure

__all__ = ["new_figure", "save_figure"]
