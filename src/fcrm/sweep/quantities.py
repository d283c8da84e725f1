"""Point functions of a sweep and the chunk kernel that evaluates them on a worker.

A quantity maps one validated `Config` (plus its spec parameters) to a float or a 1-D array
over its extra dimensions. It signals a physically unbounded point by raising `Unbounded`
(value NaN, status code 1); a bad combination of config values raises `FcrmInputError`
(code 2); any other exception or a non-finite value is a failure (code 3). A value that is
stored but qualified (e.g. a steady state that did not converge) is returned as
`Flagged(value, NOT_CONVERGED, message)` (code 4); a value beyond a search cap is stored as
the cap with code 5 (CAPPED). The sweep goes on.

The analysis modules are imported lazily inside the quantities so a worker only loads what its
quantity needs.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from fcrm.config import Config
from fcrm.errors import FcrmInputError

OK, UNBOUNDED, INVALID, FAILED, NOT_CONVERGED, CAPPED = 0, 1, 2, 3, 4, 5
STATUS_MEANINGS = "ok unbounded invalid_input failed not_converged capped"
MESSAGE_CHARS = 200


class Unbounded(Exception):  # noqa: N818 - it is a result, not a bug
    """Raised by a quantity that is unbounded at this point: a diverging response, an
    infinite threshold, a multiplier that overflows (stored as NaN, code 1)."""


@dataclass(frozen=True)
class Flagged:
    """A value that is stored together with a non-zero status code and a message."""

    value: Any
    code: int
    message: str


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
                    raise FcrmInputError(f"quantity.{k}: must be an integer >= 1 (got {v!r})")
            elif isinstance(default, str):
                if not isinstance(v, str):
                    raise FcrmInputError(f"quantity.{k}: must be a string (got {v!r})")
            elif isinstance(default, float):
                if not isinstance(v, int | float) or isinstance(v, bool) or not np.isfinite(v):
                    raise FcrmInputError(f"quantity.{k}: must be a finite number (got {v!r})")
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
                      max_chunk_points: int = 64, min_chunk_points: int = 1) -> Quantity:
    """Register a point function under `name` (replaces an existing one of that name).

    func must be a module-level function (it is pickled by reference to worker processes).
    dims: extra dimensions {name: coordinates or callable(base, params)}; a bare sequence
    of names gets coordinates 1..n from a parameter of the same name.
    min/max_chunk_points bound the default chunk size (aim: ~0.25..2 s of work per chunk).
    """
    if not isinstance(dims, dict):
        dims = {d: (lambda b, p, _d=d: range(1, int(p[_d]) + 1)) for d in dims}
    q = Quantity(name=name, func=func, dims=dict(dims), units=units, description=description,
                 params=dict(params or {}), defaults=defaults, check=check,
                 max_chunk_points=max_chunk_points, min_chunk_points=min_chunk_points)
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


def _rom(config: Config):
    """ROM of a config; cached per worker on the parts a ROM depends on (not the excitation)."""
    from fcrm.rom import build_rom

    key = config.model_dump_json(include={"beam", "payload", "damping", "model"})
    rom = _ROM_CACHE.get(key)
    if rom is None:
        rom = build_rom(config)
        if len(_ROM_CACHE) >= 16:
            _ROM_CACHE.pop(next(iter(_ROM_CACHE)))
        _ROM_CACHE[key] = rom
    return rom


def _model(config: Config):
    """Model of config.model.kinematics (cubic ROM or exact model, fcrm.models.build_model);
    cached per worker like _rom (the cache key includes model.kinematics)."""
    if config.model.kinematics == "cubic":
        return _rom(config)
    from fcrm.models import build_model

    key = "model:" + config.model_dump_json(include={"beam", "payload", "damping", "model"})
    m = _ROM_CACHE.get(key)
    if m is None:
        m = build_model(config)
        if len(_ROM_CACHE) >= 16:
            _ROM_CACHE.pop(next(iter(_ROM_CACHE)))
        _ROM_CACHE[key] = m
    return m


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


register_quantity("natural_frequencies", natural_frequencies,
                  {"mode": lambda b, p: np.arange(1, p["modes"] + 1)}, units="Hz",
                  description="natural frequencies of the arm with payload",
                  params={"modes": None}, defaults=_modes_default, check=_check_modes,
                  max_chunk_points=256, min_chunk_points=32)
register_quantity("critical_a0", critical_a0, units="m/s^2",
                  description="principal parametric resonance threshold (first order)",
                  params={"mode": 1}, check=_check_mode, max_chunk_points=64,
                  min_chunk_points=16)
register_quantity("max_multiplier", max_multiplier, units="-",
                  description="largest Floquet multiplier modulus at the axial excitation",
                  max_chunk_points=32, min_chunk_points=16)
register_quantity("envelope_max_multiplier", envelope_max_multiplier, units="-",
                  description="operating envelope: max Floquet multiplier under the drive ripple",
                  max_chunk_points=16, min_chunk_points=4)
register_quantity("envelope_margin", envelope_margin, units="-", params={"margin_cap": 1e3},
                  description="operating envelope: ripple growth factor to instability",
                  max_chunk_points=8, min_chunk_points=2)
register_quantity("envelope_tip_amplitude", envelope_tip_amplitude, units="mm",
                  description="operating envelope: forced tip amplitude from lateral ripple",
                  max_chunk_points=16, min_chunk_points=4)
register_quantity("steady_amplitude", steady_amplitude, units="mm",
                  description="steady-state tip amplitude under the base excitation",
                  params={"initial_tip_m": 1e-3, "max_periods": 5000}, max_chunk_points=4)


# -- chunk kernel (runs on the worker) -------------------------------------------------------

@dataclass(frozen=True)
class ChunkTask:
    """One chunk: its grid position and region, and everything a worker needs to evaluate it."""

    index: tuple[int, ...]
    start: tuple[int, ...]
    values: tuple[tuple[Any, ...], ...]  # axis values of this chunk, one tuple per axis
    keys: tuple[str, ...]
    base: Config
    func: Callable[..., Any]
    params: dict[str, Any]
    extra_shape: tuple[int, ...]

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(v) for v in self.values)

    @property
    def n_points(self) -> int:
        return int(np.prod(self.shape))


@dataclass(frozen=True)
class ChunkResult:
    """Values (chunk shape + extra shape), status codes and messages of one chunk."""

    index: tuple[int, ...]
    values: np.ndarray
    status: np.ndarray
    messages: np.ndarray
    elapsed_s: float


def _message(exc: BaseException) -> str:
    text = " ".join(f"{type(exc).__name__}: {exc}".split())
    return text[:MESSAGE_CHARS]


def compute_chunk(task: ChunkTask) -> ChunkResult:
    """Evaluate every point of a chunk; per-point errors are recorded, never raised."""
    t0 = time.perf_counter()
    shape = task.shape
    values = np.full(shape + task.extra_shape, np.nan)
    status = np.zeros(shape, dtype=np.int8)
    messages = np.full(shape, "", dtype=object)
    for idx in np.ndindex(*shape):
        over = {k: task.values[a][i] for a, (k, i) in enumerate(zip(task.keys, idx, strict=True))}
        try:
            cfg = task.base.with_overrides(over)
            out = task.func(cfg, **task.params)
            flag = out if isinstance(out, Flagged) else None
            v = np.asarray(flag.value if flag else out, dtype=float)
            if v.shape != task.extra_shape:
                raise ValueError(f"quantity returned shape {v.shape}, "
                                 f"expected {task.extra_shape}")
            if not np.all(np.isfinite(v)):
                raise FloatingPointError("non-finite value")
            values[idx] = v
            if flag is not None:
                status[idx], messages[idx] = flag.code, flag.message[:MESSAGE_CHARS]
        except Unbounded as exc:
            status[idx], messages[idx] = UNBOUNDED, _message(exc)
        except FcrmInputError as exc:
            status[idx], messages[idx] = INVALID, _message(exc)
        except Exception as exc:  # noqa: BLE001 - a failing point must not stop the sweep
            status[idx], messages[idx] = FAILED, _message(exc)
    return ChunkResult(task.index, values, status, messages, time.perf_counter() - t0)


def failed_chunk(task: ChunkTask, message: str) -> ChunkResult:
    """Every point of a chunk FAILED (its worker died repeatedly): recorded, not raised."""
    shape = task.shape
    return ChunkResult(task.index, np.full(shape + task.extra_shape, np.nan),
                       np.full(shape, FAILED, dtype=np.int8),
                       np.full(shape, message[:MESSAGE_CHARS], dtype=object), 0.0)
