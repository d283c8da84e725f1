"""Geometrically exact reduced model of the arm and its corotational FE validation.

Public API: `ExactModel`, `build_exact_model`, `exact_rhs` (compiled RHS), `simulate_exact`,
`steady_exact` and, in `fcrm.exact.corotational`, the independent corotational beam FE.
"""

from fcrm.exact.model import ExactModel, build_exact_model, exact_accel, exact_rhs

__all__ = ["ExactModel", "build_exact_model", "exact_accel", "exact_rhs"]
