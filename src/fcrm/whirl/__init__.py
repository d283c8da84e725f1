"""Nonlinear motion of an isotropic arm in both planes and its whirling (docs/spatial.md).

`build_spatial_rom`: the 2N-mode ReducedOrderModel (w and v on the planar modes);
`whirl_multipliers` / `whirl_boundary`: the Floquet multipliers of a planar periodic orbit
in the out-of-plane variational equation, over an (Omega, a0) grid.
"""

from fcrm.whirl.boundary import WhirlBoundary, whirl_boundary, whirl_multipliers
from fcrm.whirl.branches import NonplanarBranch, nonplanar_branch
from fcrm.whirl.circular import CircularWhirl, circular_whirl
from fcrm.whirl.modulation import ModulationEquations, one_to_one
from fcrm.whirl.ms_chart import whirl_boundary_multiple_scales
from fcrm.whirl.planes import (
    PLANES,
    PlaneCharts,
    directed_lateral,
    plane_charts,
    plane_rom,
    turned_section,
)
from fcrm.whirl.rom3d import (
    build_spatial_rom,
    check_isotropic,
    check_out_of_plane,
    out_of_plane_forcing,
    plane_split,
)

__all__ = ["build_spatial_rom", "check_isotropic", "check_out_of_plane", "out_of_plane_forcing",
           "plane_split",
           "WhirlBoundary", "whirl_boundary", "whirl_multipliers", "ModulationEquations",
           "one_to_one", "whirl_boundary_multiple_scales", "NonplanarBranch",
           "nonplanar_branch", "CircularWhirl", "circular_whirl", "PLANES", "PlaneCharts",
           "directed_lateral", "plane_charts", "plane_rom", "turned_section"]
