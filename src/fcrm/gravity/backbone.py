"""Backbone of a mode about the sagged equilibrium (fcrm.statics.backbone, re-exported).

The computation sits below fcrm.rom, since fcrm.rom.mode_summary and fcrm.perturbation use it
for a model built under gravity; see fcrm.statics.backbone for the method and its checks.
"""

from fcrm.statics.backbone import Backbone, effective_backbone

__all__ = ["Backbone", "effective_backbone"]
