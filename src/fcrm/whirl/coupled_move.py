"""The linear response of the arm in three dimensions to a base move: bending in both planes
and twist, with an offset payload (docs/spatial.md, "A move with an offset payload").

On the coupled modes of `fcrm.spatial.spatial_modes` (mass-normalised with the payload's
rigid-body inertia, shapes v, w, theta and the tip coordinates q = (v, w, theta, v', w')):

    eta_k'' + 2 zeta_k omega_k eta_k' + omega_k^2 eta_k = -G_k R_lat''(t) + H_k Rx''(t),
    G_k = int rho A (sin(a) v_k + cos(a) w_k) dx + q_k^T M_p (sin a, cos a, 0, 0, 0),
    H_k = m (e_y v_k'(L) + e_z w_k'(L)),

a the lateral direction from z towards y. The second term: the payload's centre of mass lies
off the axis, so an axial acceleration pushes it with the lever e (its axial displacement
-(e_y v' + e_z w') makes Rx'' a force, not only a parametric load). Each mode is integrated
exactly between the breakpoints of the input (linear on each interval; an exact matrix
exponential of the mode augmented with the inputs and their slopes).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from fcrm.config import Config
from fcrm.errors import FcrmInputError
from fcrm.excitation import BaseMotion
from fcrm.shaping.verify import RESIDUAL_PERIODS, residual_window
from fcrm.spatial import spatial_modes

FIELDS = ("v", "w", "theta")  # tip deflection along y, along z [m] and twist [rad]


@dataclass(frozen=True, eq=False)
class CoupledMoveResponse:
    """Tip history of the linear coupled model under a base move (`coupled_move_response`).

    Parameters
    ----------
    t : numpy.ndarray
        (nt,) times [s].
    tip : numpy.ndarray
        (3, nt) tip v [m] (along y), w [m] (along z) and twist theta [rad].
    payload : numpy.ndarray
        (2, nt) the payload's centre of mass, y [m] (v - e_z theta) and z [m] (w + e_y theta).
    residual : dict
        After the move (`RESIDUAL_PERIODS` periods of the first mode): half peak-to-peak of
        v, w [mm], theta [mrad] and the payload's y, z [mm].
    frequencies_hz : numpy.ndarray
        The coupled modes' frequencies [Hz].
    kinds : list of str
        Their kinds ("bending_in", "bending_out", "twist", "coupled").
    """

    t: np.ndarray
    tip: np.ndarray
    payload: np.ndarray
    residual: dict
    frequencies_hz: np.ndarray
    kinds: list

    def to_dict(self) -> dict:
        """JSON-ready summary: residuals, frequencies, kinds, the largest tip values."""
        return {"residual": dict(self.residual),
                "max_tip": {"v_mm": 1e3 * float(np.abs(self.tip[0]).max()),
                            "w_mm": 1e3 * float(np.abs(self.tip[1]).max()),
                            "theta_mrad": 1e3 * float(np.abs(self.tip[2]).max())},
                "frequencies_hz": self.frequencies_hz.tolist(), "kinds": list(self.kinds)}

    def to_xarray(self) -> Any:
        """The histories as an xarray.Dataset (dims time, field)."""
        import xarray as xr

        return xr.Dataset(
            {"tip": (("field", "time"), self.tip, {"units": "m, m, rad"}),
             "payload": (("axis", "time"), self.payload, {"units": "m"})},
            coords={"time": ("time", self.t, {"units": "s"}), "field": list(FIELDS),
                    "axis": ["y", "z"]})

    def plot(self, ax: Any = None) -> Any:
        """Tip v, w [mm] and theta [mrad] against time; returns the Axes."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots()
        for row, label, style in ((self.tip[0] * 1e3, "v [mm]", "-"),
                                  (self.tip[1] * 1e3, "w [mm]", "--"),
                                  (self.tip[2] * 1e3, "theta [mrad]", ":")):
            ax.plot(self.t, row, style, label=label)
        ax.set_xlabel("time [s]")
        ax.set_ylabel("tip")
        ax.legend()
        return ax


def default_coupled_modes(config: Config) -> int:
    """Coupled modes taken by default: 2 per ``model.modes`` (both planes), 3 with twist."""
    return (3 if config.model.twist else 2) * config.model.modes


def participation(config: Config, modes, angle_rad: float) -> tuple[np.ndarray, np.ndarray]:
    """(G, H) of every coupled mode: the lateral (along angle_rad from z towards y) and the
    axial base acceleration's modal forces per unit acceleration [kg^0.5]."""
    arm = modes.arm
    x, wq = modes.quadrature()
    s = modes.shapes(x)
    sa, ca = math.sin(angle_rad), math.cos(angle_rad)
    q = modes.tip()
    g = arm.mass_per_length * ((sa * s[0] + ca * s[1]) @ wq)
    g += q @ arm.tip_mass_matrix @ np.array([sa, ca, 0.0, 0.0, 0.0])
    p = config.payload
    h = p.mass * (p.offset_y * q[:, 3] + p.offset_z * q[:, 4])
    return g, h


def coupled_move_response(config: Config, motion: BaseMotion, angle_deg: float = 0.0,
                          modes: int | None = None, samples_per_period: int = 40
                          ) -> CoupledMoveResponse:
    """The linear response of the arm in three dimensions to a move of its base.

    Parameters
    ----------
    config : Config
        The arm with a section shape, its payload (mass, offset_y, offset_z [m], inertias
        [kg m^2]), ``model.twist`` and damping.
    motion : BaseMotion
        A point-to-point move (lateral or axial) and any harmonics, e.g.
        ``fcrm.excitation.point_to_point(0.2, 0.5, 5.0, direction="lateral")``.
    angle_deg : float
        Direction [deg] of the lateral base acceleration from z towards y.
    modes : int, optional
        Coupled modes (default 2 ``model.modes``, 3 ``model.modes`` with twist).
    samples_per_period : int
        Output samples per period of the highest mode.

    Returns
    -------
    CoupledMoveResponse

    Examples
    --------
    >>> from fcrm import load_config
    >>> from fcrm.excitation import point_to_point
    >>> from fcrm.whirl.coupled_move import coupled_move_response
    >>> cfg = load_config(overrides={"beam.section": "rect_tube", "beam.width": 0.03,
    ...     "beam.height": 0.02, "beam.wall": 0.002, "beam.material": "aluminium_6061",
    ...     "beam.length": 0.5, "payload.mass": 0.3, "payload.offset_y": 0.025,
    ...     "model.planes": 2, "model.twist": True, "model.modes": 2})
    >>> r = coupled_move_response(cfg, point_to_point(0.1, 0.5, 5.0, direction="lateral"))
    >>> r.residual["theta_mrad"] > 0  # a lateral move along z twists the arm (offset in y)
    True
    """
    a = float(angle_deg)
    if not math.isfinite(a):
        raise FcrmInputError(f"angle_deg: must be finite (got {angle_deg})")
    if motion.move is None:
        raise FcrmInputError("motion: needs a point-to-point move (fcrm.excitation."
                             "point_to_point)")
    n = modes or default_coupled_modes(config)
    sm = spatial_modes(config, n)
    g, h = participation(config, sm, math.radians(a))
    w = sm.omega_rad_s
    zeta = np.array(config.damping.ratios(list(w * config.beam.time_scale)))
    win = residual_window(motion, float(sm.frequencies_hz[0]), RESIDUAL_PERIODS)
    dt = 1.0 / (samples_per_period * float(np.max(sm.frequencies_hz)))
    brk = motion.move.segments[:, 0]
    grid = np.unique(np.concatenate([np.arange(0.0, win[1], dt), brk[brk < win[1]],
                                     [win[1]]]))
    grid = grid[np.concatenate([[True], np.diff(grid) > 1e-12])]
    step = np.diff(grid)
    ev = [motion.evaluate(grid[:-1] + f * step) for f in (0.25, 0.75)]
    inputs = []
    for key in ("lateral_acceleration_m_s2", "axial_acceleration_m_s2"):
        ua, ub = ev[0][key], ev[1][key]
        inputs.append((1.5 * ua - 0.5 * ub, (ub - ua) / (0.5 * step)))
    eta = _integrate(w, zeta, g, h, step, inputs)
    fields = sm.shapes(np.array([sm.arm.length]))[:, :, 0]  # (3, n): v, w, theta at the tip
    tip = fields @ eta
    p = config.payload
    payload = np.vstack([tip[0] - p.offset_z * tip[2], tip[1] + p.offset_y * tip[2]])
    for row in (*tip, *payload):  # round-off of a field the move does not excite: 0
        row[np.abs(row) < 1e-12 * max(np.abs(tip).max(), 1e-300)] = 0.0
    sel = (grid >= win[0]) & (grid <= win[1] * (1 + 1e-12))
    res = {f"{k}_{u}": s * 0.5 * float(np.ptp(row[sel]))
           for k, u, s, row in (("v", "mm", 1e3, tip[0]), ("w", "mm", 1e3, tip[1]),
                                ("theta", "mrad", 1e3, tip[2]),
                                ("payload_y", "mm", 1e3, payload[0]),
                                ("payload_z", "mm", 1e3, payload[1]))}
    return CoupledMoveResponse(grid, tip, payload, res, sm.frequencies_hz, sm.kinds)


def _integrate(w, zeta, g, h, step, inputs) -> np.ndarray:
    """Modal coordinates (n, nt) under -g a_lat + h a_ax, exact for piecewise-linear inputs
    (all modes advanced together: one (n, 2, 6) propagator per distinct step)."""
    from scipy.linalg import expm

    n = len(w)
    (ul, sl), (ux, sx) = inputs
    m = np.zeros((n, 6, 6))
    m[:, 0, 1] = 1.0
    m[:, 1, 0], m[:, 1, 1] = -w**2, -2 * zeta * w
    m[:, 1, 2], m[:, 1, 4] = -g, h
    m[:, 2, 3] = m[:, 4, 5] = 1.0
    cache: dict[float, np.ndarray] = {}
    out = np.zeros((n, step.size + 1))
    aug = np.zeros((n, 6))
    for i, hi in enumerate(step):
        key = round(float(hi), 15)
        e = cache.get(key)
        if e is None:
            e = cache[key] = np.stack([expm(mk * hi)[:2] for mk in m])
        aug[:, 2:] = ul[i], sl[i], ux[i], sx[i]
        aug[:, :2] = np.einsum("kij,kj->ki", e, aug)
        out[:, i + 1] = aug[:, 0]
    return out
