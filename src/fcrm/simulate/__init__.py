"""Direct time simulation of the nonlinear N-mode arm model (numba-compiled).

Public API: `simulate`, `steady_state`, `frequency_sweep`, the base-motion builders and the
compiled integrators (`dopri5`, `rk4`, `rk4_batch`).

`simulate`, `steady_state` and `frequency_sweep` take either model of `fcrm.models.
build_model`: the cubic `ReducedOrderModel` (fcrm.simulate.core / steady / sweep) or the
geometrically exact `fcrm.exact.ExactModel` (fcrm.simulate.exact_path: exact tip deflection
y(L), divergence on the tip rotation ``|theta(L)| > theta_limit_rad = pi``), with the same
arguments and result types.
"""

from __future__ import annotations

import functools
import sys

from fcrm.excitation.motion import (
    BaseMotion,
    harmonic,
    harmonic_axial,
    harmonic_lateral,
    harmonic_parts,
    point_to_point,
)
from fcrm.simulate import core as _core
from fcrm.simulate import steady as _steady
from fcrm.simulate import sweep as _sweep
from fcrm.simulate.core import SimulationResult
from fcrm.simulate.integrators import dop853, dopri5, rk4, rk4_batch
from fcrm.simulate.steady import SteadyState
from fcrm.simulate.sweep import FrequencySweep

_EXACT_NOTE = """
    Model: a cubic ReducedOrderModel or a geometrically exact fcrm.exact.ExactModel (then
    integrated by fcrm.simulate.exact_path, tip deflection = exact y(L); extra keyword
    theta_limit_rad [rad], default pi, stops a run whose tip rotation exceeds it)."""


_EXCITATION_NOTE = """
    Excitation: instead of (frequency_hz, a0_m_s2, lateral_amplitude_m_s2,
    lateral_frequency_hz), a fcrm.excitation.BaseMotion of at most one axial and one lateral
    harmonic, e.g. ``steady_state(rom, fcrm.excitation.axial(a0_m_s2=25.0,
    frequency_hz=14.1))`` (or excitation=...)."""


def _is_exact(model) -> bool:
    # an ExactModel can only exist once fcrm.exact.model is loaded: cubic callers never
    # import it
    if "fcrm.exact.model" not in sys.modules:
        return False
    from fcrm.models import is_exact

    return is_exact(model)


def _excitation_args(args: tuple, kwargs: dict) -> tuple[tuple, dict]:
    # steady_state also takes the one excitation form (a fcrm.excitation.BaseMotion, second
    # argument or excitation=) in place of (frequency_hz, a0_m_s2, lateral_...)
    exc = kwargs.pop("excitation", None)
    if exc is None and args and isinstance(args[0], BaseMotion):
        exc, args = args[0], args[1:]
    if exc is None:
        return args, kwargs
    f, a0, al, fl = harmonic_parts(exc)
    kwargs.update(lateral_amplitude_m_s2=al, lateral_frequency_hz=fl)
    return (f, a0, *args), kwargs


def _dispatch(cubic, exact_name: str):
    @functools.wraps(cubic)
    def run(model, *args, **kwargs):
        if exact_name == "steady_state_exact_model":
            args, kwargs = _excitation_args(args, kwargs)
        if _is_exact(model):
            from fcrm.simulate import exact_path

            return getattr(exact_path, exact_name)(model, *args, **kwargs)
        return cubic(model, *args, **kwargs)

    run.__doc__ = _with_notes(cubic.__doc__ or "", _EXACT_NOTE + (
        "\n" + _EXCITATION_NOTE if exact_name == "steady_state_exact_model" else ""))
    run.__module__ = __name__
    return run


def _with_notes(doc: str, notes: str) -> str:
    # numpydoc's section order puts Notes before Examples; the closing quotes stay last
    head = "    Notes\n    -----"
    if head in doc:  # the function has Notes already: these open them
        return doc.replace(head, head + notes + "\n", 1)
    block = head + notes + "\n\n"
    i = doc.find("    Examples\n    --------")
    return doc[:i] + block + doc[i:] if i >= 0 else doc.rstrip() + "\n\n" + block


simulate = _dispatch(_core.simulate, "simulate_exact_model")
steady_state = _dispatch(_steady.steady_state, "steady_state_exact_model")
frequency_sweep = _dispatch(_sweep.frequency_sweep, "frequency_sweep_exact_model")

__all__ = ["BaseMotion", "FrequencySweep", "SimulationResult", "SteadyState", "dop853", "dopri5",
           "frequency_sweep", "harmonic", "harmonic_axial", "harmonic_lateral",
           "point_to_point", "rk4", "rk4_batch", "simulate", "steady_state"]
