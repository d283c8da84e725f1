"""Static equilibrium of the arm under gravity plus a constant base acceleration.

Cubic model (fcrm.rom): R(q) = K q - Rx''_s G q + Ry''_s f + K3[q,q,q] = 0.
Exact model (fcrm.exact): F(q, 0, Rx''_s, Ry''_s) = 0 (the generalised force at rest).
Both are solved by Newton's method with load stepping (the load is raised in equal steps from
zero, each step's solution predicting the next), to a residual below 1e-12 of the load scale.
Independent references: the linear FE (fcrm.fem, consistent load vector, geometric stiffness)
and the corotational FE (fcrm.exact.corotational, Newton on its internal force), used by the
tests and by `fem_static_tip`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from fcrm.config import Config, ConfigError
from fcrm.errors import FcrmInputError
from fcrm.gravity.loads import check_buckling, static_acceleration

_TOL = 1e-12


def axial_quartic(config: Config, modes: int) -> np.ndarray:
    """H_ijkl = int_0^L (rho A (L - x) + m_t) phi_i' phi_j' phi_k' phi_l' dx (N, N, N, N)
    [kg^-1 m^-2] (unit-modal-mass modes): the quartic foreshortening of an axial load.

    The inextensible arm's axial position is x(s) = int_0^s sqrt(1 - w'^2) = s - 1/2 int w'^2
    - 1/8 int w'^4 - ...; the base potential Rx'' int mu x then holds -1/2 Rx'' q^T G q (the
    ROM's parametric term) and -1/8 Rx'' H[q,q,q,q]. The ROM drops the second because the
    ripple is small; a constant axial load (gravity, ~10 m/s^2) keeps it: its cubic force
    -1/2 Rx''_s H[q,q,q] is of the order rho A g L^3 / EI (0.15 for the paper's arm) of the
    curvature term K3.
    """
    from fcrm.modal import modal_analysis
    from fcrm.quadrature import composite_gauss

    modal = modal_analysis(config, modes)
    b = config.beam
    x, w = composite_gauss(b.length, max(8, 3 * modes), 16)
    p1 = modal.shapes(x, 1)
    n_x = b.mass_per_length * (b.length - x) + config.payload.mass
    return np.einsum("iq,jq,kq,lq,q->ijkl", p1, p1, p1, p1, n_x * w)


def gravity_rom(rom: Any, config: Config, axial_m_s2: float) -> Any:
    """The cubic ROM with the constant axial load's quartic foreshortening term in its cubic
    tensor: K3 - 1/2 Rx''_s H (see axial_quartic); unchanged for Rx''_s = 0 or if already
    added. Mass-normalised ROMs only (fcrm.rom.build_rom's default)."""
    import dataclasses

    if axial_m_s2 == 0.0 or "gravity_axial_m_s2" in rom.meta:
        return rom
    if rom.meta.get("normalization", "mass") != "mass":
        raise FcrmInputError("normalization: gravity needs the mass-normalised ROM")
    h = axial_quartic(config, rom.modes)
    return dataclasses.replace(rom, cubic=rom.cubic - 0.5 * axial_m_s2 * h,
                               meta=dict(rom.meta) | {"gravity_axial_m_s2": axial_m_s2})


STATIC_KEY = "static_acceleration_m_s2"  # meta keys of a ROM built under gravity
EQUILIBRIUM_KEY = "static_q"


def with_equilibrium(rom: Any, config: Config, base_axial_m_s2: float = 0.0,
                     base_lateral_m_s2: float = 0.0) -> Any:
    """The cubic ROM under the configured gravity (plus a constant base acceleration
    [m/s^2]): the axial load's quartic term in K3 (gravity_rom) and, in meta, the constant
    base acceleration (STATIC_KEY) and the static equilibrium q0 (EQUILIBRIUM_KEY) that
    fcrm.simulate and fcrm.floquet use. Raises ConfigError if the arm buckles."""
    import dataclasses

    check_buckling(config, base_axial_m_s2)
    ax, ay = static_acceleration(config, base_axial_m_s2, base_lateral_m_s2)
    rom = gravity_rom(rom, config, ax)
    q0 = cubic_equilibrium(rom, ax, ay)[0]
    return dataclasses.replace(rom, meta=dict(rom.meta) | {
        STATIC_KEY: (ax, ay), EQUILIBRIUM_KEY: q0.tolist(),
        "static_tip_m": float(rom.tip_shape @ q0)})


def static_state(model: Any) -> tuple[tuple[float, float], np.ndarray] | None:
    """((Rx''_s, Ry''_s) [m/s^2], q0) of a model built under gravity, else None."""
    meta = getattr(model, "meta", None) or {}
    if STATIC_KEY not in meta:
        return None
    ax, ay = meta[STATIC_KEY]
    return (float(ax), float(ay)), np.asarray(meta[EQUILIBRIUM_KEY], float)


def cubic_jacobian(cubic: np.ndarray, q: np.ndarray) -> np.ndarray:
    """d/dq of K3[q,q,q] (N, N); K3 need not be symmetric (formulation "ju2017")."""
    return (np.einsum("mnkl,k,l->mn", cubic, q, q) + np.einsum("mjnl,j,l->mn", cubic, q, q)
            + np.einsum("mjkn,j,k->mn", cubic, q, q))


def _newton(residual, jacobian, n: int, scale: float, steps: int, name: str
            ) -> tuple[np.ndarray, int, float]:
    """Load-stepped Newton for residual(q, s) = 0 at s = 1 (s: load fraction)."""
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
    """Modal coordinates q0 [m kg^1/2] of the cubic ROM at rest under the constant base
    acceleration (axial_m_s2, lateral_m_s2) [m/s^2]; also Newton iterations and the relative
    residual."""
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
    return _newton(res, jac, rom.modes, scale, steps, "gravity")


def exact_equilibrium(model: Any, axial_m_s2: float, lateral_m_s2: float, steps: int = 8
                      ) -> tuple[np.ndarray, int, float]:
    """Modal coordinates of the geometrically exact model at rest under the constant base
    acceleration [m/s^2] (Jacobian by central differences of the compiled force)."""
    n = model.modes
    zero = np.zeros(n)
    scale = max(abs(lateral_m_s2) * float(np.abs(model.tip_shape).max())
                * model.rho_a * model.length, 1e-300) if lateral_m_s2 else 1.0
    qs = 1e-7 * model.length / float(np.abs(model.tip_shape).max())

    def res(q, s):
        return -model.mass_and_force(q, zero, s * axial_m_s2, s * lateral_m_s2)[1]

    def jac(q, s):
        J = np.empty((n, n))
        for j in range(n):
            e = np.zeros(n)
            e[j] = qs
            J[:, j] = (res(q + e, s) - res(q - e, s)) / (2 * qs)
        return J

    return _newton(res, jac, n, scale, steps, "gravity")


@dataclass(frozen=True, eq=False)
class Equilibrium:
    """Static equilibrium of the arm. q: modal coordinates [m kg^1/2]; tip_m: transverse tip
    deflection [m]; axial_m_s2, lateral_m_s2: the constant base acceleration (gravity
    included) [m/s^2]; kinematics "cubic" | "exact"; x_m, w_m: centreline samples (axial
    position and transverse deflection [m]); iterations, residual: Newton's record."""

    q: np.ndarray
    tip_m: float
    axial_m_s2: float
    lateral_m_s2: float
    kinematics: str
    x_m: np.ndarray
    w_m: np.ndarray
    iterations: int
    residual: float

    @property
    def tip_mm(self) -> float:
        """Transverse tip deflection [mm]."""
        return 1e3 * self.tip_m

    def to_dict(self) -> dict:
        """JSON-ready summary."""
        return {"kinematics": self.kinematics, "static_tip_mm": self.tip_mm,
                "axial_m_s2": self.axial_m_s2, "lateral_m_s2": self.lateral_m_s2,
                "q": self.q.tolist(), "newton_iterations": self.iterations,
                "relative_residual": self.residual}

    def to_xarray(self) -> Any:
        """Centreline w(x) as an xarray.Dataset (units as attrs)."""
        import xarray as xr

        return xr.Dataset({"w": (("x",), self.w_m, {"units": "m"})},
                          coords={"x": ("x", self.x_m, {"units": "m"})},
                          attrs={"static_tip_m": self.tip_m, "kinematics": self.kinematics,
                                 "axial_m_s2": self.axial_m_s2,
                                 "lateral_m_s2": self.lateral_m_s2})

    def plot(self, ax: Any = None) -> Any:
        """The sagged centreline [mm]; returns the Axes."""
        import matplotlib.pyplot as plt

        ax = ax or plt.figure().add_subplot()
        ax.plot(1e3 * self.x_m, 1e3 * self.w_m, label=self.kinematics)
        ax.set_xlabel("x [mm]")
        ax.set_ylabel("w [mm]")
        return ax


def static_equilibrium(config: Config, modes: int | None = None, kinematics: str | None = None,
                       base_axial_m_s2: float = 0.0, base_lateral_m_s2: float = 0.0
                       ) -> Equilibrium:
    """Static equilibrium of the configured arm under its gravity plus the constant base
    acceleration (base_axial_m_s2, base_lateral_m_s2) [m/s^2], for the cubic model or the
    geometrically exact one (kinematics, default config.model.kinematics).

    Raises ConfigError (one line naming gravity) if the arm buckles under the axial load.
    """
    from fcrm.modal import modal_analysis
    from fcrm.models import build_model

    kin = config.model.kinematics if kinematics is None else kinematics
    if kin not in ("cubic", "exact"):
        raise FcrmInputError(f"kinematics: must be 'cubic' or 'exact' (got {kin!r})")
    ax, ay = static_acceleration(config, base_axial_m_s2, base_lateral_m_s2)
    check_buckling(config, base_axial_m_s2)
    cfg = config if kin == config.model.kinematics else \
        config.with_overrides({"model.kinematics": kin})
    model = build_model(cfg, modes)
    x = np.linspace(0.0, config.beam.length, 81)
    if kin == "cubic":
        model = gravity_rom(model, config, ax)
        q, it, res = cubic_equilibrium(model, ax, ay)
        w = modal_analysis(config, model.modes).shapes(x).T @ q
        xs = x
        tip = float(model.tip_shape @ q)
    else:
        q, it, res = exact_equilibrium(model, ax, ay)
        xs, w = model.centreline(q)
        tip = float(model.tip(q)[0])
    if not math.isfinite(tip):
        raise FcrmInputError("gravity: static equilibrium not found (non-finite)")
    return Equilibrium(q=q, tip_m=tip, axial_m_s2=ax, lateral_m_s2=ay, kinematics=kin,
                       x_m=np.asarray(xs), w_m=np.asarray(w), iterations=it, residual=res)


def fem_static_tip(config: Config, elements: int = 40, base_axial_m_s2: float = 0.0,
                   base_lateral_m_s2: float = 0.0) -> float:
    """Linear FE tip deflection [m] under the static load: (K - Rx''_s Kg) u = F with the
    consistent load of the body force -mu Ry''_s (an independent small-sag reference)."""
    from fcrm.fem import _hermite, assemble

    ax, ay = static_acceleration(config, base_axial_m_s2, base_lateral_m_s2)
    fe = assemble(config, elements)
    n = fe.elements
    h = config.beam.length / n
    xg, wg = np.polynomial.legendre.leggauss(4)
    xi = 0.5 * (xg + 1)
    fel = -ay * config.beam.mass_per_length * (0.5 * h * wg) @ _hermite(xi, h)  # (4,)
    load = np.zeros(2 * n + 2)
    for e in range(n):
        load[2 * e:2 * e + 4] += fel
    load = load[2:]
    load[-2] += -ay * config.payload.mass
    u = np.linalg.solve(fe.K - ax * fe.Kg, load)
    return float(u[-2])


def corotational_static_state(config: Config, elements: int, axial_m_s2: float,
                              lateral_m_s2: float, steps: int = 10) -> tuple[Any, np.ndarray]:
    """(CorotationalBeam, nodal DOFs u) of the corotational FE at rest under the constant
    base acceleration [m/s^2]: Newton with the consistent tangent and load stepping."""
    from fcrm.exact.corotational import assemble as co_assemble
    from fcrm.exact.corotational import band_ldl_solve, build_corotational

    beam = build_corotational(config, elements)
    n = beam.dofs
    par = beam.params()
    ext = np.zeros(n)
    ext[0::3] = -beam.node_mass * axial_m_s2
    ext[1::3] = -beam.node_mass * lateral_m_s2
    scale = float(np.abs(ext).max()) or 1.0
    u, zero, du = np.zeros(n), np.zeros(n), np.zeros(n)
    F, KB, CB = np.empty(n), np.empty((n, 6)), np.empty((n, 6))
    for s in np.linspace(0.0, 1.0, steps + 1)[1:]:
        for _ in range(60):
            co_assemble(u, zero, par, beam.elements, F, KB, CB)
            r = F - s * ext
            if np.linalg.norm(r) <= 1e-11 * scale:
                break
            # the tangent in its band storage, solved by the FE's own banded LDL^T
            if not band_ldl_solve(KB.copy(), r, du):
                raise FcrmInputError("gravity: corotational tangent is singular (buckled?)")
            u = u - du
            # the axial stiffness EA makes |r| round off at ~EA eps: stop on the update too
            if np.abs(du).max() <= 1e-12 * config.beam.length:
                break
        else:
            raise FcrmInputError("gravity: corotational static solution did not converge")
    return beam, u


def corotational_static_tip(config: Config, elements: int = 40, base_axial_m_s2: float = 0.0,
                            base_lateral_m_s2: float = 0.0) -> tuple[float, float]:
    """(transverse tip deflection [m], tip rotation [rad]) of the corotational FE
    (fcrm.exact.corotational, lumped body force) at rest under the static load: an
    independent large-sag reference."""
    ax, ay = static_acceleration(config, base_axial_m_s2, base_lateral_m_s2)
    _, u = corotational_static_state(config, elements, ax, ay)
    return float(u[-2]), float(u[-1])
