"""The sections of an arm's configuration: beam, payload, damping, excitation, model, drive,
gravity (validated, immutable pydantic models; every quantity SI).

`fcrm.config._config` assembles them into `Config`; the numbers they default to are the arm of
Ju et al. (2017).
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BeforeValidator, Field, model_validator

from fcrm.config._beam import Beam as Beam
from fcrm.config._numbers import Int as Int
from fcrm.config._numbers import NonNegative as NonNegative
from fcrm.config._numbers import Num as Num
from fcrm.config._numbers import Positive as Positive
from fcrm.config._numbers import _Frozen as _Frozen
from fcrm.config._numbers import _integer as _integer
from fcrm.config._numbers import _number as _number


class Payload(_Frozen):
    """Tip payload: a rigid body of mass m_t [kg], its inertias [kg m^2] and offset [m].

    The offset is that of its centre of mass from the tip's axis.

    Axes: x along the arm (clamp to tip), z the planar model's bending direction (across
    `beam.thickness`), y the out-of-plane direction (across `beam.width`). The planar model
    (``model.planes = 1``) reads `mass` and `rotary_inertia` only; the three-dimensional modes
    (``model.planes = 2``, `fcrm.spatial`) read all of them (docs/spatial.md).

    Parameters
    ----------
    mass : float, default 0.0
        Payload mass m_t [kg], >= 0.
    rotary_inertia : float, default 0.0
        Rotary inertia J_t about the tip's y axis (the axis of planar bending) [kg m^2], >= 0:
        inertia_yy + mass * offset_z^2 (parallel axes). Resolved from `inertia_yy` when only
        that is given; with neither, the point mass's mass * offset_z^2.
    offset_y, offset_z : float, default 0.0
        Centre of mass of the payload from the tip's axis, along y and z [m]; its distance
        from the axis is at most the arm's length.
    inertia_xx : float, default 0.0
        Inertia about the payload's centre of mass, axis parallel to x [kg m^2], >= 0
        (principal axes along the arm's axes).
    inertia_yy : float, optional
        Inertia about the centre of mass, axis parallel to y [kg m^2], >= 0 (default
        rotary_inertia - mass * offset_z^2, which must not be negative).
    inertia_zz : float, default 0.0
        Inertia about the centre of mass, axis parallel to z [kg m^2], >= 0.

    Examples
    --------
    >>> from fcrm.config import Payload
    >>> Payload(mass=0.05).rotary_inertia  # a point mass unless given
    0.0
    >>> p = Payload(mass=0.1, offset_z=0.02, inertia_yy=1e-5)  # J_t = I_yy + m e_z^2
    >>> print(f"J_t = {p.rotary_inertia:.2e} kg m^2")
    J_t = 5.00e-05 kg m^2
    """

    mass: NonNegative = 0.0
    rotary_inertia: NonNegative = 0.0
    offset_y: Num = 0.0
    offset_z: Num = 0.0
    inertia_xx: NonNegative = 0.0
    inertia_yy: NonNegative | None = None
    inertia_zz: NonNegative = 0.0

    @model_validator(mode="after")
    def _parallel_axes(self) -> Payload:
        given = self.model_fields_set
        shift = self.mass * self.offset_z**2  # parallel-axis part of J_t
        if self.inertia_yy is not None and "rotary_inertia" in given:
            tip = self.inertia_yy + shift
            if abs(self.rotary_inertia - tip) > 1e-9 * max(tip, self.rotary_inertia, 1e-300):
                raise ValueError(
                    f"payload.rotary_inertia: {self.rotary_inertia:g} kg m^2 disagrees with "
                    f"payload.inertia_yy + payload.mass * payload.offset_z^2 = {tip:g} kg m^2 "
                    "(give one of them)")
        elif self.inertia_yy is not None:
            object.__setattr__(self, "rotary_inertia", self.inertia_yy + shift)
        elif "rotary_inertia" in given:
            iyy = self.rotary_inertia - shift
            if iyy < -1e-9 * shift:
                raise ValueError(
                    f"payload.rotary_inertia: {self.rotary_inertia:g} kg m^2 about the tip is "
                    f"less than payload.mass * payload.offset_z^2 = {shift:g} kg m^2, the "
                    "offset's own part (give payload.inertia_yy about the centre of mass)")
            object.__setattr__(self, "inertia_yy", max(iyy, 0.0))
        else:  # a point mass at the offset
            object.__setattr__(self, "rotary_inertia", shift)
            object.__setattr__(self, "inertia_yy", 0.0)
        return self

    def given(self) -> dict[str, Any]:
        """The keys given by the user (not the inertias resolved from each other).

        Returns
        -------
        dict
            Key to value, for the keys the payload was built with.

        Examples
        --------
        >>> from fcrm.config import Payload
        >>> Payload(mass=0.1, inertia_yy=1e-5).given()
        {'inertia_yy': 1e-05, 'mass': 0.1}
        """
        return {k: getattr(self, k) for k in sorted(self.model_fields_set)}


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
    planes : {1, 2}, default 1
        1: bending in the plane of vibration only (the paper's model); 2: bending in both
        planes (`fcrm.spatial`, the linear modes so far).
    twist : bool, default False
        With ``planes = 2``: the twist of the arm as a third field (St Venant torsion).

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
    planes: Annotated[int, BeforeValidator(_integer), Field(ge=1, le=2)] = 1
    twist: bool = False

    @model_validator(mode="after")
    def _twist_needs_planes(self) -> Model:
        if self.twist and self.planes != 2:
            raise ValueError("model.twist: needs model.planes = 2 (the planar model has no "
                             "twist)")
        return self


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
