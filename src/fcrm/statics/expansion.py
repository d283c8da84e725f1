"""The cubic ROM expanded about its static equilibrium: quadratic terms and direct forcing.

With q = q0 + r (q0: the equilibrium of fcrm.statics.equilibrium under Rx''_s, Ry''_s) and the
base excitation Rx'' = Rx''_s + a_x(t), Ry'' = Ry''_s + a_y(t), the equations of
fcrm.rom_types become, exactly (nothing dropped),

    M1 r'' + C r' + Kt r + Q[r,r] + K3[r,r,r] + Md[r] r'' + E[r, r, r''] + E[q0, r', r']
        + E[r, r', r'] - a_x(t) G r = a_x(t) G q0 - a_y(t) f

    M1 = M(q0) = M0 + E[q0, ., q0, .],    Kt = K - Rx''_s G + dK3(q0)
    Q_mkl = K3_mjkl q0_j + K3_mkjl q0_j + K3_mklj q0_j          (quadratic stiffness)
    Md[r]_ml = E_mikl (q0_i r_k + r_i q0_k)                         (quadratic inertia)

The sag turns the axial ripple a_x into a direct force a_x G q0: a primary resonance at
Omega = omega_p that the straight arm (q0 = 0) cannot show. `linear_rom` is the linear part
(M1, C, Kt, G) as a ReducedOrderModel, for Floquet charts of the equilibrium. The analyses
built on it (sag_model from a config, linear periodic response, simulation and steady state
about the equilibrium) are in fcrm.gravity.sag; this module sits below fcrm.rom (imports
rom_types and fcrm.statics.equilibrium only).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fcrm.rom_types import ReducedOrderModel
from fcrm.statics.equilibrium import (
    EQUILIBRIUM_KEY,
    STATIC_KEY,
    cubic_equilibrium,
    cubic_jacobian,
)


@dataclass(frozen=True, eq=False)
class SagModel:
    """The cubic ROM about its static equilibrium q0, in the deviation r = q - q0.

    Built by `expand_about_equilibrium`; the equations are in the module docstring. N is the
    number of modes; modal coordinates are in [m kg^1/2].

    Parameters
    ----------
    rom : ReducedOrderModel
        The model about the straight arm (its cubic tensor carries the constant axial load's
        quartic foreshortening, `fcrm.statics.gravity_rom`).
    q0 : numpy.ndarray
        Static equilibrium (N,) [m kg^1/2].
    static_tip_m : float
        Tip deflection at the equilibrium [m].
    axial_m_s2 : float
        Constant axial base acceleration, gravity included [m/s^2].
    lateral_m_s2 : float
        Constant lateral base acceleration, gravity included [m/s^2].
    mass : numpy.ndarray
        Mass matrix M1 = M(q0) (N, N) [-].
    stiffness : numpy.ndarray
        Tangent stiffness Kt (N, N) [1/s^2].
    quadratic : numpy.ndarray
        Quadratic stiffness Q (N, N, N) [1/(s^2 m kg^1/2)].
    mass_gradient : numpy.ndarray
        Quadratic inertia (N, N, N), Md[r]_ml = mass_gradient_mlk r_k [1/(m kg^1/2)].
    direct_axial : numpy.ndarray
        Direct force per unit axial ripple acceleration G q0 (N,) [kg^1/2].

    Examples
    --------
    >>> import fcrm
    >>> from fcrm.statics import expand_about_equilibrium
    >>> rom = fcrm.build_rom(fcrm.load_config(overrides={"payload.mass": 0.05}), modes=2)
    >>> sag = expand_about_equilibrium(rom, 0.0, -9.80665)  # horizontal arm, gravity down
    >>> print(f"{1e3 * sag.static_tip_m:.1f} mm, {sag.natural_frequencies_hz[0]:.2f} Hz")
    16.9 mm, 4.19 Hz
    """

    rom: ReducedOrderModel
    q0: np.ndarray
    static_tip_m: float
    axial_m_s2: float
    lateral_m_s2: float
    mass: np.ndarray
    stiffness: np.ndarray
    quadratic: np.ndarray
    mass_gradient: np.ndarray
    direct_axial: np.ndarray

    @property
    def modes(self) -> int:
        """Number of modes N of the underlying ROM.

        Returns
        -------
        int
            N: q0, the stiffness and the mass gradient are sized by it.

        Examples
        --------
        >>> import fcrm
        >>> from fcrm.statics import expand_about_equilibrium
        >>> rom = fcrm.build_rom(fcrm.load_config(), modes=2)
        >>> expand_about_equilibrium(rom, 0.0, -9.80665).modes
        2
        """
        return self.rom.modes

    @property
    def natural_frequencies(self) -> np.ndarray:
        """Natural frequencies of the linearisation about the equilibrium [rad/s].

        Returns
        -------
        numpy.ndarray
            sqrt of the eigenvalues of (M1, Kt), ascending (N,) [rad/s].

        Examples
        --------
        Without a static load the equilibrium is the straight arm: the bare arm's first
        frequency is 1.87510^2 / L^2 sqrt(EI / rho A) = 44.5238 rad/s.

        >>> import fcrm
        >>> from fcrm.statics import expand_about_equilibrium
        >>> straight = expand_about_equilibrium(fcrm.build_rom(fcrm.load_config(), modes=1),
        ...                                     0.0, 0.0)
        >>> print(f"{straight.natural_frequencies[0]:.4f} rad/s")
        44.5238 rad/s
        """
        w2 = np.linalg.eigvals(np.linalg.solve(self.mass, self.stiffness)).real
        return np.sqrt(np.sort(w2))

    @property
    def natural_frequencies_hz(self) -> np.ndarray:
        """Natural frequencies about the equilibrium [Hz].

        Returns
        -------
        numpy.ndarray
            `natural_frequencies` / (2 pi) (N,) [Hz].

        Examples
        --------
        The sag of the horizontal arm with 0.05 kg shifts f1 by 0.1 % (4.1897 Hz straight).

        >>> import fcrm
        >>> from fcrm.statics import expand_about_equilibrium
        >>> cfg = fcrm.load_config(overrides={"payload.mass": 0.05})
        >>> hz = expand_about_equilibrium(fcrm.build_rom(cfg, modes=1), 0.0, -9.80665)
        >>> print(f"{hz.natural_frequencies_hz[0]:.3f} Hz")
        4.195 Hz
        """
        return self.natural_frequencies / (2 * math.pi)

    def direct_gains(self) -> np.ndarray:
        """Modal direct-forcing gains d_p: static tip deflection per unit axial ripple.

        d_p = phi_p(L) (v_p . G q0) / omega_p^2 with v_p the mass-normalised modes of
        (M1, Kt): the tip deflection of mode p per m/s^2 of axial ripple acceleration.

        Returns
        -------
        numpy.ndarray
            Gains d_p (N,) [m per m/s^2].

        Examples
        --------
        Their sum is the static tip response Kt^-1 G q0 solved directly:

        >>> import numpy as np
        >>> import fcrm
        >>> from fcrm.statics import expand_about_equilibrium
        >>> s = expand_about_equilibrium(fcrm.build_rom(fcrm.load_config(), modes=2), 0, -9.8)
        >>> direct = s.rom.tip_shape @ np.linalg.solve(s.stiffness, s.direct_axial)
        >>> bool(np.isclose(s.direct_gains().sum(), direct, rtol=1e-10))
        True
        """
        from scipy.linalg import eigh

        w2, v = eigh(0.5 * (self.stiffness + self.stiffness.T),
                     0.5 * (self.mass + self.mass.T))
        return (v.T @ self.direct_axial) * (v.T @ self.rom.tip_shape) / w2

    def linear_rom(self) -> ReducedOrderModel:
        """Linear part (M1, C, Kt, G, f) as a ReducedOrderModel, without nonlinear terms.

        It is the variational equation of the equilibrium, for Floquet charts
        (`fcrm.floquet`) and the multiple-scales thresholds.

        Returns
        -------
        ReducedOrderModel
            The linear model about the equilibrium (cubic and inertia tensors zero).

        Examples
        --------
        >>> import numpy as np
        >>> import fcrm
        >>> from fcrm.statics import expand_about_equilibrium
        >>> about = expand_about_equilibrium(fcrm.build_rom(fcrm.load_config(), modes=2),
        ...                                  0.0, -9.80665)
        >>> lin = about.linear_rom()
        >>> np.allclose(lin.natural_frequencies, about.natural_frequencies), bool(lin.cubic.any())
        (True, False)
        """
        n = self.modes
        zeta = self.rom.damping_ratios
        w = self.natural_frequencies
        damp = self.rom.damping
        return ReducedOrderModel(
            mass=self.mass, damping=damp, stiffness=self.stiffness,
            parametric=self.rom.parametric, forcing=self.rom.forcing,
            cubic=np.zeros((n,) * 4), inertia=np.zeros((n,) * 4),
            tip_shape=self.rom.tip_shape, tip_slope=self.rom.tip_slope,
            length=self.rom.length, natural_frequencies=w, damping_ratios=zeta,
            time_scale=self.rom.time_scale, formulation=self.rom.formulation,
            label=self.rom.label + " about the static equilibrium",
            # already about the equilibrium: drop the static load so nothing re-applies it
            meta={k: v for k, v in self.rom.meta.items() if k not in (STATIC_KEY,
                                                                      EQUILIBRIUM_KEY)}
            | {"static_tip_m": self.static_tip_m})

    def nonlinear_force(self, r: np.ndarray, rd: np.ndarray, rdd: np.ndarray) -> np.ndarray:
        """Every nonlinear term of the r-equation.

        Q[r,r] + K3[r,r,r] + Md[r] r'' + E[r, r, r''] + E[q0 + r, r', r'].

        Parameters
        ----------
        r : numpy.ndarray
            Deviation from the equilibrium (N,) [m kg^1/2].
        rd : numpy.ndarray
            Its velocity (N,) [m kg^1/2 / s].
        rdd : numpy.ndarray
            Its acceleration (N,) [m kg^1/2 / s^2].

        Returns
        -------
        numpy.ndarray
            The nonlinear force (N,) [m kg^1/2 / s^2].

        Examples
        --------
        At rest and near the equilibrium the quadratic stiffness dominates: doubling r
        quadruples the force.

        >>> import numpy as np
        >>> import fcrm
        >>> from fcrm.statics import expand_about_equilibrium
        >>> s = expand_about_equilibrium(fcrm.build_rom(fcrm.load_config(), modes=1), 0, -9.8)
        >>> r, z = np.array([1e-6]), np.zeros(1)
        >>> print(f"{(s.nonlinear_force(2 * r, z, z) / s.nonlinear_force(r, z, z))[0]:.2f}")
        4.00
        """
        e = self.rom.inertia
        return (np.einsum("mkl,k,l->m", self.quadratic, r, r)
                + np.einsum("mjkl,j,k,l->m", self.rom.cubic, r, r, r)
                + np.einsum("mlk,k,l->m", self.mass_gradient, r, rdd)
                + np.einsum("mikl,i,k,l->m", e, r, r, rdd)
                + np.einsum("mikl,i,k,l->m", e, self.q0 + r, rd, rd))

    def to_dict(self) -> dict:
        """JSON-ready summary of the equilibrium and its linearisation.

        Returns
        -------
        dict
            Keys static_tip_mm [mm], axial_m_s2 and lateral_m_s2 [m/s^2], frequencies_hz [Hz]
            and direct_gain_m_per_m_s2 [m per m/s^2] (see `direct_gains`).

        Examples
        --------
        >>> import fcrm
        >>> from fcrm.statics import expand_about_equilibrium
        >>> d = expand_about_equilibrium(fcrm.build_rom(fcrm.load_config(), modes=1), 0, -9.8)
        >>> sorted(d.to_dict())  # doctest: +NORMALIZE_WHITESPACE
        ['axial_m_s2', 'direct_gain_m_per_m_s2', 'frequencies_hz', 'lateral_m_s2',
         'static_tip_mm']
        """
        return {"static_tip_mm": 1e3 * self.static_tip_m, "axial_m_s2": self.axial_m_s2,
                "lateral_m_s2": self.lateral_m_s2,
                "frequencies_hz": self.natural_frequencies_hz.tolist(),
                "direct_gain_m_per_m_s2": self.direct_gains().tolist()}


def expand_about_equilibrium(rom: ReducedOrderModel, axial_m_s2: float, lateral_m_s2: float
                             ) -> SagModel:
    """Expand the cubic ROM about its equilibrium under a constant base acceleration.

    The equilibrium q0 is `fcrm.statics.cubic_equilibrium`'s; the expansion is exact (module
    docstring).

    Parameters
    ----------
    rom : ReducedOrderModel
        The cubic model about the straight arm. It should carry the axial load's quartic
        term (`fcrm.statics.gravity_rom`; `fcrm.gravity.sag_model` and `fcrm.rom.build_rom`
        under gravity do this).
    axial_m_s2 : float
        Constant axial base acceleration, gravity included [m/s^2]
        (`fcrm.statics.static_acceleration`).
    lateral_m_s2 : float
        Constant lateral base acceleration, gravity included [m/s^2].

    Returns
    -------
    SagModel
        The model in the deviation r = q - q0.

    Examples
    --------
    The horizontal arm's sag against the linear cantilever under its weight and the tip
    load, g (rho A L^4 / 8 EI + m L^3 / 3 EI) = 16.94 mm:

    >>> import fcrm
    >>> from fcrm.statics import expand_about_equilibrium
    >>> cfg = fcrm.load_config(overrides={"payload.mass": 0.05})
    >>> sagged = expand_about_equilibrium(fcrm.build_rom(cfg, modes=2), 0.0, -9.80665)
    >>> print(f"sag {1e3 * sagged.static_tip_m:.2f} mm")
    sag 16.91 mm
    """
    q0, _, _ = cubic_equilibrium(rom, axial_m_s2, lateral_m_s2)
    k3, e = rom.cubic, rom.inertia
    quad = (np.einsum("mjkl,j->mkl", k3, q0) + np.einsum("mkjl,j->mkl", k3, q0)
            + np.einsum("mklj,j->mkl", k3, q0))
    # Md[r]_ml = E_mikl (q0_i r_k + r_i q0_k), stored as [m, l, k]
    grad = np.einsum("mikl,i->mlk", e, q0) + np.einsum("mkil,i->mlk", e, q0)
    kt = rom.stiffness - axial_m_s2 * rom.parametric + cubic_jacobian(k3, q0)
    return SagModel(rom=rom, q0=q0, static_tip_m=float(rom.tip_shape @ q0),
                    axial_m_s2=float(axial_m_s2), lateral_m_s2=float(lateral_m_s2),
                    mass=rom.mass_matrix(q0), stiffness=kt, quadratic=quad,
                    mass_gradient=grad, direct_axial=rom.parametric @ q0)
