"""The linearised arm in three dimensions with an offset payload, as a ReducedOrderModel for
the Floquet analyses (docs/spatial.md, "The Floquet chart with an offset payload").

On the coupled modes (`fcrm.spatial.spatial_modes`), an axial base acceleration Rx'' does work
on the axial displacements: on the arm's u(x) = -1/2 int_0^x (v'^2 + w'^2) and on the
payload's centre of mass, whose axial position is, to second order,

    X_p = u(L) - (e_y v' + e_z w') + theta (e_z v' - e_y w')      (at x = L),

from its offset e = (0, e_y, e_z) turned by the tip section's rotation (R_z(psi) R_y(theta_y)
R_x(theta) with psi = v', theta_y = -w'). With V = Rx'' (int rho A u dx + m X_p):
- the linear part is the force H_k Rx'' = m (e_y v_k' + e_z w_k') Rx'' (`coupled_move`);
- the quadratic part is the parametric matrix of M q'' + C q' + (K - Rx'' G) q = ...:

    G_kl = int N (v_k' v_l' + w_k' w_l') dx
           - m [e_z (theta_k v_l' + theta_l v_k') - e_y (theta_k w_l' + theta_l w_k')](L),
    N(x) = rho A (L - x) + m.

The offset's term couples bending to twist parametrically, so combination tongues
(f_i + f_j) / n open between coupled modes that a centred payload keeps apart.
"""

from __future__ import annotations

import numpy as np

from fcrm.config import Config
from fcrm.rom_types import ReducedOrderModel
from fcrm.spatial import spatial_modes
from fcrm.whirl.coupled_move import default_coupled_modes, participation


def coupled_parametric(config: Config, modes) -> np.ndarray:
    """G (n, n) [kg^0 m^-1 ... per unit modal mass] of the coupled modes, see the module."""
    arm = modes.arm
    x, wq = modes.quadrature()
    d = modes.shapes(x, 1)
    m = config.payload.mass
    n_x = arm.mass_per_length * (arm.length - x) + m
    g = (d[0] * n_x * wq) @ d[0].T + (d[1] * n_x * wq) @ d[1].T
    q = modes.tip()  # (v, w, theta, v', w') at the tip
    p = config.payload
    th, vp, wp = q[:, 2], q[:, 3], q[:, 4]
    g -= m * (p.offset_z * (np.outer(th, vp) + np.outer(vp, th))
              - p.offset_y * (np.outer(th, wp) + np.outer(wp, th)))
    return g


def coupled_linear_rom(config: Config, modes: int | None = None,
                       lateral_angle_deg: float = 0.0) -> ReducedOrderModel:
    """The linear model on the coupled modes: M = I, K = diag(omega^2), modal damping, G of
    `coupled_parametric`, the lateral forcing along lateral_angle_deg; no cubic terms.

    Parameters
    ----------
    config : Config
        The arm with a section shape, its payload (offset, inertias), ``model.twist``.
    modes : int, optional
        Coupled modes (default 2 ``model.modes``, 3 with twist).
    lateral_angle_deg : float
        Direction [deg] of the lateral base acceleration from z towards y.

    Returns
    -------
    ReducedOrderModel
        For `fcrm.floquet` (charts with the combination tongues of the coupled modes);
        ``tip_shape`` gives w(L), ``meta["kinds"]`` the modes' kinds and
        ``meta["axial_forcing"]`` the offset's axial force vector H [kg^0.5].

    Examples
    --------
    >>> from fcrm import load_config
    >>> from fcrm.whirl.coupled_floquet import coupled_linear_rom
    >>> cfg = load_config(overrides={"beam.section": "rect_tube", "beam.width": 0.03,
    ...     "beam.height": 0.02, "beam.wall": 0.002, "beam.material": "aluminium_6061",
    ...     "beam.length": 0.5, "payload.mass": 0.3, "payload.offset_y": 0.025,
    ...     "model.planes": 2, "model.twist": True, "model.modes": 2})
    >>> rom = coupled_linear_rom(cfg)
    >>> rom.modes, rom.meta["kinds"][:2]
    (6, ['bending_in', 'bending_out'])
    """
    n = modes or default_coupled_modes(config)
    sm = spatial_modes(config, n)
    w = sm.omega_rad_s
    zeta = np.array(config.damping.ratios(list(w * config.beam.time_scale)))
    g_lat, h_ax = participation(config, sm, np.radians(lateral_angle_deg))
    tip = sm.shapes(np.array([sm.arm.length]))[:, :, 0]
    k = len(w)
    return ReducedOrderModel(
        mass=np.eye(k), damping=np.diag(2 * zeta * w), stiffness=np.diag(w**2),
        parametric=coupled_parametric(config, sm), forcing=g_lat,
        cubic=np.zeros((k,) * 4), inertia=np.zeros((k,) * 4), tip_shape=tip[1],
        length=sm.arm.length, natural_frequencies=w, damping_ratios=zeta,
        time_scale=config.beam.time_scale, label="coupled modes (linear)",
        meta={"kinds": sm.kinds, "axial_forcing": h_ax.tolist(),
              "tip_v": tip[0].tolist(), "tip_theta": tip[2].tolist(), "planes": 2,
              "coupled": True})
