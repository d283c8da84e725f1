"""Gravity as a constant base acceleration, the axial force it causes, and buckling.

Gravity g (components g_a along the arm, towards the tip, and g_l along +w) is a uniform body
force mu g on every mass element; a base acceleration R'' is the body force -mu R'' in the
base frame. Gravity is therefore exactly a constant base acceleration

    Rx''_s = a_x - g_a,     Ry''_s = a_y - g_l

(a_x, a_y: any constant acceleration of the base itself), and every model of fcrm takes it
through the same terms as the ripple: -Rx'' G q (axial prestress) and Ry'' f (sag). The axial
force of the straight arm (compression positive) is N(x) = Rx''_s (rho A (L - x) + m_t).

Buckling (standing arms, Rx''_s > 0): the smallest load factor lambda with
det(K - lambda Rx''_s Kg) = 0 (FE geometric stiffness, fcrm.fem); the critical payload m_c
solves det(K - Rx''_s (Kg_self + m_c Kg_tip)) = 0, Kg_self for N = rho A (L - x), Kg_tip for
N = 1 (both linear in the load, so each is one generalised eigenproblem).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from scipy.linalg import eigh

from fcrm.config import Config, ConfigError
from fcrm.errors import FcrmInputError
from fcrm.fem import assemble, geometric_stiffness
from fcrm.statics._docs import doc

BUCKLING_ELEMENTS = 40  # Hermite elements: buckling loads converged to ~1e-7 (tests)


@doc
def static_acceleration(config: Config, base_axial_m_s2: float = 0.0,
                        base_lateral_m_s2: float = 0.0) -> tuple[float, float]:
    """Compute the constant base acceleration (Rx''_s, Ry''_s) equivalent to the loads.

    The configured gravity plus a constant base acceleration (base_axial_m_s2,
    base_lateral_m_s2) [m/s^2].

    Parameters
    ----------
    %(loads)s

    Returns
    -------
    tuple of float
        (Rx''_s, Ry''_s) [m/s^2].

    Examples
    --------
    %(standing)s
    >>> from fcrm.statics.loads import static_acceleration
    >>> static_acceleration(cfg)
    (9.80665, 0.0)
    """
    for name, v in (("base_axial_m_s2", base_axial_m_s2),
                    ("base_lateral_m_s2", base_lateral_m_s2)):
        if not math.isfinite(float(v)):
            raise FcrmInputError(f"{name}: must be finite (got {v})")
    g = config.gravity
    return float(base_axial_m_s2) - g.axial_m_s2, float(base_lateral_m_s2) - g.lateral_m_s2


@doc
def axial_force(config: Config, axial_m_s2: float):
    """Return the axial force N(x) of the straight arm under a constant axial acceleration.

    N(x) = Rx''_s (rho A (L - x) + m_t) [N], compression positive, for Rx''_s = axial_m_s2.

    Parameters
    ----------
    config : Config
        The arm: rho A [kg/m], L [m], m_t [kg].
    axial_m_s2 : float
        Constant axial base acceleration Rx''_s [m/s^2].

    Returns
    -------
    callable
        N(x) [N] for x [m].

    Examples
    --------
    %(standing)s
    >>> from fcrm.statics.loads import axial_force
    >>> print(f"N(0) = {float(axial_force(cfg, -9.80665)(0.0)):.4f} N")
    N(0) = -1.5653 N
    """
    b = config.beam
    rho_a, length, m_t = b.mass_per_length, b.length, config.payload.mass
    return lambda x: axial_m_s2 * (rho_a * (length - np.asarray(x, dtype=float)) + m_t)


@doc
def fem_buckling_factor(config: Config, force: Any, elements: int = BUCKLING_ELEMENTS
                        ) -> float:
    """Compute the smallest positive lambda with det(K - lambda Kg[N]) = 0 (FE buckling).

    Parameters
    ----------
    config : Config
        The arm.
    force : callable
        N(x) [N] for x [m], compression positive.
    elements : int, default BUCKLING_ELEMENTS
        Number of Hermite elements.

    Returns
    -------
    float
        Load factor lambda [-]; inf if N never buckles the arm (tension).

    Examples
    --------
    %(standing)s
    >>> from fcrm.fem import unit_axial_force
    >>> from fcrm.statics.loads import fem_buckling_factor
    >>> print(f"{fem_buckling_factor(cfg, unit_axial_force(cfg), 20):.1f} m/s^2 to buckle")
    208.1 m/s^2 to buckle
    """
    fe = assemble(config, elements)
    kg = geometric_stiffness(config, elements, force)
    # K v = lambda Kg v  <=>  Kg v = mu K v with mu = 1/lambda; the largest mu > 0 is critical
    mu = eigh(kg, fe.K, eigvals_only=True)
    top = float(mu[-1])
    return math.inf if top <= 1e-14 * float(np.abs(mu).max() + 1e-300) else 1.0 / top


@doc.result
class Buckling:
    """Buckling of the arm under its constant axial load, as returned by `buckling`.

    Parameters
    ----------
    axial_m_s2 : float
        Rx''_s [m/s^2] (compression positive).
    load_factor : float
        The multiple of the present load that buckles the arm [-] (inf in tension).
    critical_payload_kg : float
        The tip mass [kg] at which the arm buckles under this acceleration (0 when its own
        weight alone buckles it; inf in tension).
    payload_kg : float
        The present payload [kg].

    Attributes
    ----------
    buckled : bool
        load_factor <= 1.
    margin : float
        load_factor - 1 [-].

    Examples
    --------
    >>> from fcrm import load_config
    >>> from fcrm.statics.loads import buckling
    >>> b = buckling(load_config(overrides={"gravity.orientation": "standing"}))
    >>> b.buckled
    False
    """

    axial_m_s2: float
    load_factor: float
    critical_payload_kg: float
    payload_kg: float

    @property
    def buckled(self) -> bool:
        """True when the present load reaches the buckling load.

        Examples
        --------
        %(buckling)s
        >>> b.buckled
        False
        """
        return self.load_factor <= 1.0

    @property
    def margin(self) -> float:
        """Fraction load_factor - 1 [-] by which the axial load may still grow.

        Examples
        --------
        %(buckling)s
        >>> print(f"{b.margin:.2f}")
        20.22
        """
        return self.load_factor - 1.0

    def to_dict(self) -> dict:
        """Return a JSON-ready summary (inf becomes null in the CLI).

        Returns
        -------
        dict
            Keys axial_m_s2, load_factor, margin, critical_payload_kg, payload_kg, buckled.

        Examples
        --------
        %(buckling)s
        >>> b.to_dict()["buckled"]
        False
        """
        return {"axial_m_s2": self.axial_m_s2, "load_factor": self.load_factor,
                "margin": self.margin, "critical_payload_kg": self.critical_payload_kg,
                "payload_kg": self.payload_kg, "buckled": self.buckled}

    def to_xarray(self) -> Any:
        """Return the summary as a 0-d xarray Dataset (units in attrs).

        Returns
        -------
        xarray.Dataset
            Variables load_factor [-], critical_payload [kg].

        Examples
        --------
        %(buckling)s
        >>> b.to_xarray()["critical_payload"].attrs["units"]
        'kg'
        """
        import xarray as xr

        return xr.Dataset({
            "load_factor": ((), self.load_factor, {"units": "1"}),
            "critical_payload": ((), self.critical_payload_kg, {"units": "kg"})},
            attrs={"axial_m_s2": self.axial_m_s2, "payload_kg": self.payload_kg})

    def plot(self, ax: Any = None) -> Any:
        """Plot a bar of the present payload [kg] against the critical one.

        %(plot_ax)s

        %(ex_buckling)s
        >>> ax = b.plot()
        """
        import matplotlib.pyplot as plt

        ax = ax or plt.figure().add_subplot()
        crit = self.critical_payload_kg if math.isfinite(self.critical_payload_kg) else 0.0
        ax.bar(["payload", "critical payload"], [self.payload_kg, crit])
        ax.set_ylabel("tip mass [kg]")
        return ax


@doc
def buckling(config: Config, base_axial_m_s2: float = 0.0,
             elements: int = BUCKLING_ELEMENTS) -> Buckling:
    """Compute the buckling load factor and critical payload of the arm under gravity.

    Gravity plus a constant axial base acceleration base_axial_m_s2 [m/s^2], FE with
    `elements` Hermite elements.

    %(axial_load)s
    elements : int, default BUCKLING_ELEMENTS
        Number of Hermite elements.

    Returns
    -------
    Buckling
        Load factor [-], critical payload [kg], ``buckled``.

    Examples
    --------
    %(standing)s
    >>> from fcrm.statics.loads import buckling
    >>> print(f"load factor {buckling(cfg).load_factor:.2f}")
    load factor 21.22
    """
    ax, _ = static_acceleration(config, base_axial_m_s2)
    m_t = config.payload.mass
    if ax <= 0.0:
        return Buckling(ax, math.inf, math.inf, m_t)
    factor = fem_buckling_factor(config, axial_force(config, ax), elements)
    b = config.beam
    fe = assemble(config, elements)
    self_weight = geometric_stiffness(
        config, elements, lambda x: ax * b.mass_per_length * (b.length - np.asarray(x)))
    tip = geometric_stiffness(config, elements, lambda x: ax * np.ones_like(np.asarray(x)))
    a = fe.K - self_weight
    if np.linalg.eigvalsh(a)[0] <= 0.0:
        crit = 0.0  # the arm's own weight alone exceeds its buckling load
    else:
        crit = 1.0 / float(eigh(tip, a, eigvals_only=True)[-1])
    return Buckling(ax, factor, crit, m_t)


@doc
def check_buckling(config: Config, base_axial_m_s2: float = 0.0) -> Buckling:
    """Run `buckling`, raising ConfigError (one line naming gravity) if the arm buckles.

    %(axial_load)s

    Returns
    -------
    Buckling
        As `buckling`, for an arm that does not buckle.

    Examples
    --------
    %(standing)s
    >>> from fcrm.statics.loads import check_buckling
    >>> check_buckling(cfg).buckled
    False
    """
    res = buckling(config, base_axial_m_s2)
    if res.buckled:
        raise ConfigError("gravity: the arm buckles under its own weight and payload "
                          f"(critical payload {res.critical_payload_kg:.4g} kg)")
    return res
