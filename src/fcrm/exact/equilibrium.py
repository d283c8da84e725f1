"""Static equilibrium of the geometrically exact model under a constant base acceleration.

F(q, 0, Rx''_s, Ry''_s) = 0 (the compiled generalised force at rest), solved by the
load-stepped Newton of fcrm.statics (Jacobian by central differences of the force), to a
residual below 1e-12 of the load scale. fcrm.exact.model uses it to attach the equilibrium to
a model built under gravity; fcrm.gravity for its analyses.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from fcrm.statics.equilibrium import load_stepped_newton


def exact_equilibrium(model: Any, axial_m_s2: float, lateral_m_s2: float, steps: int = 8
                      ) -> tuple[np.ndarray, int, float]:
    """Modal coordinates q0 of the geometrically exact model at rest under the constant base
    acceleration (axial_m_s2, lateral_m_s2) [m/s^2]; also Newton iterations and the relative
    residual (Jacobian by central differences of the compiled force)."""
    n = model.modes
    zero = np.zeros(n)
    scale = max(abs(lateral_m_s2) * float(np.abs(model.tip_shape).max())
                * model.rho_a * model.length, 1e-300) if lateral_m_s2 else 1.0
    qs = 1e-7 * model.length / float(np.abs(model.tip_shape).max())

    def res(q, s):
        return -model.mass_and_force(q, zero, s * axial_m_s2, s * lateral_m_s2)[1]

    def jac(q, s):
        J = np.empty((n, n))
        for j in range(n):
            e = np.zeros(n)
            e[j] = qs
            J[:, j] = (res(q + e, s) - res(q - e, s)) / (2 * qs)
        return J

    return load_stepped_newton(res, jac, n, scale, steps, "gravity")
