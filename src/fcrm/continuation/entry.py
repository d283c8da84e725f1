"""The continuation entry points: continue_branch, continuation_diagram and
trace_parametric_resonance (see fcrm.continuation for methods and parameters)."""

from __future__ import annotations

from typing import Any

import numpy as np

from fcrm._docfill import docfill
from fcrm.continuation.analysis import (
    EXACT_NEEDS_SHOOTING,
    Method,
    _check_range,
    _Driver,
    make_problem,
)
from fcrm.continuation.hb import HarmonicBalance
from fcrm.continuation.model import Excitation, linear_frequencies_hz
from fcrm.continuation.palc import PalcOptions
from fcrm.continuation.results import Branch, ContinuationResult, SpecialPoint
from fcrm.continuation.shooting import Shooting
from fcrm.errors import FcrmInputError, as_written
from fcrm.excitation import BaseMotion
from fcrm.rom_types import ReducedOrderModel

# the Parameters the entry points share, worded once
doc = docfill(problem="""\
rom : ReducedOrderModel
    The N-mode model (`fcrm.rom.build_rom`).
method : HarmonicBalance or Shooting
    Discretisation of the periodic solutions.
parameter : str
    The continuation parameter: ``"excitation.axial_frequency"`` [Hz],
    ``"excitation.axial_amplitude"`` [m/s^2], the lateral ones, or ``"payload.mass"``
    [kg].
range : tuple of float
    (lo, hi) of the parameter, in its unit.
config : Config, optional
    Source of the fixed excitation and of the payload (default: the paper's arm).
excitation : str or BaseMotion, optional
    ``"axial"`` or ``"lateral"`` (default from the parameter), or the fixed excitation as
    a `fcrm.excitation.BaseMotion` of one zero-phase harmonic (e.g.
    ``fcrm.excitation.axial(a0_m_s2=12.6, frequency_hz=8.4)``; `Excitation.from_motion`)
    in place of direction, amplitude_m_s2 and frequency_hz.
amplitude_m_s2 : float, optional
    Fixed excitation amplitude [m/s^2] (default from config.excitation).
frequency_hz : float, optional
    Fixed excitation frequency [Hz] (default from config.excitation).""", stops="""\
options : PalcOptions, optional
    Pseudo-arclength continuation settings.
max_tip_mm : float, optional
    Stop a branch above this tip amplitude [mm] (default L/2).
n_scan : int
    Points of the scan of the trivial branch for its branch points.""", diagram_returns="""
Returns
-------
ContinuationResult
    The branches (the trivial one first) and their special points.""",
    arm='>>> import fcrm\n'
        '>>> rom = fcrm.build_rom(fcrm.load_config(overrides={"payload.mass": 0.05}), modes=2)')


def _driver(rom, method, parameter, range, config, excitation, amplitude_m_s2, frequency_hz,
            options, max_tip_mm) -> _Driver:
    from fcrm.models import is_exact

    if is_exact(rom):
        if not isinstance(method, Shooting):  # no tensor form of the exact model for HB
            raise FcrmInputError(EXACT_NEEDS_SHOOTING)
    elif not isinstance(rom, ReducedOrderModel):
        raise FcrmInputError("rom: must be a ReducedOrderModel or an exact model "
                             "(fcrm.models.build_model)")
    rng = _check_range(parameter, range)
    if excitation is not None and not isinstance(excitation, str):  # a BaseMotion
        if amplitude_m_s2 is not None or frequency_hz is not None:
            raise FcrmInputError("excitation: give a BaseMotion or amplitude_m_s2 / "
                                 "frequency_hz, not both")
        ex = Excitation.from_motion(excitation)
        excitation, amplitude_m_s2, frequency_hz = ex.direction, ex.amplitude_m_s2, \
            ex.frequency_hz
    pb = make_problem(rom, parameter, config=config, direction=excitation,
                      amplitude_m_s2=amplitude_m_s2, frequency_hz=frequency_hz)
    return _Driver(pb, method, rng, options, max_tip_mm)


@doc
def continue_branch(rom: ReducedOrderModel, method: Method = HarmonicBalance(harmonics=5),
                    parameter: str = "excitation.axial_frequency",
                    range: tuple[float, float] = (1.0, 2.0), *, config: Any = None,
                    excitation: str | BaseMotion | None = None,
                    amplitude_m_s2: float | None = None,
                    frequency_hz: float | None = None, start: np.ndarray | None = None,
                    start_parameter: float | None = None, direction: int = 1,
                    options: PalcOptions | None = None, max_tip_mm: float | None = None,
                    n_scan: int = 201, settle_periods: int = 0) -> Branch:
    """Continue one branch of periodic solutions in `parameter` over `range`.

    The fixed excitation is `excitation` ("axial" | "lateral", default from the parameter)
    with amplitude [m/s^2] and frequency [Hz] from the arguments or config.excitation.
    Start: `start` (HB coefficients (2H+1, N) [m kg^0.5] or shooting state (2N,)) at
    `start_parameter`; else under lateral forcing the linear response at the range end
    (direction +1: lo, -1: hi); else the first branch point of the trivial solution q = 0 in
    the range. Stops at the range boundary, at max_tip_mm (default L/2), or on return to q = 0.
    Under gravity (a model built with [gravity]) q is the motion about the static
    equilibrium; with a sag the axial ripple forces the arm (start: the linear response, as
    under lateral forcing) and the response period is the excitation period.

    A given start is any orbit the user knows, e.g. an asymmetric one of a symmetric system
    (which the default starts never reach): with Shooting, `start` may be any initial state
    (q, q') [m kg^0.5, m kg^0.5/s] in the orbit's basin and `settle_periods` > 0 first
    integrates it over that many response periods (the period map, so a stable orbit is
    approached) before Newton converges it.

    Parameters
    ----------
    %(problem)s
    start : numpy.ndarray, optional
        HB coefficients (2H+1, N) [m kg^0.5] or shooting state (2N,) of a known orbit.
    start_parameter : float, optional
        Parameter value of `start`.
    direction : int
        +1: from lo upwards, -1: from hi downwards.
    %(stops)s
    settle_periods : int
        With Shooting, response periods `start` is integrated over before Newton.

    Returns
    -------
    Branch
        Parameter, tip amplitude [mm], Floquet multipliers and stability along the branch,
        its special points and why it stopped.

    Raises
    ------
    FcrmInputError
        When a given start's Newton fails.

    Examples
    --------
    >>> import fcrm
    >>> from fcrm.continuation import HarmonicBalance, continue_branch
    >>> rom = fcrm.build_rom(fcrm.load_config(overrides={"payload.mass": 0.05}), modes=2)
    >>> br = continue_branch(rom, HarmonicBalance(harmonics=3), "excitation.axial_frequency",
    ...                      (8.2, 8.6), amplitude_m_s2=12.6, n_scan=41, max_tip_mm=20.0)
    >>> print(f"from {br.parameter[0]:.3f} Hz, stopped: {br.stop}")
    from 8.284 Hz, stopped: max_tip_amplitude
    """
    d = _driver(rom, method, parameter, range, config, excitation, amplitude_m_s2,
                frequency_hz, options, max_tip_mm)
    if direction not in (1, -1):
        raise FcrmInputError(f"direction: must be +1 or -1 (got {direction!r})")
    if start is not None:
        lam0 = d.lo if start_parameter is None else float(start_parameter)
        if not d.lo <= lam0 <= d.hi:
            raise FcrmInputError(f"start_parameter: must lie in the range (got {lam0})")
        y0 = _check_start(d, start, settle_periods)
        if settle_periods:
            k = 0  # (`range` is an argument here)
            while k < settle_periods and np.all(np.isfinite(y0)):  # a stable orbit attracts
                y0, k = d.sys.integrate(y0, lam0, var=False)[0], k + 1
            if not np.all(np.isfinite(y0)):
                raise FcrmInputError(f"start: the response diverged within settle_periods = "
                                     f"{settle_periods} (unbounded at {d.problem.parameter} "
                                     f"= {lam0:g})")
        return d.from_state(d.sys.pack(y0), lam0, 1, direction)[0]
    if settle_periods:
        raise FcrmInputError("settle_periods: needs a start state (start=...)")
    if d.problem.excitation.forced:  # lateral, or axial on a sag under gravity
        lam0 = d.lo if direction > 0 else d.hi
        return d.from_state(d.sys.initial_guess_linear(lam0), lam0, 1, direction)[0]
    _, _, starts = d.trivial(n_scan)
    if not starts:
        raise FcrmInputError(f"range: no branch point of the trivial solution in "
                             f"{d.lo:g} .. {d.hi:g} (q = 0 is the only branch found)")
    lam, v = starts[0] if direction > 0 else starts[-1]
    return d.from_branch_point(lam, v, 1)[0]


def _check_start(d: _Driver, start: Any, settle_periods: Any) -> np.ndarray:
    """The user's start as a float array of the method's layout, validated."""
    if not isinstance(settle_periods, int | np.integer) or isinstance(settle_periods, bool) \
            or settle_periods < 0:
        raise FcrmInputError(f"settle_periods: must be an integer >= 0 "
                             f"(got {as_written(settle_periods)})")
    shooting = isinstance(d.method, Shooting)
    if settle_periods and not shooting:
        raise FcrmInputError("settle_periods: needs method=Shooting(...) (harmonic balance "
                             "starts from coefficients)")
    N = d.problem.rom.modes
    shape = (2 * N,) if shooting else (d.sys.K, N)
    what = "state (q, q')" if shooting else "harmonic coefficients [a0, a1, b1, ...] x modes"
    try:
        y0 = np.array(start, dtype=float)
    except (TypeError, ValueError):
        raise FcrmInputError(f"start: must be an array of numbers (got {start!r})") from None
    if y0.shape != shape:
        raise FcrmInputError(f"start: must be the {what} of shape {shape} (got shape "
                             f"{y0.shape})")
    if not np.all(np.isfinite(y0)):
        raise FcrmInputError("start: must be finite")
    return y0


# the keywords of continue_branch again (duplicates: the same public signature, on purpose)
@doc
def continuation_diagram(rom: ReducedOrderModel, method: Method = HarmonicBalance(harmonics=5),
                         parameter: str = "excitation.axial_frequency",
                         range: tuple[float, float] = (1.0, 2.0), *, config: Any = None,
                         excitation: str | BaseMotion | None = None,
                         amplitude_m_s2: float | None = None,
                         frequency_hz: float | None = None, options: PalcOptions | None = None,
                         max_tip_mm: float | None = None, n_scan: int = 201
                         ) -> ContinuationResult:
    """Continue every branch of periodic solutions over `range`.

    Under axial excitation the trivial branch q = 0 (with its
    Floquet stability on n_scan points and its branch points) and each nontrivial branch
    started from a branch point (a branch that ends on q = 0 at a later branch point uses
    that one up); under lateral forcing, or axial ripple on a sag under gravity, the branch
    from the linear response at the range start. Branch 0 is the trivial branch where there
    is one. Under gravity every branch is about the static equilibrium.

    Parameters
    ----------
    %(problem)s
    %(stops, diagram_returns)s

    %(ex_arm)s
    >>> from fcrm.continuation import HarmonicBalance, continuation_diagram
    >>> res = continuation_diagram(rom, HarmonicBalance(harmonics=3),
    ...                            "excitation.axial_frequency", (8.2, 8.6),
    ...                            amplitude_m_s2=12.6, n_scan=41, max_tip_mm=20.0)
    >>> print([f"{p.type} at {p.parameter:.3f} Hz" for p in res.special_points])
    ['branch_point at 8.284 Hz', 'branch_point at 8.473 Hz']
    """
    d = _driver(rom, method, parameter, range, config, excitation, amplitude_m_s2,
                frequency_hz, options, max_tip_mm)
    branches: list[Branch] = []
    specials: list[SpecialPoint] = []
    if d.problem.excitation.forced:  # lateral, or axial on a sag under gravity
        b, sp, _ = d.from_state(d.sys.initial_guess_linear(d.lo), d.lo, 0)
        branches.append(b)
        specials += sp
    else:
        tb, sp, starts = d.trivial(n_scan)
        branches.append(tb)
        specials += sp
        used = [False] * len(starts)
        for i, (lam, v) in enumerate(starts):
            if used[i]:
                continue
            used[i] = True
            b, sp, why = d.from_branch_point(lam, v, len(branches))
            branches.append(b)
            specials += sp
            if why == "trivial_solution":
                end = b.parameter[-1]
                j = int(np.argmin([abs(s[0] - end) if not used[k] else np.inf
                                   for k, s in enumerate(starts)])) if not all(used) else -1
                if j >= 0:
                    used[j] = True
    ex = d.problem.excitation
    meta = {"method": d.method_name, "excitation": ex.direction,
            "amplitude_m_s2": ex.amplitude_m_s2, "modes": rom.modes,
            "harmonics": getattr(method, "harmonics", None),
            "range": [d.lo, d.hi], "max_tip_mm": d.max_tip}
    if not d.problem.parameter.endswith("_frequency"):
        meta["frequency_hz"] = ex.frequency_hz
    return ContinuationResult(d.problem.parameter, tuple(branches), tuple(specials), meta)


@doc
def trace_parametric_resonance(rom: ReducedOrderModel, mode: int, a0_m_s2: float,
                               range_hz: tuple[float, float] | None = None, *,
                               method: Method = HarmonicBalance(harmonics=5),
                               options: PalcOptions | None = None,
                               max_tip_mm: float | None = None, n_scan: int = 201
                               ) -> ContinuationResult:
    """Trace the principal parametric resonance of `mode` under Rx'' = a0 cos(2 pi f t).

    The trivial branch, its branch points (the transition curve at a0 [m/s^2]) and the
    nontrivial branches started from them.

    Parameters
    ----------
    rom : ReducedOrderModel
        The N-mode model (`fcrm.rom.build_rom`).
    mode : int
        Mode number, 1-based.
    a0_m_s2 : float
        Axial base acceleration amplitude [m/s^2].
    range_hz : tuple of float, optional
        Excitation frequency range [Hz] (default 2 f_mode (1 +- 5 %)).
    method : HarmonicBalance or Shooting
        Discretisation of the periodic solutions.
    %(stops, diagram_returns)s

    %(ex_arm)s
    >>> from fcrm.continuation import HarmonicBalance, trace_parametric_resonance
    >>> res = trace_parametric_resonance(rom, 1, 12.6, (8.2, 8.6), n_scan=41,
    ...                                  method=HarmonicBalance(harmonics=3), max_tip_mm=20.0)
    >>> kinds = [p.type for p in res.special_points]
    """
    if not isinstance(mode, int | np.integer) or not 1 <= mode <= rom.modes:
        raise FcrmInputError(f"mode: must be an integer in 1..{rom.modes} (got {as_written(mode)})")
    if range_hz is None:
        f2 = 2 * linear_frequencies_hz(rom)[mode - 1]  # about the equilibrium under gravity
        range_hz = (0.95 * f2, 1.05 * f2)
    return continuation_diagram(rom, method, "excitation.axial_frequency", range_hz,
                                excitation="axial", amplitude_m_s2=a0_m_s2, options=options,
                                max_tip_mm=max_tip_mm, n_scan=n_scan)
