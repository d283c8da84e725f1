"""Gravity: prestress, sag, buckling, and the linearisation about the static equilibrium.

Gravity is a constant base acceleration (fcrm.gravity.loads); the equilibrium of the cubic
and of the exact model under it is fcrm.gravity.statics; the modes about it
fcrm.gravity.modes. Default config: no gravity, and nothing here changes any result.
"""

from fcrm.gravity.loads import (
    Buckling,
    axial_force,
    buckling,
    check_buckling,
    fem_buckling_factor,
    static_acceleration,
)
from fcrm.gravity.statics import Equilibrium, fem_static_tip, static_equilibrium

__all__ = ["Buckling", "Equilibrium", "axial_force", "buckling", "check_buckling",
           "fem_buckling_factor", "fem_static_tip", "static_acceleration",
           "static_equilibrium"]
