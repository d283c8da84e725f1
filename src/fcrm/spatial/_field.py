"""The linear field equations of the arm in three dimensions and their frequency roots.

Fields: v(x) (bending along y, out of the plane), w(x) (bending along z, the planar model's
plane) and the twist theta(x); a rigid payload at the tip (mass, inertias about its centre of
mass, centre of mass offset (e_y, e_z) from the tip's axis). At one omega the three fields have
different wavenumbers, so the frequency equation is a determinant in omega (docs/spatial.md):

* `boundary_matrix`: the 9 x 9 (8 x 8 without twist) clamp and tip conditions in the bounded
  bases {cos, sin, exp(-l xi), exp(-l (1 - xi))} (bending) and sin(kappa xi) (twist), rows
  scaled to unit norm; its determinant vanishes exactly at the natural frequencies.
* `mode_count`: the Wittrick-Williams count of the natural frequencies below omega, from the
  tip's 5 x 5 dynamic stiffness matrix and the clamped-clamped frequencies of the fields.
  It brackets every root (a double one included) before Brent's method refines it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cache

import numpy as np
from scipy.optimize import brentq

from fcrm.config import Config
from fcrm.errors import FcrmInputError

# tip coordinates q = (v, w, theta, v', w') [m, m, rad, -, -]
TIP_NAMES = ("v", "w", "theta", "v'", "w'")


def basis(lam: float, xi: np.ndarray, derivative: int) -> np.ndarray:
    """Bending basis functions' d-th xi-derivative divided by lam^d: (4, len(xi)) [-]."""
    xi = np.asarray(xi, dtype=float)
    c, s = np.cos(lam * xi), np.sin(lam * xi)
    e1, e2 = np.exp(-lam * xi), np.exp(-lam * (1 - xi))
    trig = [(c, s), (-s, c), (-c, -s), (s, -c)][derivative % 4]
    sign = -1.0 if derivative % 2 else 1.0
    return np.array([trig[0], trig[1], sign * e1, e2])


@dataclass(frozen=True)
class SpatialArm:
    """The uniform arm and its rigid tip payload in three dimensions [SI].

    Parameters
    ----------
    length : float
        L [m].
    mass_per_length : float
        Mass per length rho A [kg/m].
    ei_in : float
        Bending stiffness for w (bending along z, the planar model's plane) [N m^2].
    ei_out : float
        Bending stiffness for v (bending along y) [N m^2].
    gj : float
        St Venant torsion stiffness G J [N m^2].
    polar_inertia_per_length : float
        Polar mass moment per length rho I_p = rho (I_y + I_z) [kg m].
    tip_mass_matrix : numpy.ndarray
        (5, 5) payload mass matrix in the tip coordinates (v, w, theta, v', w') [SI].
    twist : bool
        Whether the twist is a field (False: a torsionally rigid arm, theta = 0).

    Examples
    --------
    >>> from fcrm import load_config
    >>> from fcrm.spatial import SpatialArm
    >>> arm = SpatialArm.from_config(load_config(overrides={"model.planes": 2}))
    >>> print(f"EI_out / EI_in = {arm.ei_out / arm.ei_in:.2f}")  # (67.5 / 2)^2
    EI_out / EI_in = 1139.06
    """

    length: float
    mass_per_length: float
    ei_in: float
    ei_out: float
    gj: float
    polar_inertia_per_length: float
    tip_mass_matrix: np.ndarray
    twist: bool

    @classmethod
    def from_config(cls, config: Config) -> SpatialArm:
        """Build the arm from a configuration with a section shape.

        Parameters
        ----------
        config : Config
            The arm (beam section shape, material with its shear modulus, payload).

        Returns
        -------
        SpatialArm
            Its stiffnesses, inertias and tip mass matrix [SI].

        Examples
        --------
        >>> from fcrm import load_config
        >>> from fcrm.spatial import SpatialArm
        >>> SpatialArm.from_config(load_config()).tip_mass_matrix.shape
        (5, 5)
        """
        beam = config.beam
        props = beam.properties()
        if props is None:
            raise FcrmInputError("model.planes: 2 needs a section shape (beam.section and its "
                                 "dimensions), not beam.area and beam.second_moment")
        e, rho = beam.youngs_modulus, beam.density
        i_in, i_out = props["second_moment"], props["second_moment_out_of_plane"]
        return cls(beam.length, beam.mass_per_length, e * i_in, e * i_out,
                   beam.shear_modulus * props["torsion_constant"], rho * (i_in + i_out),
                   tip_mass_matrix(config), bool(config.model.twist))

    def wavenumbers(self, omega: float) -> tuple[float, float, float]:
        """Dimensionless wavenumbers (lambda_v, lambda_w, kappa) = (beta_v L, beta_w L, k L).

        Parameters
        ----------
        omega : float
            Circular frequency [rad/s].

        Returns
        -------
        tuple of float
            The beta L of v and of w, and k L of the twist [-].

        Examples
        --------
        >>> from fcrm import load_config
        >>> from fcrm.spatial import SpatialArm
        >>> arm = SpatialArm.from_config(load_config())
        >>> lv, lw, kappa = arm.wavenumbers(1.0)
        >>> bool(lw > lv)
        True
        """
        L, ra = self.length, self.mass_per_length
        lam_v = (omega**2 * ra * L**4 / self.ei_out) ** 0.25
        lam_w = (omega**2 * ra * L**4 / self.ei_in) ** 0.25
        kappa = omega * L * math.sqrt(self.polar_inertia_per_length / self.gj)
        return lam_v, lam_w, kappa

    @property
    def dofs(self) -> list[int]:
        """Indices of the tip coordinates kept: all five, or four without the twist.

        Examples
        --------
        >>> from fcrm import load_config
        >>> from fcrm.spatial import SpatialArm
        >>> SpatialArm.from_config(load_config()).dofs  # (v, w, v', w'): no twist field
        [0, 1, 3, 4]
        """
        return [0, 1, 2, 3, 4] if self.twist else [0, 1, 3, 4]


def tip_mass_matrix(config: Config) -> np.ndarray:
    """The payload's kinetic energy T = 1/2 q'^T M q' in the tip coordinates q.

    With the tip's small rotation (theta, -w', v') the centre of mass at (0, e_y, e_z) moves
    by (-(e_y v' + e_z w'), v - e_z theta, w + e_y theta); the inertias are about the centre
    of mass (principal axes along x, y, z).

    Parameters
    ----------
    config : Config
        The payload: mass [kg], offsets [m], inertias [kg m^2].

    Returns
    -------
    numpy.ndarray
        (5, 5) symmetric mass matrix over (v, w, theta, v', w') [kg, kg m, kg m^2].

    Examples
    --------
    >>> from fcrm import load_config
    >>> from fcrm.spatial import tip_mass_matrix
    >>> m = tip_mass_matrix(load_config(overrides={"payload.mass": 0.1,
    ...                                            "payload.offset_y": 0.01}))
    >>> print(f"{m[1, 2]:.4f} kg m")  # lateral w couples to twist through e_y
    0.0010 kg m
    """
    p = config.payload
    m, ey, ez = p.mass, p.offset_y, p.offset_z
    out = np.zeros((5, 5))
    out[0, 0] = out[1, 1] = m
    out[0, 2] = out[2, 0] = -m * ez
    out[1, 2] = out[2, 1] = m * ey
    out[2, 2] = p.inertia_xx + m * (ey**2 + ez**2)
    out[3, 3] = p.inertia_zz + m * ey**2
    out[4, 4] = p.inertia_yy + m * ez**2  # = payload.rotary_inertia
    out[3, 4] = out[4, 3] = m * ey * ez
    return out


def tip_rows(arm: SpatialArm, omega: float) -> tuple[np.ndarray, np.ndarray]:
    """Tip coordinates q and tip end forces f of the fields as linear maps of the unknowns.

    Unknowns: the bending coefficients c_v, c_w (v = L c_v . basis, likewise w) and the twist
    amplitude s (theta = s sin(kappa xi)): 9 [-]. f = (-EI_out v''', -EI_in w''', GJ theta',
    EI_out v'', EI_in w'') at x = L; the tip conditions are f = omega^2 M q.
    """
    L = arm.length
    lv, lw, kappa = arm.wavenumbers(omega)
    one = np.array([1.0])
    q = np.zeros((5, 9))
    f = np.zeros((5, 9))
    for blk, lam, ei, iq, islope in ((slice(0, 4), lv, arm.ei_out, 0, 3),
                                     (slice(4, 8), lw, arm.ei_in, 1, 4)):
        b = [basis(lam, one, d)[:, 0] for d in range(4)]
        q[iq, blk], q[islope, blk] = L * b[0], lam * b[1]
        f[iq, blk] = -ei * lam**3 / L**2 * b[3]
        f[islope, blk] = ei * lam**2 / L * b[2]
    q[2, 8] = math.sin(kappa)
    f[2, 8] = arm.gj * kappa / L * math.cos(kappa)
    return q, f


def boundary_matrix(arm: SpatialArm, omega: float) -> np.ndarray:
    """The clamp and tip conditions at omega, rows scaled to unit norm.

    Parameters
    ----------
    arm : SpatialArm
        The arm.
    omega : float
        Circular frequency [rad/s], > 0.

    Returns
    -------
    numpy.ndarray
        (9, 9) matrix (8 x 8 without twist) over (c_v, c_w, s) [-]; singular exactly at the
        natural frequencies.

    Examples
    --------
    >>> from fcrm import load_config
    >>> from fcrm.spatial import SpatialArm, boundary_matrix
    >>> arm = SpatialArm.from_config(load_config(overrides={"model.planes": 2,
    ...                                                     "model.twist": True}))
    >>> boundary_matrix(arm, 10.0).shape
    (9, 9)
    """
    lv, lw, _ = arm.wavenumbers(omega)
    zero = np.array([0.0])
    clamp = np.zeros((4, 9))
    clamp[0:2, 0:4] = np.array([basis(lv, zero, d)[:, 0] for d in range(2)])
    clamp[2:4, 4:8] = np.array([basis(lw, zero, d)[:, 0] for d in range(2)])
    q, f = tip_rows(arm, omega)
    tip = f - omega**2 * arm.tip_mass_matrix @ q
    # a tip row's scale from the magnitudes of its terms (with |sin|, |cos| of the twist set
    # to 1), not from the row itself, which vanishes where a field alone meets its condition
    q_env, f_env = np.abs(q), np.abs(f)
    _, _, kappa = arm.wavenumbers(omega)
    q_env[2, 8], f_env[2, 8] = 1.0, arm.gj * kappa / arm.length
    scale = (np.linalg.norm(f_env, axis=1)
             + omega**2 * np.linalg.norm(np.abs(arm.tip_mass_matrix) @ q_env, axis=1))
    keep = arm.dofs
    clamp /= np.linalg.norm(clamp, axis=1, keepdims=True)
    rows = np.vstack([clamp, tip[keep] / scale[keep, None]])
    return rows if arm.twist else rows[:, :8]


def scaled_determinant(arm: SpatialArm, omega: float) -> float:
    """det `boundary_matrix` [-]: O(1), continuous in omega, zero at the natural frequencies.

    Parameters
    ----------
    arm : SpatialArm
        The arm.
    omega : float
        Circular frequency [rad/s], > 0.

    Returns
    -------
    float
        The determinant of the scaled boundary matrix [-]; it changes sign at a simple
        natural frequency.

    Examples
    --------
    The bare arm's first mode is the cantilever's, omega_1 = 1.8751^2 sqrt(EI / rho A) / L^2:

    >>> import numpy as np
    >>> from fcrm import load_config
    >>> from fcrm.spatial import SpatialArm, scaled_determinant
    >>> arm = SpatialArm.from_config(load_config(overrides={"model.planes": 2}))
    >>> w1 = 1.8751041**2 * np.sqrt(arm.ei_in / arm.mass_per_length) / arm.length**2
    >>> below, above = scaled_determinant(arm, 0.99 * w1), scaled_determinant(arm, 1.01 * w1)
    >>> bool(below * above < 0)
    True
    """
    return float(np.linalg.det(boundary_matrix(arm, omega)))


@cache
def _clamped_clamped_root(n: int) -> float:
    """lambda_n of cos(l) cosh(l) = 1, n >= 1 (4.7300, 7.8532, ...)."""
    mid = (n + 0.5) * math.pi
    def g(x: float) -> float:  # cos x - 1 / cosh x, bounded
        return math.cos(x) - 2.0 * math.exp(-x) / (1.0 + math.exp(-2.0 * x))

    return brentq(g, mid - 0.1, mid + 0.1, xtol=1e-15, rtol=1e-15)


def _clamped_clamped_count(lam: float) -> int:
    """Number of clamped-clamped bending frequencies with beta L below lam."""
    n = max(int(lam / math.pi - 0.5) - 1, 0)
    while _clamped_clamped_root(n + 1) < lam:
        n += 1
    return n


def dynamic_stiffness(arm: SpatialArm, omega: float) -> np.ndarray:
    """The tip's dynamic stiffness matrix K(omega) - omega^2 M in (v/L, w/L, theta, v', w').

    Parameters
    ----------
    arm : SpatialArm
        The arm.
    omega : float
        Circular frequency [rad/s], > 0, not a clamped-clamped frequency of a field.

    Returns
    -------
    numpy.ndarray
        (5, 5) symmetric matrix [N m] (4 x 4 without twist): the end forces of the fields
        clamped at x = 0 with the tip at q, less the payload's inertia forces.

    Examples
    --------
    >>> import numpy as np
    >>> from fcrm import load_config
    >>> from fcrm.spatial import SpatialArm, dynamic_stiffness
    >>> arm = SpatialArm.from_config(load_config())
    >>> k = dynamic_stiffness(arm, 1e-3)  # static: 12 EI / L^3 times L^2, EI = 1.125
    >>> print(f"{k[1, 1]:.4f} N m")
    33.7500 N m
    """
    L = arm.length
    lv, lw, kappa = arm.wavenumbers(omega)
    zero, one = np.array([0.0]), np.array([1.0])
    k = np.zeros((5, 5))
    for lam, ei, iq, islope in ((lv, arm.ei_out, 0, 3), (lw, arm.ei_in, 1, 4)):
        b0 = [basis(lam, zero, d)[:, 0] for d in range(2)]
        b1 = [basis(lam, one, d)[:, 0] for d in range(4)]
        a = np.array([b0[0], b0[1], b1[0], lam * b1[1]])  # c -> (v0/L, v0'/l, vL/L, vL')
        cols = np.linalg.solve(a, np.eye(4)[:, 2:4])  # c for unit vL/L and unit vL'
        forces = np.array([-ei * lam**3 / L * b1[3], ei * lam**2 / L * b1[2]]) @ cols
        idx = [iq, islope]
        k[np.ix_(idx, idx)] = forces
    k[2, 2] = arm.gj / L * kappa / math.tan(kappa) if kappa > 0 else arm.gj / L
    s = np.diag([L, L, 1.0, 1.0, 1.0])
    k = k - omega**2 * s @ arm.tip_mass_matrix @ s
    keep = arm.dofs
    k = k[np.ix_(keep, keep)]
    return 0.5 * (k + k.T)


def mode_count(arm: SpatialArm, omega: float) -> int:
    """Wittrick-Williams: the number of natural frequencies below omega (multiplicity counted).

    J(omega) = J0(omega) + s{K(omega)}: the clamped-clamped frequencies of the fields below
    omega plus the negative eigenvalues of the tip's dynamic stiffness matrix.

    Parameters
    ----------
    arm : SpatialArm
        The arm.
    omega : float
        Circular frequency [rad/s], > 0.

    Returns
    -------
    int
        Number of natural frequencies strictly below omega.

    Examples
    --------
    >>> from fcrm import load_config
    >>> from fcrm.spatial import SpatialArm, mode_count
    >>> arm = SpatialArm.from_config(load_config(overrides={"model.planes": 2}))
    >>> mode_count(arm, 2 * 3.1416 * 10.0)  # only the first in-plane mode (7.09 Hz) below 10 Hz
    1
    """
    lv, lw, kappa = arm.wavenumbers(omega)
    j0 = _clamped_clamped_count(lv) + _clamped_clamped_count(lw)
    if arm.twist:
        j0 += max(math.ceil(kappa / math.pi) - 1, 0)
    k = dynamic_stiffness(arm, omega)
    if not np.all(np.isfinite(k)):
        return mode_count(arm, omega * (1 + 1e-12))
    return j0 + int(np.sum(np.linalg.eigvalsh(k) < 0))


_REL = 1e-13  # relative width at which a bracket holding several roots is one multiple root


def frequency_roots(arm: SpatialArm, n: int) -> tuple[np.ndarray, np.ndarray]:
    """The first n natural frequencies, each multiple one repeated, and their multiplicities.

    The Wittrick-Williams count brackets the roots by bisection until each bracket holds one
    (or a multiple root narrower than 1e-13 relative); Brent's method refines a simple root on
    the scaled determinant (a sign change is guaranteed there), a multiple one is bisected on
    the count to 1e-13.

    Parameters
    ----------
    arm : SpatialArm
        The arm.
    n : int
        Number of frequencies, >= 1.

    Returns
    -------
    omegas : numpy.ndarray
        (n,) natural frequencies [rad/s], ascending, a multiple one repeated.
    multiplicity : numpy.ndarray
        (n,) the multiplicity of each root [-].

    Examples
    --------
    >>> from fcrm import load_config
    >>> from fcrm.spatial import SpatialArm, frequency_roots
    >>> cfg = load_config(overrides={"model.planes": 2, "beam.section": "round_bar",
    ...                              "beam.diameter": 0.01})
    >>> w, mult = frequency_roots(SpatialArm.from_config(cfg), 2)
    >>> mult.tolist()  # a round arm bends alike in both planes
    [2, 2]
    """
    lam1 = 1.8751040687119611
    hi = lam1**2 * math.sqrt(min(arm.ei_in, arm.ei_out)
                             / (arm.mass_per_length * arm.length**4))
    while mode_count(arm, hi) < n:
        hi *= 2.0
    lo = hi * 1e-3  # the bounded basis loses digits as (beta L)^4 -> 0: start not too low
    while mode_count(arm, lo) > 0:
        lo *= 0.1
    found: list[tuple[float, int]] = []
    stack = [(lo, hi, mode_count(arm, lo), mode_count(arm, hi))]
    while stack:
        a, b, ja, jb = stack.pop()
        if jb == ja or ja >= n:
            continue
        if jb - ja == 1:
            fa, fb = scaled_determinant(arm, a), scaled_determinant(arm, b)
            if fa * fb < 0:
                found.append((brentq(lambda w: scaled_determinant(arm, w), a, b,
                                     xtol=_REL * b, rtol=1e-15), 1))
                continue
        if b - a <= _REL * b:
            found.append((0.5 * (a + b), jb - ja))
            continue
        mid = 0.5 * (a + b)
        jm = mode_count(arm, mid)
        stack += [(mid, b, jm, jb), (a, mid, ja, jm)]
    found.sort()
    omegas = np.array([w for w, m in found for _ in range(m)])[:n]
    mult = np.array([m for _, m in found for _ in range(m)])[:n]
    return omegas, mult
