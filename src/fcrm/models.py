"""One factory for the arm model chosen by `model.kinematics`.

    build_model(config)          # config.model.kinematics == "cubic" (default):
                                 #   fcrm.rom.build_rom -> ReducedOrderModel
                                 # == "exact": fcrm.exact.build_exact_model -> ExactModel

Both models share the linear modes, modal damping, `modes`, `length` [m], `tip_shape`,
`natural_frequencies` [rad/s] / `natural_frequencies_hz` [Hz] and `damping_ratios`; the
time-domain analyses (fcrm.simulate, the sweep quantity steady_amplitude, shooting
continuation) accept either.
"""

from __future__ import annotations

from typing import Any

from fcrm.config import Config
from fcrm.errors import FcrmInputError

KINEMATICS = ("cubic", "exact")


def build_model(config: Config, modes: int | None = None) -> Any:
    """Build the N-mode model of the configured arm, by ``config.model.kinematics``.

    The cubic `ReducedOrderModel` or the geometrically exact `ExactModel`, with N = modes or
    ``config.model.modes``.

    Parameters
    ----------
    config : Config
        The arm; ``model.kinematics`` is "cubic" or "exact".
    modes : int, optional
        Number of modes N (default ``config.model.modes``).

    Returns
    -------
    ReducedOrderModel or ExactModel
        Accepted alike by `fcrm.simulate.simulate`, `steady_state` and shooting continuation.

    Examples
    --------
    >>> import fcrm
    >>> from fcrm.models import build_model
    >>> cfg = fcrm.load_config(overrides={"model.kinematics": "exact", "payload.mass": 0.05})
    >>> model = build_model(cfg, modes=3)
    """
    kin = config.model.kinematics
    if kin == "exact":
        from fcrm.exact.model import build_exact_model

        return build_exact_model(config, modes=modes)
    if kin == "cubic":
        from fcrm.rom import build_rom

        return build_rom(config, modes=modes)
    raise FcrmInputError(f"model.kinematics: must be one of {', '.join(KINEMATICS)} "
                         f"(got {kin!r})")


def is_exact(model: Any) -> bool:
    """Tell whether a model is the geometrically exact one.

    Parameters
    ----------
    model : ReducedOrderModel or ExactModel
        A model from `build_model`.

    Returns
    -------
    bool
        True for fcrm.exact.ExactModel.

    Examples
    --------
    >>> from fcrm import build_rom, load_config
    >>> from fcrm.models import is_exact
    >>> is_exact(build_rom(load_config(), modes=1))
    False
    """
    from fcrm.exact.model import ExactModel

    return isinstance(model, ExactModel)


def kinematics_of(model: Any) -> str:
    """Name the kinematics of a model.

    Parameters
    ----------
    model : ReducedOrderModel or ExactModel
        The cubic or the exact model (`build_model` builds either).

    Returns
    -------
    str
        "exact" or "cubic".

    Examples
    --------
    >>> from fcrm import build_rom, load_config
    >>> from fcrm.models import kinematics_of
    >>> kinematics_of(build_rom(load_config(), modes=1))
    'cubic'
    """
    return "exact" if is_exact(model) else "cubic"
