"""Hand-built models shared by the simulate tests (not a test module itself)."""

from __future__ import annotations

import numpy as np

from fcrm.rom_types import ReducedOrderModel


def mathieu_duffing(omega: float, zeta: float, G: float, K3: float, E: float,
                    tip: float = 1.5, length: float = 0.4, f: float = 0.0) -> ReducedOrderModel:
    """Single mode, unit mass: (1 + E q^2) q'' + 2 zeta w q' + w^2 q - Rx'' G q + Ry'' f
    + K3 q^3 + E q q'^2 = 0."""
    t4 = np.zeros((1, 1, 1, 1))
    return ReducedOrderModel(
        mass=[[1.0]], damping=[[2 * zeta * omega]], stiffness=[[omega**2]], parametric=[[G]],
        forcing=[f], cubic=t4 + K3, inertia=t4 + E, tip_shape=[tip], length=length)


def two_mode(damped: bool = False) -> ReducedOrderModel:
    """Two coupled modes with nonzero cubic (fully symmetric) and inertia tensors (symmetric
    in (m,i), (k,l) and under pair swap), positive-definite mass for the amplitudes used."""
    rng = np.random.default_rng(7)
    n = 2
    A = rng.normal(size=(n, n, n, n))
    # fully symmetric K3: average over all permutations of the 4 indices
    from itertools import permutations

    K3 = sum(np.transpose(A, p) for p in permutations(range(4))) / 24.0
    K3 = 2e4 * K3 + 3e4 * np.einsum("ij,kl->ijkl", np.eye(n), np.eye(n))  # keep V convex
    B = rng.normal(size=(n, n, n, n))
    E = B + B.transpose(1, 0, 2, 3)
    E = E + E.transpose(0, 1, 3, 2)
    E = E + E.transpose(2, 3, 0, 1)
    E = 5.0 * E / 8.0 + 20.0 * np.einsum("ij,kl->ijkl", np.eye(n), np.eye(n))
    w = np.array([2 * np.pi * 4.0, 2 * np.pi * 11.0])
    K = np.diag(w**2) + np.array([[0.0, 30.0], [30.0, 0.0]])
    C = np.diag(2 * 0.02 * w) if damped else np.zeros((n, n))
    return ReducedOrderModel(
        mass=np.array([[1.0, 0.05], [0.05, 1.0]]), damping=C, stiffness=K,
        parametric=np.array([[2.0, 0.3], [0.3, 5.0]]), forcing=np.array([1.2, -0.7]),
        cubic=K3, inertia=E, tip_shape=np.array([1.4, -1.1]), length=0.4)
