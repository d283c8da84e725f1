"""Moved to `fcrm.excitation` (issue 17); re-exported here for existing scripts."""

from fcrm.excitation.motion import (  # noqa: F401
    _DIRS,
    BaseMotion,
    Move,
    as_motion,
    axial,
    drive_ripple,
    harmonic,
    harmonic_axial,
    harmonic_lateral,
    lateral,
    point_to_point,
    shaped_move,
    with_ripple,
)
