"""Galerkin coefficients of the nonlinear arm model (derivation in docs/model.md).

Inextensible arm, transverse deflection w(x, t) = sum phi_i(x) q_i(t) in the base frame,
axial foreshortening u = -1/2 int_0^x w'^2, curvature to cubic order. With
a_ij(x) = int_0^x phi_i' phi_j' and b_ij = phi_i'(L) phi_j'(L):

    M0_ij = int rho A phi_i phi_j + m_t phi_i(L) phi_j(L) + J_t phi_i'(L) phi_j'(L)
    K_ij  = int EI phi_i'' phi_j''
    G_ij  = int (rho A (L - x) + m_t) phi_i' phi_j'        (axial inertia load N(x))
    f_i   = int rho A phi_i + m_t phi_i(L)
    E_mikl = int rho A a_mi a_kl + m_t a_mi(L) a_kl(L) + J_t b_mi b_kl
    K3    = 2 sym(D),  D_ijkl = int EI phi_i'' phi_j'' phi_k' phi_l'

`formulation="ju2017"` instead uses the paper's printed Eqs. (15)/(17) (see docs/errata.md).
"""

from __future__ import annotations

from itertools import permutations

import numpy as np

from fcrm.config import Config
from fcrm.modal import ModalResult, modal_analysis
from fcrm.quadrature import composite_gauss, running_integral
from fcrm.rom_types import ReducedOrderModel
from fcrm.statics import (
    effective_backbone,
    expand_about_equilibrium,
    static_state,
    with_equilibrium,
)

__all__ = ["ReducedOrderModel", "build_rom", "dimensionless_form", "mode_summary",
           "quadrature_convergence"]


def _symmetrize(d: np.ndarray) -> np.ndarray:
    return sum(np.transpose(d, p) for p in permutations(range(4))) / 24.0


def _panels(n: int) -> int:
    return max(8, 3 * n)


def galerkin_tensors(x: np.ndarray, w: np.ndarray, p0: np.ndarray, p1: np.ndarray,
                     p2: np.ndarray, t0: np.ndarray, t1: np.ndarray, *, length: float,
                     mass_per_length: float, bending_stiffness: float, tip_mass: float,
                     tip_rotary_inertia: float, panels: int, order: int = 16,
                     formulation: str = "consistent") -> dict[str, np.ndarray]:
    """Coefficient tensors for any shape functions sampled at composite Gauss nodes x
    (weights w): p0, p1, p2 = phi, phi', phi'' (N, Q); t0, t1 = phi(L), phi'(L) (N,)."""
    L, rho_a, ei = length, mass_per_length, bending_stiffness
    mt, jt = tip_mass, tip_rotary_inertia
    mass = rho_a * (p0 * w) @ p0.T + mt * np.outer(t0, t0) + jt * np.outer(t1, t1)
    stiff = ei * (p2 * w) @ p2.T
    prod1 = p1[:, None, :] * p1[None, :, :]  # phi_i' phi_j' (N, N, Q)
    a = running_integral(prod1, L, panels, order)  # a_ij(x_q)
    beta = prod1 @ w  # a_ij(L)
    b = np.outer(t1, t1)
    tip_factor = 0.5 if formulation == "ju2017" else 1.0
    par = rho_a * (prod1 * ((L - x) * w)).sum(-1) + tip_factor * mt * beta
    force = rho_a * p0 @ w + tip_factor * mt * t0
    inertia = rho_a * np.einsum("miq,klq,q->mikl", a, a, w)
    if formulation == "ju2017":
        # Eq. (17): E^mt = m_bar int phi_i' phi_j' phi_h' phi_k' d eta (integral of a product)
        inertia = inertia + mt * L * np.einsum("mq,iq,kq,lq,q->mikl", p1, p1, p1, p1, w)
        # Eq. (15): EI (v_jk beta_ih + v_ik beta_jh) q_i q_j q_h, v_ij = int phi_i'' phi_j''
        v = (p2 * w) @ p2.T
        cubic = ei * (np.einsum("jk,ih->kijh", v, beta) + np.einsum("ik,jh->kijh", v, beta))
    else:
        inertia = inertia + mt * np.einsum("mi,kl->mikl", beta, beta) \
            + jt * np.einsum("mi,kl->mikl", b, b)
        d = ei * np.einsum("iq,jq,kq,lq,q->ijkl", p2, p2, p1, p1, w)
        cubic = 2.0 * _symmetrize(d)
    return dict(mass=mass, stiffness=stiff, parametric=par, forcing=force, inertia=inertia,
                cubic=cubic, tip_shape=t0, tip_slope=t1)


def _coefficients(modal: ModalResult, config: Config, panels: int, order: int,
                  formulation: str) -> dict[str, np.ndarray]:
    L = modal.length
    x, w = composite_gauss(L, panels, order)
    p0, p1, p2 = (modal.shapes(x, d) for d in range(3))
    xl = np.array([L])
    t0, t1 = modal.shapes(xl)[:, 0], modal.shapes(xl, 1)[:, 0]
    return galerkin_tensors(x, w, p0, p1, p2, t0, t1, length=L,
                            mass_per_length=modal.mass_per_length,
                            bending_stiffness=modal.bending_stiffness, tip_mass=modal.tip_mass,
                            tip_rotary_inertia=modal.tip_rotary_inertia, panels=panels,
                            order=order, formulation=formulation)


def quadrature_convergence(config: Config, modes: int | None = None) -> float:
    """Measure the quadrature error of the Galerkin coefficients.

    Parameters
    ----------
    config : Config
        The arm and ``model.formulation``.
    modes : int, optional
        Number of Galerkin modes N (default ``config.model.modes``).

    Returns
    -------
    float
        Largest relative change [-] of any coefficient tensor when the number of 16-point
        Gauss panels is doubled.

    Examples
    --------
    >>> from fcrm import load_config
    >>> from fcrm.rom import quadrature_convergence
    >>> bool(quadrature_convergence(load_config(), modes=2) < 1e-12)
    True
    """
    n = config.model.modes if modes is None else modes
    modal = modal_analysis(config, n)
    form = config.model.formulation
    c1 = _coefficients(modal, config, _panels(n), 16, form)
    c2 = _coefficients(modal, config, 2 * _panels(n), 16, form)
    return max(float(np.abs(c1[k] - c2[k]).max() / (np.abs(c2[k]).max() + 1e-300)) for k in c1)


def build_rom(config: Config, modes: int | None = None, normalization: str = "mass"
              ) -> ReducedOrderModel:
    """N-mode reduced-order model of the configured arm, physical units (SI).

    Modal damping C = 2 zeta_p omega_p M0_pp.

    Parameters
    ----------
    config : Config
        The arm, its damping and ``model.formulation`` ("consistent" or "ju2017").
    modes : int, optional
        Number of Galerkin modes N (default ``config.model.modes``).
    normalization : {"mass", "paper"}
        Unit modal mass, or the paper's Eq. 26 shapes (cos coefficient 1); every physical
        output is independent of this choice.

    Returns
    -------
    ReducedOrderModel
        Mass, damping, stiffness, parametric matrices (N, N), forcing and tip shape (N,),
        cubic and inertia tensors (N, N, N, N); time in s, modal coordinates in m kg^0.5.

    Examples
    --------
    >>> import fcrm
    >>> rom = fcrm.build_rom(fcrm.load_config(overrides={"payload.mass": 0.05}), modes=3)
    >>> print(f"f1 = {rom.natural_frequencies_hz[0]:.3f} Hz")
    f1 = 4.190 Hz
    """
    n = config.model.modes if modes is None else int(modes)
    modal = modal_analysis(config, n)
    form = config.model.formulation
    c = _coefficients(modal, config, _panels(n), 16, form)
    if normalization == "paper":
        s = modal.paper_scale
        c = _rescale(c, s)
    elif normalization != "mass":
        raise ValueError(f"normalization: must be 'mass' or 'paper' (got {normalization!r})")
    T = config.beam.time_scale
    omega_hat = modal.omega_rad_s * T
    zeta = np.array(config.damping.ratios(list(omega_hat)))
    if form == "ju2017" and config.damping.dimensionless is not None:
        # the paper's damping term is eps * 2 xi y'; its physical size depends on eps
        zeta = zeta * config.model.epsilon
    damp = np.diag(2 * zeta * modal.omega_rad_s * np.diag(c["mass"]))
    rom = ReducedOrderModel(
        mass=c["mass"], damping=damp, stiffness=c["stiffness"], parametric=c["parametric"],
        forcing=c["forcing"], cubic=c["cubic"], inertia=c["inertia"], tip_shape=c["tip_shape"],
        tip_slope=c["tip_slope"], length=config.beam.length,
        natural_frequencies=modal.omega_rad_s, damping_ratios=zeta, time_scale=T,
        formulation=form, label=f"m_t = {config.payload.mass:g} kg",
        meta={"payload_mass_kg": config.payload.mass, "beta_l": modal.beta_l.tolist(),
              "normalization": normalization, "epsilon": config.model.epsilon},
    )
    if config.gravity.active:
        # under gravity the model carries its static load and equilibrium (fcrm.statics):
        # simulate, steady_state and the Floquet analyses then run about the equilibrium
        rom = with_equilibrium(rom, config)
    return rom


def _rescale(c: dict[str, np.ndarray], s: np.ndarray) -> dict[str, np.ndarray]:
    """Coefficients for modes phi_i * s_i."""
    out = dict(c)
    for k in ("mass", "stiffness", "parametric"):
        out[k] = c[k] * np.outer(s, s)
    for k in ("forcing", "tip_shape", "tip_slope"):
        out[k] = c[k] * s
    s4 = np.einsum("i,j,k,l->ijkl", s, s, s, s)
    out["inertia"] = c["inertia"] * s4
    out["cubic"] = c["cubic"] * s4
    return out


def dimensionless_form(rom: ReducedOrderModel, config: Config) -> ReducedOrderModel:
    """Rewrite the model in tau = t/T, eta = x/L, mass unit rho A L: q = L sqrt(rho A L) y.

    Base accelerations enter as Rx'' T^2 / L; the returned model has length 1, time_scale 1.

    Parameters
    ----------
    rom : ReducedOrderModel
        The model in SI units (from `build_rom`).
    config : Config
        The arm it was built from (gives L [m], rho A [kg/m] and T [s]).

    Returns
    -------
    ReducedOrderModel
        The dimensionless model; natural frequencies are omega T [-].

    Examples
    --------
    >>> from fcrm import load_config
    >>> from fcrm.rom import build_rom, dimensionless_form
    >>> cfg = load_config(overrides={"payload.mass": 0.05})
    >>> d = dimensionless_form(build_rom(cfg, modes=2), cfg)
    >>> print(f"omega_1 T = {d.natural_frequencies[0]:.4f}")
    omega_1 T = 2.0788
    """
    L, T = config.beam.length, config.beam.time_scale
    mL = config.beam.mass_per_length * L
    Q = L * np.sqrt(mL)
    return ReducedOrderModel(
        mass=rom.mass, damping=rom.damping * T, stiffness=rom.stiffness * T**2,
        parametric=rom.parametric * L, forcing=rom.forcing / np.sqrt(mL),
        cubic=rom.cubic * Q**2 * T**2, inertia=rom.inertia * Q**2,
        tip_shape=rom.tip_shape * Q / L, tip_slope=None if rom.tip_slope is None
        else rom.tip_slope * Q, length=1.0, natural_frequencies=rom.natural_frequencies * T,
        damping_ratios=rom.damping_ratios, time_scale=1.0, formulation=rom.formulation,
        label=rom.label + " (dimensionless)", meta=dict(rom.meta),
    )


def mode_summary(rom: ReducedOrderModel) -> list[dict]:
    """Summarise each mode, independently of the mode normalisation.

    A model built under gravity is summarised about its static equilibrium
    (fcrm.statics.backbone).

    Parameters
    ----------
    rom : ReducedOrderModel
        The model (from `build_rom`).

    Returns
    -------
    list of dict
        Per mode: ``index`` (1-based), ``omega_rad_s`` [rad/s], ``frequency_hz`` [Hz],
        ``damping_ratio`` [-], ``parametric_gain`` g_p [-] (q'' + 2 zeta w q' + w^2 q -
        (Rx''/L) g_p q = 0), ``backbone_coefficient`` kappa_p [-] (w_NL = w_p (1 + kappa_p
        (w_tip/L)^2)) and ``character`` ("hardening" or "softening").

    Examples
    --------
    >>> from fcrm import load_config
    >>> from fcrm.rom import build_rom, mode_summary
    >>> first = mode_summary(build_rom(load_config(overrides={"payload.mass": 0.05}), 2))[0]
    >>> print(f"{first['frequency_hz']:.3f} Hz, {first['character']}")
    4.190 Hz, hardening
    """
    out = []
    L = rom.length
    sag = None
    if static_state(rom) is not None:
        # built under gravity: about the static equilibrium, quadratic terms condensed
        (ax, ay), _ = static_state(rom)
        sag = expand_about_equilibrium(rom, ax, ay)
        freqs = sag.natural_frequencies
    for p in range(rom.modes):
        m = rom.mass[p, p] if sag is None else sag.mass[p, p]
        w = rom.natural_frequencies[p] if sag is None else freqs[p]
        gain = L * rom.parametric[p, p] / m
        alpha, e = rom.cubic[p, p, p, p] / m, rom.inertia[p, p, p, p] / m
        kappa = (3 * alpha / (8 * w**2) - e / 4) * L**2 / rom.tip_shape[p] ** 2
        if sag is not None:
            kappa = effective_backbone(sag, p + 1).backbone_coefficient
        out.append({"index": p + 1, "omega_rad_s": w, "frequency_hz": w / (2 * np.pi),
                    "damping_ratio": float(rom.damping_ratios[p]), "parametric_gain": gain,
                    "backbone_coefficient": kappa,
                    "character": "hardening" if kappa > 0 else "softening"})
    return out
