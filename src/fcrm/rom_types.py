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

from fcrm._docfill import docfill


def _frozen(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


# the modal state (q, qd) the model's methods take, and the model their Examples build
_doc = docfill(
    q_qd=("Parameters\n----------\nq : numpy.ndarray\n    (N,) modal coordinates [m kg^0.5].\n"
          "qd : numpy.ndarray\n    (N,) modal velocities [m kg^0.5 / s]."),
    ax_ay=("ax : float\n    Axial base acceleration Rx'' [m/s^2].\n"
           "ay : float\n    Lateral base acceleration Ry'' [m/s^2]."),
    rom=(">>> import numpy as np\n>>> from fcrm import build_rom, load_config\n"
         '>>> rom = build_rom(load_config(overrides={"payload.mass": 0.05}), modes=2)'))


@dataclass(frozen=True, eq=False)
@_doc
class ReducedOrderModel:
    """N-mode Galerkin model of the arm, physical units (SI, time in s).

    Modal coordinates q are in m kg^0.5 for unit-modal-mass modes; the equations of motion
    are those of the module docstring.

    Parameters
    ----------
    mass : numpy.ndarray
        (N, N) constant mass matrix M0 [-] (kg x shape^2).
    damping : numpy.ndarray
        (N, N) damping matrix C [1/s], modal: 2 zeta_p omega_p M0_pp.
    stiffness : numpy.ndarray
        (N, N) stiffness K [1/s^2].
    parametric : numpy.ndarray
        (N, N) parametric matrix G [1/m] multiplying the axial base acceleration Rx'' [m/s^2].
    forcing : numpy.ndarray
        (N,) lateral forcing vector f [kg^0.5] multiplying Ry'' [m/s^2].
    cubic : numpy.ndarray
        (N, N, N, N) cubic stiffness tensor K3 [1/(s^2 m^2 kg)].
    inertia : numpy.ndarray
        (N, N, N, N) nonlinear inertia tensor E [1/(m^2 kg)].
    tip_shape : numpy.ndarray
        (N,) phi_i(L) [kg^-0.5]: tip deflection w(L) = tip_shape @ q [m].
    length : float
        Arm length L [m].
    tip_slope : numpy.ndarray, optional
        (N,) phi_i'(L) [kg^-0.5 m^-1].
    natural_frequencies : numpy.ndarray, optional
        (N,) linear natural frequencies [rad/s]; from K and M0 when None.
    damping_ratios : numpy.ndarray, optional
        (N,) modal damping ratios [-]; from the diagonals when None.
    time_scale : float, default 1.0
        T [s] of the dimensionless form (1 for a model already dimensionless).
    formulation : str, default "consistent"
        "consistent" or "ju2017" (the paper's printed coefficients).
    label : str, default ""
        Legend text, e.g. the payload.
    meta : dict, optional
        Provenance: payload mass [kg], beta_l [-], normalisation, epsilon.

    Attributes
    ----------
    modes : int
        Number of retained modes N.
    natural_frequencies_hz : numpy.ndarray
        (N,) natural frequencies [Hz].

    Examples
    --------
    >>> from fcrm import build_rom, load_config
    >>> rom = build_rom(load_config(overrides={"payload.mass": 0.05}), modes=2)
    >>> rom.parametric.shape
    (2, 2)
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
        """Number of retained modes N.

        %(ex_rom)s
        >>> rom.modes
        2
        """
        return len(self.tip_shape)

    @property
    def natural_frequencies_hz(self) -> np.ndarray:
        """Natural frequencies [Hz].

        %(ex_rom)s
        >>> print(f"{rom.natural_frequencies_hz[0]:.3f} Hz")
        4.190 Hz
        """
        return self.natural_frequencies / (2 * np.pi)

    def tip_deflection(self, q: np.ndarray) -> np.ndarray:
        """Compute the tip deflection w(L) = tip_shape @ q.

        Parameters
        ----------
        q : numpy.ndarray
            (..., N) modal coordinates [m kg^0.5].

        Returns
        -------
        numpy.ndarray
            (...) tip deflection [m].

        %(ex_rom)s
        >>> print(f"{1e3 * rom.tip_deflection(np.array([0.01, 0.0])):.2f} mm")
        36.19 mm
        """
        return np.asarray(q) @ self.tip_shape

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """Evaluate the state-dependent mass matrix M(q) = M0 + E[., q, q].

        Parameters
        ----------
        q : numpy.ndarray
            (N,) modal coordinates [m kg^0.5].

        Returns
        -------
        numpy.ndarray
            (N, N) mass matrix [-].

        %(ex_rom)s
        >>> bool(np.allclose(rom.mass_matrix(np.zeros(2)), rom.mass))
        True
        """
        return self.mass + np.einsum("mikl,i,k->ml", self.inertia, q, q)

    def nonlinear_force(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """Evaluate K3[q,q,q] + E[q,q',q'], the cubic curvature and velocity-inertia terms.

        %(q_qd)s

        Returns
        -------
        numpy.ndarray
            (N,) generalised force per unit modal mass [m kg^0.5 / s^2].

        %(ex_rom)s
        >>> rom.nonlinear_force(np.zeros(2), np.zeros(2)).tolist()
        [0.0, 0.0]
        """
        return (np.einsum("mjkl,j,k,l->m", self.cubic, q, q, q)
                + np.einsum("mikl,i,k,l->m", self.inertia, q, qd, qd))

    def acceleration(self, q: np.ndarray, qd: np.ndarray, ax: float, ay: float) -> np.ndarray:
        """Solve the equations of motion for q''.

        %(q_qd, ax_ay)s

        Returns
        -------
        numpy.ndarray
            (N,) modal accelerations q'' [m kg^0.5 / s^2].

        %(ex_rom)s
        >>> qdd = rom.acceleration(np.zeros(2), np.zeros(2), 0.0, 1.0)
        >>> bool(np.allclose(qdd, -np.linalg.solve(rom.mass, rom.forcing)))
        True
        """
        rhs = -(self.damping @ qd + self.stiffness @ q - ax * (self.parametric @ q)
                + ay * self.forcing + self.nonlinear_force(q, qd))
        return np.linalg.solve(self.mass_matrix(q), rhs)

    def energy(self, q: np.ndarray, qd: np.ndarray) -> float:
        """Compute the total mechanical energy of the unforced model.

        %(q_qd)s

        Returns
        -------
        float
            Kinetic (incl. the quartic inertia term) plus potential energy [J].

        %(ex_rom)s
        >>> e = rom.energy(np.array([0.01, 0.0]), np.zeros(2))
        >>> w1 = rom.natural_frequencies[0]
        >>> bool(abs(e / (0.5 * w1**2 * 0.01**2) - 1) < 0.01)  # small amplitude: linear
        True
        """
        t = 0.5 * qd @ self.mass_matrix(q) @ qd
        v = 0.5 * q @ self.stiffness @ q + 0.25 * np.einsum("mjkl,m,j,k,l->", self.cubic,
                                                            q, q, q, q)
        return float(t + v)
