"""Built-in materials of the arm: Young's modulus, density, allowable stress, Poisson ratio,
shear modulus (SI). Sources and assumptions: docs/design.md ("Materials")."""

from __future__ import annotations

from typing import Literal, NamedTuple


class Material(NamedTuple):
    """One material's properties [SI].

    Parameters
    ----------
    youngs_modulus : float
        E along the arm [Pa].
    density : float
        Density rho [kg/m^3].
    allowable_stress : float
        Yield stress (metals) or the lower of the tensile and compressive strengths along the
        arm (composites) [Pa]; the safety factor is applied on top of it.
    poisson_ratio : float
        Poisson ratio nu [-] (the major Poisson ratio for composites).
    shear_modulus : float
        G [Pa] (in-plane shear modulus G12 for composites), used by the torsion stiffness.

    Examples
    --------
    >>> from fcrm.config import MATERIALS
    >>> print(f"{MATERIALS['steel'].youngs_modulus:.3g} Pa")
    2.1e+11 Pa
    """

    youngs_modulus: float
    density: float
    allowable_stress: float
    poisson_ratio: float
    shear_modulus: float


MaterialName = Literal["aluminium_6061", "steel", "stainless_304", "cfrp_ud", "cfrp_qi",
                       "paper_composite"]

MATERIALS: dict[str, Material] = {
    # ASM handbook / MatWeb, 6061-T6: E 68.9 GPa, rho 2700, yield 276 MPa, nu 0.33, G 26 GPa
    "aluminium_6061": Material(68.9e9, 2700.0, 276e6, 0.33, 26.0e9),
    # structural steel S235, EN 1993-1-1 3.2.6 (E 210 GPa, G 81 GPa, nu 0.3), fy 235 MPa
    "steel": Material(210e9, 7850.0, 235e6, 0.30, 81e9),
    # ASTM A240 type 304 annealed: minimum yield 205 MPa; E 193 GPa, rho 8000, nu 0.29
    "stainless_304": Material(193e9, 8000.0, 205e6, 0.29, 77.2e9),
    # standard-modulus carbon/epoxy, unidirectional, Vf 60 %: E1 135 GPa, compressive
    # strength 1200 MPa (below the tensile 1500 MPa), G12 5 GPa, nu12 0.3
    "cfrp_ud": Material(135e9, 1600.0, 1200e6, 0.30, 5.0e9),
    # the same ply as a quasi-isotropic [0/45/90/-45]s laminate (laminate theory estimate)
    "cfrp_qi": Material(50e9, 1600.0, 450e6, 0.31, 19e9),
    # Ju et al. (2017): E 25 GPa, rho 2030 kg/m^3 (a glass/epoxy laminate); the paper gives no
    # strength: 300 MPa, an assumed glass/epoxy laminate allowable, nu 0.3 assumed
    "paper_composite": Material(25e9, 2030.0, 300e6, 0.30, 25e9 / 2.6),
}
"""The built-in material table, by name (docs/design.md gives the source of each number)."""

DEFAULT_MATERIAL = "paper_composite"
