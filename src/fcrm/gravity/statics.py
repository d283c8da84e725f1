"""Static equilibrium of the configured arm under gravity, and its independent references.

`static_equilibrium` solves the cubic model (fcrm.statics.equilibrium) or the geometrically
exact one (fcrm.exact.equilibrium) at rest under gravity plus a constant base acceleration,
by Newton's method with load stepping to a residual below 1e-12 of the load scale.
Independent references: the linear FE (fcrm.fem, consistent load vector, geometric stiffness,
`fem_static_tip`) and the corotational FE (fcrm.exact.corotational, Newton on its internal
force, `corotational_static_tip`), used by the tests.

The low-level solvers and meta keys live in fcrm.statics (below fcrm.rom); the names below are
re-exported for the API documented with fcrm.gravity.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from fcrm.config import Config
from fcrm.errors import FcrmInputError
from fcrm.fem import _hermite, assemble
from fcrm.gravity._docs import doc
from fcrm.modal import modal_analysis
from fcrm.models import build_model
from fcrm.statics.equilibrium import (  # noqa: F401  (re-exported)
    EQUILIBRIUM_KEY,
    STATIC_KEY,
    axial_quartic,
    cubic_equilibrium,
    cubic_jacobian,
    gravity_rom,
    static_state,
    with_equilibrium,
)
from fcrm.statics.loads import check_buckling, static_acceleration


@doc.result
class Equilibrium:
    """Static equilibrium of the arm under gravity and a constant base acceleration.

    Parameters
    ----------
    q : numpy.ndarray
        Modal coordinates [m kg^1/2].
    tip_m : float
        Transverse tip deflection [m] (``tip_mm`` in [mm]).
    axial_m_s2 : float
        Constant axial base acceleration, gravity included [m/s^2].
    lateral_m_s2 : float
        Constant lateral base acceleration, gravity included [m/s^2].
    kinematics : str
        ``"cubic"`` or ``"exact"``.
    x_m : numpy.ndarray
        Centreline samples: axial position [m].
    w_m : numpy.ndarray
        Centreline samples: transverse deflection [m].
    iterations : int
        Newton iterations.
    residual : float
        Final relative residual [-].

    Examples
    --------
    %(level)s
    >>> from fcrm.gravity import static_equilibrium
    >>> print(f"{static_equilibrium(cfg).tip_mm:.3f} mm")
    -7.635 mm
    """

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
        """Transverse tip deflection [mm].

        Returns
        -------
        float
            1e3 * tip_m [mm].

        Examples
        --------
        The horizontal bare arm sags within 0.2 % of the linear cantilever under its
        weight, rho A g L^4 / (8 EI) = 7.645 mm (downwards: negative):

        >>> import fcrm
        >>> from fcrm.gravity import static_equilibrium
        >>> flat = fcrm.load_config(overrides={"gravity.orientation": "horizontal"})
        >>> print(f"{static_equilibrium(flat, modes=2).tip_mm:.2f} mm")
        -7.64 mm
        """
        return 1e3 * self.tip_m

    def to_dict(self) -> dict:
        """JSON-ready summary.

        Returns
        -------
        dict
            Kinematics, static tip [mm], base acceleration [m/s^2], q and Newton's record.

        Examples
        --------
        >>> import fcrm
        >>> from fcrm.gravity import static_equilibrium
        >>> side = fcrm.load_config(overrides={"gravity.orientation": "horizontal",
        ...                                    "payload.mass": 0.05})
        >>> d = static_equilibrium(side, modes=2).to_dict()
        >>> d["kinematics"], len(d["q"]), d["lateral_m_s2"]
        ('cubic', 2, 9.80665)
        """
        return {"kinematics": self.kinematics, "static_tip_mm": self.tip_mm,
                "axial_m_s2": self.axial_m_s2, "lateral_m_s2": self.lateral_m_s2,
                "q": self.q.tolist(), "newton_iterations": self.iterations,
                "relative_residual": self.residual}

    def to_xarray(self) -> Any:
        """Centreline w(x) as an xarray.Dataset over x_m [m] (units as attrs).

        Returns
        -------
        xarray.Dataset
            Variable ``w`` [m] over ``x_m`` [m]; tip [m] and loads [m/s^2] in attrs.

        Examples
        --------
        The centreline is clamped at x = 0 and ends at the tip deflection:

        >>> import fcrm
        >>> from fcrm.gravity import static_equilibrium
        >>> level = fcrm.load_config(overrides={"gravity.orientation": "horizontal"})
        >>> ds = static_equilibrium(level, modes=1).to_xarray()
        >>> abs(float(ds.w[0])) < 1e-15, float(ds.w[-1]) == ds.attrs["static_tip_m"]
        (True, True)
        """
        import xarray as xr

        return xr.Dataset({"w": (("x_m",), self.w_m, {"units": "m"})},
                          coords={"x_m": ("x_m", self.x_m, {"units": "m"})},
                          attrs={"static_tip_m": self.tip_m, "kinematics": self.kinematics,
                                 "axial_m_s2": self.axial_m_s2,
                                 "lateral_m_s2": self.lateral_m_s2})

    def plot(self, ax: Any = None) -> Any:
        """Plot the sagged centreline [mm].

        %(plot_ax)s

        Examples
        --------
        The sagged centreline of the horizontal bare arm, both axes in [mm]:

        >>> import fcrm
        >>> from fcrm.gravity import static_equilibrium
        >>> arm = fcrm.load_config(overrides={"gravity.orientation": "horizontal"})
        >>> static_equilibrium(arm, modes=1).plot().get_ylabel()
        'w [mm]'
        """
        import matplotlib.pyplot as plt

        ax = ax or plt.figure().add_subplot()
        ax.plot(1e3 * self.x_m, 1e3 * self.w_m, label=self.kinematics)
        ax.set_xlabel("x [mm]")
        ax.set_ylabel("w [mm]")
        return ax


@doc
def static_equilibrium(config: Config, modes: int | None = None, kinematics: str | None = None,
                       base_axial_m_s2: float = 0.0, base_lateral_m_s2: float = 0.0
                       ) -> Equilibrium:
    """Solve the static equilibrium of the configured arm under gravity.

    The load is gravity plus the constant base acceleration (base_axial_m_s2,
    base_lateral_m_s2) [m/s^2], for the cubic model or the geometrically exact one.

    %(arm)s
    modes : int, optional
        Modes of the model (default ``config.model.modes``).
    kinematics : str, optional
        ``"cubic"`` or ``"exact"`` (default ``config.model.kinematics``).
    %(base_acc)s

    Returns
    -------
    Equilibrium
        Modal coordinates, tip deflection [m] and centreline [m].

    Raises
    ------
    ConfigError
        One line naming gravity, if the arm buckles under the axial load.

    Examples
    --------
    %(level)s
    >>> from fcrm.gravity import static_equilibrium
    >>> eq = static_equilibrium(cfg, base_lateral_m_s2=9.80665)  # base accelerating by 1 g
    >>> print(f"{eq.tip_mm:.3f} mm")
    -15.257 mm
    """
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
        from fcrm.exact.equilibrium import exact_equilibrium  # compiled kernels: on use

        q, it, res = exact_equilibrium(model, ax, ay)
        xs, w = model.centreline(q)
        tip = float(model.tip(q)[0])
    if not math.isfinite(tip):
        raise FcrmInputError("gravity: static equilibrium not found (non-finite)")
    return Equilibrium(q=q, tip_m=tip, axial_m_s2=ax, lateral_m_s2=ay, kinematics=kin,
                       x_m=np.asarray(xs), w_m=np.asarray(w), iterations=it, residual=res)


@doc
def fem_static_tip(config: Config, elements: int = 40, base_axial_m_s2: float = 0.0,
                   base_lateral_m_s2: float = 0.0) -> float:
    """Linear FE tip deflection [m] under the static load (a small-sag reference).

    Solves (K - Rx''_s Kg) u = F with the consistent load of the body force -mu Ry''_s.

    %(arm)s
    elements : int
        Hermite beam elements.
    %(base_acc)s

    Returns
    -------
    float
        Transverse tip deflection [m].

    Examples
    --------
    %(level)s
    >>> from fcrm.gravity import fem_static_tip, static_equilibrium
    >>> fe, galerkin = fem_static_tip(cfg), static_equilibrium(cfg).tip_m  # two methods
    >>> print(f"FE {1e3 * fe:.3f} mm, Galerkin {1e3 * galerkin:.3f} mm")
    FE -7.644 mm, Galerkin -7.635 mm
    """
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
