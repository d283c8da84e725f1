"""Gravity: prestress, sag, buckling, and the linearisation about the static equilibrium.

Gravity is a constant base acceleration. The low-level part that fcrm.rom, fcrm.exact and the
analyses apply when a model is built under [gravity] (static load, buckling, the cubic ROM's
equilibrium, its expansion and effective backbone) is fcrm.statics, below fcrm.rom; this
package holds the analyses of the equilibrium, at the analyses layer: the equilibrium of the
cubic and of the exact model with FE / corotational references (fcrm.gravity.statics), the
modes about it (fcrm.gravity.modes), the sag model of a config, its periodic response and the
simulation / steady state about it (fcrm.gravity.sag), its Floquet / forced-response chart
with primary-resonance bands (fcrm.gravity.charts). Default config: no gravity, and nothing
here changes any result.
"""

from fcrm.gravity.modes import GravityModes, modes_about_equilibrium
from fcrm.gravity.sag import (
    linear_periodic_response,
    sag_model,
    simulate_about_equilibrium,
    steady_about_equilibrium,
)
from fcrm.gravity.statics import Equilibrium, fem_static_tip, static_equilibrium
from fcrm.statics import (
    Backbone,
    Buckling,
    SagModel,
    axial_force,
    buckling,
    check_buckling,
    effective_backbone,
    expand_about_equilibrium,
    fem_buckling_factor,
    static_acceleration,
)

__all__ = ["Backbone", "Buckling", "Equilibrium", "GravityModes", "SagModel", "axial_force",
           "buckling", "check_buckling", "effective_backbone", "expand_about_equilibrium",
           "fem_buckling_factor", "fem_static_tip", "linear_periodic_response",
           "modes_about_equilibrium", "sag_model", "simulate_about_equilibrium",
           "static_acceleration", "static_equilibrium", "steady_about_equilibrium"]
