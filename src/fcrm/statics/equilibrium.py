"""Static equilibrium of the cubic ROM under a constant base acceleration (gravity).

R(q) = K q - Rx''_s G q + Ry''_s f + K3[q,q,q] = 0, solved by Newton's method with load
stepping (the load is raised in equal steps from zero, each step's solution predicting the
next) to a residual below 1e-12 of the load scale. `with_equilibrium` attaches the static load
and equilibrium to a ROM's meta (STATIC_KEY, EQUILIBRIUM_KEY), `static_state` reads them back:
this is how fcrm.rom, fcrm.simulate, fcrm.floquet and fcrm.perturbation see gravity. The exact
model's equilibrium uses the same solver (fcrm.exact.equilibrium).

This module sits below fcrm.rom: it imports only config, modal, quadrature, errors and
fcrm.statics.loads (fem).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

import numpy as np

from fcrm.config import Config, ConfigError
from fcrm.errors import FcrmInputError
from fcrm.modal import modal_analysis
from fcrm.quadrature import composite_gauss
from fcrm.statics._docs import doc
from fcrm.statics.loads import check_buckling, static_acceleration

_TOL = 1e-12


def axial_quartic(config: Config, modes: int) -> np.ndarray:
    """Compute the quartic foreshortening tensor H of an axial load.

    H_ijkl = int_0^L (rho A (L - x) + m_t) phi_i' phi_j' phi_k' phi_l' dx (N, N, N, N)
    [kg^-1 m^-2] (unit-modal-mass modes).

    The inextensible arm's axial position is x(s) = int_0^s sqrt(1 - w'^2) = s - 1/2 int w'^2
    - 1/8 int w'^4 - ...; the base potential Rx'' int mu x then holds -1/2 Rx'' q^T G q (the
    ROM's parametric term) and -1/8 Rx'' H[q,q,q,q]. The ROM drops the second because the
    ripple is small; a constant axial load (gravity, ~10 m/s^2) keeps it: its cubic force
    -1/2 Rx''_s H[q,q,q] is of the order rho A g L^3 / EI (0.15 for the paper's arm) of the
    curvature term K3.

    Parameters
    ----------
    config : Config
        The arm: rho A [kg/m], L [m], m_t [kg].
    modes : int
        Number of modes N.

    Returns
    -------
    numpy.ndarray
        (N, N, N, N) tensor H [kg^-1 m^-2].

    Examples
    --------
    >>> from fcrm import load_config
    >>> from fcrm.statics.equilibrium import axial_quartic
    >>> axial_quartic(load_config(), 2).shape
    (2, 2, 2, 2)
    """
    modal = modal_analysis(config, modes)
    b = config.beam
    x, w = composite_gauss(b.length, max(8, 3 * modes), 16)
    p1 = modal.shapes(x, 1)
    n_x = b.mass_per_length * (b.length - x) + config.payload.mass
    return np.einsum("iq,jq,kq,lq,q->ijkl", p1, p1, p1, p1, n_x * w)


def gravity_rom(rom: Any, config: Config, axial_m_s2: float) -> Any:
    """Add the constant axial load's quartic foreshortening term to the cubic tensor.

    K3 - 1/2 Rx''_s H (see axial_quartic); unchanged for Rx''_s = 0 or if already added.
    Mass-normalised ROMs only (fcrm.rom.build_rom's default).

    Parameters
    ----------
    rom : ReducedOrderModel
        The cubic ROM.
    config : Config
        The arm it was built from.
    axial_m_s2 : float
        Constant axial base acceleration Rx''_s [m/s^2].

    Returns
    -------
    ReducedOrderModel
        The ROM with the modified cubic tensor.

    Examples
    --------
    >>> from fcrm import build_rom, load_config
    >>> from fcrm.statics.equilibrium import gravity_rom
    >>> cfg = load_config()
    >>> rom = build_rom(cfg, modes=1)
    >>> gravity_rom(rom, cfg, 0.0) is rom
    True
    """
    if axial_m_s2 == 0.0 or "gravity_axial_m_s2" in rom.meta:
        return rom
    if rom.meta.get("normalization", "mass") != "mass":
        raise FcrmInputError("normalization: gravity needs the mass-normalised ROM")
    h = axial_quartic(config, rom.modes)
    return dataclasses.replace(rom, cubic=rom.cubic - 0.5 * axial_m_s2 * h,
                               meta=dict(rom.meta) | {"gravity_axial_m_s2": axial_m_s2})


STATIC_KEY = "static_acceleration_m_s2"  # meta keys of a ROM built under gravity
EQUILIBRIUM_KEY = "static_q"


@doc
def with_equilibrium(rom: Any, config: Config, base_axial_m_s2: float = 0.0,
                     base_lateral_m_s2: float = 0.0) -> Any:
    """Return the cubic ROM under the configured gravity, with its static equilibrium.

    Gravity plus a constant base acceleration [m/s^2]: the axial load's quartic term in K3
    (gravity_rom) and, in meta, the constant base acceleration (STATIC_KEY) and the static
    equilibrium q0 (EQUILIBRIUM_KEY) that fcrm.simulate and fcrm.floquet use. Raises
    ConfigError if the arm buckles.

    Parameters
    ----------
    rom : ReducedOrderModel
        The cubic ROM.
    %(loads)s

    Returns
    -------
    ReducedOrderModel
        A copy of `rom` whose meta holds STATIC_KEY and EQUILIBRIUM_KEY (q0 [m kg^1/2]).

    Examples
    --------
    >>> from fcrm import build_rom, load_config
    >>> rom = build_rom(load_config(overrides={"payload.mass": 0.05}), modes=2)
    >>> from fcrm.statics.equilibrium import static_state, with_equilibrium
    >>> cfg = load_config(overrides={"payload.mass": 0.05})
    >>> static_state(with_equilibrium(rom, cfg, base_lateral_m_s2=-9.80665))[0]
    (0.0, -9.80665)
    """
    check_buckling(config, base_axial_m_s2)
    ax, ay = static_acceleration(config, base_axial_m_s2, base_lateral_m_s2)
    rom = gravity_rom(rom, config, ax)
    q0 = cubic_equilibrium(rom, ax, ay)[0]
    return dataclasses.replace(rom, meta=dict(rom.meta) | {
        STATIC_KEY: (ax, ay), EQUILIBRIUM_KEY: q0.tolist(),
        "static_tip_m": float(rom.tip_shape @ q0)})


def static_state(model: Any) -> tuple[tuple[float, float], np.ndarray] | None:
    """Return the static load and equilibrium of a model built under gravity.

    Parameters
    ----------
    model : ReducedOrderModel
        A model, e.g. from `fcrm.rom.build_rom`.

    Returns
    -------
    tuple or None
        ((Rx''_s, Ry''_s) [m/s^2], q0 [m kg^1/2]), or None without gravity.

    Examples
    --------
    >>> from fcrm import build_rom, load_config
    >>> rom = build_rom(load_config(overrides={"payload.mass": 0.05}), modes=2)
    >>> from fcrm.statics.equilibrium import static_state
    >>> static_state(rom) is None
    True
    """
    meta = getattr(model, "meta", None) or {}
    if STATIC_KEY not in meta:
        return None
    ax, ay = meta[STATIC_KEY]
    return (float(ax), float(ay)), np.asarray(meta[EQUILIBRIUM_KEY], float)


@doc
def cubic_jacobian(cubic: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Compute d/dq of K3[q,q,q]; K3 need not be symmetric (formulation "ju2017").

    Parameters
    ----------
    cubic : numpy.ndarray
        (N, N, N, N) cubic tensor K3.
    q : numpy.ndarray
        (N,) modal coordinates [m kg^1/2].

    Returns
    -------
    numpy.ndarray
        (N, N) Jacobian [1/s^2].

    Examples
    --------
    %(rom2)s
    >>> from fcrm.statics.equilibrium import cubic_jacobian
    >>> cubic_jacobian(rom.cubic, np.zeros(2)).tolist()
    [[0.0, 0.0], [0.0, 0.0]]
    """
    return (np.einsum("mnkl,k,l->mn", cubic, q, q) + np.einsum("mjnl,j,l->mn", cubic, q, q)
            + np.einsum("mjkn,j,k->mn", cubic, q, q))


def load_stepped_newton(residual: Callable[[np.ndarray, float], np.ndarray],
                        jacobian: Callable[[np.ndarray, float], np.ndarray], n: int,
                        scale: float, steps: int, name: str
                        ) -> tuple[np.ndarray, int, float]:
    """Solve residual(q, s) = 0 at s = 1 by load-stepped Newton (s: load fraction).

    The load is raised in `steps` equal steps from zero, each solution predicting the next,
    to ``|residual| <= 1e-12 scale``. Returns (q, Newton iterations, relative residual); raises
    FcrmInputError naming `name` if a step does not converge or the residual is not finite.

    Parameters
    ----------
    residual : callable
        The residual, residual(q, s) -> (n,) array.
    jacobian : callable
        Its Jacobian, jacobian(q, s) -> (n, n) array.
    n : int
        Number of unknowns.
    scale : float
        Residual scale of the convergence test.
    steps : int
        Number of load steps.
    name : str
        Parameter named in the error message.

    Returns
    -------
    tuple
        (q, Newton iterations, relative residual).

    Examples
    --------
    >>> import numpy as np
    >>> from fcrm.statics.equilibrium import load_stepped_newton
    >>> q, _, _ = load_stepped_newton(lambda q, s: q**3 + q - 2 * s,
    ...                               lambda q, s: np.diag(3 * q**2 + 1), 1, 2.0, 4, "x")
    >>> print(f"{q[0]:.6f}")  # the root of q^3 + q = 2
    1.000000
    """
    q = np.zeros(n)
    total = 0
    for s in np.linspace(0.0, 1.0, steps + 1)[1:]:
        for _ in range(50):
            r = residual(q, s)
            if not np.all(np.isfinite(r)):
                raise FcrmInputError(f"{name}: static equilibrium not found (non-finite)")
            if np.linalg.norm(r) <= _TOL * scale:
                break
            q = q - np.linalg.solve(jacobian(q, s), r)
            total += 1
        else:
            raise FcrmInputError(f"{name}: static equilibrium not found (Newton did not "
                                 f"converge at load fraction {s:.2f})")
    return q, total, float(np.linalg.norm(residual(q, 1.0)) / scale)


def cubic_equilibrium(rom: Any, axial_m_s2: float, lateral_m_s2: float, steps: int = 8
                      ) -> tuple[np.ndarray, int, float]:
    """Solve for the modal coordinates q0 of the cubic ROM at rest under a constant load.

    Parameters
    ----------
    rom : ReducedOrderModel
        The cubic ROM.
    axial_m_s2 : float
        Constant axial base acceleration [m/s^2].
    lateral_m_s2 : float
        Constant lateral base acceleration [m/s^2].
    steps : int, default 8
        Number of load steps of the Newton continuation.

    Returns
    -------
    tuple
        (q0 [m kg^1/2], Newton iterations, relative residual).

    Examples
    --------
    >>> from fcrm import build_rom, load_config
    >>> rom = build_rom(load_config(overrides={"payload.mass": 0.05}), modes=2)
    >>> from fcrm.statics.equilibrium import cubic_equilibrium
    >>> q0, _, _ = cubic_equilibrium(rom, 0.0, -9.80665)
    >>> linear = 9.80665 * (0.27405 * 0.4**4 / 9.0 + 0.05 * 0.4**3 / 3.375)  # qL^4/8EI + PL^3/3EI
    >>> bool(abs(rom.tip_deflection(q0) / linear - 1) < 0.01)
    True
    """
    K, G, f, K3 = rom.stiffness, rom.parametric, rom.forcing, rom.cubic
    scale = max(float(np.abs(lateral_m_s2 * f).max()), 1e-300) if lateral_m_s2 else 1.0

    def res(q, s):
        return K @ q - s * axial_m_s2 * (G @ q) + s * lateral_m_s2 * f \
            + np.einsum("mjkl,j,k,l->m", K3, q, q, q)

    def jac(q, s):
        return K - s * axial_m_s2 * G + cubic_jacobian(K3, q)

    if np.linalg.eigvalsh(0.5 * ((K - axial_m_s2 * G) + (K - axial_m_s2 * G).T))[0] <= 0:
        raise ConfigError("gravity: the arm buckles under its own weight and payload "
                          "(the model's straight state is unstable)")
    return load_stepped_newton(res, jac, rom.modes, scale, steps, "gravity")


@doc
def galerkin_linearisation(rom: Any, q0: np.ndarray, axial_m_s2: float
                           ) -> tuple[np.ndarray, np.ndarray]:
    """Linearise the cubic ROM about its equilibrium: mass and tangent stiffness.

    (M(q0), K - Rx''_s G + dK3(q0)) about the equilibrium q0 [m kg^1/2] under the constant
    axial base acceleration axial_m_s2 [m/s^2].

    Parameters
    ----------
    rom : ReducedOrderModel
        The cubic ROM.
    q0 : numpy.ndarray
        (N,) equilibrium [m kg^1/2].
    axial_m_s2 : float
        Constant axial base acceleration [m/s^2].

    Returns
    -------
    mass : numpy.ndarray
        (N, N) M(q0).
    stiffness : numpy.ndarray
        (N, N) tangent stiffness [1/s^2].

    Examples
    --------
    %(rom2)s
    >>> from fcrm.statics.equilibrium import galerkin_linearisation
    >>> m, k = galerkin_linearisation(rom, np.zeros(2), 0.0)
    >>> bool(np.allclose(k, rom.stiffness))
    True
    """
    kt = rom.stiffness - axial_m_s2 * rom.parametric + cubic_jacobian(rom.cubic, q0)
    return rom.mass_matrix(q0), kt
