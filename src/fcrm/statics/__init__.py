"""The arm at rest under a constant base acceleration (gravity): the low-level part.

Gravity is exactly a constant base acceleration (fcrm.statics.loads: the static load, the
axial force, buckling). fcrm.statics.equilibrium solves the cubic ROM's static equilibrium and
attaches it to a ROM built under gravity (with_equilibrium, static_state); fcrm.statics.expansion
expands the ROM about it (SagModel) and fcrm.statics.backbone condenses the sag's quadratic terms
into an effective backbone coefficient; fcrm.statics.stress gives the root stress under the
move's acceleration and gravity.

Layer: below fcrm.rom, above fcrm.fem / fcrm.rom_types (pyproject's import-linter contract):
fcrm.rom, fcrm.exact, fcrm.simulate, fcrm.floquet and fcrm.perturbation use it; the analyses
of the equilibrium (modes with FE / corotational references, sag model from a config, charts,
simulation about the equilibrium) are in fcrm.gravity, at the analyses layer.
"""

from fcrm.statics.backbone import Backbone, effective_backbone
from fcrm.statics.equilibrium import (
    EQUILIBRIUM_KEY,
    STATIC_KEY,
    axial_quartic,
    cubic_equilibrium,
    cubic_jacobian,
    galerkin_linearisation,
    gravity_rom,
    load_stepped_newton,
    static_state,
    with_equilibrium,
)
from fcrm.statics.expansion import SagModel, expand_about_equilibrium
from fcrm.statics.loads import (
    BUCKLING_ELEMENTS,
    Buckling,
    axial_force,
    buckling,
    check_buckling,
    fem_buckling_factor,
    static_acceleration,
)
from fcrm.statics.stress import Stress, arm_stress, root_stress

__all__ = ["Stress", "arm_stress", "root_stress",
           "BUCKLING_ELEMENTS", "Backbone", "Buckling", "EQUILIBRIUM_KEY", "STATIC_KEY",
           "SagModel", "axial_force", "axial_quartic", "buckling", "check_buckling",
           "cubic_equilibrium", "cubic_jacobian", "effective_backbone",
           "expand_about_equilibrium", "fem_buckling_factor", "galerkin_linearisation",
           "gravity_rom", "load_stepped_newton", "static_acceleration", "static_state",
           "with_equilibrium"]
