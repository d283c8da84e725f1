"""Figs. 4-8: principal parametric resonance by first-order multiple scales."""

PLANNED = [("fig04", "Fig. 4: parametric resonance of mode 1")]
REQUIRES = ("fcrm.perturbation",)


def build(ctx):
    return []
