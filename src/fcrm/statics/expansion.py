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
    """The cubic ROM about its static equilibrium (module doc). rom: the model about the
    straight arm (its cubic tensor with the constant axial load's quartic foreshortening,
    fcrm.statics.gravity_rom); q0 [m kg^1/2] and static_tip_m [m]; axial_m_s2,
    lateral_m_s2: the constant base acceleration incl. gravity [m/s^2]; mass M1, stiffness
    Kt (N, N); quadratic Q and mass_gradient (N, N, N) with Md[r]_ml = mass_gradient_mlk r_k;
    direct_axial = G q0 (N,) [kg^1/2]: the force per unit axial ripple acceleration."""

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
        """Number of modes N."""
        return self.rom.modes

    @property
    def natural_frequencies(self) -> np.ndarray:
        """Frequencies of the linearisation about the equilibrium [rad/s]."""
        w2 = np.linalg.eigvals(np.linalg.solve(self.mass, self.stiffness)).real
        return np.sqrt(np.sort(w2))

    @property
    def natural_frequencies_hz(self) -> np.ndarray:
        """Frequencies about the equilibrium [Hz]."""
        return self.natural_frequencies / (2 * math.pi)

    def direct_gains(self) -> np.ndarray:
        """Modal direct-forcing gains d_p [m per m/s^2 of ripple, at the tip]: the static tip
        deflection of mode p per unit axial acceleration, phi_p(L) (v_p . G q0) / omega_p^2
        with v_p the mass-normalised modes of (M1, Kt)."""
        from scipy.linalg import eigh

        w2, v = eigh(0.5 * (self.stiffness + self.stiffness.T),
                     0.5 * (self.mass + self.mass.T))
        return (v.T @ self.direct_axial) * (v.T @ self.rom.tip_shape) / w2

    def linear_rom(self) -> ReducedOrderModel:
        """(M1, C, Kt, G, f) without nonlinear terms: the variational equation of the
        equilibrium, for Floquet charts (fcrm.floquet) and the multiple-scales thresholds."""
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
        """Every nonlinear term of the r-equation (N,): Q[r,r] + K3[r,r,r] + Md[r] r''
        + E[r, r, r''] + E[q0 + r, r', r']."""
        e = self.rom.inertia
        return (np.einsum("mkl,k,l->m", self.quadratic, r, r)
                + np.einsum("mjkl,j,k,l->m", self.rom.cubic, r, r, r)
                + np.einsum("mlk,k,l->m", self.mass_gradient, r, rdd)
                + np.einsum("mikl,i,k,l->m", e, r, r, rdd)
                + np.einsum("mikl,i,k,l->m", e, self.q0 + r, rd, rd))

    def to_dict(self) -> dict:
        """JSON-ready summary."""
        return {"static_tip_mm": 1e3 * self.static_tip_m, "axial_m_s2": self.axial_m_s2,
                "lateral_m_s2": self.lateral_m_s2,
                "frequencies_hz": self.natural_frequencies_hz.tolist(),
                "direct_gain_m_per_m_s2": self.direct_gains().tolist()}


def expand_about_equilibrium(rom: ReducedOrderModel, axial_m_s2: float, lateral_m_s2: float
                             ) -> SagModel:
    """The cubic ROM expanded about its equilibrium under the constant base acceleration
    (axial_m_s2, lateral_m_s2) [m/s^2] (gravity included, fcrm.statics.static_acceleration).
    rom should carry the axial load's quartic term (fcrm.statics.gravity_rom;
    fcrm.gravity.sag_model and fcrm.rom.build_rom under gravity do this)."""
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
