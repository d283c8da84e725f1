"""Moved to `fcrm.excitation`; re-exported here for existing scripts."""

from fcrm.excitation import *  # noqa: F403
from fcrm.excitation import __all__  # noqa: F401
