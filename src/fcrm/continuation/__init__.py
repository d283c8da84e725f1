"""Periodic solutions of the N-mode arm model by numerical continuation.

Methods are values passed to the analysis functions:
`HarmonicBalance(harmonics=H)` (AFT harmonic balance, Hill stability) or `Shooting(rtol=...)`
(period map with the monodromy from the variational equations). Shooting also accepts the
geometrically exact model (fcrm.models.build_model with model.kinematics = "exact"; monodromy
by finite differences of the period map, see ExactShootingSystem); harmonic balance does not.
Entry points::

    continue_branch(rom, HarmonicBalance(7), "excitation.lateral_frequency", (3.5, 5.0),
                    lateral_amplitude_m_s2=0.5) -> Branch
    trace_parametric_resonance(rom, mode=1, a0_m_s2=12.0) -> ContinuationResult
    continuation_diagram(rom, method, parameter, range, ...) -> ContinuationResult

Parameters: "excitation.axial_frequency" [Hz], "excitation.axial_amplitude" [m/s^2],
"excitation.lateral_frequency" [Hz], "excitation.lateral_amplitude" [m/s^2],
"payload.mass" [kg] (needs config=). Tip amplitudes are half the peak-to-peak tip deflection
over the response period [mm] (period 2/f under axial excitation, 1/f under lateral).

Under gravity (a model built from a config with [gravity], which carries its static load and
equilibrium q0) both methods solve for the motion about q0 (coefficients and states are about
it; amplitudes are about the mean, as fcrm.simulate.steady_state's); with a sag the axial
ripple also forces the arm directly, the response period is then 1/f and the branch starts
from the linear forced response (no trivial branch). See fcrm.continuation.model.
"""

from fcrm.continuation.entry import (
    continuation_diagram,
    continue_branch,
    trace_parametric_resonance,
)
from fcrm.continuation.hb import HarmonicBalance
from fcrm.continuation.model import PARAMETERS, Excitation
from fcrm.continuation.palc import PalcOptions
from fcrm.continuation.results import Branch, ContinuationResult, SpecialPoint
from fcrm.continuation.shooting import Shooting

__all__ = ["PARAMETERS", "Branch", "ContinuationResult", "Excitation", "HarmonicBalance",
           "PalcOptions", "Shooting", "SpecialPoint", "continuation_diagram", "continue_branch",
           "trace_parametric_resonance"]
