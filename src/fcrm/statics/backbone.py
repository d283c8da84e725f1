"""Backbone of a mode about the sagged equilibrium: the quadratic terms' effective cubic.

About the sag the r-equation (fcrm.statics.expansion) has quadratic terms N2 = Q[r,r] +
Md[r] r'' + E[q0, r', r'] beside the cubic ones N3 = K3[r,r,r] + E[r, r, r''] + E[r, r', r'].
Second-order Lindstedt-Poincare (equivalently multiple scales to O(eps^2)) for mode p with
M1-normalised shape v, r = A v cos(tau) + r1 + ..., tau = Omega t, Omega = omega + Omega2:

    O(A^2):  omega^2 M1 r1'' + Kt r1 = -N2(u0)         ->  r1 = c0 + c2 cos 2 tau
             (Kt c0 = -F0, (Kt - 4 omega^2 M1) c2 = -F2: all modes, not only p)
    O(A^3):  2 omega Omega2 A = v . [N2(u0 + r1) - N2(u0) - N2(r1) + N3(u0)]_(cos tau)

so omega_NL = omega (1 + kappa (w/L)^2) with w = A v(L) the tip amplitude of the fundamental
and kappa the effective backbone coefficient. Without gravity (q0 = 0) N2 vanishes and kappa
is fcrm.rom.mode_summary's. For the paper's arm, horizontal with 0.05 kg, the quadratic
terms soften mode 1 (kappa 0.0213 -> 0.0188; straight arm 0.0229). The harmonic projections
are done by sampling tau (exact for these trigonometric polynomials). Checked against the
free periodic orbit of the full ROM by shooting (tests/test_gravity_backbone.py). For vertical
arms the axial load's quartic foreshortening (fcrm.statics.gravity_rom) dominates:
kappa_1 = 0.0185 hanging, 0.0277 standing (exact-model NNM: 0.0185, 0.0277), where the ROM
without it gives 0.0058 and 0.0417.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.linalg import eigh

from fcrm.errors import FcrmInputError, as_written
from fcrm.statics._docs import doc
from fcrm.statics.expansion import SagModel

_NT = 32  # samples of tau per period: exact for products up to degree 31


def _n2(model: SagModel, r: np.ndarray, rd: np.ndarray, rdd: np.ndarray) -> np.ndarray:
    """Quadratic forces (T, N) for states (T, N)."""
    e = model.rom.inertia
    return (np.einsum("mkl,tk,tl->tm", model.quadratic, r, r)
            + np.einsum("mlk,tk,tl->tm", model.mass_gradient, r, rdd)
            + np.einsum("mikl,i,tk,tl->tm", e, model.q0, rd, rd))


def _n3(model: SagModel, r: np.ndarray, rd: np.ndarray, rdd: np.ndarray) -> np.ndarray:
    e = model.rom.inertia
    return (np.einsum("mjkl,tj,tk,tl->tm", model.rom.cubic, r, r, r)
            + np.einsum("mikl,ti,tk,tl->tm", e, r, r, rdd)
            + np.einsum("mikl,ti,tk,tl->tm", e, r, rd, rd))


@doc.result
class Backbone:
    """Effective backbone of one mode about the equilibrium.

    omega_rad_s [rad/s]; backbone_coefficient kappa [-] (omega_NL = omega (1 + kappa
    (w/L)^2), w tip amplitude); cubic_only: kappa without the quadratic terms (the straight
    arm's formula at the equilibrium); mean_shift_per_amplitude2 [m per m^2]: tip offset of
    the mean per w^2.

    Parameters
    ----------
    mode : int
        Mode number, 1-based.
    omega_rad_s : float
        Linear frequency about the equilibrium [rad/s].
    backbone_coefficient : float
        The backbone coefficient kappa [-].
    cubic_only : float
        The coefficient kappa without the quadratic terms [-].
    mean_shift_per_amplitude2 : float
        Tip offset of the mean per squared tip amplitude [m per m^2].

    Examples
    --------
    %(sagged)s
    >>> print(f"kappa = {bb.backbone_coefficient:.4f} (cubic terms only {bb.cubic_only:.4f})")
    kappa = 0.0188 (cubic terms only 0.0213)
    """

    mode: int
    omega_rad_s: float
    backbone_coefficient: float
    cubic_only: float
    mean_shift_per_amplitude2: float

    def frequency_hz(self, tip_amplitude_m: float, length_m: float) -> float:
        """Evaluate the backbone frequency at a tip amplitude.

        Parameters
        ----------
        tip_amplitude_m : float
            Tip amplitude w [m].
        length_m : float
            Arm length L [m].

        Returns
        -------
        float
            The frequency omega (1 + kappa (w/L)^2) / (2 pi) [Hz].

        Examples
        --------
        %(sagged)s
        >>> print(f"{bb.frequency_hz(0.0, 0.4):.3f} Hz")
        4.195 Hz
        """
        return self.omega_rad_s * (1 + self.backbone_coefficient
                                   * (tip_amplitude_m / length_m) ** 2) / (2 * math.pi)

    def to_dict(self) -> dict:
        """Return a JSON-ready summary.

        Returns
        -------
        dict
            The fields and ``character`` ("hardening" or "softening").

        Examples
        --------
        %(sagged)s
        >>> bb.to_dict()["character"]
        'hardening'
        """
        return {"mode": self.mode, "omega_rad_s": self.omega_rad_s,
                "backbone_coefficient": self.backbone_coefficient,
                "cubic_only": self.cubic_only,
                "mean_shift_per_amplitude2": self.mean_shift_per_amplitude2,
                "character": "hardening" if self.backbone_coefficient > 0 else "softening"}


def effective_backbone(model: SagModel, mode: int = 1) -> Backbone:
    """Compute the second-order backbone coefficient of `mode` about the equilibrium.

    The quadratic terms are condensed over every retained mode. Raises FcrmInputError on a
    2:1 internal resonance (Kt - 4 omega^2 M1 singular).

    Parameters
    ----------
    model : SagModel
        The ROM expanded about its equilibrium (`expand_about_equilibrium`).
    mode : int, default 1
        Mode number, 1-based.

    Returns
    -------
    Backbone
        The frequency omega [rad/s], kappa [-] with and without the quadratic terms,
        mean shift.

    Examples
    --------
    >>> from fcrm import build_rom, load_config
    >>> from fcrm.statics import effective_backbone, expand_about_equilibrium
    >>> rom = build_rom(load_config(overrides={"payload.mass": 0.05}), modes=2)
    >>> bb = effective_backbone(expand_about_equilibrium(rom, 0.0, -9.80665), 1)
    >>> print(f"f = {bb.omega_rad_s / 6.283185307179586:.3f} Hz")
    f = 4.195 Hz
    """
    n = model.modes
    if isinstance(mode, bool) or not isinstance(mode, int) or not 1 <= mode <= n:
        raise FcrmInputError(f"mode: must be an integer in [1, {n}] (got {as_written(mode)})")
    m1 = 0.5 * (model.mass + model.mass.T)
    kt = 0.5 * (model.stiffness + model.stiffness.T)
    w2, vecs = eigh(kt, m1)
    om = math.sqrt(w2[mode - 1])
    v = vecs[:, mode - 1]
    tip = float(v @ model.rom.tip_shape)
    amp = 1.0  # the coefficients scale exactly with A^2; any A gives the same kappa
    tau = 2 * math.pi * np.arange(_NT) / _NT
    c, s = np.cos(tau), np.sin(tau)
    u0 = amp * np.outer(c, v)
    u0d = -om * amp * np.outer(s, v)
    u0dd = -om**2 * u0
    f2 = -_n2(model, u0, u0d, u0dd)  # (T, N) right-hand side at O(A^2)
    f0 = f2.mean(axis=0)
    fc2 = 2 * (np.cos(2 * tau) @ f2) / _NT
    c0 = np.linalg.solve(kt, f0)
    dyn = kt - 4 * w2[mode - 1] * m1
    if np.min(np.abs(np.linalg.eigvalsh(dyn))) < 1e-6 * w2[mode - 1]:
        raise FcrmInputError(f"mode: {mode} is in 2:1 internal resonance; no backbone")
    c2 = np.linalg.solve(dyn, fc2)
    r1 = c0[None] + np.outer(np.cos(2 * tau), c2)
    r1d = -2 * om * np.outer(np.sin(2 * tau), c2)
    r1dd = -4 * om**2 * np.outer(np.cos(2 * tau), c2)
    bil = (_n2(model, u0 + r1, u0d + r1d, u0dd + r1dd) - _n2(model, u0, u0d, u0dd)
           - _n2(model, r1, r1d, r1dd))
    cub = _n3(model, u0, u0d, u0dd)

    def cos1(f):
        return 2 * (c @ f) / _NT

    om2 = float(v @ cos1(bil + cub)) / (2 * om * amp)
    om2_cubic = float(v @ cos1(cub)) / (2 * om * amp)
    scale = model.rom.length**2 / (amp * tip) ** 2
    return Backbone(mode=mode, omega_rad_s=om, backbone_coefficient=om2 / om * scale,
                    cubic_only=om2_cubic / om * scale,
                    mean_shift_per_amplitude2=float(c0 @ model.rom.tip_shape) / (amp * tip) ** 2)
