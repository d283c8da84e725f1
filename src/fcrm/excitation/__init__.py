"""The base excitation, below the models and the analyses: one frozen description of the
base motion (`BaseMotion`: harmonic axial / lateral components, a point-to-point move,
optionally input shaped, with drive ripple, and sums of these) and one compiled
base-acceleration kernel (`fcrm.excitation.kernel`) used by every model.

Keyword helpers cover the common case: ``axial(a0_m_s2=25.0, frequency_hz=14.1)``,
``lateral(amplitude_m_s2=..., frequency_hz=...)``; ``+`` superposes two motions.
`periodic_axial` gives the common period and harmonic rows of a periodic axial motion (the
form of the Floquet analyses, which take a BaseMotion).
"""

from __future__ import annotations

from fcrm.excitation.kernel import base_accel, base_acceleration, harmonic_acceleration
from fcrm.excitation.motion import (
    BaseMotion,
    Move,
    as_motion,
    axial,
    drive_ripple,
    harmonic,
    harmonic_axial,
    harmonic_lateral,
    harmonic_parts,
    lateral,
    point_to_point,
    shaped_move,
    with_ripple,
)
from fcrm.excitation.periodic import common_period, periodic_axial, single_axial

__all__ = ["BaseMotion", "Move", "as_motion", "axial", "base_accel", "base_acceleration",
           "common_period",
           "drive_ripple", "harmonic", "harmonic_acceleration", "harmonic_axial",
           "harmonic_lateral", "harmonic_parts", "lateral", "periodic_axial", "point_to_point",
           "shaped_move", "single_axial", "with_ripple"]
