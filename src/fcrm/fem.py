"""Finite-element cross-check of the arm: Hermite-cubic Euler-Bernoulli elements.

Uniform cantilever clamped at x = 0, tip payload (mass m_t [kg], rotary inertia J_t [kg m^2])
lumped on the last node's w and w' DOFs. Consistent element mass, generalised symmetric
eigenproblem K phi = omega^2 M phi (scipy.linalg.eigh). Global DOF order after clamping:
(w_1, w'_1, w_2, w'_2, ..., w_n, w'_n) at nodes x_1..x_n, with x_0 = 0 removed.

Consistent-mass Hermite elements converge in frequency like h^4; at 40 elements the first five
cantilever frequencies are within about 1e-6 of the exact ones.

The geometric stiffness Kg_ij = int_0^L N(x) N_i'(x) N_j'(x) dx (axial force N [N], compression
positive) is integrated with 5-point Gauss-Legendre quadrature per element (exact for N up to
degree 5). Buckling: det(K - P Kg) = 0; with N(x) = rho A (L - x) + m_t, phi^T Kg phi is the ROM's
parametric matrix G for unit axial base acceleration.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.linalg import eigh
from scipy.optimize import brentq

from fcrm.errors import FcrmInputError, as_written

AxialForce = Callable[[np.ndarray], Any]

_MAX_ELEMENTS = 2000  # dense matrices: 4000 x 4000 is the practical limit
_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(5)


def _frozen(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


def _check_elements(elements: Any) -> int:
    if isinstance(elements, bool) or not isinstance(elements, int | np.integer):
        raise FcrmInputError(f"elements: must be an integer (got {as_written(elements)})")
    if not 1 <= int(elements) <= _MAX_ELEMENTS:
        raise FcrmInputError(f"elements: must be in [1, {_MAX_ELEMENTS}] (got {elements})")
    return int(elements)


def _hermite(xi: np.ndarray, h: float, derivative: int = 0) -> np.ndarray:
    """Hermite cubic shape functions (w1, w'1, w2, w'2) at local xi in [0, 1], element length
    h [m]; derivative d/dx of order 0..2. Returns shape xi.shape + (4,)."""
    xi = np.asarray(xi, dtype=float)
    if derivative == 0:
        n = [1 - 3 * xi**2 + 2 * xi**3, h * (xi - 2 * xi**2 + xi**3),
             3 * xi**2 - 2 * xi**3, h * (-(xi**2) + xi**3)]
    elif derivative == 1:
        n = [(-6 * xi + 6 * xi**2) / h, 1 - 4 * xi + 3 * xi**2,
             (6 * xi - 6 * xi**2) / h, -2 * xi + 3 * xi**2]
    elif derivative == 2:
        n = [(-6 + 12 * xi) / h**2, (-4 + 6 * xi) / h,
             (6 - 12 * xi) / h**2, (-2 + 6 * xi) / h]
    else:
        raise FcrmInputError(f"derivative: must be 0, 1 or 2 (got {derivative!r})")
    return np.stack(np.broadcast_arrays(*n), axis=-1)


def _element_matrices(ei: float, rho_a: float, h: float) -> tuple[np.ndarray, np.ndarray]:
    ke = ei / h**3 * np.array([
        [12.0, 6 * h, -12.0, 6 * h],
        [6 * h, 4 * h**2, -6 * h, 2 * h**2],
        [-12.0, -6 * h, 12.0, -6 * h],
        [6 * h, 2 * h**2, -6 * h, 4 * h**2],
    ])
    me = rho_a * h / 420.0 * np.array([
        [156.0, 22 * h, 54.0, -13 * h],
        [22 * h, 4 * h**2, 13 * h, -3 * h**2],
        [54.0, 13 * h, 156.0, -22 * h],
        [-13 * h, -3 * h**2, -22 * h, 4 * h**2],
    ])
    return ke, me


def _scatter(elements: int, local: Callable[[int], np.ndarray]) -> np.ndarray:
    """Assemble element matrices into the clamped global matrix (root DOFs dropped)."""
    ndof = 2 * elements
    out = np.zeros((ndof + 2, ndof + 2))
    for e in range(elements):
        s = slice(2 * e, 2 * e + 4)
        out[s, s] += local(e)
    return out[2:, 2:]


def _beam(config: Any) -> tuple[float, float, float, float, float]:
    b = config.beam
    return (b.bending_stiffness, b.mass_per_length, b.length,
            config.payload.mass, config.payload.rotary_inertia)


def geometric_stiffness(config: Any, elements: int, axial_force: AxialForce) -> np.ndarray:
    """Assemble the clamped geometric stiffness Kg for an axial force N(x).

    Kg_ij = int_0^L N(x) N_i'(x) N_j'(x) dx with N [N] compression positive, integrated with
    5-point Gauss-Legendre quadrature per element; entries in N/m, N and N m like K.

    Parameters
    ----------
    config : Config
        The arm (beam length [m] is used).
    elements : int
        Number of equal Hermite elements, in [1, 2000].
    axial_force : callable
        N(x): takes an array of x [m] and returns N(x) [N] (same shape, or a scalar).

    Returns
    -------
    numpy.ndarray
        (2 elements, 2 elements) geometric stiffness on the free DOFs (w_1, w'_1, ...).

    Raises
    ------
    FcrmInputError
        If `axial_force` is not callable or returns non-finite values, or `elements` is bad.

    Examples
    --------
    >>> from fcrm import load_config
    >>> from fcrm.fem import geometric_stiffness
    >>> geometric_stiffness(load_config(), 4, lambda x: 1.0).shape
    (8, 8)
    """
    n = _check_elements(elements)
    if not callable(axial_force):
        raise FcrmInputError("axial_force: must be a callable N(x) [N]")
    length = config.beam.length
    h = length / n
    xi = 0.5 * (_GAUSS_X + 1.0)
    wq = 0.5 * h * _GAUSS_W
    x = (np.arange(n)[:, None] + xi[None, :]) * h  # (n, 5) quadrature points [m]
    force = np.broadcast_to(np.asarray(axial_force(x), dtype=float), x.shape)
    if not np.all(np.isfinite(force)):
        raise FcrmInputError("axial_force: N(x) must be finite on [0, L]")
    d = _hermite(xi, h, derivative=1)  # (5, 4), identical for every element
    # per element: sum_q w_q N(x_eq) d_qi d_qj
    kg_e = np.einsum("eq,qi,qj->eij", force * wq[None, :], d, d)
    return _scatter(n, lambda e: kg_e[e])


def unit_axial_force(config: Any) -> Callable[[np.ndarray], np.ndarray]:
    """Return N(x) = rho A (L - x) + m_t, the axial force per unit axial base acceleration.

    This is the load behind the ROM's parametric matrix G.

    Parameters
    ----------
    config : Config
        The arm: rho A [kg/m], L [m], tip mass m_t [kg].

    Returns
    -------
    callable
        N(x) [N per m/s^2, i.e. kg] for x [m].

    Examples
    --------
    >>> from fcrm import load_config
    >>> from fcrm.fem import unit_axial_force
    >>> n = unit_axial_force(load_config(overrides={"payload.mass": 0.05}))
    >>> print(f"N(0) = {float(n(0.0)):.4f} kg")
    N(0) = 0.1596 kg
    """
    _, rho_a, length, m_t, _ = _beam(config)
    return lambda x: rho_a * (length - np.asarray(x, dtype=float)) + m_t


@dataclass(frozen=True, eq=False)
class FemModel:
    """Assembled clamped FE model, as returned by `assemble`.

    K [N/m, N, N m], M [kg, kg m, kg m^2] (tip m_t, J_t on the last node), Kg for unit axial
    base acceleration (N(x) = rho A (L - x) + m_t), node positions x [m] (0..L, n+1 nodes;
    x[0] = 0 is clamped and carries no DOF).

    Parameters
    ----------
    stiffness : numpy.ndarray
        (2n, 2n) global stiffness after clamping [N/m, N, N m].
    mass : numpy.ndarray
        (2n, 2n) consistent mass with tip m_t and J_t [kg, kg m, kg m^2].
    geometric : numpy.ndarray
        (2n, 2n) geometric stiffness for the chosen axial force.
    x : numpy.ndarray
        (n + 1,) node positions [m].
    elements : int
        Number of elements n.
    length : float
        Arm length L [m].
    bending_stiffness : float
        EI [N m^2].
    mass_per_length : float
        Mass per length rho A [kg/m].
    tip_mass : float
        Payload mass m_t [kg].
    tip_rotary_inertia : float
        Payload rotary inertia J_t [kg m^2].

    Attributes
    ----------
    K, M, Kg : numpy.ndarray
        Aliases of `stiffness`, `mass` and `geometric`.

    Examples
    --------
    >>> from fcrm import load_config
    >>> from fcrm.fem import assemble
    >>> model = assemble(load_config(), elements=4)
    >>> model.K.shape
    (8, 8)
    """

    stiffness: np.ndarray
    mass: np.ndarray
    geometric: np.ndarray
    x: np.ndarray
    elements: int
    length: float
    bending_stiffness: float
    mass_per_length: float
    tip_mass: float
    tip_rotary_inertia: float

    def __post_init__(self) -> None:
        for name in ("stiffness", "mass", "geometric", "x"):
            object.__setattr__(self, name, _frozen(getattr(self, name)))

    @property
    def K(self) -> np.ndarray:
        """Global stiffness after clamping, (2n, 2n) [N/m, N, N m].

        Examples
        --------
        >>> import numpy as np
        >>> from fcrm import load_config
        >>> from fcrm.fem import assemble
        >>> fem = assemble(load_config(), elements=2)
        >>> bool(np.allclose(fem.K, fem.K.T))  # symmetric
        True
        """
        return self.stiffness

    @property
    def M(self) -> np.ndarray:
        """Global consistent mass incl. tip mass and rotary inertia, (2n, 2n) [kg, kg m, kg m^2].

        Examples
        --------
        >>> from fcrm import load_config
        >>> from fcrm.fem import assemble
        >>> assemble(load_config(), elements=2).M.shape
        (4, 4)
        """
        return self.mass

    @property
    def Kg(self) -> np.ndarray:
        """Geometric stiffness for unit axial base acceleration, (2n, 2n).

        Examples
        --------
        >>> from fcrm.fem import assemble
        >>> from fcrm import load_config
        >>> fem = assemble(load_config(), elements=3)
        >>> fem.Kg.shape  # two dofs per free node
        (6, 6)
        """
        return self.geometric


def assemble(config: Any, elements: int = 40,
             axial_force: AxialForce | None = None) -> FemModel:
    """Assemble K, M and Kg for `elements` equal Hermite elements.

    Parameters
    ----------
    config : Config
        The arm: beam [m, kg/m^3, Pa], tip payload [kg, kg m^2].
    elements : int, default 40
        Number of equal elements, in [1, 2000].
    axial_force : callable, optional
        N(x) [N] for x [m] behind Kg; default `unit_axial_force` (unit axial base
        acceleration, N(x) = rho A (L - x) + m_t).

    Returns
    -------
    FemModel
        The clamped matrices K, M, Kg and the node positions [m].

    Examples
    --------
    >>> from fcrm import load_config
    >>> from fcrm.fem import assemble
    >>> model = assemble(load_config(overrides={"payload.mass": 0.05}), elements=10)
    >>> element_part = 156 / 420 * model.mass_per_length * 0.04  # consistent mass, h = 0.04 m
    >>> print(f"tip mass on the last w DOF: {model.M[-2, -2] - element_part:.3f} kg")
    tip mass on the last w DOF: 0.050 kg
    """
    n = _check_elements(elements)
    ei, rho_a, length, m_t, j_t = _beam(config)
    h = length / n
    ke, me = _element_matrices(ei, rho_a, h)
    k = _scatter(n, lambda e: ke)
    m = _scatter(n, lambda e: me)
    m[-2, -2] += m_t
    m[-1, -1] += j_t
    kg = geometric_stiffness(config, n, axial_force or unit_axial_force(config))
    return FemModel(stiffness=k, mass=m, geometric=kg, x=np.linspace(0.0, length, n + 1),
                    elements=n, length=length, bending_stiffness=ei, mass_per_length=rho_a,
                    tip_mass=m_t, tip_rotary_inertia=j_t)


@dataclass(frozen=True, eq=False)
class FemModes:
    """FE modes of the arm, as returned by `fem_modes`.

    Parameters
    ----------
    omega_rad_s : numpy.ndarray
        (modes,) natural frequencies [rad/s].
    frequencies_hz : numpy.ndarray
        (modes,) natural frequencies [Hz].
    beta_l : numpy.ndarray
        (modes,) (omega^2 rho A L^4 / EI)^(1/4) [-].
    x : numpy.ndarray
        (n + 1,) node positions [m].
    w : numpy.ndarray
        (n + 1, modes) nodal deflections incl. the clamped root [m kg^-1/2].
    slope : numpy.ndarray
        (n + 1, modes) nodal slopes [kg^-1/2].
    vectors : numpy.ndarray
        (2n, modes) free-DOF eigenvectors with vectors^T M vectors = I (tip m_t and J_t
        included) and w(L) > 0.
    length : float
        Arm length L [m].

    Attributes
    ----------
    modes : int
        Number of modes held.

    Examples
    --------
    >>> from fcrm import load_config
    >>> from fcrm.fem import fem_modes
    >>> fe = fem_modes(load_config(), elements=20, modes=2)
    >>> print(f"f1 = {fe.frequencies_hz[0]:.4f} Hz")
    f1 = 7.0862 Hz
    """

    omega_rad_s: np.ndarray
    frequencies_hz: np.ndarray
    beta_l: np.ndarray
    x: np.ndarray
    w: np.ndarray
    slope: np.ndarray
    vectors: np.ndarray
    length: float

    def __post_init__(self) -> None:
        for name in ("omega_rad_s", "frequencies_hz", "beta_l", "x", "w", "slope", "vectors"):
            object.__setattr__(self, name, _frozen(getattr(self, name)))

    @property
    def modes(self) -> int:
        """Number of modes held.

        Examples
        --------
        >>> from fcrm import load_config
        >>> from fcrm.fem import fem_modes
        >>> fem_modes(load_config(), elements=4, modes=2).modes
        2
        """
        return len(self.omega_rad_s)

    def shape(self, x: Any, mode: int | None = None, derivative: int = 0) -> np.ndarray:
        """Interpolate the mode shapes (or their 1st/2nd x-derivative) with the Hermite cubics.

        Parameters
        ----------
        x : array_like
            Stations [m] in [0, L].
        mode : int, optional
            A single 1-based mode (as in fcrm.modal); all modes when None.
        derivative : int, default 0
            Order of the x-derivative: 0, 1 or 2.

        Returns
        -------
        numpy.ndarray
            Shape x.shape + (modes,), or x.shape for a single `mode` [m^(1-d) kg^-1/2].

        Raises
        ------
        FcrmInputError
            If x lies outside [0, L] or `mode` is not in [1, modes].

        Examples
        --------
        >>> from fcrm import load_config
        >>> from fcrm.fem import fem_modes
        >>> fem_modes(load_config(), elements=8, modes=2).shape([0.1, 0.4]).shape
        (2, 2)
        """
        xa = np.asarray(x, dtype=float)
        tol = 1e-12 * self.length
        if not np.all(np.isfinite(xa)) or np.any(xa < -tol) or np.any(xa > self.length + tol):
            raise FcrmInputError(f"x: must lie in [0, {self.length}] m")
        n = len(self.x) - 1
        h = self.length / n
        s = np.clip(xa / h, 0.0, n)
        e = np.minimum(s.astype(int), n - 1)
        xi = s - e
        basis = _hermite(xi, h, derivative)  # x.shape + (4,)
        cols = slice(None) if mode is None else [self._mode_index(mode)]
        w, t = self.w[:, cols], self.slope[:, cols]
        out = (basis[..., 0, None] * w[e] + basis[..., 1, None] * t[e]
               + basis[..., 2, None] * w[e + 1] + basis[..., 3, None] * t[e + 1])
        return out[..., 0] if mode is not None else out

    def nodes_m(self, k: int) -> np.ndarray:
        """Find the interior zeros (0 < x < L) of mode k; mode k of a cantilever has k - 1.

        Parameters
        ----------
        k : int
            Mode number, 1-based (as fcrm.modal).

        Returns
        -------
        numpy.ndarray
            Node positions [m], ascending.

        Examples
        --------
        >>> from fcrm import load_config
        >>> from fcrm.fem import fem_modes
        >>> print(f"{fem_modes(load_config(), elements=20, modes=2).nodes_m(2)[0]:.4f} m")
        0.3134 m
        """
        k = self._mode_index(k) + 1
        n = len(self.x) - 1
        h = self.length / n
        sub = 16  # sub-samples per element: resolves zeros closer together than h/16
        grid = np.linspace(0.0, self.length, n * sub + 1)[1:]  # skip the clamp, w(0) = 0
        vals = self.shape(grid, k)
        zeros = []
        for i in np.nonzero(np.sign(vals[:-1]) * np.sign(vals[1:]) < 0)[0]:
            zeros.append(brentq(lambda z: float(self.shape(z, k)), grid[i], grid[i + 1],
                                xtol=1e-14 * self.length))
        return np.array([z for z in zeros if h * 1e-9 < z < self.length * (1 - 1e-12)])

    def _mode_index(self, k: Any) -> int:
        """1-based mode number -> column index."""
        if isinstance(k, bool) or not isinstance(k, int | np.integer) or not 1 <= k <= self.modes:
            raise FcrmInputError(f"mode: must be an integer in [1, {self.modes}] "
                                 f"(got {as_written(k)})")
        return int(k) - 1

    def to_xarray(self) -> Any:
        """Return the nodal mode shapes as an xarray Dataset.

        Returns
        -------
        xarray.Dataset
            ``w`` [m kg^-1/2] and ``slope`` [kg^-1/2] over (x [m], mode), ``frequency_hz``
            [Hz] over mode.

        Examples
        --------
        >>> from fcrm import load_config
        >>> from fcrm.fem import fem_modes
        >>> fem_modes(load_config(), elements=4, modes=2).to_xarray()["w"].shape
        (5, 2)
        """
        import xarray as xr

        coords = {"x": self.x, "mode": np.arange(1, self.modes + 1)}
        return xr.Dataset(
            {"w": (("x", "mode"), self.w), "slope": (("x", "mode"), self.slope),
             "frequency_hz": (("mode",), self.frequencies_hz)}, coords=coords)


def fem_modes(config: Any, elements: int = 40, modes: int | None = None) -> FemModes:
    """First `modes` FE modes of the arm with tip payload (cubic Hermite beam elements).

    Solves K phi = omega^2 M phi with scipy.linalg.eigh (as M phi = omega^-2 K phi).

    Parameters
    ----------
    config : Config
        The arm and its tip payload.
    elements : int
        Number of equal elements (>= 1); frequency errors fall as h^4.
    modes : int, optional
        Number of modes returned (default: all 2 * elements; only the low ones are accurate).

    Returns
    -------
    FemModes
        ``frequencies_hz`` [Hz], ``beta_l`` [-], nodal shapes ``w`` [m kg^-1/2] and ``slope``.

    Examples
    --------
    >>> import fcrm
    >>> from fcrm.fem import fem_modes
    >>> fe = fem_modes(fcrm.load_config(), elements=40, modes=3)
    >>> print(f"f1 = {fe.frequencies_hz[0]:.4f} Hz")
    f1 = 7.0862 Hz
    """
    model = assemble(config, elements)
    ndof = 2 * model.elements
    if modes is None:
        modes = ndof
    if isinstance(modes, bool) or not isinstance(modes, int | np.integer) \
            or not 1 <= modes <= ndof:
        raise FcrmInputError(f"modes: must be an integer in [1, {ndof}] (got {modes!r})")
    # Inverse problem M v = mu K v, largest mu = 1/omega^2: the low modes then come out with
    # relative accuracy ~1e-10 instead of eps * cond(K) ~ 1e-8 at 40 elements.
    mu, vec = eigh(model.M, model.K, subset_by_index=[ndof - int(modes), ndof - 1])
    if not np.all(np.isfinite(mu)) or np.any(mu <= 0):
        raise FcrmInputError("config: FE eigenproblem has non-positive eigenvalues")
    mu, vec = mu[::-1], vec[:, ::-1]
    lam = 1.0 / mu
    vec = vec / np.sqrt(mu)  # v^T K v = 1 -> phi^T M phi = 1
    vec = vec * np.where(vec[-2] < 0, -1.0, 1.0)  # w(L) > 0
    omega = np.sqrt(lam)
    ei, rho_a, length = model.bending_stiffness, model.mass_per_length, model.length
    beta_l = (lam * rho_a * length**4 / ei) ** 0.25
    zero = np.zeros((1, vec.shape[1]))
    return FemModes(omega_rad_s=omega, frequencies_hz=omega / (2 * math.pi), beta_l=beta_l,
                    x=model.x, w=np.vstack([zero, vec[0::2]]),
                    slope=np.vstack([zero, vec[1::2]]), vectors=vec, length=length)
