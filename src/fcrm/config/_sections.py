"""The sections of an arm's configuration: beam, payload, damping, excitation, model, drive,
gravity (validated, immutable pydantic models; every quantity SI).

`fcrm.config._config` assembles them into `Config`; the numbers they default to are the arm of
Ju et al. (2017).
"""

from __future__ import annotations

import math
from typing import Annotated, Any, Literal

from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, model_validator


def _number(v: Any) -> float:
    if isinstance(v, bool) or not isinstance(v, int | float):
        raise ValueError(f"must be a number (got {v!r})")
    v = float(v)
    if not math.isfinite(v):
        raise ValueError(f"must be finite (got {v!r})")
    return v


def _integer(v: Any) -> int:
    if isinstance(v, bool) or not isinstance(v, int):
        if isinstance(v, float) and v.is_integer():
            return int(v)
        raise ValueError(f"must be an integer (got {v!r})")
    return v


Num = Annotated[float, BeforeValidator(_number)]
Int = Annotated[int, BeforeValidator(_integer)]
Positive = Annotated[float, BeforeValidator(_number), Field(gt=0)]
NonNegative = Annotated[float, BeforeValidator(_number), Field(ge=0)]


class _Frozen(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Beam(_Frozen):
    """Uniform Euler-Bernoulli arm: length [m], density [kg/m^3], area [m^2], E [Pa], I [m^4].

    The section is given either as `area` and `second_moment` or as a rectangle `width` x
    `thickness`, not both; with neither, the paper's A = 1.35e-4 m^2 and I = 4.5e-11 m^4.

    Parameters
    ----------
    length : float, default 0.4
        Arm length L [m], > 0.
    density : float, default 2030.0
        Material density rho [kg/m^3], > 0.
    youngs_modulus : float, default 25e9
        Young's modulus E [Pa], > 0.
    area : float, optional
        Cross-section area A [m^2], > 0.
    second_moment : float, optional
        Second moment of area I about the bending axis [m^4], > 0.
    width : float, optional
        Rectangular section width b [m], > 0 (with `thickness`).
    thickness : float, optional
        Rectangular section thickness h [m] in the bending direction, > 0 (with `width`).

    Attributes
    ----------
    section_area : float
        A [m^2].
    section_second_moment : float
        I [m^4].
    bending_stiffness : float
        EI [N m^2].
    mass_per_length : float
        rho A [kg/m].
    time_scale : float
        T = sqrt(rho A L^4 / EI) [s].

    Examples
    --------
    >>> from fcrm.config import Beam
    >>> beam = Beam(width=0.0675, thickness=0.002)
    >>> print(f"EI = {beam.bending_stiffness:.4f} N m^2")
    EI = 1.1250 N m^2
    """

    length: Positive = 0.4
    density: Positive = 2030.0
    youngs_modulus: Positive = 25e9
    area: Positive | None = None
    second_moment: Positive | None = None
    width: Positive | None = None
    thickness: Positive | None = None

    @model_validator(mode="after")
    def _section(self) -> Beam:
        rect = self.width is not None or self.thickness is not None
        direct = self.area is not None or self.second_moment is not None
        if rect and direct:
            raise ValueError("beam.width/thickness are exclusive with beam.area/second_moment")
        if rect and (self.width is None or self.thickness is None):
            raise ValueError("beam.width and beam.thickness must be given together")
        return self

    @property
    def section_area(self) -> float:
        """Cross-section area [m^2].

        Examples
        --------
        >>> from fcrm.config import Beam
        >>> print(f"{Beam().section_area:.3e} m^2")
        1.350e-04 m^2
        """
        return self._rect_or(lambda b, h: b * h, self.area, 1.35e-4)

    @property
    def section_second_moment(self) -> float:
        """Second moment of area about the bending axis [m^4].

        Examples
        --------
        >>> from fcrm.config import Beam
        >>> beam = Beam(width=0.0675, thickness=0.002)  # b h^3 / 12
        >>> bool(beam.section_second_moment == 0.0675 * 0.002**3 / 12)
        True
        """
        return self._rect_or(lambda b, h: b * h**3 / 12.0, self.second_moment, 4.5e-11)

    def _rect_or(self, rect: Any, given: float | None, default: float) -> float:
        """rect(width, thickness) of a rectangular section, else the given value, else the
        paper arm's (default)."""
        if self.width is not None:
            return rect(self.width, self.thickness)
        return default if given is None else given

    @property
    def bending_stiffness(self) -> float:
        """Bending stiffness EI [N m^2].

        Examples
        --------
        >>> from fcrm.config import Beam
        >>> Beam(youngs_modulus=1e9, second_moment=1e-10).bending_stiffness  # E I
        0.1
        """
        return self.youngs_modulus * self.section_second_moment

    @property
    def mass_per_length(self) -> float:
        """Mass per unit length rho A [kg/m].

        Examples
        --------
        >>> from fcrm.config import Beam
        >>> [Beam(density=rho, area=1e-4).mass_per_length for rho in (1000.0, 2000.0)]
        [0.1, 0.2]
        """
        return self.density * self.section_area

    @property
    def time_scale(self) -> float:
        """Time unit T = sqrt(rho A L^4 / EI) [s] of the paper.

        Examples
        --------
        >>> from fcrm import load_config
        >>> print(f"T = {load_config().beam.time_scale:.5f} s")  # the paper's arm
        T = 0.07897 s
        """
        return math.sqrt(self.mass_per_length * self.length**4 / self.bending_stiffness)


class Payload(_Frozen):
    """Tip payload: mass [kg] and rotary inertia about the tip [kg m^2].

    Parameters
    ----------
    mass : float, default 0.0
        Payload mass m_t [kg], >= 0.
    rotary_inertia : float, default 0.0
        Rotary inertia J_t about the tip [kg m^2], >= 0.

    Examples
    --------
    >>> from fcrm.config import Payload
    >>> Payload(mass=0.05).rotary_inertia  # a point mass unless given
    0.0
    """

    mass: NonNegative = 0.0
    rotary_inertia: NonNegative = 0.0


class Damping(_Frozen):
    """Modal damping: `ratio` zeta (number or one per mode) or the paper's dimensionless xi.

    Parameters
    ----------
    ratio : float or tuple of float, optional
        Modal damping ratio zeta [-], >= 0; a list gives one per mode (the last repeats).
        Default 0.01 when neither is given.
    dimensionless : float, optional
        The paper's xi [-], >= 0: zeta_p = xi / omega_hat_p; exclusive with `ratio`.

    Examples
    --------
    >>> from fcrm.config import Damping
    >>> Damping(ratio=(0.01, 0.02)).ratios([3.0, 19.0, 53.0])
    [0.01, 0.02, 0.02]
    """

    ratio: NonNegative | tuple[NonNegative, ...] | None = None
    dimensionless: NonNegative | None = None

    @model_validator(mode="after")
    def _exclusive(self) -> Damping:
        if self.ratio is not None and self.dimensionless is not None:
            raise ValueError("damping.ratio and damping.dimensionless are exclusive")
        if isinstance(self.ratio, tuple) and len(self.ratio) == 0:
            raise ValueError("damping.ratio list must not be empty")
        return self

    def ratios(self, dimensionless_omegas: list[float] | Any) -> list[float]:
        """Return the modal damping ratios zeta_p of the modes.

        Parameters
        ----------
        dimensionless_omegas : list of float
            Dimensionless natural frequencies omega_hat_p = omega_p T [-], one per mode.

        Returns
        -------
        list of float
            The ratios zeta_p [-], one per mode.

        Examples
        --------
        >>> from fcrm.config import Damping
        >>> Damping(dimensionless=0.1).ratios([2.0, 10.0])
        [0.05, 0.01]
        """
        n = len(dimensionless_omegas)
        if self.dimensionless is not None:
            return [self.dimensionless / w for w in dimensionless_omegas]
        r = 0.01 if self.ratio is None else self.ratio
        if isinstance(r, tuple):
            return [r[min(i, len(r) - 1)] for i in range(n)]
        return [r] * n


class Excitation(_Frozen):
    """Harmonic base acceleration: amplitudes [m/s^2], frequencies [Hz].

    Parameters
    ----------
    axial_amplitude : float, default 1.5
        Axial base acceleration amplitude A0 [m/s^2], >= 0.
    axial_frequency : float, default 14.0
        Axial excitation frequency [Hz], >= 0.
    lateral_amplitude : float, default 0.0
        Lateral base acceleration amplitude [m/s^2], >= 0.
    lateral_frequency : float, default 7.0
        Lateral excitation frequency [Hz], >= 0.

    Examples
    --------
    >>> from fcrm import load_config
    >>> load_config(overrides={"excitation.axial_amplitude": 25}).excitation.axial_amplitude
    25.0
    """

    axial_amplitude: NonNegative = 1.5
    axial_frequency: NonNegative = 14.0
    lateral_amplitude: NonNegative = 0.0
    lateral_frequency: NonNegative = 7.0


class Model(_Frozen):
    """Reduced-order model options.

    Parameters
    ----------
    modes : int, default 3
        Number of Galerkin modes N, in [1, 40].
    formulation : {"consistent", "ju2017"}
        Re-derived coefficients, or the paper's printed ones (docs/errata.md).
    epsilon : float, default 1.0
        The paper's bookkeeping parameter [-], in (0, 1].
    kinematics : {"cubic", "exact"}
        Cubic reduced-order model, or the geometrically exact arm for large deflection.

    Examples
    --------
    >>> from fcrm import load_config
    >>> load_config(overrides={"model.modes": 2}).model.modes
    2
    """

    modes: Annotated[int, BeforeValidator(_integer), Field(ge=1, le=40)] = 3
    formulation: Literal["consistent", "ju2017"] = "consistent"
    epsilon: Annotated[float, BeforeValidator(_number), Field(gt=0, le=1)] = 1.0
    kinematics: Literal["cubic", "exact"] = "cubic"


class Harmonic(_Frozen):
    """One ripple harmonic of the drive.

    Its order is relative to the motor rotation (or electrical) frequency; the amplitude is an
    acceleration [m/s^2] or a speed-ripple fraction [-], exactly one of them.

    Parameters
    ----------
    order : float
        Harmonic order [-], > 0.
    reference : {"mechanical", "electrical"}
        Frequency the order multiplies: screw rotation v / lead, or pole_pairs times it.
    direction : {"axial", "lateral"}
        Direction of the base acceleration.
    acceleration : float, optional
        Acceleration amplitude [m/s^2], >= 0.
    speed_ripple : float, optional
        Speed-ripple fraction [-], >= 0: amplitude 2 pi f r v.
    phase : float, default 0.0
        Phase [rad].

    Examples
    --------
    >>> from fcrm.config import Harmonic
    >>> Harmonic(order=1, speed_ripple=0.01).direction
    'axial'
    """

    order: Positive
    reference: Literal["mechanical", "electrical"] = "mechanical"
    direction: Literal["axial", "lateral"] = "axial"
    acceleration: NonNegative | None = None
    speed_ripple: NonNegative | None = None
    phase: Num = 0.0

    @model_validator(mode="after")
    def _one_amplitude(self) -> Harmonic:
        if (self.acceleration is None) == (self.speed_ripple is None):
            raise ValueError("drive.harmonics: give exactly one of acceleration, speed_ripple")
        return self


class Drive(_Frozen):
    """Screw drive: lead, pole pairs, ripple spectrum and the traverse speed.

    Defaults are assumptions for the paper's disturbance sources (docs/envelope.md).

    Parameters
    ----------
    screw_lead : float, default 0.01
        Screw lead [m/rev], > 0.
    traverse_speed : float, default 0.5
        Traverse speed of one operating point [m/s], > 0 (the axis of envelope sweeps).
    pole_pairs : int, default 4
        Motor pole pairs, >= 1.
    harmonics : tuple of Harmonic
        Ripple spectrum of the drive.

    Examples
    --------
    >>> from fcrm import load_config
    >>> drive = load_config().drive
    >>> print(f"screw rotation at 0.5 m/s: {drive.traverse_speed / drive.screw_lead:.0f} Hz")
    screw rotation at 0.5 m/s: 50 Hz
    """

    screw_lead: Positive = 0.01
    traverse_speed: Positive = 0.5
    pole_pairs: Annotated[int, BeforeValidator(_integer), Field(ge=1)] = 4
    harmonics: tuple[Harmonic, ...] = (
        Harmonic(order=1, direction="axial", speed_ripple=0.01),
        Harmonic(order=2, reference="electrical", direction="axial", speed_ripple=0.005),
        Harmonic(order=1, direction="lateral", acceleration=0.2),
    )


STANDARD_GRAVITY = 9.80665  # m/s^2
_ORIENTATIONS = {"none": (0.0, 0.0), "hanging": (1.0, 0.0), "standing": (-1.0, 0.0),
                 "horizontal": (0.0, -1.0)}


class Gravity(_Frozen):
    """Gravitational acceleration in the arm's frame [m/s^2] (default: none, the paper's case).

    Either the components, `axial` along the arm from the clamp towards the tip (positive:
    the tip hangs below the clamp, the arm is in tension) and `lateral` across the arm in its
    plane of vibration (positive along +w), or `orientation` ("none", "hanging", "standing",
    "horizontal": gravity along -w) with the magnitude `g` (default 9.80665), not both.

    Parameters
    ----------
    axial : float, optional
        Axial component [m/s^2], positive from the clamp towards the tip.
    lateral : float, optional
        Lateral component [m/s^2], positive along +w.
    orientation : {"none", "hanging", "standing", "horizontal"}, optional
        Named orientation of the arm.
    g : float, optional
        Magnitude [m/s^2] with `orientation`, >= 0 (default 9.80665).

    Attributes
    ----------
    axial_m_s2, lateral_m_s2 : float
        The components [m/s^2].
    active : bool
        True when any component is non-zero.

    Examples
    --------
    >>> from fcrm.config import Gravity
    >>> Gravity(orientation="standing").axial_m_s2
    -9.80665
    """

    axial: Num | None = None
    lateral: Num | None = None
    orientation: Literal["none", "hanging", "standing", "horizontal"] | None = None
    g: NonNegative | None = None

    @property
    def axial_m_s2(self) -> float:
        """Axial component [m/s^2] (positive towards the tip: tension).

        Examples
        --------
        >>> from fcrm.config import Gravity
        >>> Gravity(orientation="hanging").axial_m_s2
        9.80665
        """
        return self._component(0, self.axial)

    @property
    def lateral_m_s2(self) -> float:
        """Lateral component [m/s^2] (positive along +w).

        Examples
        --------
        >>> from fcrm.config import Gravity
        >>> [Gravity(orientation="horizontal", g=g).lateral_m_s2 for g in (9.81, 1.62)]
        [-9.81, -1.62]
        """
        return self._component(1, self.lateral)

    def _component(self, k: int, given: float | None) -> float:
        """Component k (0 axial, 1 lateral) [m/s^2] of the orientation, else the given one."""
        if self.orientation is not None:
            g = STANDARD_GRAVITY if self.g is None else self.g
            return _ORIENTATIONS[self.orientation][k] * g
        return 0.0 if given is None else given

    @property
    def active(self) -> bool:
        """True when any component is non-zero.

        Examples
        --------
        >>> from fcrm.config import Gravity
        >>> Gravity().active
        False
        """
        return self.axial_m_s2 != 0.0 or self.lateral_m_s2 != 0.0

    @model_validator(mode="after")
    def _one_form(self) -> Gravity:
        components = self.axial is not None or self.lateral is not None
        if components and (self.orientation is not None or self.g is not None):
            raise ValueError("gravity: give either gravity.axial/lateral or "
                             "gravity.orientation (with gravity.g), not both")
        if self.g is not None and self.orientation is None:
            raise ValueError("gravity: gravity.g needs gravity.orientation")
        return self
