"""Natural frequencies of the linearisation about the static equilibrium under gravity.

* "galerkin": the cubic ROM linearised about its equilibrium q0,
  M(q0) r'' + (K - Rx''_s G + dK3(q0)) r = 0 (geometric stiffness G of the free modes,
  curvature stiffening and inertia of the sag);
* "exact": the geometrically exact model linearised about its equilibrium (Jacobian of the
  compiled generalised force by central differences);
* "fem": Hermite FE with the geometric stiffness of N(x) = Rx''_s (rho A (L - x) + m_t),
  (K - Rx''_s Kg) v = omega^2 M v, about the straight arm (exact when gravity is axial); with a
  lateral component the FE is linearised about its sagged state, as the corotational FE
  (fcrm.exact.corotational, consistent tangent, lumped mass).

There is no closed form with the variable axial load N(x) of self-weight, so no "analytic"
route with gravity (fcrm.modal's analytic modes are those of the unloaded arm).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.linalg import eigh

from fcrm.config import Config
from fcrm.errors import FcrmInputError
from fcrm.fem import assemble
from fcrm.gravity._docs import doc
from fcrm.gravity.statics import corotational_static_state, static_equilibrium
from fcrm.modal import modal_analysis
from fcrm.models import build_model
from fcrm.statics.equilibrium import galerkin_linearisation, gravity_rom
from fcrm.statics.loads import axial_force, buckling, check_buckling, static_acceleration

METHODS = ("galerkin", "exact", "fem")
__all__ = ["METHODS", "GravityModes", "LoadedModeShapes", "galerkin_linearisation",
           "modes_about_equilibrium"]


# (duplicates: the frozen-result header GravityModes shares with Equilibrium and others)
@doc.result
class GravityModes:
    """Natural frequencies of the linearisation about the static equilibrium under gravity.

    Parameters
    ----------
    omega_rad_s : numpy.ndarray
        Angular natural frequencies (modes,) [rad/s]; ``frequencies_hz`` in [Hz].
    static_tip_m : float
        Static transverse tip deflection [m].
    method : str
        ``"galerkin"``, ``"exact"`` or ``"fem"``.
    axial_m_s2 : float
        Constant axial base acceleration, gravity included [m/s^2].
    lateral_m_s2 : float
        Constant lateral base acceleration, gravity included [m/s^2].
    buckling_load_factor : float
        Factor [-] on the axial load that buckles the arm (inf when in tension).
    critical_payload_kg : float
        Payload [kg] that buckles the arm (inf when in tension).
    nodes_m : tuple, optional
        Per mode, the interior zeros of the mode shape [m] (galerkin only).
    vectors : numpy.ndarray, optional
        (N, count) mode vectors in the unloaded modal basis, mass-normalised with M(q0)
        (galerkin only); `shapes` turns them into mode shapes.
    basis : ModalResult, optional
        The unloaded modes the vectors are written in (galerkin only).

    Examples
    --------
    %(level)s
    >>> from fcrm.gravity import modes_about_equilibrium
    >>> print(f"{modes_about_equilibrium(cfg).frequencies_hz[0]:.3f} Hz")
    7.088 Hz
    """

    omega_rad_s: np.ndarray
    static_tip_m: float
    method: str
    axial_m_s2: float
    lateral_m_s2: float
    buckling_load_factor: float
    critical_payload_kg: float
    nodes_m: tuple | None = None  # per mode: interior zeros [m] (galerkin only)
    vectors: np.ndarray | None = None
    basis: Any = None

    @property
    def frequencies_hz(self) -> np.ndarray:
        """Natural frequencies of the small vibration about the equilibrium [Hz].

        Returns
        -------
        numpy.ndarray
            omega_rad_s / (2 pi), lowest first (modes,) [Hz].

        Examples
        --------
        To first order gravity shifts f^2 by equal and opposite amounts hanging and
        standing; one Galerkin mode is linear in the axial load, so their mean f^2 is the
        bare arm's (7.0862 Hz)^2 = 50.2140 Hz^2:

        >>> import fcrm
        >>> from fcrm.gravity import modes_about_equilibrium
        >>> f = {o: modes_about_equilibrium(fcrm.load_config(overrides={
        ...     "gravity.orientation": o, "model.modes": 1})).frequencies_hz[0]
        ...     for o in ("hanging", "standing")}
        >>> print(f"{(f['hanging']**2 + f['standing']**2) / 2:.4f} Hz^2")
        50.2140 Hz^2
        """
        return self.omega_rad_s / (2 * math.pi)

    def shapes(self) -> LoadedModeShapes:
        """Mode shapes of the linearisation about the equilibrium (galerkin only).

        Returns
        -------
        LoadedModeShapes
            Shapes with the interface of fcrm.modal.ModalResult that the mode-shape
            figures use (mode_shape, nodes_m, length, mass_per_length).

        Raises
        ------
        FcrmInputError
            For the ``"fem"`` and ``"exact"`` methods (no shapes kept).

        Examples
        --------
        Mode 2's node of the horizontal arm sits within 0.01 % of the bare clamped-free
        beam's, x = 0.78345 L = 0.3134 m:

        >>> import fcrm
        >>> from fcrm.gravity import modes_about_equilibrium
        >>> sideways = fcrm.load_config(overrides={"gravity.orientation": "horizontal",
        ...                                        "model.modes": 2})
        >>> print(f"{modes_about_equilibrium(sideways).shapes().nodes_m(2)[0]:.4f} m")
        0.3134 m
        """
        if self.vectors is None:
            raise FcrmInputError(f"method: mode shapes about the equilibrium need "
                                 f"'galerkin' (got {self.method!r})")
        return LoadedModeShapes(self.basis, self.vectors, self.nodes_m, self.frequencies_hz)

    def to_dict(self) -> dict:
        """JSON-ready summary.

        Returns
        -------
        dict
            Method, frequencies [Hz], static tip [mm], base acceleration [m/s^2], buckling.

        Examples
        --------
        The standing bare arm buckles under its own weight at q L^3 / EI = 7.837
        (Greenhill): 7.837 EI / (rho A g L^3) = 51.26 times gravity.

        >>> import fcrm
        >>> from fcrm.gravity import modes_about_equilibrium
        >>> up = fcrm.load_config(overrides={"gravity.orientation": "standing",
        ...                                  "model.modes": 1})
        >>> print(f"{modes_about_equilibrium(up).to_dict()['buckling_load_factor']:.2f}")
        51.26
        """
        return {"method": self.method, "frequencies_hz": self.frequencies_hz.tolist(),
                "static_tip_mm": 1e3 * self.static_tip_m, "axial_m_s2": self.axial_m_s2,
                "lateral_m_s2": self.lateral_m_s2,
                "buckling_load_factor": self.buckling_load_factor,
                "critical_payload_kg": self.critical_payload_kg}

    def to_xarray(self) -> Any:
        """Return the frequencies as an xarray.Dataset over dim mode (units as attrs).

        Returns
        -------
        xarray.Dataset
            Variable ``frequency`` [Hz] over ``mode``; static tip [m] and method in attrs.

        Examples
        --------
        %(hanging)s
        >>> ds = modes_about_equilibrium(hung).to_xarray()
        >>> ds.frequency.attrs["units"], ds.sizes["mode"], ds.attrs["method"]
        ('Hz', 2, 'galerkin')
        """
        import xarray as xr

        return xr.Dataset(
            {"frequency": (("mode",), self.frequencies_hz, {"units": "Hz"})},
            coords={"mode": np.arange(1, self.omega_rad_s.size + 1)},
            attrs={"static_tip_m": self.static_tip_m, "method": self.method})

    def plot(self, ax: Any = None) -> Any:
        """Plot the frequencies [Hz] per mode.

        %(plot_ax)s

        %(ex_hanging)s
        >>> modes_about_equilibrium(hung).plot().get_ylabel()
        'frequency [Hz]'
        """
        import matplotlib.pyplot as plt

        ax = ax or plt.figure().add_subplot()
        ax.semilogy(np.arange(1, self.omega_rad_s.size + 1), self.frequencies_hz, "o")
        ax.set_xlabel("mode")
        ax.set_ylabel("frequency [Hz]")
        return ax


@dataclass(frozen=True, eq=False)
class LoadedModeShapes:
    """Mode shapes about the static equilibrium: w_k(x) = sum_i v_ik phi_i(x) [m^0 kg^-1/2].

    The vectors v_k are mass-normalised with M(q0) (so with the tip mass, as
    fcrm.modal's shapes) and signed so that their largest component is positive (mode k
    then looks like unloaded mode k). Same interface as fcrm.modal.ModalResult for the
    mode-shape figures (fcrm.plots.modes.plot_mode_shapes).

    Parameters
    ----------
    basis : ModalResult
        The unloaded modes phi_i.
    vectors : numpy.ndarray
        (N, count) coefficients v_ik.
    nodes : tuple
        Per mode, the interior zeros [m].
    frequencies_hz : numpy.ndarray
        (count,) natural frequencies about the equilibrium [Hz].
    """

    basis: Any
    vectors: np.ndarray
    nodes: tuple
    frequencies_hz: np.ndarray

    @property
    def length(self) -> float:
        """Arm length L [m]."""
        return float(self.basis.length)

    @property
    def mass_per_length(self) -> float:
        """rho A [kg/m]."""
        return float(self.basis.mass_per_length)

    @property
    def modes(self) -> int:
        """Number of shapes."""
        return int(self.vectors.shape[1])

    def mode_shape(self, k: int, x: np.ndarray) -> np.ndarray:
        """Shape of mode k (1-based) at positions x [m] (mass-normalised, [kg^-1/2])."""
        return self.vectors[:, k - 1] @ self.basis.shapes(np.asarray(x, float))

    def nodes_m(self, k: int) -> np.ndarray:
        """Interior zeros of mode k's shape [m]."""
        return np.asarray(self.nodes[k - 1], float)


def _eig(k: np.ndarray, m: np.ndarray, count: int) -> tuple[np.ndarray, np.ndarray]:
    k = 0.5 * (k + k.T)
    m = 0.5 * (m + m.T)
    if np.linalg.eigvalsh(k)[0] <= 0:
        raise FcrmInputError("gravity: the equilibrium is unstable (non-positive stiffness)")
    # inverse problem (M v = mu K v, largest mu): accurate low modes, as in fcrm.fem
    mu, v = eigh(m, k, subset_by_index=[k.shape[0] - count, k.shape[0] - 1])
    return np.sqrt(1.0 / mu[::-1]), v[:, ::-1]


def _nodes(config: Config, vectors: np.ndarray) -> tuple:
    """Interior zeros [m] of each Galerkin mode sum_i v_i phi_i(x)."""
    from scipy.optimize import brentq

    modal = modal_analysis(config, vectors.shape[0])
    L = config.beam.length
    x = np.linspace(0.0, L, 400 * vectors.shape[1] + 400)[1:]
    out = []
    for v in vectors.T:
        f = v @ modal.shapes(x)
        zs = [brentq(lambda s, v=v: float(v @ modal.shapes(np.array([s]))[:, 0]), x[i], x[i + 1],
                     xtol=1e-13) for i in np.nonzero(f[:-1] * f[1:] < 0)[0]]
        out.append(tuple(zs))
    return tuple(out)


def _exact_linearisation(model: Any, q0: np.ndarray, ax: float, ay: float
                         ) -> tuple[np.ndarray, np.ndarray]:
    n = model.modes
    zero = np.zeros(n)
    h = 1e-6 * model.length / float(np.abs(model.tip_shape).max())
    kt = np.empty((n, n))
    for j in range(n):
        e = np.zeros(n)
        e[j] = h
        fp = model.mass_and_force(q0 + e, zero, ax, ay)[1]
        fm = model.mass_and_force(q0 - e, zero, ax, ay)[1]
        kt[:, j] = -(fp - fm) / (2 * h)
    return model.mass_matrix(q0), kt


def _corotational_frequencies(config: Config, elements: int, ax: float, ay: float,
                              count: int) -> tuple[np.ndarray, float]:
    from fcrm.exact.corotational import assemble as co_assemble  # compiled: on use

    beam, u = corotational_static_state(config, elements, ax, ay)
    n = beam.dofs
    F, KB, CB = np.empty(n), np.empty((n, 6)), np.empty((n, 6))
    co_assemble(u, np.zeros(n), beam.params(), beam.elements, F, KB, CB)
    K = np.zeros((n, n))
    for d in range(6):
        i = np.arange(d, n)
        K[i, i - d] = KB[d:, d]
        K[i - d, i] = KB[d:, d]
    w2 = eigh(K, np.diag(beam.mass), eigvals_only=True, subset_by_index=[0, count - 1])
    return np.sqrt(w2), float(u[-2])


@doc
def modes_about_equilibrium(config: Config, method: str = "galerkin", modes: int | None = None,
                            count: int | None = None, elements: int = 40,
                            base_axial_m_s2: float = 0.0, base_lateral_m_s2: float = 0.0
                            ) -> GravityModes:
    """Compute the natural frequencies about the static equilibrium under gravity.

    Gravity (``config.gravity``) plus a constant base acceleration [m/s^2] loads the arm;
    the frequencies are those of the linearisation about its static equilibrium.

    %(arm)s
    method : str
        ``"galerkin"`` (cubic ROM with `modes` modes), ``"exact"`` (exact model) or
        ``"fem"`` (`elements` Hermite elements; corotational FE with a lateral component).
    modes : int, optional
        Modes of the Galerkin / exact model (default ``config.model.modes``).
    count : int, optional
        Number of frequencies returned (default: `modes`).
    elements : int
        Finite elements of the ``"fem"`` method.
    %(base_acc)s

    Returns
    -------
    GravityModes
        Frequencies [rad/s, Hz], static tip [m] and the buckling load factor.

    %(buckles)s

    Examples
    --------
    %(level)s
    >>> from fcrm.gravity import modes_about_equilibrium
    >>> standing = cfg.with_overrides({"gravity.orientation": "standing"})
    >>> gm = modes_about_equilibrium(standing, method="fem", count=2)
    >>> print(f"{gm.frequencies_hz[0]:.3f} Hz, buckles at {gm.buckling_load_factor:.1f} g")
    7.017 Hz, buckles at 51.3 g
    """
    if method not in METHODS:
        raise FcrmInputError(f"method: must be one of {', '.join(METHODS)} (got {method!r})")
    n = config.model.modes if modes is None else int(modes)
    c = n if count is None else int(count)
    if not 1 <= c <= (2 * elements if method == "fem" else n):
        raise FcrmInputError(f"count: must be in [1, {n}] (got {count})")
    ax, ay = static_acceleration(config, base_axial_m_s2, base_lateral_m_s2)
    check_buckling(config, base_axial_m_s2)
    bk = buckling(config, base_axial_m_s2)
    nodes = vectors = basis = None
    if method == "fem":
        if ay == 0.0:
            fe = assemble(config, elements, axial_force=axial_force(config, ax))
            omega, tip = _eig(fe.K - fe.Kg, fe.M, c)[0], 0.0
        else:
            omega, tip = _corotational_frequencies(config, elements, ax, ay, c)
    else:
        kin = "cubic" if method == "galerkin" else "exact"
        eq = static_equilibrium(config, modes=n, kinematics=kin,
                                base_axial_m_s2=base_axial_m_s2,
                                base_lateral_m_s2=base_lateral_m_s2)
        model = build_model(config.with_overrides({"model.kinematics": kin}), n)
        if kin == "cubic":
            m, k = galerkin_linearisation(gravity_rom(model, config, ax), eq.q, ax)
        else:
            m, k = _exact_linearisation(model, eq.q, ax, ay)
        omega, vec = _eig(k, m, c)
        tip = eq.tip_m
        if kin == "cubic":
            nodes = _nodes(config, vec)
            # eigh normalises with K: rescale to M(q0), sign by the largest component
            msym = 0.5 * (m + m.T)
            vec = vec / np.sqrt(np.einsum("ik,ij,jk->k", vec, msym, vec))
            big = vec[np.argmax(np.abs(vec), axis=0), np.arange(vec.shape[1])]
            vectors, basis = vec * np.sign(big), modal_analysis(config, n)
    return GravityModes(omega_rad_s=np.asarray(omega), static_tip_m=tip, method=method,
                        axial_m_s2=ax, lateral_m_s2=ay,
                        buckling_load_factor=bk.load_factor,
                        critical_payload_kg=bk.critical_payload_kg, nodes_m=nodes,
                        vectors=vectors, basis=basis)
