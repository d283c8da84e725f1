"""Geometrically exact reduced model of the arm and its corotational FE validation.

Public API: `ExactModel`, `build_exact_model`, `exact_rhs` / `exact_accel` (compiled kernels),
`dopri5_exact` (compiled integrator); `simulate_exact` / `steady_exact` are deprecated
(simulate it through fcrm.simulate.simulate / steady_state, method="shooting" for Newton
shooting); the independent corotational beam FE is in `fcrm.exact.corotational`; the
validation script is validation/exact_compare.py (outside the library).
"""

from fcrm.exact.integrate import dopri5_exact, harmonic_rows
from fcrm.exact.model import ExactModel, build_exact_model, exact_accel, exact_rhs
from fcrm.exact.simulate import ExactSimulation, ExactSteadyState, simulate_exact, steady_exact

__all__ = ["ExactModel", "ExactSimulation", "ExactSteadyState", "build_exact_model",
           "dopri5_exact", "exact_accel", "exact_rhs", "harmonic_rows", "simulate_exact",
           "steady_exact"]
