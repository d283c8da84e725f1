"""Validated, immutable arm configuration (TOML in, built-in paper defaults).

Every quantity is SI. No file means the arm of Ju et al. (2017): L = 0.4 m, rho = 2030 kg/m^3,
E = 25 GPa, a 67.5 mm x 2 mm solid rectangle: A = 1.35e-4 m^2 and I = 4.5e-11 m^4 (the paper
omits I; this section gives A exactly and reproduces the paper's bare-arm frequencies). The
beam's section is a shape (rect, rect_tube, round_tube, round_bar) with its dimensions and its
material a name of the built-in table (`MATERIALS`), any property given by value.
"""

# the sections (_sections), the whole arm and its overrides (_config), reading it (_loading);
# the private names stay reachable where they were (fcrm.config._apply, fcrm.config._number)
from fcrm.config._beam import MATERIAL_KEYS, PAPER_THICKNESS, PAPER_WIDTH
from fcrm.config._config import _ALIASES as _ALIASES
from fcrm.config._config import DEFAULT, Config, ConfigError
from fcrm.config._config import _apply as _apply
from fcrm.config._config import _validate as _validate
from fcrm.config._geometry import DIMENSIONS, SHAPES, section_properties
from fcrm.config._loading import load_config, parse_assignments, parse_value, read_toml
from fcrm.config._materials import MATERIALS, Material
from fcrm.config._sections import _ORIENTATIONS as _ORIENTATIONS
from fcrm.config._sections import (
    STANDARD_GRAVITY,
    Beam,
    Damping,
    Drive,
    Excitation,
    Gravity,
    Harmonic,
    Model,
    Payload,
)
from fcrm.config._sections import Int as Int
from fcrm.config._sections import NonNegative as NonNegative
from fcrm.config._sections import Num as Num
from fcrm.config._sections import Positive as Positive
from fcrm.config._sections import _Frozen as _Frozen
from fcrm.config._sections import _integer as _integer
from fcrm.config._sections import _number as _number
from fcrm.errors import FcrmInputError as FcrmInputError

__all__ = [
    "ConfigError", "Beam", "Payload", "Damping", "Excitation", "Model", "Harmonic", "Drive",
    "STANDARD_GRAVITY", "Gravity", "Config", "parse_value", "parse_assignments", "read_toml",
    "load_config", "DEFAULT", "MATERIALS", "Material", "MATERIAL_KEYS", "SHAPES", "DIMENSIONS",
    "section_properties", "PAPER_WIDTH", "PAPER_THICKNESS",
]
