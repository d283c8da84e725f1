"""Moved to `fcrm.excitation` (issue 17); re-exported here for existing scripts."""

from fcrm.excitation import *  # noqa: F403
from fcrm.excitation import __all__  # noqa: F401
