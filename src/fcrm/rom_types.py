"""The reduced-order model as a plain immutable object (no numerics that reach upstream).

Equations of motion for the modal coordinates q (unit-modal-mass modes, q in m kg^0.5):

    M(q) q'' + C q' + K q - Rx''(t) G q + Ry''(t) f + K3[q,q,q] + E[q, q', q'] = 0

    M(q)_ml   = M0_ml + sum_ik E_mikl q_i q_k
    K3[q,q,q]_m  = sum_jkl K3_mjkl q_j q_k q_l
    E[q,q',q']_m = sum_ikl E_mikl q_i q'_k q'_l

Tip deflection w(L, t) = sum_i tip_shape_i q_i [m].
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


def _frozen(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class ReducedOrderModel:
    """N-mode Galerkin model of the arm, physical units (SI, time in s).

    mass, damping, stiffness, parametric: (N, N); forcing, tip_shape, tip_slope: (N,);
    cubic, inertia: (N, N, N, N). natural_frequencies in rad/s, length in m.
    """

    mass: np.ndarray
    damping: np.ndarray
    stiffness: np.ndarray
    parametric: np.ndarray
    forcing: np.ndarray
    cubic: np.ndarray
    inertia: np.ndarray
    tip_shape: np.ndarray
    length: float
    tip_slope: np.ndarray | None = None
    natural_frequencies: np.ndarray | None = None
    damping_ratios: np.ndarray | None = None
    time_scale: float = 1.0
    formulation: str = "consistent"
    label: str = ""
    meta: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        n = len(self.tip_shape)
        for name in ("mass", "damping", "stiffness", "parametric", "forcing", "cubic",
                     "inertia", "tip_shape"):
            object.__setattr__(self, name, _frozen(getattr(self, name)))
        for name in ("tip_slope", "natural_frequencies", "damping_ratios"):
            v = getattr(self, name)
            if v is not None:
                object.__setattr__(self, name, _frozen(v))
        if self.natural_frequencies is None:
            w2 = np.linalg.eigvals(np.linalg.solve(self.mass, self.stiffness)).real
            object.__setattr__(self, "natural_frequencies", _frozen(np.sqrt(np.sort(w2))))
        if self.damping_ratios is None:
            z = np.diag(self.damping) / (2 * np.sqrt(np.diag(self.stiffness) * np.diag(self.mass)))
            object.__setattr__(self, "damping_ratios", _frozen(z))
        shapes = {"mass": (n, n), "damping": (n, n), "stiffness": (n, n),
                  "parametric": (n, n), "forcing": (n,), "cubic": (n,) * 4,
                  "inertia": (n,) * 4}
        for name, shp in shapes.items():
            if getattr(self, name).shape != shp:
                raise ValueError(f"{name} has shape {getattr(self, name).shape}, expected {shp}")

    @property
    def modes(self) -> int:
        """Number of retained modes N."""
        return len(self.tip_shape)

    @property
    def natural_frequencies_hz(self) -> np.ndarray:
        """Natural frequencies [Hz]."""
        return self.natural_frequencies / (2 * np.pi)

    def tip_deflection(self, q: np.ndarray) -> np.ndarray:
        """Tip deflection [m] for modal coordinates q (..., N)."""
        return np.asarray(q) @ self.tip_shape

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """State-dependent mass matrix M(q) (N, N)."""
        return self.mass + np.einsum("mikl,i,k->ml", self.inertia, q, q)

    def nonlinear_force(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """K3[q,q,q] + E[q,q',q'] (N,): the cubic curvature and velocity-inertia terms."""
        return (np.einsum("mjkl,j,k,l->m", self.cubic, q, q, q)
                + np.einsum("mikl,i,k,l->m", self.inertia, q, qd, qd))

    def acceleration(self, q: np.ndarray, qd: np.ndarray, ax: float, ay: float) -> np.ndarray:
        """q'' from the equations of motion at base accelerations ax = Rx'', ay = Ry'' [m/s^2]."""
        rhs = -(self.damping @ qd + self.stiffness @ q - ax * (self.parametric @ q)
                + ay * self.forcing + self.nonlinear_force(q, qd))
        return np.linalg.solve(self.mass_matrix(q), rhs)

    def energy(self, q: np.ndarray, qd: np.ndarray) -> float:
        """Total mechanical energy of the unforced model [J] (kinetic incl. quartic inertia)."""
        t = 0.5 * qd @ self.mass_matrix(q) @ qd
        v = 0.5 * q @ self.stiffness @ q + 0.25 * np.einsum("mjkl,m,j,k,l->", self.cubic,
                                                            q, q, q, q)
        return float(t + v)
