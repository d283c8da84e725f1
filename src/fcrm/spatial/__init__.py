"""The arm in three dimensions: bending in both planes, twist, an offset payload.

Axes: x along the arm, z the planar model's bending direction (across ``beam.thickness``), y
the out-of-plane one (across ``beam.width``). So far the linear coupled modes
(`spatial_modes`, docs/spatial.md).
"""

from fcrm.spatial._field import (
    SpatialArm,
    boundary_matrix,
    dynamic_stiffness,
    frequency_roots,
    mode_count,
    scaled_determinant,
    tip_mass_matrix,
)
from fcrm.spatial._modes import KINDS, SpatialModes, spatial_modes

__all__ = ["SpatialArm", "SpatialModes", "spatial_modes", "boundary_matrix",
           "dynamic_stiffness", "frequency_roots", "mode_count", "scaled_determinant",
           "tip_mass_matrix", "KINDS"]
