"""The nonlinear arm bending in both planes: a 2N-mode ReducedOrderModel (docs/spatial.md).

Inextensible arm with a section of second moments I_in (bending w along z) and I_out (v
along y), the twist condensed (quasi-static, `_curvature`), a tip payload of mass m_t and
rotary inertia J_t about both transverse tip axes, no offset, no spin inertia. The two planes
have the same mass and inertia ratios, so the same mode shapes phi_k; q = [q_w (N); q_v (N)].
To cubic order in the equations:

    u' = -1/2 (v'^2 + w'^2),   |t_dot(L)|^2 = v_dot'^2 + w_dot'^2 + (v' v_dot' + w' w_dot')^2,

and with p(A) the plane of coordinate A:

    M0, G = blockdiag(planar, planar),  K = blockdiag(K, (I_out / I_in) K),  C modal per plane,
    f = [f; 0] (lateral Rz'' along w),  E_MIKL = d_{p(M)p(I)} d_{p(K)p(L)} E^planar_{mikl},
    K3 = 2 sym(D)  with 1/2 D qqqq the quartic bending energy (`_curvature.quartic_tensor`;
    for I_out = I_in: D_ABCD = d_{p(A)p(B)} d_{p(C)p(D)} int EI phi_A' phi_B'' phi_C' phi_D''),

so the model has the planar model's algebraic form and every analysis runs on it.
"""

from __future__ import annotations

import numpy as np

from fcrm.config import Config
from fcrm.errors import FcrmInputError
from fcrm.rom import build_rom
from fcrm.rom_types import ReducedOrderModel
from fcrm.whirl._curvature import quartic_tensor, symmetrize

__all__ = ["build_spatial_rom", "check_isotropic", "check_out_of_plane", "plane_split",
           "out_of_plane_forcing"]

ISOTROPY_RTOL = 1e-9  # EI_y = EI_z and I_yy = I_zz to this relative tolerance
TWIST_SEPARATION = 3.0  # condensed twist: omega_twist / omega_bending at least (error ~ 1/9)


def check_isotropic(config: Config) -> None:
    """Refuse an arm the nonlinear model in both planes does not describe (one line).

    Anisotropic sections (EI_out != EI_in) are taken, with the twist condensed; the name is
    kept from when only isotropic ones were (`check_spatial_nonlinear` is the same check).

    Parameters
    ----------
    config : Config
        The arm: a section shape (its two second moments), a payload without offset, with
        inertia_yy = inertia_zz [kg m^2] and no spin inertia inertia_xx, no gravity; for an
        anisotropic section a shear modulus (out-of-plane motion also needs its first twist
        frequency `TWIST_SEPARATION` times the highest bending one: `check_out_of_plane`).

    Raises
    ------
    FcrmInputError
        Naming the key and the reason.

    Examples
    --------
    >>> from fcrm import load_config
    >>> from fcrm.whirl import check_isotropic
    >>> from fcrm.errors import FcrmInputError
    >>> try:
    ...     check_isotropic(load_config(overrides={"payload.offset_y": 0.01}))
    ... except FcrmInputError as exc:
    ...     print(str(exc)[:44])
    payload.offset_y: the nonlinear model in bot
    """
    props = config.beam.properties()
    if props is None:
        raise FcrmInputError("beam.section: the nonlinear model in both planes needs a section "
                             "shape (beam.section and its dimensions), not beam.area and "
                             "beam.second_moment")
    p = config.payload
    if p.offset_y != 0.0 or p.offset_z != 0.0:
        key = "offset_y" if p.offset_y != 0.0 else "offset_z"
        raise FcrmInputError(f"payload.{key}: the nonlinear model in both planes takes a "
                             "payload centred on the arm's axis (an offset couples bending "
                             "to twist, not modelled nonlinearly)")
    if p.inertia_xx != 0.0:
        raise FcrmInputError("payload.inertia_xx: the nonlinear model in both planes takes no "
                             "spin inertia (the tip's spin is quadratic in the bending and "
                             "gyroscopic, not of the model's form); set it to 0")
    j_out = p.inertia_zz
    if abs(j_out - p.rotary_inertia) > ISOTROPY_RTOL * max(p.rotary_inertia, 1e-300):
        raise FcrmInputError(
            f"payload.inertia_zz: {j_out:g} kg m^2 must equal payload.rotary_inertia "
            f"(= inertia_yy) {p.rotary_inertia:g} kg m^2 for the nonlinear model in both "
            "planes (an isotropic payload)")
    if config.gravity.active:
        raise FcrmInputError("gravity: the nonlinear model in both planes runs without "
                             "gravity so far (its sag breaks the symmetry of the two planes)")


check_spatial_nonlinear = check_isotropic


def _twist_stiffness(config: Config, highest_bending_rad_s: float) -> tuple[float, float]:
    """GJ [N m^2] for the condensed twist of an anisotropic section (inf when isotropic) and
    the ratio of the first twist frequency to the highest bending one of the model."""
    b, props = config.beam, config.beam.properties()
    i_in, i_out = props["second_moment"], props["second_moment_out_of_plane"]
    if abs(i_out - i_in) <= ISOTROPY_RTOL * i_in:
        return np.inf, np.inf
    if b.shear_modulus is None:
        raise FcrmInputError("beam.shear_modulus: an anisotropic section in the nonlinear "
                             "model in both planes needs the twist stiffness (give "
                             "beam.shear_modulus [Pa] or a material)")
    gj = b.shear_modulus * props["torsion_constant"]
    omega_t = np.pi / (2 * b.length) * np.sqrt(gj / (b.density * (i_in + i_out)))
    return float(gj), float(omega_t / highest_bending_rad_s)


def check_out_of_plane(rom: ReducedOrderModel) -> None:
    """Refuse out-of-plane motion where the condensed twist is not far above the bending.

    The model's first twist frequency must be far above its bending frequencies (a strip is
    not: its lateral-torsional coupling needs the twist as a coordinate). Its in-plane motion
    (v = 0) does not involve the twist and is exact in any case.

    Parameters
    ----------
    rom : ReducedOrderModel
        A model in both planes (`build_spatial_rom`): 2N coordinates, the in-plane then the
        out-of-plane modes.

    Raises
    ------
    FcrmInputError
        ``beam.section: ...`` with the two frequencies.

    Examples
    --------
    >>> from fcrm import load_config
    >>> from fcrm.whirl import build_spatial_rom, check_out_of_plane
    >>> check_out_of_plane(build_spatial_rom(load_config(overrides={
    ...     "beam.section": "round_bar", "beam.diameter": 0.01}), 1))  # isotropic: no twist
    """
    sep = rom.meta.get("twist_separation", np.inf)
    if sep < TWIST_SEPARATION:
        hi = float(np.max(rom.natural_frequencies)) / (2 * np.pi)
        raise FcrmInputError(
            f"beam.section: the first twist frequency {sep * hi:.4g} Hz is below "
            f"{TWIST_SEPARATION:g} x the highest bending frequency of the model {hi:.4g} Hz; "
            "out of the plane the nonlinear model in both planes condenses the twist and "
            "needs it far above (fewer model.modes or a stiffer section in torsion)")


def spatial_tensors(planar: dict[str, np.ndarray], d1: np.ndarray) -> dict[str, np.ndarray]:
    """The 2N-coordinate tensors from the planar ones and the curvature integrals.

    planar: the planar model's mass, damping, stiffness, parametric, forcing, inertia (N...);
    d1: (N, N, N, N) int EI phi_a' phi_b'' phi_c' phi_d'' [SI]."""
    n = len(planar["forcing"])
    plane = np.repeat([0, 1], n)
    k = np.tile(np.arange(n), 2)
    same = (plane[:, None] == plane[None, :]).astype(float)
    out = {}
    for name in ("mass", "damping", "stiffness", "parametric"):
        out[name] = np.kron(np.eye(2), planar[name])
    out["forcing"] = np.concatenate([planar["forcing"], np.zeros(n)])
    ix = np.ix_(k, k, k, k)
    pair = same[:, :, None, None] * same[None, None, :, :]
    out["inertia"] = pair * planar["inertia"][ix]
    out["cubic"] = 2.0 * symmetrize(pair * d1[ix])
    return out


def build_spatial_rom(config: Config, modes: int | None = None) -> ReducedOrderModel:
    """The nonlinear 2N-mode model of an isotropic arm bending in both planes (SI).

    Coordinates q = [q_w (N modes along z, the planar plane); q_v (N modes along y)] [m kg^0.5];
    Rx'' [m/s^2] acts on both planes through G, the ROM's lateral Ry'' [m/s^2] is the
    in-plane one (along z, as in the planar model); `out_of_plane_forcing` gives the vector
    of the lateral acceleration along y.

    Parameters
    ----------
    config : Config
        An isotropic arm (`check_isotropic`), its damping and ``model.modes``.
    modes : int, optional
        Modes per plane N (default ``config.model.modes``).

    Returns
    -------
    ReducedOrderModel
        2N coordinates; ``meta["planes"] = 2``; tip_shape gives w(L) only.

    Examples
    --------
    >>> import numpy as np
    >>> from fcrm import build_rom, load_config
    >>> from fcrm.whirl import build_spatial_rom
    >>> cfg = load_config(overrides={"beam.section": "rect_tube", "beam.width": 0.02,
    ...                              "beam.height": 0.02, "beam.wall": 0.0015})
    >>> rom3 = build_spatial_rom(cfg, modes=2)
    >>> rom3.modes
    4
    >>> bool(np.allclose(rom3.cubic[:2, :2, :2, :2], build_rom(cfg, 2).cubic, rtol=1e-12))
    True
    """
    check_isotropic(config)
    if str(config.model.formulation) != "consistent":
        raise FcrmInputError("model.formulation: the nonlinear model in both planes is "
                             "derived for 'consistent' only")
    from fcrm.modal import modal_analysis

    rom = build_rom(config, modes)
    n = rom.modes
    props = config.beam.properties()
    ratio = props["second_moment_out_of_plane"] / props["second_moment"]
    # same mass and inertia ratios: the out-of-plane modes have the in-plane shapes
    omega_v = rom.natural_frequencies * np.sqrt(ratio)
    zeta_v = np.array(config.damping.ratios(list(omega_v * rom.time_scale)))
    gj, separation = _twist_stiffness(config, float(max(omega_v.max(),
                                                        rom.natural_frequencies.max())))
    modal = modal_analysis(config, n)
    ei = modal.bending_stiffness
    quartic = quartic_tensor(modal.length, modal.shapes, n, ei, ei * ratio, gj)
    z = np.zeros((n, n))

    def blockdiag(a, b):
        return np.block([[a, z], [z, b]])

    planar = {k: getattr(rom, k) for k in ("mass", "parametric", "forcing", "inertia")}
    t = spatial_tensors(dict(planar, damping=rom.damping, stiffness=rom.stiffness),
                        np.zeros((n,) * 4))
    damping = blockdiag(rom.damping, np.diag(2 * zeta_v * omega_v * np.diag(rom.mass)))
    meta = dict(rom.meta, planes=2, modes_per_plane=n, out_of_plane_stiffness_ratio=ratio,
                twist_stiffness_n_m2=None if not np.isfinite(gj) else gj,
                twist_separation=separation,
                out_of_plane_tip_shape=np.concatenate([np.zeros(n), rom.tip_shape]).tolist(),
                out_of_plane_forcing=np.concatenate([np.zeros(n), rom.forcing]).tolist())
    return ReducedOrderModel(
        mass=t["mass"], damping=damping, stiffness=blockdiag(rom.stiffness,
                                                             ratio * rom.stiffness),
        parametric=t["parametric"], forcing=t["forcing"], cubic=2.0 * symmetrize(quartic),
        inertia=t["inertia"], tip_shape=np.concatenate([rom.tip_shape, np.zeros(n)]),
        length=rom.length, tip_slope=np.concatenate([rom.tip_slope, np.zeros(n)]),
        natural_frequencies=np.concatenate([rom.natural_frequencies, omega_v]),
        damping_ratios=np.concatenate([rom.damping_ratios, zeta_v]), time_scale=rom.time_scale,
        formulation=rom.formulation, label=rom.label + " (both planes)", meta=meta)


def plane_split(rom: ReducedOrderModel, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Tip deflections (w(L), v(L)) [m] of 2N-coordinate states q (..., 2N).

    Parameters
    ----------
    rom : ReducedOrderModel
        A model in both planes (`build_spatial_rom`): 2N coordinates, the in-plane then the
        out-of-plane modes.
    q : numpy.ndarray
        (..., 2N) modal coordinates [m kg^0.5].

    Returns
    -------
    tuple of numpy.ndarray
        The in-plane w(L) and out-of-plane v(L) tip deflections [m], shape (...).

    Examples
    --------
    >>> import numpy as np
    >>> from fcrm import load_config
    >>> from fcrm.whirl import build_spatial_rom, plane_split
    >>> cfg = load_config(overrides={"beam.section": "round_bar", "beam.diameter": 0.01})
    >>> rom3 = build_spatial_rom(cfg, modes=1)
    >>> w, v = plane_split(rom3, np.array([0.0, 0.01]))
    >>> float(w), bool(v > 0)
    (0.0, True)
    """
    q = np.asarray(q, dtype=float)
    return q @ rom.tip_shape, q @ np.asarray(rom.meta["out_of_plane_tip_shape"])


def out_of_plane_forcing(rom: ReducedOrderModel) -> np.ndarray:
    """The (2N,) forcing vector [kg^0.5] of a lateral base acceleration along y [m/s^2].

    Parameters
    ----------
    rom : ReducedOrderModel
        A model in both planes (`build_spatial_rom`): 2N coordinates, the in-plane then the
        out-of-plane modes.

    Returns
    -------
    numpy.ndarray
        (2N,) [kg^0.5]: the modal force per unit base acceleration along y (zero on the
        in-plane coordinates).

    Examples
    --------
    >>> from fcrm import load_config
    >>> from fcrm.whirl import build_spatial_rom, out_of_plane_forcing
    >>> cfg = load_config(overrides={"beam.section": "round_bar", "beam.diameter": 0.01})
    >>> out_of_plane_forcing(build_spatial_rom(cfg, modes=1)).shape
    (2,)
    """
    return np.asarray(rom.meta["out_of_plane_forcing"], dtype=float)
