"""fcrm: nonlinear dynamics and stability of flexible Cartesian robot arms.

Data flows one way: config -> modal / fem -> rom -> analyses (perturbation, simulate, floquet,
continuation) -> envelope -> sweep -> report / plots / cli / explore.

The subpackages load on first use (``fcrm.floquet`` works after ``import fcrm``), so that
importing fcrm, and ``fcrm --help``, stays fast.
"""

from __future__ import annotations

import functools
import importlib
import pkgutil

from fcrm.config import Config, ConfigError, load_config
from fcrm.errors import FcrmInputError

__version__ = "0.1.0"

_FUNCTIONS = {"build_rom": "fcrm.rom", "modal_analysis": "fcrm.modal"}


@functools.cache  # the package's folder does not change while it runs: scan it once
def _submodules() -> tuple[str, ...]:
    return tuple(sorted(m.name for m in pkgutil.iter_modules(__path__)
                        if not m.name.startswith("_") and m.name != "cli"))


__all__ = ["Config", "ConfigError", "FcrmInputError", "load_config", "build_rom",
           "modal_analysis", "__version__"]


def __getattr__(name: str):
    # lazy: importing fcrm must not pull numba/scipy for `fcrm --help`
    if name in _FUNCTIONS:
        return getattr(importlib.import_module(_FUNCTIONS[name]), name)
    if name in _submodules() or name == "cli":
        return importlib.import_module(f"fcrm.{name}")
    raise AttributeError(f"module 'fcrm' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(__all__) | set(_submodules()))
