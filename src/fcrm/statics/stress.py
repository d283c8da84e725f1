"""Root stress of the arm under the move's acceleration and gravity (quasi-static).

A cantilever of mass per length mu = rho A and length L carrying a tip mass m_t, under a
uniform lateral acceleration a (the base's, plus gravity's lateral component), is loaded by
q = mu a and P = m_t a; its root bending moment is

    M = |a| (mu L^2 / 2 + m_t L)

and the root bending stress sigma_b = M c / I = M / S (S: the section modulus in the bending
plane). The axial acceleration (gravity along the arm, hanging or standing) adds the uniform
axial stress sigma_a = |a_x| (mu L + m_t) / A at the root; the largest stress is
sigma_b + sigma_a (the extreme fibre on the side where both have the same sign). The move's
acceleration and the lateral gravity are taken in the worst sense: |a_move| + |g_l|.
The safety factor is allowable / sigma. Quasi-static: a step in acceleration makes the first
mode overshoot its static deflection up to twice (`dynamic_factor` scales the move's part).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from fcrm._docfill import fill_doc
from fcrm.config import Config, ConfigError
from fcrm.errors import FcrmInputError


def root_stress(mass_per_length, length, payload_mass, lateral_m_s2, axial_m_s2,
                section_modulus, area):
    """Root stress [Pa] of a cantilever under uniform accelerations (numpy-vectorised).

    Parameters
    ----------
    mass_per_length : float or numpy.ndarray
        Mass per length mu = rho A [kg/m].
    length : float or numpy.ndarray
        Length L [m].
    payload_mass : float or numpy.ndarray
        Tip mass m_t [kg].
    lateral_m_s2, axial_m_s2 : float or numpy.ndarray
        Lateral and axial acceleration magnitudes [m/s^2] (signs do not matter).
    section_modulus : float or numpy.ndarray
        S = I / c [m^3].
    area : float or numpy.ndarray
        A [m^2].

    Returns
    -------
    tuple of numpy.ndarray
        The root bending moment M [N m], bending stress M / S [Pa], axial stress [Pa].

    Examples
    --------
    >>> from fcrm.statics.stress import root_stress
    >>> m, sb, sa = root_stress(1.0, 1.0, 0.0, 2.0, 0.0, 1e-6, 1e-4)  # M = mu a L^2 / 2
    >>> float(m), float(sb), float(sa)
    (1.0, 1000000.0, 0.0)
    """
    mu, L, mt = (np.asarray(v, float) for v in (mass_per_length, length, payload_mass))
    moment = np.abs(lateral_m_s2) * (mu * L**2 / 2.0 + mt * L)
    return moment, moment / section_modulus, np.abs(axial_m_s2) * (mu * L + mt) / area


@fill_doc
@dataclass(frozen=True)
class Stress:
    """Root stress of the arm, as returned by `arm_stress`.

    Parameters
    ----------
    max_stress_pa : float
        Largest root stress sigma_b + sigma_a [Pa].
    allowable_pa : float
        The material's allowable stress [Pa].
    bending_stress_pa : float
        M / S [Pa].
    axial_stress_pa : float
        N / A at the root [Pa].
    root_moment_nm : float
        M [N m].
    lateral_m_s2 : float
        The lateral acceleration taken: dynamic_factor abs(a_move) + abs(g_l) [m/s^2].
    axial_m_s2 : float
        The axial gravity's magnitude [m/s^2].
    section_modulus_m3 : float
        S [m^3].
    required_safety_factor : float or None
        The factor asked for [-] (None: none).
    direction_deg : float
        Direction [deg] of the move's acceleration from the in-plane z axis towards y.
    out_of_plane_moment_nm : float
        The root moment of the out-of-plane bending (along y) [N m]; 0 for a move in the
        plane.
    out_of_plane_section_modulus_m3 : float or None
        S of the out-of-plane bending [m^3] (None when no such moment acts).

    Attributes
    ----------
    safety_factor : float
        allowable / max_stress [-] (inf without load).
    meets : bool or None
        safety_factor >= required_safety_factor (None without a requirement).

    Examples
    --------
    >>> from fcrm import load_config
    >>> from fcrm.statics.stress import arm_stress
    >>> s = arm_stress(load_config(overrides={"payload.mass": 0.05}), acceleration_m_s2=5.0)
    >>> print(f"{s.max_stress_pa / 1e6:.2f} MPa, safety factor {s.safety_factor:.1f}")
    4.66 MPa, safety factor 64.4
    """

    max_stress_pa: float
    allowable_pa: float
    bending_stress_pa: float
    axial_stress_pa: float
    root_moment_nm: float
    lateral_m_s2: float
    axial_m_s2: float
    section_modulus_m3: float
    required_safety_factor: float | None = None
    direction_deg: float = 0.0
    out_of_plane_moment_nm: float = 0.0
    out_of_plane_section_modulus_m3: float | None = None

    @property
    def safety_factor(self) -> float:
        """allowable / max_stress [-] (inf without load).

        Examples
        --------
        >>> from fcrm import load_config
        >>> from fcrm.statics.stress import arm_stress
        >>> arm_stress(load_config()).safety_factor  # no move, no gravity
        inf
        """
        return math.inf if self.max_stress_pa == 0 else self.allowable_pa / self.max_stress_pa

    @property
    def meets(self) -> bool | None:
        """True when the safety factor reaches the required one (None: none required).

        Examples
        --------
        >>> from fcrm import load_config
        >>> from fcrm.statics.stress import arm_stress
        >>> arm_stress(load_config(), 5.0, required_safety_factor=2.0).meets
        True
        """
        if self.required_safety_factor is None:
            return None
        return self.safety_factor >= self.required_safety_factor

    def to_dict(self) -> dict:
        """Return a JSON-ready summary (inf becomes null in the CLI).

        Returns
        -------
        dict
            The max_stress_pa, allowable_pa, safety_factor and the parts of the stress.

        Examples
        --------
        >>> from fcrm import load_config
        >>> from fcrm.statics.stress import arm_stress
        >>> sorted(arm_stress(load_config(), 5.0).to_dict())[:3]
        ['allowable_pa', 'axial_m_s2', 'axial_stress_pa']
        """
        return {"max_stress_pa": self.max_stress_pa, "allowable_pa": self.allowable_pa,
                "safety_factor": self.safety_factor,
                "bending_stress_pa": self.bending_stress_pa,
                "axial_stress_pa": self.axial_stress_pa, "root_moment_nm": self.root_moment_nm,
                "lateral_m_s2": self.lateral_m_s2, "axial_m_s2": self.axial_m_s2,
                "section_modulus_m3": self.section_modulus_m3,
                "required_safety_factor": self.required_safety_factor, "meets": self.meets,
                "direction_deg": self.direction_deg,
                "out_of_plane_moment_nm": self.out_of_plane_moment_nm,
                "out_of_plane_section_modulus_m3": self.out_of_plane_section_modulus_m3}

    def to_xarray(self) -> Any:
        """Return the summary as a 0-d xarray Dataset (units in attrs).

        Returns
        -------
        xarray.Dataset
            Variables max_stress, allowable [Pa], safety_factor [-].

        Examples
        --------
        >>> from fcrm import load_config
        >>> from fcrm.statics.stress import arm_stress
        >>> arm_stress(load_config(), 5.0).to_xarray()["max_stress"].attrs["units"]
        'Pa'
        """
        import xarray as xr

        return xr.Dataset({"max_stress": ((), self.max_stress_pa, {"units": "Pa"}),
                           "allowable": ((), self.allowable_pa, {"units": "Pa"}),
                           "safety_factor": ((), self.safety_factor, {"units": "1"})})

    def plot(self, ax: Any = None) -> Any:
        """Bars of the root stress parts against the allowable (and allowable / required).

        %(plot_ax)s

        Examples
        --------
        >>> from fcrm import load_config
        >>> from fcrm.statics.stress import arm_stress
        >>> ax = arm_stress(load_config(), 5.0).plot()
        """
        import matplotlib.pyplot as plt

        ax = ax or plt.figure().add_subplot()
        ax.bar(["bending", "axial"], [self.bending_stress_pa / 1e6, self.axial_stress_pa / 1e6],
               bottom=[0.0, self.bending_stress_pa / 1e6])
        ax.axhline(self.allowable_pa / 1e6, color="k", label="allowable")
        if self.required_safety_factor:
            ax.axhline(self.allowable_pa / self.required_safety_factor / 1e6, color="k",
                       ls="--", label="allowable / required factor")
        ax.set_ylabel("root stress [MPa]")
        ax.legend()
        return ax


def arm_stress(config: Config, acceleration_m_s2: float = 0.0,
               required_safety_factor: float | None = None, dynamic_factor: float = 1.0,
               direction_deg: float = 0.0) -> Stress:
    """Root stress of the arm under a lateral move's acceleration and the configured gravity.

    A move at direction_deg bends the arm in both planes: M_in from its in-plane share and the
    lateral gravity, M_out from its out-of-plane share. The largest bending stress is
    M_in / S_in + M_out / S_out at a corner of a rectangle or rectangular tube, and
    sqrt(M_in^2 + M_out^2) / S on a round section.

    Parameters
    ----------
    config : Config
        The arm: section (a shape: its section modulus), material (allowable stress),
        payload (the tip mass), gravity.
    acceleration_m_s2 : float, default 0.0
        Peak lateral acceleration of the move [m/s^2].
    required_safety_factor : float, optional
        The factor the design must reach [-], > 0.
    dynamic_factor : float, default 1.0
        Factor [-], >= 1, on the move's acceleration (2: the first mode's overshoot after a
        step in acceleration).
    direction_deg : float, default 0.0
        Direction [deg] of the move's acceleration from the in-plane z axis towards y.

    Returns
    -------
    Stress
        The stress: max_stress_pa, allowable_pa, safety_factor, ...

    Raises
    ------
    FcrmInputError
        A non-finite or negative input; ConfigError for a section without a shape.

    Examples
    --------
    >>> from fcrm import load_config
    >>> from fcrm.statics.stress import arm_stress
    >>> cfg = load_config(overrides={"gravity.orientation": "horizontal"})
    >>> print(f"{arm_stress(cfg).max_stress_pa / 1e6:.3f} MPa")  # own weight: mu g L^2 / 2 / S
    4.778 MPa
    """
    for name, v, lo in (("acceleration_m_s2", acceleration_m_s2, -math.inf),
                        ("dynamic_factor", dynamic_factor, 1.0),
                        ("direction_deg", direction_deg, -math.inf)):
        if not (math.isfinite(float(v)) and float(v) >= lo):
            raise FcrmInputError(f"{name}: must be finite and >= {lo:g} (got {v})")
    if required_safety_factor is not None and not (
            math.isfinite(required_safety_factor) and required_safety_factor > 0):
        raise FcrmInputError(f"required_safety_factor: must be > 0 (got {required_safety_factor})")
    b = config.beam
    s = b.section_modulus
    if s is None:
        raise ConfigError("beam.area/second_moment: the stress needs the section's shape "
                          "(beam.section with its dimensions) for its section modulus")
    g = config.gravity
    move = dynamic_factor * abs(float(acceleration_m_s2))
    th = math.radians(float(direction_deg))
    lat = move * abs(math.cos(th)) + abs(g.lateral_m_s2)
    ax = abs(g.axial_m_s2)
    m, sb, sa = root_stress(b.mass_per_length, b.length, config.payload.mass, lat, ax, s,
                            b.section_area)
    m_out, s_out = 0.0, None
    if abs(math.sin(th)) > 1e-12 and move > 0:
        s_out = _out_of_plane_section_modulus(b)
        m_out = float(move * abs(math.sin(th)) * (b.mass_per_length * b.length**2 / 2
                                                   + config.payload.mass * b.length))
        if b.shape in ("round_tube", "round_bar"):
            sb = math.hypot(float(m), m_out) / s
        else:
            sb = float(sb) + m_out / s_out
    return Stress(float(sb + sa), float(b.allowable_stress), float(sb), float(sa), float(m),
                  lat, ax, float(s), required_safety_factor, float(direction_deg), m_out, s_out)


def _out_of_plane_section_modulus(beam) -> float:
    """I_out / c_out [m^3]: c_out half the width of a rectangle or rectangular tube, half the
    diameter of a round section."""
    if beam.shape is None:
        raise ConfigError("beam.area/second_moment: the stress of a move out of the plane "
                          "needs the section's shape (beam.section with its dimensions)")
    c = 0.5 * (beam.diameter if beam.shape in ("round_tube", "round_bar") else beam.width)
    return beam.properties()["second_moment_out_of_plane"] / c
