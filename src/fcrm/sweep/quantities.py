"""The quantities of a sweep: point functions, their block (batched) forms, the registry.

A quantity maps one validated `Config` (plus its spec parameters) to a float or a 1-D array
over its extra dimensions. It signals a physically unbounded point by raising `Unbounded`
(value NaN, status code 1); a bad combination of config values raises `FcrmInputError`
(code 2); any other exception or a non-finite value is a failure (code 3). A value that is
stored but qualified (e.g. a steady state that did not converge) is returned as
`Flagged(value, NOT_CONVERGED, message)` (code 4); a value beyond a search cap is stored as
the cap with code 5 (CAPPED). The sweep goes on.

A quantity may also have a *block* function, block(config, grid, **params) -> Block | None,
that evaluates a whole sub-grid at once: `grid` maps each of the quantity's `vector_keys` that
is an axis of the chunk to its values there (in chunk axis order); the config carries every
other axis value. It returns the values and status codes of the sub-grid, or None to have the
points evaluated one by one (fcrm.sweep.chunks). The built-in blocks are in fcrm.sweep.blocks.

The analysis modules are imported lazily inside the quantities so a worker only loads what its
quantity needs.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from fcrm.config import Config
from fcrm.errors import FcrmInputError, as_written
from fcrm.sweep._docs import doc

OK, UNBOUNDED, INVALID, FAILED, NOT_CONVERGED, CAPPED = 0, 1, 2, 3, 4, 5
STATUS_MEANINGS = "ok unbounded invalid_input failed not_converged capped"
MESSAGE_CHARS = 200


class Unbounded(Exception):  # noqa: N818 - it is a result, not a bug
    """Raised by a quantity that is unbounded at this point (stored as NaN, code 1).

    A diverging response, an infinite threshold, a multiplier that overflows.

    Examples
    --------
    >>> from fcrm.sweep import Unbounded
    >>> def tip_amplitude_mm(config):
    ...     raise Unbounded("the response diverges")
    """


@dataclass(frozen=True)
class Flagged:
    """A value that is stored together with a non-zero status code and a message.

    Parameters
    ----------
    value : Any
        The value stored (in the quantity's units).
    code : int
        Status code (see NOT_CONVERGED, CAPPED, ...).
    message : str
        Why the value is flagged.

    Examples
    --------
    >>> from fcrm.sweep import NOT_CONVERGED, Flagged
    >>> f = Flagged(1.5, NOT_CONVERGED, "steady state not reached in 200 periods")
    """

    value: Any
    code: int
    message: str


@doc.result  # it holds arrays: compared by identity
class Block:
    """Result of a block function on a sub-grid of shape S (the vector axes, in chunk order).

    Parameters
    ----------
    values : numpy.ndarray
        S + extra shape, float (NaN where there is no value), in the quantity's units.
    status : numpy.ndarray
        S, int8 codes as the point function's.
    messages : dict
        {flat index in S (C order): text} for the non-zero statuses.

    Examples
    --------
    >>> import numpy as np
    >>> from fcrm.sweep import Block
    >>> b = Block(np.array([1.0, np.nan]), np.array([0, 1], np.int8), {1: "unbounded"})
    """

    values: np.ndarray
    status: np.ndarray
    messages: dict[int, str] = field(default_factory=dict)


# config keys that change the excitation but not the model (the axes a batched solver sweeps)
EXCITATION_KEYS = ("excitation.axial_frequency", "excitation.axial_amplitude",
                   "excitation.lateral_frequency", "excitation.lateral_amplitude",
                   "drive.traverse_speed", "drive.screw_lead", "drive.pole_pairs")


@dataclass(frozen=True)
class Quantity:
    """A registered point function.

    func(config, **params) -> float | array over `dims`; dims maps each extra dimension to its
    coordinate values, or to a callable (base_config, params) -> coordinate values.
    params holds the allowed spec parameters and their defaults (None: filled by `defaults`).
    """

    name: str
    func: Callable[..., Any]
    dims: dict[str, Sequence | Callable[[Config, dict], Sequence]] = field(default_factory=dict)
    units: str = "-"
    description: str = ""
    params: dict[str, Any] = field(default_factory=dict)
    defaults: Callable[[Config, dict], dict] | None = None
    check: Callable[[Config, dict, tuple[str, ...]], None] | None = None
    max_chunk_points: int = 64
    min_chunk_points: int = 1
    block: Callable[..., Block | None] | str | None = None
    vector_keys: tuple[str, ...] = ()
    cost: Callable[[Config, dict], tuple[float, float]] | None = None

    def validate_params(self, given: dict[str, Any], base: Config,
                        axis_keys: tuple[str, ...]) -> dict[str, Any]:
        """Complete and check the spec's [quantity] parameters (raises FcrmInputError)."""
        out = dict(self.params)
        for k, v in given.items():
            if k not in self.params:
                allowed = ", ".join(["name", *self.params]) or "name"
                raise FcrmInputError(f"quantity.{k}: unknown key for {self.name} "
                                     f"(allowed: {allowed})")
            default = self.params[k]
            if isinstance(default, int) or default is None:
                if not isinstance(v, int) or isinstance(v, bool) or v < 1:
                    raise FcrmInputError(f"quantity.{k}: must be an integer >= 1 "
                                         f"(got {as_written(v)})")
            elif isinstance(default, str):
                if not isinstance(v, str):
                    raise FcrmInputError(f"quantity.{k}: must be a string (got {as_written(v)})")
            elif isinstance(default, float):
                if not isinstance(v, int | float) or isinstance(v, bool) or not np.isfinite(v):
                    raise FcrmInputError(f"quantity.{k}: must be a finite number "
                                         f"(got {as_written(v)})")
                v = float(v)
            out[k] = v
        if self.defaults is not None:
            out = {**out, **{k: v for k, v in self.defaults(base, out).items()
                             if out.get(k) is None}}
        if self.check is not None:
            self.check(base, out, axis_keys)
        return out

    def coords(self, base: Config, params: dict[str, Any]) -> dict[str, np.ndarray]:
        """Coordinate values of the extra dimensions."""
        return {d: np.asarray(c(base, params) if callable(c) else c)
                for d, c in self.dims.items()}


_REGISTRY: dict[str, Quantity] = {}


def register_quantity(name: str, func: Callable[..., Any],
                      dims: dict[str, Any] | Sequence[str] = (), *, units: str = "-",
                      description: str = "", params: dict[str, Any] | None = None,
                      defaults: Callable | None = None, check: Callable | None = None,
                      max_chunk_points: int = 64, min_chunk_points: int = 1,
                      block: Callable | str | None = None, vector_keys: Sequence[str] = (),
                      cost: Callable[[Config, dict], tuple[float, float]] | None = None
                      ) -> Quantity:
    """Register a point function under `name` (replaces an existing one of that name).

    Parameters
    ----------
    name : str
        The quantity's name in specs (``[quantity] name = ...``).
    func : callable
        ``func(config, **params)`` returning the value at one point (raise `Unbounded` or
        return `Flagged` for flagged points); a module-level function (it is pickled by
        reference to worker processes).
    dims : dict or sequence of str
        Extra dimensions {name: coordinates or callable(base, params)}; a bare sequence of
        names gets coordinates 1..n from a parameter of the same name.
    units : str
        Units of the value (stored as attribute), SI or derived (``"mm"``, ``"Hz"``).
    description : str
        One line for ``fcrm sweep --list``.
    params : dict, optional
        The parameters and their defaults.
    defaults : callable, optional
        ``defaults(base, params)`` filling parameters that depend on the base config.
    check : callable, optional
        ``check(base, params)`` validating the parameters (raise FcrmInputError).
    max_chunk_points : int
        Upper bound of the default chunk size of a point quantity.
    min_chunk_points : int
        Lower bound of the default chunk size of a point quantity.
    block : callable or str, optional
        Batched form, ``block(config, grid, **params) -> Block | None`` (a module-level
        function or 'module:function'), vectorising over `vector_keys`; axes not in
        vector_keys are looped over outside it.
    vector_keys : sequence of str
        The config keys the block function vectorises over.
    cost : callable, optional
        ``cost(base, params) -> (seconds per model build, seconds per point)`` of one worker
        core; sets the default chunk shape of a block quantity.

    Returns
    -------
    Quantity
        The registered quantity.

    Examples
    --------
    >>> from fcrm.sweep import register_quantity
    >>> def static_tip_mm(config):  # a module-level function in real use
    ...     from fcrm.gravity import static_equilibrium
    ...     return static_equilibrium(config).tip_mm
    >>> q = register_quantity("static_tip", static_tip_mm, units="mm")  # doctest: +SKIP
    """
    if not isinstance(dims, dict):
        dims = {d: (lambda b, p, _d=d: range(1, int(p[_d]) + 1)) for d in dims}
    q = Quantity(name=name, func=func, dims=dict(dims), units=units, description=description,
                 params=dict(params or {}), defaults=defaults, check=check,
                 max_chunk_points=max_chunk_points, min_chunk_points=min_chunk_points,
                 block=block, vector_keys=tuple(vector_keys), cost=cost)
    _REGISTRY[name] = q
    return q


def get_quantity(name: Any) -> Quantity:
    """The registered quantity `name` (raises FcrmInputError naming the choices)."""
    if not isinstance(name, str) or name not in _REGISTRY:
        raise FcrmInputError(f"quantity.name: unknown quantity {name!r} "
                             f"(choose from {', '.join(quantity_names())})")
    return _REGISTRY[name]


def quantity_names() -> list[str]:
    return sorted(_REGISTRY)


# -- built-in quantities --------------------------------------------------------------------

_ROM_CACHE: dict[str, Any] = {}


def _cached(key: str, build: Callable[[], Any]) -> Any:
    """Per-worker cache of models (the 16 most recently built; the oldest goes first)."""
    m = _ROM_CACHE.get(key)
    if m is None:
        m = build()
        if len(_ROM_CACHE) >= 16:
            _ROM_CACHE.pop(next(iter(_ROM_CACHE)))
        _ROM_CACHE[key] = m
    return m


def _rom(config: Config):
    """ROM of a config; cached per worker on the parts a ROM depends on (not the excitation)."""
    from fcrm.rom import build_rom

    return _cached(config.model_dump_json(exclude={"excitation", "drive"}),
                   lambda: build_rom(config))


def _model(config: Config):
    """Model of config.model.kinematics (cubic ROM or exact model, fcrm.models.build_model);
    cached per worker like _rom (the cache key includes model.kinematics)."""
    if config.model.kinematics == "cubic":
        return _rom(config)
    from fcrm.models import build_model

    return _cached("model:" + config.model_dump_json(exclude={"excitation", "drive"}),
                   lambda: build_model(config))


def natural_frequencies(config: Config, modes: int) -> np.ndarray:
    """Natural frequencies [Hz] of the first `modes` bending modes of the arm with payload."""
    from fcrm.modal import modal_analysis

    return np.asarray(modal_analysis(config, modes=modes).frequencies_hz, dtype=float)


def critical_a0(config: Config, mode: int) -> float:
    """First-order principal parametric threshold of `mode` (1 = fundamental) [m/s^2]:
    a0_c = 4 zeta omega^2 M0_pp / |G_pp|; no threshold (G_pp = 0) -> Unbounded."""
    from fcrm.perturbation import critical_a0 as _crit

    v = float(_crit(_rom(config), mode))
    if not np.isfinite(v):
        raise Unbounded(f"mode {mode} has no parametric threshold (G_pp = 0)")
    return v


def max_multiplier(config: Config) -> float:
    """Largest Floquet multiplier modulus [-] of the trivial state at the config's axial
    excitation (a0 = excitation.axial_amplitude [m/s^2], f = excitation.axial_frequency [Hz]);
    > 1: parametrically unstable. Overflow within one period -> Unbounded."""
    from fcrm.floquet import max_multiplier as _mm

    ex = config.excitation
    v = float(_mm(_rom(config), ex.axial_frequency, ex.axial_amplitude))
    if not np.isfinite(v):
        raise Unbounded("multiplier overflows within one period")
    return v


def steady_amplitude(config: Config, initial_tip_m: float = 1e-3,
                     max_periods: int = 5000) -> float | Flagged:
    """Steady-state tip amplitude [mm] (half peak-to-peak) under the config's harmonic axial
    and lateral base excitation, from an initial tip deflection `initial_tip_m` [m] in mode 1,
    with the model of model.kinematics ("cubic" or the geometrically "exact" one).

    Diverging response -> Unbounded; no periodic orbit within `max_periods` excitation periods
    -> the last amplitude, flagged NOT_CONVERGED.
    """
    from fcrm.simulate import steady_state

    ex = config.excitation
    res = steady_state(_model(config), ex.axial_frequency, ex.axial_amplitude,
                       lateral_amplitude_m_s2=ex.lateral_amplitude,
                       lateral_frequency_hz=ex.lateral_frequency,
                       initial_tip_m=initial_tip_m, max_periods=max_periods)
    return steady_value(res)


def steady_value(res) -> float | Flagged:
    """The stored value of a SteadyState (raises Unbounded for a diverging response)."""
    if not res.bounded or res.tip_amplitude_mm is None:
        raise Unbounded(res.warning or f"response unbounded ({res.status})")
    if not res.converged:
        return Flagged(float(res.tip_amplitude_mm), NOT_CONVERGED,
                       res.warning or "no periodic orbit")
    return float(res.tip_amplitude_mm)


def _envelope_point(config: Config):
    from fcrm.envelope import operating_envelope

    return operating_envelope(config, [config.drive.traverse_speed], [config.payload.mass])


def envelope_max_multiplier(config: Config) -> float:
    """Largest Floquet multiplier modulus [-] over one motor revolution under the whole axial
    ripple spectrum of the drive at drive.traverse_speed [m/s] (> 1: unstable)."""
    v = float(_envelope_point(config).max_multiplier[0, 0])
    if not np.isfinite(v):
        raise Unbounded("multiplier overflows within one period")
    return v


def envelope_margin(config: Config, margin_cap: float = 1e3) -> float | Flagged:
    """Factor [-] by which the drive's whole axial ripple may grow before the straight arm
    turns unstable at drive.traverse_speed; beyond margin_cap: the cap, status CAPPED."""
    from fcrm.envelope import operating_envelope

    env = operating_envelope(config, [config.drive.traverse_speed], [config.payload.mass],
                             margin_cap=margin_cap)
    v = float(env.margin[0, 0])
    if not np.isfinite(v):
        return Flagged(margin_cap, CAPPED, f"margin > {margin_cap:g}")
    return v


def envelope_tip_amplitude(config: Config) -> float:
    """Forced tip amplitude [mm] (half peak-to-peak) from the drive's lateral ripple at
    drive.traverse_speed; unbounded where the straight arm is parametrically unstable."""
    v = float(_envelope_point(config).tip_amplitude_mm[0, 0])
    if not np.isfinite(v):
        raise Unbounded("parametrically unstable: no bounded forced response")
    return v


def _modes_default(base: Config, p: dict) -> dict:
    return {"modes": base.model.modes}


def _check_mode(base: Config, p: dict, axis_keys: tuple[str, ...]) -> None:
    if "model.modes" not in axis_keys and p["mode"] > base.model.modes:
        raise FcrmInputError(f"quantity.mode: must be <= model.modes = {base.model.modes} "
                             f"(got {p['mode']})")


def _check_modes(base: Config, p: dict, axis_keys: tuple[str, ...]) -> None:
    if p["modes"] > 40:
        raise FcrmInputError(f"quantity.modes: must be <= 40 (got {p['modes']})")


def _n_modes(base: Config, p: dict) -> int:
    return int(p.get("modes") or base.model.modes)


def _cost_floquet(base: Config, p: dict) -> tuple[float, float]:
    # one worker core, measured on the paper's arm: ROM ~0.1 s, Floquet point ~2.5 us N^2
    return 0.15, 2.5e-6 * _n_modes(base, p) ** 2


def _cost_model_only(base: Config, p: dict) -> tuple[float, float]:
    return 0.15, 1e-7


def _cost_steady(base: Config, p: dict) -> tuple[float, float]:
    exact = base.model.kinematics == "exact"
    return 0.15, (20.0 if exact else 1.0) * 0.015 * _n_modes(base, p)


def _cost_envelope(base: Config, p: dict) -> tuple[float, float]:
    n = _n_modes(base, p)
    return 0.15, 4e-3 * n * max(1.0, math.log2(p.get("margin_cap", 2.0)) / 4)


_B = "fcrm.sweep.blocks:"
_MODEL_FREE = EXCITATION_KEYS  # quantities of the model alone: one value per model

register_quantity("natural_frequencies", natural_frequencies,
                  {"mode": lambda b, p: np.arange(1, p["modes"] + 1)}, units="Hz",
                  description="natural frequencies of the arm with payload",
                  params={"modes": None}, defaults=_modes_default, check=_check_modes,
                  block=_B + "natural_frequencies_block",
                  vector_keys=_MODEL_FREE, cost=_cost_model_only)
register_quantity("critical_a0", critical_a0, units="m/s^2",
                  description="principal parametric resonance threshold (first order)",
                  params={"mode": 1}, check=_check_mode, block=_B + "critical_a0_block",
                  vector_keys=_MODEL_FREE, cost=_cost_model_only)
register_quantity("max_multiplier", max_multiplier, units="-",
                  description="largest Floquet multiplier modulus at the axial excitation",
                  block=_B + "max_multiplier_block",
                  vector_keys=("excitation.axial_frequency", "excitation.axial_amplitude"),
                  cost=_cost_floquet)
_ENV_KEYS = ("drive.traverse_speed", "payload.mass")
register_quantity("envelope_max_multiplier", envelope_max_multiplier, units="-",
                  description="operating envelope: max Floquet multiplier under the drive ripple",
                  block=_B + "envelope_max_multiplier_block",
                  vector_keys=_ENV_KEYS, cost=_cost_envelope)
register_quantity("envelope_margin", envelope_margin, units="-", params={"margin_cap": 1e3},
                  description="operating envelope: ripple growth factor to instability",
                  block=_B + "envelope_margin_block",
                  vector_keys=_ENV_KEYS, cost=_cost_envelope)
register_quantity("envelope_tip_amplitude", envelope_tip_amplitude, units="mm",
                  description="operating envelope: forced tip amplitude from lateral ripple",
                  block=_B + "envelope_tip_amplitude_block",
                  vector_keys=_ENV_KEYS, cost=_cost_envelope)
register_quantity("steady_amplitude", steady_amplitude, units="mm",
                  description="steady-state tip amplitude under the base excitation",
                  params={"initial_tip_m": 1e-3, "max_periods": 5000},
                  block=_B + "steady_block",
                  vector_keys=("excitation.axial_frequency", "excitation.axial_amplitude",
                               "excitation.lateral_frequency", "excitation.lateral_amplitude"),
                  cost=_cost_steady)
