"""Floquet multipliers of a planar periodic orbit in the variational equation of both planes.

About x0(t) = [q0(t); 0] the linearised equations are
    M(x0) dx'' + D(t) dx' + S(t) dx = 0,
    D_mk = C_mk + sum_il (E_mikl + E_milk) x0_i x0'_l,
    S_mj = K_mj - Rx'' G_mj + 3 K3_mjkl x0_k x0_l + E_mjkl x0'_k x0'_l
           + (E_mjkl + E_mkjl) x0_k x0''_l;
the planar symmetry w -> w, v -> -v splits them into the in-plane block (the planar orbit's
own stability) and the out-of-plane block (its stability against whirling).
"""

from __future__ import annotations

import numpy as np

from fcrm.rom_types import ReducedOrderModel


def _accel(rom: ReducedOrderModel, x: np.ndarray, xd: np.ndarray, ax: float, ay: float
           ) -> tuple[np.ndarray, np.ndarray]:
    m = rom.mass + np.einsum("mikl,i,k->ml", rom.inertia, x, x)
    r = -(rom.damping @ xd + rom.stiffness @ x - ax * (rom.parametric @ x) + ay * rom.forcing
          + np.einsum("mjkl,j,k,l->m", rom.cubic, x, x, x)
          + np.einsum("mikl,i,k,l->m", rom.inertia, x, xd, xd))
    return np.linalg.solve(m, r), m


def _rhs(rom: ReducedOrderModel, y: np.ndarray, phi: np.ndarray, ax: float, ay: float
         ) -> tuple[np.ndarray, np.ndarray]:
    n = rom.modes
    x, xd = y[:n], y[n:]
    xdd, m = _accel(rom, x, xd, ax, ay)
    e, k3 = rom.inertia, rom.cubic
    d = (rom.damping + np.einsum("mikl,i,l->mk", e, x, xd)
         + np.einsum("milk,i,l->mk", e, x, xd))
    s = (rom.stiffness - ax * rom.parametric + 3.0 * np.einsum("mjkl,k,l->mj", k3, x, x)
         + np.einsum("mjkl,k,l->mj", e, xd, xd) + np.einsum("mjkl,k,l->mj", e, x, xdd)
         + np.einsum("mkjl,k,l->mj", e, x, xdd))
    dphi = np.empty_like(phi)
    dphi[:n] = phi[n:]
    dphi[n:] = -np.linalg.solve(m, s @ phi[:n] + d @ phi[n:])
    return np.concatenate([xd, xdd]), dphi


def monodromy(rom: ReducedOrderModel, y0: np.ndarray, period_s: float, frequency_hz: float,
              axial_m_s2: float, lateral_m_s2: float, steps: int
              ) -> tuple[np.ndarray, np.ndarray]:
    """Integrate the orbit from y0 at t = 0 over period_s with the fundamental matrix (RK4).

    Excitation Rx'' = axial cos(2 pi f t), Ry'' = lateral cos(2 pi f t) [m/s^2].
    Returns the end state (2n,) and the monodromy matrix (2n, 2n)."""
    n2 = 2 * rom.modes
    y, phi = np.array(y0, dtype=float), np.eye(n2)
    h = period_s / steps
    om = 2 * np.pi * frequency_hz

    def f(t, y, phi):
        c = np.cos(om * t)
        return _rhs(rom, y, phi, axial_m_s2 * c, lateral_m_s2 * c)

    t = 0.0
    for _ in range(steps):
        k1 = f(t, y, phi)
        k2 = f(t + h / 2, y + h / 2 * k1[0], phi + h / 2 * k1[1])
        k3 = f(t + h / 2, y + h / 2 * k2[0], phi + h / 2 * k2[1])
        k4 = f(t + h, y + h * k3[0], phi + h * k3[1])
        y = y + h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        phi = phi + h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        t += h
    return y, phi


def blocks(n: int) -> tuple[np.ndarray, np.ndarray]:
    """State indices of the in-plane and out-of-plane blocks of [x; x'] (x = [q_w; q_v])."""
    i_in = np.concatenate([np.arange(n), 2 * n + np.arange(n)])
    return i_in, i_in + n


def deflate(p: np.ndarray, e0: np.ndarray) -> tuple[np.ndarray, float]:
    """Multipliers of p on the quotient by its eigenvector e0 (the rotated orbit, multiplier 1
    by the symmetry about the arm's axis) and the Rayleigh quotient of e0."""
    nrm = float(np.linalg.norm(e0))
    q, _ = np.linalg.qr(np.column_stack([e0 / nrm, np.eye(len(e0))]))
    if q[:, 0] @ e0 < 0:
        q = -q
    b = q.T @ p @ q
    return np.linalg.eigvals(b[1:, 1:]), float(b[0, 0])
