"""Coupled bending-bending-twist modes of the arm with an offset tip payload (`spatial_modes`)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from fcrm._docfill import docfill
from fcrm.config import Config
from fcrm.spatial._field import SpatialArm, basis, boundary_matrix, frequency_roots, tip_rows

KINDS = ("bending_in", "bending_out", "twist")
PURE = 0.9  # a mode is of one kind when that field holds >= 90 % of its strain energy


def _fields(arm: SpatialArm, omega: float, x: np.ndarray, derivative: int) -> np.ndarray:
    """(3, len(x), 9): v, w [m m^-d] and theta [rad m^-d] at x per unknown (c_v, c_w, s)."""
    L = arm.length
    lv, lw, kappa = arm.wavenumbers(omega)
    xi = np.asarray(x, dtype=float) / L
    out = np.zeros((3, xi.size, 9))
    out[0, :, 0:4] = (L * (lv / L) ** derivative * basis(lv, xi, derivative)).T
    out[1, :, 4:8] = (L * (lw / L) ** derivative * basis(lw, xi, derivative)).T
    trig = (np.sin, np.cos, lambda t: -np.sin(t), lambda t: -np.cos(t))[derivative % 4]
    out[2, :, 8] = (kappa / L) ** derivative * trig(kappa * xi)
    return out


def _grams(arm: SpatialArm, omega: float) -> tuple[np.ndarray, np.ndarray]:
    """Mass Gram (9, 9) [kg] and strain-energy Grams (3, 9, 9) [N m] (in, out, twist)."""
    from fcrm.quadrature import composite_gauss

    L = arm.length
    lv, lw, kappa = arm.wavenumbers(omega)
    x, wq = composite_gauss(L, panels=max(8, int(max(lv, lw, kappa)) + 1), order=16)
    f0 = _fields(arm, omega, x, 0)
    mass = (arm.mass_per_length * (f0[0].T * wq) @ f0[0] + arm.mass_per_length
            * (f0[1].T * wq) @ f0[1] + arm.polar_inertia_per_length * (f0[2].T * wq) @ f0[2])
    q, _ = tip_rows(arm, omega)
    mass = mass + q.T @ arm.tip_mass_matrix @ q
    f2, f1 = _fields(arm, omega, x, 2), _fields(arm, omega, x, 1)
    strain = np.array([arm.ei_in * (f2[1].T * wq) @ f2[1], arm.ei_out * (f2[0].T * wq) @ f2[0],
                       arm.gj * (f1[2].T * wq) @ f1[2]])
    return mass, strain


def _mode_vectors(arm: SpatialArm, omega: float, r: int) -> tuple[np.ndarray, np.ndarray]:
    """The r mass-normalised null vectors (r, 9) at a root and their energy fractions (r, 3).

    A multiple root's null space is rotated to extremal in-plane bending fractions, so a
    square arm without offset gives one pure mode per plane."""
    size = 9 if arm.twist else 8
    _, _, vt = np.linalg.svd(boundary_matrix(arm, omega))
    null = np.zeros((r, 9))
    null[:, :size] = vt[size - r:]
    mass, strain = _grams(arm, omega)
    g = null @ mass @ null.T
    if r > 1:
        from scipy.linalg import eigh

        _, y = eigh(null @ strain[0] @ null.T, g)
        null = y.T @ null
    else:
        null = null / np.sqrt(g[0, 0])
    energy = np.einsum("ri,kij,rj->rk", null, strain, null)
    frac = energy / energy.sum(axis=1, keepdims=True)
    for k in range(r):  # sign: the largest tip value (theta times L) positive
        q, _ = tip_rows(arm, omega)
        tip = q[:3] @ null[k] * np.array([1.0, 1.0, arm.length])
        if tip[np.argmax(np.abs(tip))] < 0:
            null[k] = -null[k]
    return null, frac


_doc = docfill()


@dataclass(frozen=True, eq=False)
@_doc
class SpatialModes:
    """Coupled modes of the arm in three dimensions, as returned by `spatial_modes`.

    Shapes v(x) (along y), w(x) (along z, the planar model's plane) [kg^-1/2] and theta(x)
    [rad kg^-1/2 m], mass-normalised with the payload's rigid-body inertia.

    Parameters
    ----------
    arm : SpatialArm
        The arm's stiffnesses and inertias [SI].
    omega_rad_s : numpy.ndarray
        (n,) natural frequencies [rad/s], a multiple one repeated.
    multiplicity : numpy.ndarray
        (n,) multiplicity of each frequency [-].
    coefficients : numpy.ndarray
        (n, 9) shape coefficients (c_v, c_w, s) [kg^-1/2].
    participation : numpy.ndarray
        (n, 3) strain-energy fractions of (bending_in, bending_out, twist) [-], rows sum to 1.

    Attributes
    ----------
    frequencies_hz : numpy.ndarray
        (n,) natural frequencies [Hz].
    kinds : list of str
        "bending_in", "bending_out", "twist" (a fraction >= 0.9) or "coupled".

    Examples
    --------
    >>> from fcrm import load_config
    >>> from fcrm.spatial import spatial_modes
    >>> res = spatial_modes(load_config(overrides={"model.planes": 2, "model.twist": True}), 4)
    >>> res.kinds
    ['bending_in', 'bending_in', 'twist', 'bending_in']
    """

    arm: SpatialArm
    omega_rad_s: np.ndarray
    multiplicity: np.ndarray
    coefficients: np.ndarray
    participation: np.ndarray

    @property
    def modes(self) -> int:
        """Number of modes n.

        Examples
        --------
        >>> from fcrm import load_config
        >>> from fcrm.spatial import spatial_modes
        >>> spatial_modes(load_config(), 2).modes
        2
        """
        return len(self.omega_rad_s)

    @property
    def frequencies_hz(self) -> np.ndarray:
        """Natural frequencies [Hz].

        Examples
        --------
        >>> from fcrm import load_config
        >>> from fcrm.spatial import spatial_modes
        >>> print(f"{spatial_modes(load_config(), 1).frequencies_hz[0]:.3f} Hz")
        7.086 Hz
        """
        return self.omega_rad_s / (2 * np.pi)

    @property
    def kinds(self) -> list[str]:
        """Each mode's kind: the field with >= 90 % of the strain energy, else "coupled".

        Examples
        --------
        The thin strip (67.5 x 2 mm) bends across its thickness first:

        >>> from fcrm import load_config
        >>> from fcrm.spatial import spatial_modes
        >>> spatial_modes(load_config(), 2).kinds
        ['bending_in', 'bending_in']
        """
        return [KINDS[int(np.argmax(p))] if p.max() >= PURE else "coupled"
                for p in self.participation]

    def shapes(self, x: np.ndarray, derivative: int = 0) -> np.ndarray:
        """Evaluate the mode shapes (or their x-derivatives) at x.

        Parameters
        ----------
        x : numpy.ndarray
            Stations [m], 0 <= x <= L.
        derivative : int, default 0
            Order d of the x-derivative, >= 0.

        Returns
        -------
        numpy.ndarray
            (3, n, len(x)): v, w [kg^-1/2 m^-d] and theta [rad kg^-1/2 m^(1-d)].

        Examples
        --------
        >>> from fcrm import load_config
        >>> from fcrm.spatial import spatial_modes
        >>> spatial_modes(load_config(), 2).shapes([0.0, 0.4]).shape
        (3, 2, 2)
        """
        x = np.atleast_1d(np.asarray(x, dtype=float))
        out = np.empty((3, self.modes, x.size))
        for k, (w, c) in enumerate(zip(self.omega_rad_s, self.coefficients, strict=True)):
            out[:, k] = _fields(self.arm, w, x, derivative) @ c
        return out

    def tip(self) -> np.ndarray:
        """Tip coordinates (v, w, theta, v', w') of each mode.

        Returns
        -------
        numpy.ndarray
            (n, 5) [kg^-1/2 (m, rad, -)].

        Examples
        --------
        >>> from fcrm import load_config
        >>> from fcrm.spatial import spatial_modes
        >>> spatial_modes(load_config(), 1).tip().shape
        (1, 5)
        """
        return np.array([tip_rows(self.arm, w)[0] @ c
                         for w, c in zip(self.omega_rad_s, self.coefficients, strict=True)])

    def quadrature(self) -> tuple[np.ndarray, np.ndarray]:
        """Gauss nodes x [m] and weights on [0, L] resolving every mode's shape.

        A panel per unit of the largest wavenumber, 16 points each: for integrals over the
        arm.

        Returns
        -------
        tuple of numpy.ndarray
            The nodes x [m] and the weights [m].

        Examples
        --------
        >>> from fcrm import load_config
        >>> from fcrm.spatial import spatial_modes
        >>> x, w = spatial_modes(load_config(), 2).quadrature()
        >>> print(f"{w.sum():.6f} m")  # the arm's length
        0.400000 m
        """
        from fcrm.quadrature import composite_gauss

        lam = max(max(self.arm.wavenumbers(w)) for w in self.omega_rad_s)
        return composite_gauss(self.arm.length, panels=max(8, int(lam) + 1), order=16)

    def mass_matrix(self) -> np.ndarray:
        """The modal mass matrix with the payload [-]: the identity for exact modes.

        Returns
        -------
        numpy.ndarray
            (n, n) [-].

        Examples
        --------
        >>> import numpy as np
        >>> from fcrm import load_config
        >>> from fcrm.spatial import spatial_modes
        >>> m = spatial_modes(load_config(overrides={"payload.mass": 0.05}), 3).mass_matrix()
        >>> bool(np.allclose(m, np.eye(3), atol=1e-9))
        True
        """
        arm = self.arm
        x, wq = self.quadrature()
        s = self.shapes(x)
        out = arm.mass_per_length * ((s[0] * wq) @ s[0].T + (s[1] * wq) @ s[1].T)
        out += arm.polar_inertia_per_length * (s[2] * wq) @ s[2].T
        q = self.tip()
        return out + q @ arm.tip_mass_matrix @ q.T

    def to_dict(self) -> dict:
        """Return the modes as a JSON-ready dict.

        Returns
        -------
        dict
            ``planes`` 2, ``twist``, ``length_m``, ``frequencies_hz`` [Hz], ``omega_rad_s``
            [rad/s] and ``modes``: index, frequency_hz, omega_rad_s, multiplicity, kind and
            participation {"bending_in", "bending_out", "twist"} [-].

        Examples
        --------
        >>> from fcrm import load_config
        >>> from fcrm.spatial import spatial_modes
        >>> spatial_modes(load_config(), 1).to_dict()["modes"][0]["kind"]
        'bending_in'
        """
        kinds = self.kinds
        rows = [{"index": k + 1, "frequency_hz": float(self.frequencies_hz[k]),
                 "omega_rad_s": float(self.omega_rad_s[k]),
                 "multiplicity": int(self.multiplicity[k]), "kind": kinds[k],
                 "participation": dict(zip(KINDS, map(float, self.participation[k]),
                                           strict=True))}
                for k in range(self.modes)]
        return {"planes": 2, "twist": self.arm.twist, "length_m": self.arm.length,
                "frequencies_hz": self.frequencies_hz.tolist(),
                "omega_rad_s": self.omega_rad_s.tolist(), "modes": rows}

    def to_xarray(self, points: int = 101) -> Any:
        """Return the modes as an xarray Dataset.

        Parameters
        ----------
        points : int, default 101
            Number of stations ``x_m`` on [0, L].

        Returns
        -------
        xarray.Dataset
            Over ``mode`` (1-based), ``x_m`` [m] and ``field`` (bending_in, bending_out,
            twist): frequencies [Hz], kind, participation [-], shapes v, w [kg^-1/2] and
            theta [rad kg^-1/2 m].

        Examples
        --------
        >>> from fcrm import load_config
        >>> from fcrm.spatial import spatial_modes
        >>> spatial_modes(load_config(), 2).to_xarray(points=11)["w"].shape
        (2, 11)
        """
        import xarray as xr

        x = np.linspace(0.0, self.arm.length, points)
        s = self.shapes(x)
        return xr.Dataset(
            {"frequency_hz": ("mode", self.frequencies_hz, {"units": "Hz"}),
             "omega_rad_s": ("mode", self.omega_rad_s, {"units": "rad/s"}),
             "kind": ("mode", np.array(self.kinds)),
             "participation": (("mode", "field"), self.participation, {"units": "1"}),
             "v": (("mode", "x_m"), s[0], {"units": "kg^-0.5", "long_name": "along y"}),
             "w": (("mode", "x_m"), s[1], {"units": "kg^-0.5", "long_name": "along z"}),
             "theta": (("mode", "x_m"), s[2], {"units": "rad kg^-0.5 m"})},
            coords={"mode": np.arange(1, self.modes + 1), "field": list(KINDS),
                    "x_m": ("x_m", x, {"units": "m"})},
            attrs={"length_m": self.arm.length, "twist": int(self.arm.twist)})

    def plot(self, ax: Any = None, points: int = 201) -> Any:
        """Plot w (solid), v (dashed) and theta L (dotted) of each mode over x [mm].

        Parameters
        ----------
        %(ax)s
        points : int, default 201
            Number of stations on [0, L].

        %(returns_axes)s

        Examples
        --------
        >>> from fcrm import load_config
        >>> from fcrm.spatial import spatial_modes
        >>> ax = spatial_modes(load_config(), 2).plot(points=21)
        """
        from fcrm.plots._axes import axes

        ax = axes(ax)
        x = np.linspace(0.0, self.arm.length, points)
        s = self.shapes(x)
        for k in range(self.modes):
            color = f"C{k % 10}"
            label = f"mode {k + 1}, {self.frequencies_hz[k]:.4g} Hz, {self.kinds[k]}"
            ax.plot(1e3 * x, s[1, k], color=color, label=label)
            ax.plot(1e3 * x, s[0, k], color=color, ls="--")
            ax.plot(1e3 * x, s[2, k] * self.arm.length, color=color, ls=":")
        ax.axhline(0.0, color="0.6", lw=0.6)
        ax.set_xlabel("x [mm]")
        ax.set_ylabel("w (solid), v (dashed), theta L (dotted) [kg$^{-1/2}$]")
        ax.legend(fontsize=8)
        return ax


def spatial_modes(config: Config, modes: int | None = None) -> SpatialModes:
    """Coupled bending-bending(-twist) modes of the configured arm with its offset payload.

    Euler-Bernoulli bending in both planes, St Venant twist with ``model.twist = true`` (else
    a torsionally rigid arm), the payload a rigid body (mass, inertias, offset).

    Parameters
    ----------
    config : Config
        The arm: a beam section shape [m], material (E, rho, G) [SI], payload [kg, kg m^2, m].
    modes : int, optional
        Number of modes (default ``config.model.modes``), >= 1.

    Returns
    -------
    SpatialModes
        Frequencies [Hz], kinds, participation [-], shapes v, w, theta.

    Examples
    --------
    >>> from fcrm import load_config
    >>> from fcrm.spatial import spatial_modes
    >>> cfg = load_config(overrides={"model.planes": 2, "model.twist": True,
    ...                              "payload.mass": 0.05, "payload.offset_y": 0.02})
    >>> res = spatial_modes(cfg, 3)
    >>> [f"{f:.2f}" for f in res.frequencies_hz]
    ['4.19', '33.64', '72.24']
    """
    from fcrm.errors import FcrmInputError

    n = config.model.modes if modes is None else int(modes)
    if n < 1:
        raise FcrmInputError(f"modes: must be >= 1 (got {n})")
    arm = SpatialArm.from_config(config)
    omegas, mult = frequency_roots(arm, n)
    coeffs, frac = np.zeros((n, 9)), np.zeros((n, 3))
    k = 0
    while k < n:
        r = int(mult[k])
        vec, fr = _mode_vectors(arm, omegas[k], r)
        take = min(r, n - k)
        coeffs[k:k + take], frac[k:k + take] = vec[:take], fr[:take]
        k += take
    return SpatialModes(arm, omegas, mult, coeffs, frac)
