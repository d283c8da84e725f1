"""First-order multiple-scales analysis of one mode of the reduced-order model, physical units.

Principal parametric resonance (Rx'' = a0 cos(Omega t), Omega ~ 2 omega_p) and primary
resonance (Ry'' = ay cos(Omega t), Omega ~ omega_p). Amplitudes are tip deflections [mm],
frequencies excitation frequencies [Hz], accelerations [m/s^2]; no bookkeeping epsilon enters.
Derivation and validation: docs/perturbation.md.
"""

from fcrm.perturbation._core import (
    ModeCoefficients,
    averaged_jacobian,
    averaged_rhs,
    averaged_rhs_polar,
    mode_coefficients,
    primary_jacobian,
    primary_rhs,
)
from fcrm.perturbation.parametric import (
    Branch,
    ExcitationResponse,
    FrequencyResponse,
    TransitionCurve,
    critical_a0,
    default_frequency_range,
    excitation_response,
    frequency_response,
    steady_amplitude,
    transition_curve,
)
from fcrm.perturbation.primary import PrimaryResponse, default_primary_range, primary_resonance

__all__ = [
    "Branch", "ExcitationResponse", "FrequencyResponse", "ModeCoefficients", "PrimaryResponse",
    "TransitionCurve", "averaged_jacobian", "averaged_rhs", "averaged_rhs_polar", "critical_a0",
    "default_frequency_range", "default_primary_range", "excitation_response",
    "frequency_response", "mode_coefficients", "primary_jacobian", "primary_resonance",
    "primary_rhs", "steady_amplitude", "transition_curve",
]
