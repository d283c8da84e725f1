"""The arm's beam: length, material and cross-section (validated, immutable; SI)."""

from __future__ import annotations

import math
from typing import Annotated, Any, Literal

from pydantic import BeforeValidator, Field, model_validator

from fcrm.config._geometry import ALL_DIMENSIONS, DIMENSIONS, section_properties
from fcrm.config._materials import DEFAULT_MATERIAL, MATERIALS, MaterialName
from fcrm.config._numbers import Positive, _Frozen, _number

PAPER_WIDTH = 0.0675  # m: Ju et al. (2017)'s 67.5 mm x 2 mm section
PAPER_THICKNESS = 0.002
DIRECT = ("area", "second_moment")
MATERIAL_KEYS = ("density", "youngs_modulus", "allowable_stress", "poisson_ratio",
                 "shear_modulus")
Poisson = Annotated[float, BeforeValidator(_number), Field(gt=-1.0, lt=0.5)]


def _keys(names) -> str:
    names = [f"beam.{n}" for n in names]
    return names[0] if len(names) == 1 else ", ".join(names[:-1]) + " and " + names[-1]


class Beam(_Frozen):
    """Uniform Euler-Bernoulli arm: length, material and cross-section [SI].

    The section is a shape with its dimensions (`section`, default "rect": `width` x
    `thickness`, the paper's 67.5 mm x 2 mm where not given), or `area` and `second_moment`
    given directly (then no shape: no stress analysis). The material is a built-in name
    (`material`, default the paper's composite) whose properties any value given here
    overrides.

    Parameters
    ----------
    length : float, default 0.4
        Arm length L [m], > 0.
    material : str, optional
        "aluminium_6061", "steel", "stainless_304", "cfrp_ud", "cfrp_qi" or
        "paper_composite" (default): the built-in table (docs/design.md).
    density : float, optional
        Material density rho [kg/m^3], > 0 (default: the material's, 2030).
    youngs_modulus : float, optional
        Young's modulus E [Pa], > 0 (default: the material's, 25e9).
    allowable_stress : float, optional
        Yield or allowable stress [Pa], > 0 (default: the material's).
    poisson_ratio : float, optional
        Poisson ratio nu [-], in (-1, 0.5) (default: the material's).
    shear_modulus : float, optional
        G [Pa], > 0 (default: the material's).
    section : {"rect", "rect_tube", "round_tube", "round_bar"}, optional
        Section shape (default "rect").
    width : float, optional
        Width across the bending plane [m] (rect, rect_tube), > 0.
    thickness : float, optional
        Thickness in the bending direction [m] (rect), > 0.
    height : float, optional
        Outer height in the bending direction [m] (rect_tube), > 0.
    wall : float, optional
        Wall thickness [m] (rect_tube, round_tube), > 0.
    diameter : float, optional
        Outer diameter [m] (round_tube, round_bar), > 0.
    area : float, optional
        Cross-section area A [m^2], > 0 (the direct form, exclusive with a shape).
    second_moment : float, optional
        Second moment of area I about the bending axis [m^4], > 0 (the direct form).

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
    >>> tube = Beam(section="round_tube", diameter=0.02, wall=0.001, material="steel")
    >>> print(f"{tube.mass_per_length:.3f} kg/m")
    0.469 kg/m
    """

    length: Positive = 0.4
    material: MaterialName | None = None
    density: Positive | None = None
    youngs_modulus: Positive | None = None
    allowable_stress: Positive | None = None
    poisson_ratio: Poisson | None = None
    shear_modulus: Positive | None = None
    section: Literal["rect", "rect_tube", "round_tube", "round_bar"] | None = None
    width: Positive | None = None
    thickness: Positive | None = None
    height: Positive | None = None
    wall: Positive | None = None
    diameter: Positive | None = None
    area: Positive | None = None
    second_moment: Positive | None = None

    @model_validator(mode="after")
    def _resolve(self) -> Beam:
        given = {k for k in (*ALL_DIMENSIONS, "section") if getattr(self, k) is not None}
        direct = [k for k in DIRECT if getattr(self, k) is not None]
        if direct and given:
            raise ValueError(f"{_keys(direct)}: exclusive with a section shape "
                             f"({_keys(sorted(given))}); give one form")
        mat = MATERIALS[self.material or DEFAULT_MATERIAL]
        fill: dict[str, Any] = {k: getattr(mat, k) for k in MATERIAL_KEYS
                                if getattr(self, k) is None}
        if "shear_modulus" in fill and self.material is None and (
                self.youngs_modulus is not None or self.poisson_ratio is not None):
            e = self.youngs_modulus or mat.youngs_modulus
            fill["shear_modulus"] = e / (2.0 * (1.0 + (self.poisson_ratio or mat.poisson_ratio)))
        if not direct:
            shape = self.section or "rect"
            need = DIMENSIONS[shape]
            extra = sorted(given - set(need) - {"section"})
            if extra:
                raise ValueError(f"beam.{extra[0]}: does not apply to beam.section = "
                                 f"'{shape}' (its dimensions: {_keys(need)})")
            if shape == "rect":
                fill |= {k: v for k, v in (("width", PAPER_WIDTH), ("thickness", PAPER_THICKNESS))
                         if getattr(self, k) is None}
            missing = [k for k in need if getattr(self, k) is None and k not in fill]
            if missing:
                raise ValueError(f"beam.section = '{shape}' needs {_keys(missing)}")
            for k, v in fill.items():
                object.__setattr__(self, k, v)  # resolved: not in model_fields_set
            if shape == "rect_tube" and 2 * self.wall > min(self.width, self.height):
                raise ValueError(f"beam.wall: must be at most half of beam.width and "
                                 f"beam.height (got {self.wall:g} m)")
            if shape == "round_tube" and 2 * self.wall > self.diameter:
                raise ValueError(f"beam.wall: must be at most half of beam.diameter "
                                 f"(got {self.wall:g} m)")
        for k, v in fill.items():
            object.__setattr__(self, k, v)  # resolved defaults: not in model_fields_set
        return self

    def given(self) -> dict[str, Any]:
        """The keys given by the user (not the ones resolved from the material or the paper).

        Returns
        -------
        dict
            Key to value, for the keys the beam was built with.

        Examples
        --------
        >>> from fcrm.config import Beam
        >>> Beam(thickness=0.004).given()
        {'thickness': 0.004}
        """
        return {k: getattr(self, k) for k in self.model_fields_set
                if getattr(self, k) is not None}

    @property
    def shape(self) -> str | None:
        """The section shape, or None for a section given by area and second moment.

        Examples
        --------
        >>> from fcrm.config import Beam
        >>> Beam().shape, Beam(area=1e-4, second_moment=1e-10).shape
        ('rect', None)
        """
        if self.area is not None or self.second_moment is not None:
            return None
        return self.section or "rect"

    def properties(self) -> dict[str, float] | None:
        """The section's properties from its shape (`fcrm.config.section_properties`).

        Returns
        -------
        dict or None
            The area [m^2], second_moment, second_moment_out_of_plane [m^4], outer_fibre [m],
            section_modulus [m^3], torsion_constant [m^4]; None for the direct form.

        Examples
        --------
        >>> from fcrm.config import Beam
        >>> print(f"S = {Beam().properties()['section_modulus']:.4e} m^3")  # b h^2 / 6
        S = 4.5000e-08 m^3
        """
        shape = self.shape
        if shape is None:
            return None
        return section_properties(shape, **{k: getattr(self, k) for k in DIMENSIONS[shape]})

    @property
    def section_area(self) -> float:
        """Cross-section area [m^2].

        Examples
        --------
        >>> from fcrm.config import Beam
        >>> print(f"{Beam().section_area:.3e} m^2")
        1.350e-04 m^2
        """
        p = self.properties()
        if p is None:
            return 1.35e-4 if self.area is None else self.area
        return p["area"]

    @property
    def section_second_moment(self) -> float:
        """Second moment of area about the bending axis [m^4].

        Examples
        --------
        >>> from fcrm.config import Beam
        >>> beam = Beam(width=0.0675, thickness=0.002)  # b h^3 / 12
        >>> bool(abs(beam.section_second_moment - 0.0675 * 0.002**3 / 12) < 1e-25)
        True
        """
        p = self.properties()
        if p is None:
            return 4.5e-11 if self.second_moment is None else self.second_moment
        return p["second_moment"]

    @property
    def section_modulus(self) -> float | None:
        """Elastic section modulus S = I / c in the bending plane [m^3] (None: direct form).

        Examples
        --------
        >>> from fcrm.config import Beam
        >>> print(f"{Beam(section='round_bar', diameter=0.01).section_modulus:.4e} m^3")
        9.8175e-08 m^3
        """
        p = self.properties()
        return None if p is None else p["section_modulus"]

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
    def mass(self) -> float:
        """The arm's own mass rho A L [kg].

        Examples
        --------
        >>> from fcrm.config import Beam
        >>> print(f"{Beam().mass:.4f} kg")  # the paper's arm
        0.1096 kg
        """
        return self.mass_per_length * self.length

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
