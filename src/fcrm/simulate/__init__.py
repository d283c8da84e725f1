"""Direct time simulation of the nonlinear N-mode arm model (numba-compiled).

Public API: `simulate`, `steady_state`, `frequency_sweep`, the base-motion builders and the
compiled integrators (`dopri5`, `rk4`, `rk4_batch`).
"""

from fcrm.simulate.base_motion import (
    BaseMotion,
    harmonic,
    harmonic_axial,
    harmonic_lateral,
    point_to_point,
)
from fcrm.simulate.core import SimulationResult, simulate
from fcrm.simulate.integrators import dopri5, rk4, rk4_batch
from fcrm.simulate.steady import SteadyState, steady_state
from fcrm.simulate.sweep import FrequencySweep, frequency_sweep

__all__ = ["BaseMotion", "FrequencySweep", "SimulationResult", "SteadyState", "dopri5",
           "frequency_sweep", "harmonic", "harmonic_axial", "harmonic_lateral",
           "point_to_point", "rk4", "rk4_batch", "simulate", "steady_state"]
