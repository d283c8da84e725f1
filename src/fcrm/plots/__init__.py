"""Every figure of fcrm, in one consistent style (matplotlib, Agg backend).

The bottom layer: it imports only matplotlib, numpy and fcrm.errors, and draws result objects
duck-typed (their plot() methods call these functions). ``draw_branch`` is the one function
that draws steady-state branches stable solid / unstable dashed."""

from fcrm.plots.branches import draw_branch, segments, style_legend
from fcrm.plots.overlay import overlay
from fcrm.plots.style import COLORS, new_figure, save_figure

__all__ = ["COLORS", "draw_branch", "new_figure", "overlay", "save_figure", "segments",
           "style_legend"]
