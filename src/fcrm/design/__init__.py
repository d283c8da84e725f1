"""Sizing the arm: the lightest arm (and fastest cycle) that meets the requirements.

`parse_design_spec` reads the spec ([arm], [variables], [requirements], [objectives]);
`optimise_design` finds the lightest design (scipy SLSQP from a grid's first look, per
discrete combination) or the mass / cycle-time front (pymoo NSGA-II) and verifies every
returned design with the full analyses. See docs/design.md.
"""

from fcrm.design.optimise import DesignResult, optimise_design
from fcrm.design.spec import REQUIREMENTS, DesignError, DesignSpec, Variable, parse_design_spec

__all__ = ["DesignError", "DesignResult", "DesignSpec", "REQUIREMENTS", "Variable",
           "optimise_design", "parse_design_spec"]
