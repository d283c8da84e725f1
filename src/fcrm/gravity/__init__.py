"""Gravity: prestress, sag, buckling, and the linearisation about the static equilibrium.

Gravity is a constant base acceleration (fcrm.gravity.loads); the equilibrium of the cubic
and of the exact model under it is fcrm.gravity.statics; the modes about it
fcrm.gravity.modes; the ROM expanded about it (quadratic terms, sag-driven forcing,
simulation and steady state about it) fcrm.gravity.sag; its Floquet / forced-response chart
with primary-resonance bands fcrm.gravity.charts; the effective backbone with the quadratic
terms fcrm.gravity.backbone. Default config: no gravity, and nothing here changes any result.
"""

from fcrm.gravity.loads import (
    Buckling,
    axial_force,
    buckling,
    check_buckling,
    fem_buckling_factor,
    static_acceleration,
)
from fcrm.gravity.modes import GravityModes, modes_about_equilibrium
from fcrm.gravity.sag import (
    SagModel,
    expand_about_equilibrium,
    linear_periodic_response,
    sag_model,
    simulate_about_equilibrium,
    steady_about_equilibrium,
)
from fcrm.gravity.statics import Equilibrium, fem_static_tip, static_equilibrium

__all__ = ["Buckling", "Equilibrium", "GravityModes", "SagModel", "axial_force", "buckling",
           "check_buckling", "expand_about_equilibrium", "fem_buckling_factor",
           "fem_static_tip", "linear_periodic_response", "modes_about_equilibrium",
           "sag_model", "simulate_about_equilibrium", "static_acceleration",
           "static_equilibrium", "steady_about_equilibrium"]
