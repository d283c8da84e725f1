"""Analytic modes of a clamped-free Euler-Bernoulli arm with tip mass and tip rotary inertia.

With xi = x/L, lambda = beta L, omega^2 = EI beta^4 / (rho A), m_bar = m_t/(rho A L) and
j_bar = J_t/(rho A L^3), a mode satisfies phi'''' = lambda^4 phi on [0, 1] with

    phi(0) = phi'(0) = 0,   phi''(1) = j_bar lambda^4 phi'(1),   phi'''(1) = -m_bar lambda^4 phi(1).

The shape is written in the bounded basis {cos l xi, sin l xi, exp(-l xi), exp(-l (1 - xi))}, so
nothing overflows or cancels at high modes (mode 40 is as accurate as mode 1). The frequency
determinant is that of the 4 x 4 boundary matrix in this basis with rows scaled to O(1); it
equals, up to a positive factor, the closed form

    1 + cos l cosh l + m_bar l (cos l sinh l - sin l cosh l)
      - j_bar l^3 (cosh l sin l + sinh l cos l) + m_bar j_bar l^4 (1 - cos l cosh l) = 0,

which for j_bar = 0 is the paper's Eq. (25).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import brentq

from fcrm._docfill import docfill
from fcrm.config import Config

# the parameters of the frequency-equation functions (boundary_matrix's j_bar has no default)
_doc = docfill(bc_params=(
    "Parameters\n----------\nlam : float\n    Dimensionless wavenumber lambda = beta L [-].\n"
    "m_bar : float\n    Tip mass ratio m_t / (rho A L) [-].\nj_bar : float, default 0.0\n"
    "    Tip rotary-inertia ratio J_t / (rho A L^3) [-]."))


def boundary_matrix(lam: float, m_bar: float, j_bar: float) -> np.ndarray:
    """Build the 4 x 4 boundary-condition matrix in the bounded basis, rows scaled to O(1).

    Parameters
    ----------
    lam : float
        Dimensionless wavenumber lambda = beta L [-].
    m_bar : float
        Tip mass ratio m_t / (rho A L) [-].
    j_bar : float
        Tip rotary-inertia ratio J_t / (rho A L^3) [-].

    Returns
    -------
    numpy.ndarray
        (4, 4) matrix [-]; rows: phi(0), phi'(0), the moment and the shear condition at the tip.

    Examples
    --------
    >>> from fcrm.modal import boundary_matrix
    >>> boundary_matrix(1.8751, 0.0, 0.0).shape
    (4, 4)
    """
    c, s, e = np.cos(lam), np.sin(lam), np.exp(-lam)
    jl3, ml = j_bar * lam**3, m_bar * lam
    return np.array([
        [1.0, 0.0, 1.0, e],
        [0.0, 1.0, -1.0, e],
        np.array([-c + jl3 * s, -s - jl3 * c, e * (1 + jl3), 1 - jl3]) / (1 + jl3),
        np.array([s + ml * c, -c + ml * s, e * (ml - 1), 1 + ml]) / (1 + ml),
    ])


def _boundary_matrices(lams: np.ndarray, m_bar: float, j_bar: float) -> np.ndarray:
    """`boundary_matrix` at every lambda of `lams` at once: (n, 4, 4), the same entries."""
    lam = np.asarray(lams, dtype=float)
    c, s, e = np.cos(lam), np.sin(lam), np.exp(-lam)
    jl3, ml = j_bar * lam**3, m_bar * lam
    one, zero = np.ones_like(lam), np.zeros_like(lam)
    rows = [np.stack([one, zero, one, e], axis=-1),
            np.stack([zero, one, -one, e], axis=-1),
            np.stack([-c + jl3 * s, -s - jl3 * c, e * (1 + jl3), 1 - jl3], axis=-1)
            / (1 + jl3)[:, None],
            np.stack([s + ml * c, -c + ml * s, e * (ml - 1), 1 + ml], axis=-1)
            / (1 + ml)[:, None]]
    return np.stack(rows, axis=-2)


@_doc
def frequency_determinant(lam: float, m_bar: float, j_bar: float = 0.0) -> float:
    """Evaluate the scaled frequency determinant; its positive roots are beta L.

    %(bc_params)s

    Returns
    -------
    float
        Determinant of `boundary_matrix` [-], O(1) for any lambda.

    Examples
    --------
    >>> from fcrm.modal import frequency_determinant
    >>> abs(frequency_determinant(1.8751040687, 0.0)) < 1e-9
    True
    """
    return float(np.linalg.det(boundary_matrix(lam, m_bar, j_bar)))


@_doc
def frequency_equation(lam: float, m_bar: float, j_bar: float = 0.0) -> float:
    """Evaluate the closed-form frequency equation (for checks only).

    It overflows past lambda ~ 700; `frequency_determinant` is the bounded form.

    %(bc_params)s

    Returns
    -------
    float
        Left-hand side of the frequency equation [-]; zero at a root.

    Examples
    --------
    >>> from fcrm.modal import frequency_equation
    >>> bool(abs(frequency_equation(1.8751040687, 0.0)) < 1e-8)
    True
    """
    c, s, ch, sh = np.cos(lam), np.sin(lam), np.cosh(lam), np.sinh(lam)
    return (1 + c * ch + m_bar * lam * (c * sh - s * ch) - j_bar * lam**3 * (ch * s + sh * c)
            + m_bar * j_bar * lam**4 * (1 - c * ch))


_GRID_STEP = 0.02  # roots are > 1 apart; a sign change per root is guaranteed on this grid


def beta_l_roots(n: int, m_bar: float, j_bar: float = 0.0) -> np.ndarray:
    """Find the first n roots lambda_k = beta_k L of the frequency equation.

    Adding tip inertia lowers every root (Rayleigh), so all n roots lie below the bare
    cantilever's lambda_n < (n - 1/2) pi + 0.31; the scan covers that range and must find n.
    Each root is bracketed on a grid and refined with Brent's method (xtol 1e-14).

    Parameters
    ----------
    n : int
        Number of roots, >= 1.
    m_bar : float
        Tip mass ratio m_t / (rho A L) [-].
    j_bar : float, default 0.0
        Tip rotary-inertia ratio J_t / (rho A L^3) [-].

    Returns
    -------
    numpy.ndarray
        (n,) roots beta_k L [-], ascending.

    Examples
    --------
    >>> from fcrm.modal import beta_l_roots
    >>> print(f"{beta_l_roots(2, 0.0)[0]:.6f}")
    1.875104
    """
    hi = (n - 0.5) * np.pi + 0.5
    grid = np.concatenate([np.geomspace(1e-4, 0.5, 400, endpoint=False),
                           np.arange(0.5, hi + _GRID_STEP, _GRID_STEP)])
    vals = np.linalg.det(_boundary_matrices(grid, m_bar, j_bar))  # one batched LAPACK call
    roots = []
    for a, b, fa, fb in zip(grid[:-1], grid[1:], vals[:-1], vals[1:], strict=True):
        if fa == 0.0:
            roots.append(a)
        elif fa * fb < 0:
            roots.append(brentq(frequency_determinant, a, b, args=(m_bar, j_bar),
                                xtol=1e-14, rtol=1e-15))
        if len(roots) == n:
            break
    if len(roots) < n:
        raise RuntimeError(f"found {len(roots)} of {n} roots below {hi:.3f}")
    return np.array(roots)


def _basis(lam: float, xi: np.ndarray, derivative: int) -> np.ndarray:
    """Basis functions' derivative of order d w.r.t. xi, divided by lam^d: (4, len(xi))."""
    c, s = np.cos(lam * xi), np.sin(lam * xi)
    e1, e2 = np.exp(-lam * xi), np.exp(-lam * (1 - xi))
    trig = [(c, s), (-s, c), (-c, -s), (s, -c)][derivative % 4]
    sign = -1.0 if derivative % 2 else 1.0
    return np.array([trig[0], trig[1], sign * e1, e2])


@dataclass(frozen=True, eq=False)
@_doc
class ModalResult:
    """Modes of the arm, as returned by `modal_analysis`.

    Frequencies in rad/s and Hz, beta_l dimensionless, shapes callable on x in metres and
    mass-normalised (int rho A phi^2 dx + m_t phi(L)^2 + J_t phi'(L)^2 = 1 kg^0) so phi has
    units kg^-1/2; phi(L) > 0.

    Parameters
    ----------
    length : float
        Arm length L [m].
    mass_per_length : float
        Mass per length rho A [kg/m].
    bending_stiffness : float
        EI [N m^2].
    tip_mass : float
        Payload mass m_t [kg].
    tip_rotary_inertia : float
        Payload rotary inertia J_t about the tip [kg m^2].
    beta_l : numpy.ndarray
        (n,) dimensionless roots beta_k L [-].
    omega_rad_s : numpy.ndarray
        (n,) natural frequencies [rad/s].
    coefficients : numpy.ndarray
        (n, 4) mass-normalised shape coefficients in the bounded basis [kg^-1/2].
    paper_scale : numpy.ndarray
        (n,) factors with phi_paper = phi * paper_scale (cos coefficient = 1) [kg^1/2].

    Attributes
    ----------
    modes : int
        Number of modes n.
    frequencies_hz : numpy.ndarray
        (n,) natural frequencies [Hz].
    mass_ratio : float
        m_t / (rho A L) [-].

    Examples
    --------
    >>> from fcrm import load_config, modal_analysis
    >>> modes = modal_analysis(load_config(overrides={"payload.mass": 0.05}), 2)
    >>> print(f"f1 = {modes.frequencies_hz[0]:.3f} Hz")
    f1 = 4.190 Hz
    """

    length: float
    mass_per_length: float
    bending_stiffness: float
    tip_mass: float
    tip_rotary_inertia: float
    beta_l: np.ndarray
    omega_rad_s: np.ndarray
    coefficients: np.ndarray  # (n, 4) in the bounded basis, mass-normalised
    paper_scale: np.ndarray  # phi_paper = phi * paper_scale (cos coefficient = 1)

    @property
    def modes(self) -> int:
        """Number of modes n.

        Examples
        --------
        >>> from fcrm import load_config, modal_analysis
        >>> modal_analysis(load_config(), 2).modes
        2
        """
        return len(self.beta_l)

    @property
    def frequencies_hz(self) -> np.ndarray:
        """Natural frequencies [Hz].

        Examples
        --------
        >>> from fcrm import load_config, modal_analysis
        >>> print(f"{modal_analysis(load_config(), 1).frequencies_hz[0]:.3f} Hz")
        7.086 Hz
        """
        return self.omega_rad_s / (2 * np.pi)

    @property
    def mass_ratio(self) -> float:
        """Tip mass ratio m_bar = m_t / (rho A L) [-].

        Examples
        --------
        >>> from fcrm import load_config, modal_analysis
        >>> modal_analysis(load_config(overrides={"payload.mass": 0.05}), 1).mass_ratio > 0
        True
        """
        return self.tip_mass / (self.mass_per_length * self.length)

    def shapes(self, x: np.ndarray, derivative: int = 0) -> np.ndarray:
        """Evaluate all mode shapes (or their x-derivatives) at x.

        Parameters
        ----------
        x : numpy.ndarray
            Stations along the arm [m], 0 <= x <= L (a scalar is taken as one station).
        derivative : int, default 0
            Order d of the x-derivative, >= 0.

        Returns
        -------
        numpy.ndarray
            (n, len(x)) mass-normalised shapes [kg^-1/2 m^-d].

        Examples
        --------
        >>> from fcrm import load_config, modal_analysis
        >>> modal_analysis(load_config(), 2).shapes([0.0, 0.2, 0.4]).shape
        (2, 3)
        """
        xi = np.atleast_1d(np.asarray(x, dtype=float)) / self.length
        out = np.empty((self.modes, xi.size))
        for k, lam in enumerate(self.beta_l):
            out[k] = self.coefficients[k] @ _basis(lam, xi, derivative)
            out[k] *= (lam / self.length) ** derivative
        return out

    def mode_shape(self, k: int, x: np.ndarray, derivative: int = 0,
                   normalization: str = "mass") -> np.ndarray:
        """Evaluate mode k (1-based) at x.

        Parameters
        ----------
        k : int
            Mode number, 1-based.
        x : numpy.ndarray
            Stations along the arm [m].
        derivative : int, default 0
            Order d of the x-derivative, >= 0.
        normalization : {"mass", "paper"}
            "mass": mass-normalised [kg^-1/2 m^-d]; "paper": the paper's Eq. (26) form, cos
            coefficient 1 [m^-d].

        Returns
        -------
        numpy.ndarray
            (len(x),) shape values.

        Examples
        --------
        >>> from fcrm import load_config, modal_analysis
        >>> tip = modal_analysis(load_config(), 1).mode_shape(1, 0.4)
        >>> bool(tip[0] > 0)
        True
        """
        phi = self.shapes(x, derivative)[k - 1]
        return phi * self.paper_scale[k - 1] if normalization == "paper" else phi

    def paper_mu(self, k: int) -> float:
        """Return the paper's mu of Eq. (26): phi = (cos - cosh) + mu (sin - sinh).

        Parameters
        ----------
        k : int
            Mode number, 1-based.

        Returns
        -------
        float
            The paper's mu_k [-].

        Examples
        --------
        >>> from fcrm import load_config, modal_analysis
        >>> print(f"{modal_analysis(load_config(), 1).paper_mu(1):.4f}")
        -0.7341
        """
        a, b = self.coefficients[k - 1][:2]
        return float(b / a)

    def nodes_m(self, k: int) -> np.ndarray:
        """Find the interior zeros (nodes) of mode k on (0, L).

        Parameters
        ----------
        k : int
            Mode number, 1-based; mode k has k - 1 nodes.

        Returns
        -------
        numpy.ndarray
            (k - 1,) node positions [m], ascending, refined to 1e-13 m.

        Examples
        --------
        >>> from fcrm import load_config, modal_analysis
        >>> print(f"{modal_analysis(load_config(), 2).nodes_m(2)[0]:.4f} m")
        0.3134 m
        """
        x = np.linspace(0.0, self.length, 400 * k + 400)[1:]
        f = self.mode_shape(k, x)
        out = []
        for i in np.nonzero(f[:-1] * f[1:] < 0)[0]:
            out.append(brentq(lambda s: float(self.mode_shape(k, np.array([s]))[0]),
                              x[i], x[i + 1], xtol=1e-13))
        return np.array(out)

    def to_dict(self) -> dict:
        """Return the modes as a JSON-ready dict.

        Returns
        -------
        dict
            Beam data [SI], beta_l [-], frequencies [rad/s, Hz], mode-shape coefficients
            (n, 4) in the bounded basis and the paper's mu per mode.

        Examples
        --------
        >>> from fcrm import load_config, modal_analysis
        >>> d = modal_analysis(load_config(), 1).to_dict()
        >>> d["length_m"]
        0.4
        """
        return {"length_m": self.length, "mass_per_length_kg_m": self.mass_per_length,
                "bending_stiffness_n_m2": self.bending_stiffness, "tip_mass_kg": self.tip_mass,
                "tip_rotary_inertia_kg_m2": self.tip_rotary_inertia,
                "beta_l": self.beta_l.tolist(), "omega_rad_s": self.omega_rad_s.tolist(),
                "frequencies_hz": self.frequencies_hz.tolist(),
                "coefficients": np.asarray(self.coefficients).tolist(),
                "paper_mu": [self.paper_mu(k) for k in range(1, self.modes + 1)]}

    def to_xarray(self, points: int = 101) -> Any:
        """Return the modes as an xarray Dataset.

        Parameters
        ----------
        points : int, default 101
            Number of stations ``x_m`` on [0, L].

        Returns
        -------
        xarray.Dataset
            Over ``mode`` (1-based) and ``x_m`` [m]: frequencies [Hz, rad/s], beta_l [-],
            mass-normalised shapes [kg^-1/2]; units in attrs.

        Examples
        --------
        >>> from fcrm import load_config, modal_analysis
        >>> ds = modal_analysis(load_config(), 2).to_xarray(points=11)
        >>> ds["shape"].shape
        (2, 11)
        """
        import xarray as xr

        x = np.linspace(0.0, self.length, points)
        mode = np.arange(1, self.modes + 1)
        return xr.Dataset(
            {"frequency_hz": ("mode", self.frequencies_hz, {"units": "Hz"}),
             "omega_rad_s": ("mode", self.omega_rad_s, {"units": "rad/s"}),
             "beta_l": ("mode", self.beta_l, {"units": "1"}),
             "shape": (("mode", "x_m"), self.shapes(x), {"units": "kg^-0.5"})},
            coords={"mode": mode, "x_m": ("x_m", x, {"units": "m"})},
            attrs={"length_m": self.length, "tip_mass_kg": self.tip_mass,
                   "mass_ratio": self.mass_ratio})

    def plot(self, ax: Any = None, points: int = 201) -> Any:
        """Plot the mass-normalised mode shapes over x [mm].

        Parameters
        ----------
        %(ax)s
        points : int, default 201
            Number of stations on [0, L].

        %(returns_axes)s

        Examples
        --------
        >>> from fcrm import load_config, modal_analysis
        >>> ax = modal_analysis(load_config(), 2).plot(points=21)
        """
        from fcrm.plots.series import draw_mode_shapes

        x = np.linspace(0.0, self.length, points)
        return draw_mode_shapes(x, self.shapes(x), self.frequencies_hz, ax)

    def boundary_residuals(self) -> np.ndarray:
        """Compute the relative residuals of the four boundary conditions per mode.

        Returns
        -------
        numpy.ndarray
            (n, 4) residuals [-] of w(0), w'(0), the tip moment and the tip shear conditions.

        Examples
        --------
        >>> from fcrm import load_config, modal_analysis
        >>> bool(modal_analysis(load_config(), 2).boundary_residuals().max() < 1e-9)
        True
        """
        L, ei = self.length, self.bending_stiffness
        x0, x1 = np.array([0.0]), np.array([L])
        res = np.empty((self.modes, 4))
        for k in range(self.modes):
            lam = self.beta_l[k]
            w2 = self.omega_rad_s[k] ** 2
            d = [self.shapes(x0, j)[k, 0] for j in range(2)]
            t = [self.shapes(x1, j)[k, 0] for j in range(4)]
            scale = [abs(t[0]) * (lam / L) ** j + 1e-300 for j in range(4)]
            res[k] = [d[0] / scale[0], d[1] / scale[1],
                      (ei * t[2] - self.tip_rotary_inertia * w2 * t[1]) / (ei * scale[2]),
                      (ei * t[3] + self.tip_mass * w2 * t[0]) / (ei * scale[3])]
        return np.abs(res)

    def mass_matrix(self, points_per_mode: int = 64) -> np.ndarray:
        """Integrate the modal mass matrix with tip mass and rotary inertia.

        Parameters
        ----------
        points_per_mode : int, default 64
            Kept for compatibility; the quadrature is 16-point Gauss on max(8, 2 n) panels.

        Returns
        -------
        numpy.ndarray
            (n, n) modal mass matrix [-] (kg times kg^-1); the identity for exact modes.

        Examples
        --------
        >>> import numpy as np
        >>> from fcrm import load_config, modal_analysis
        >>> m = modal_analysis(load_config(overrides={"payload.mass": 0.05}), 2).mass_matrix()
        >>> bool(np.allclose(m, np.eye(2), atol=1e-9))
        True
        """
        from fcrm.quadrature import composite_gauss

        x, w = composite_gauss(self.length, panels=max(8, 2 * self.modes), order=16)
        phi = self.shapes(x)
        xl = np.array([self.length])
        t0, t1 = self.shapes(xl)[:, 0], self.shapes(xl, 1)[:, 0]
        return (self.mass_per_length * (phi * w) @ phi.T + self.tip_mass * np.outer(t0, t0)
                + self.tip_rotary_inertia * np.outer(t1, t1))


def modal_analysis(config: Config, modes: int | None = None) -> ModalResult:
    """Natural frequencies and mass-normalised mode shapes of the configured arm.

    Parameters
    ----------
    config : Config
        The arm: beam [m, kg/m^3, Pa], tip payload mass [kg] and rotary inertia [kg m^2].
    modes : int, optional
        Number of modes (default ``config.model.modes``), >= 1.

    Returns
    -------
    ModalResult
        ``frequencies_hz`` [Hz], ``beta_l`` [-], ``mode_shape(k, x)`` [kg^-1/2] at x [m],
        ``nodes_m(k)`` [m].

    Examples
    --------
    >>> import fcrm
    >>> modes = fcrm.modal_analysis(fcrm.load_config(overrides={"payload.mass": 0.05}), 3)
    >>> print(f"f1 = {modes.frequencies_hz[0]:.3f} Hz")
    f1 = 4.190 Hz
    >>> tip = modes.mode_shape(1, 0.4)
    """
    from fcrm.quadrature import composite_gauss

    n = config.model.modes if modes is None else int(modes)
    if n < 1:
        raise ValueError("modes must be >= 1")
    beam = config.beam
    L, rho_a, ei = beam.length, beam.mass_per_length, beam.bending_stiffness
    m_bar, j_bar = config.mass_ratio, config.inertia_ratio
    lams = beta_l_roots(n, m_bar, j_bar)
    omegas = lams**2 * np.sqrt(ei / (rho_a * L**4))
    xi, wq = composite_gauss(1.0, panels=max(8, 2 * n), order=16)
    coeffs = np.empty((n, 4))
    scale = np.empty(n)
    for k, lam in enumerate(lams):
        _, _, vt = np.linalg.svd(boundary_matrix(lam, m_bar, j_bar))
        c = vt[-1]
        phi = c @ _basis(lam, xi, 0)
        tip = c @ _basis(lam, np.array([1.0]), 0)
        slope = c @ _basis(lam, np.array([1.0]), 1) * lam / L
        modal_mass = (rho_a * L * np.dot(wq, phi**2) + config.payload.mass * tip[0] ** 2
                      + config.payload.rotary_inertia * slope[0] ** 2)
        c = c / np.sqrt(modal_mass)
        if c @ _basis(lam, np.array([1.0]), 0) < 0:
            c = -c
        coeffs[k] = c
        scale[k] = 1.0 / c[0]  # cos coefficient of the paper's form is 1
    return ModalResult(L, rho_a, ei, config.payload.mass, config.payload.rotary_inertia,
                       lams, omegas, coeffs, scale)
