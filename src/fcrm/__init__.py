"""fcrm: nonlinear dynamics and stability of flexible Cartesian robot arms.

Data flows one way: config -> modal / fem -> rom -> analyses (perturbation, simulate, floquet,
continuation) -> envelope -> sweep -> report / plots / cli / explore.
"""

from fcrm.config import Config, ConfigError, load_config
from fcrm.errors import FcrmInputError

__version__ = "0.1.0"

__all__ = ["Config", "ConfigError", "FcrmInputError", "load_config", "build_rom",
           "modal_analysis", "__version__"]


def __getattr__(name: str):
    # lazy: importing fcrm must not pull numba/scipy for `fcrm --help`
    if name == "build_rom":
        from fcrm.rom import build_rom
        return build_rom
    if name == "modal_analysis":
        from fcrm.modal import modal_analysis
        return modal_analysis
    raise AttributeError(name)
