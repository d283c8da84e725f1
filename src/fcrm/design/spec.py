"""The design spec: fixed arm keys, design variables, requirements, objectives (TOML)."""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from fcrm.config import DIMENSIONS, SHAPES, Config, ConfigError, load_config, read_toml
from fcrm.design.ripple import MARGIN_CAP
from fcrm.errors import FcrmInputError

# requirement name: (sense, the quantity, unit); "min": value >= limit, "max": value <= limit
REQUIREMENTS = {
    "min_frequency_hz": ("min", "first natural frequency at the heaviest payload", "Hz"),
    "max_residual_mm": ("max", "residual tip vibration after the move", "mm"),
    "max_sag_mm": ("max", "static tip sag under the mounting's gravity", "mm"),
    "min_buckling_factor": ("min", "buckling load factor", "-"),
    "min_stress_safety_factor": ("min", "root stress safety factor", "-"),
    "min_ripple_margin": ("min", "envelope margin of the drive's ripple over payloads x speeds",
                          "-"),
    "max_settling_time_s": ("max", "settling time after the move, with the recommended shaper",
                            "s"),
}
NOT_YET: tuple[str, ...] = ()
RANGES = ("payloads", "speeds", "move", "settling_band_mm")
SETTLING_FRACTION = 0.05  # default band: 5 % of the unshaped move's residual
OBJECTIVES = ("mass", "cycle_time")


class DesignError(FcrmInputError):
    """A bad design spec or an infeasible problem (one line naming the key).

    Examples
    --------
    >>> from fcrm.design import DesignError
    >>> issubclass(DesignError, ValueError)
    True
    """


@dataclass(frozen=True)
class Variable:
    """One design variable: a config key with bounds [lo, hi] or a list of choices.

    Parameters
    ----------
    key : str
        The config key, as ``--set`` takes it (``beam.thickness``, ``beam.section``, ...).
    bounds : tuple of float, optional
        The range [lo, hi] of a continuous variable, in the key's SI unit (lo < hi).
    choices : tuple, default ()
        The values of a discrete variable (numbers in the key's SI unit, or names).

    Examples
    --------
    >>> from fcrm.design.spec import Variable
    >>> Variable("beam.thickness", bounds=(0.001, 0.01)).continuous
    True
    """

    key: str
    bounds: tuple[float, float] | None = None
    choices: tuple[Any, ...] = ()

    @property
    def continuous(self) -> bool:
        """True for a [lo, hi] range.

        Examples
        --------
        >>> from fcrm.design.spec import Variable
        >>> Variable("beam.section", choices=("rect", "round_tube")).continuous
        False
        """
        return self.bounds is not None


@dataclass(frozen=True)
class DesignSpec:
    """A parsed, validated design spec (see `parse_design_spec`).

    Parameters
    ----------
    arm : dict
        The fixed config keys of the ``[arm]`` table (as ``--set``).
    variables : tuple of Variable
        The design variables.
    requirements : dict
        Requirement name: limit, in the requirement's unit (``min_frequency_hz`` [Hz],
        ``max_residual_mm`` [mm], ...; docs/design.md).
    payloads_kg : tuple of float
        The payload masses every design must meet the requirements at [kg].
    speeds_m_s : tuple of float
        The traverse speeds of the ripple margin [m/s].
    move : dict
        The point-to-point move: ``distance_m`` [m], ``max_accel_m_s2`` [m/s^2] and optionally
        ``max_speed_m_s`` [m/s] (empty where no requirement needs a move).
    objectives : tuple of str, default ("mass",)
        What is minimised: ``mass`` and optionally ``cycle_time``.
    base : Config, optional
        The arm the variables change (default: the default config with the ``[arm]`` keys).
    settling_band_mm : float, optional
        Tip band of the settling time [mm] (None: 5 % of the unshaped move's residual).

    Examples
    --------
    >>> from fcrm.design import parse_design_spec
    >>> spec = parse_design_spec({"variables": {"beam.thickness": [0.001, 0.01]},
    ...                           "requirements": {"min_frequency_hz": 8.0}})
    >>> spec.objectives
    ('mass',)
    """

    arm: dict[str, Any]
    variables: tuple[Variable, ...]
    requirements: dict[str, float]
    payloads_kg: tuple[float, ...]
    speeds_m_s: tuple[float, ...]
    move: dict[str, float]
    objectives: tuple[str, ...] = ("mass",)
    base: Config = field(default_factory=load_config)
    settling_band_mm: float | None = None

    @property
    def continuous(self) -> tuple[Variable, ...]:
        """The [lo, hi] variables.

        Examples
        --------
        >>> from fcrm.design import parse_design_spec
        >>> spec = parse_design_spec({"variables": {"beam.thickness": [0.001, 0.01],
        ...                                         "beam.section": ["rect", "round_bar"]}})
        >>> [v.key for v in spec.continuous]
        ['beam.thickness']
        """
        return tuple(v for v in self.variables if v.continuous)

    def combinations(self) -> list[dict[str, Any]]:
        """Every combination of the discrete choices (one empty dict if there are none).

        Returns
        -------
        list of dict
            Config key: value, one dict per combination.

        Examples
        --------
        >>> from fcrm.design import parse_design_spec
        >>> spec = parse_design_spec({"variables": {"beam.thickness": [0.001, 0.01],
        ...                                         "beam.section": ["rect", "round_bar"]}})
        >>> spec.combinations()
        [{'beam.section': 'rect'}, {'beam.section': 'round_bar'}]
        """
        disc = [v for v in self.variables if not v.continuous]
        return [dict(zip([v.key for v in disc], c, strict=True))
                for c in itertools.product(*[v.choices for v in disc])]

    def config(self, values: dict[str, Any]) -> Config:
        """The arm of one design: the base, the fixed [arm] keys and the variables' values.

        Section dimensions that do not apply to the chosen section are left out.

        Parameters
        ----------
        values : dict
            Config key: value of each design variable (SI units).

        Returns
        -------
        Config
            The design's arm.

        Examples
        --------
        >>> from fcrm.design import parse_design_spec
        >>> spec = parse_design_spec({"variables": {"beam.thickness": [0.001, 0.01]}})
        >>> print(f"{spec.config({'beam.thickness': 0.004}).beam.thickness * 1e3:g} mm")
        4 mm
        """
        over = {**self.arm, **values}
        shape = over.get("beam.section", self.base.beam.shape or "rect")
        dims = set(DIMENSIONS.get(shape, ()))
        over = {k: v for k, v in over.items()
                if not (k.startswith("beam.") and k[5:] in _ALL_DIMS and k[5:] not in dims)}
        return self.base.with_overrides(over)


_ALL_DIMS = ("width", "thickness", "height", "wall", "diameter")


def _grid(name: str, v: Any) -> tuple[float, ...]:
    if not (isinstance(v, list) and len(v) == 3 and all(isinstance(x, int | float)
                                                        for x in v)):
        raise DesignError(f"requirements.{name}: must be [lo, hi, n] (got {v!r})")
    lo, hi, n = float(v[0]), float(v[1]), v[2]
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 <= lo <= hi) or int(n) != n or n < 1:
        raise DesignError(f"requirements.{name}: needs 0 <= lo <= hi and an integer n >= 1 "
                          f"(got {v!r})")
    n = int(n)
    if n == 1 or lo == hi:
        return (lo,) if lo == hi or n == 1 else (lo, hi)
    return tuple(lo + (hi - lo) * i / (n - 1) for i in range(n))


def _variable(key: str, v: Any) -> Variable:
    if not isinstance(v, list) or not v:
        raise DesignError(f"variables.{key}: must be [lo, hi] or a non-empty list of choices "
                          f"(got {v!r})")
    if len(v) == 2 and all(isinstance(x, int | float) and not isinstance(x, bool) for x in v):
        lo, hi = float(v[0]), float(v[1])
        if not (math.isfinite(lo) and math.isfinite(hi)) or not lo < hi:
            raise DesignError(f"variables.{key}: empty bounds [{v[0]}, {v[1]}] (need lo < hi)")
        return Variable(key, bounds=(lo, hi))
    if len(set(map(repr, v))) != len(v):
        raise DesignError(f"variables.{key}: repeated choices in {v!r}")
    return Variable(key, choices=tuple(v))


def parse_design_spec(data: dict[str, Any] | str | Path) -> DesignSpec:
    """Parse and validate a design spec (a TOML file or its tables).

    Parameters
    ----------
    data : dict or str or Path
        Tables ``[arm]`` (fixed config keys, as ``--set``), ``[variables]`` (config key:
        ``[lo, hi]`` or a list of choices), ``[requirements]`` (each optional: see
        docs/design.md; ``payloads = [lo, hi, n]`` kg, ``speeds = [lo, hi, n]`` m/s,
        ``move = {distance_m, max_accel_m_s2}``), ``[objectives]`` (``minimise = ["mass"]``
        or ``["mass", "cycle_time"]``).

    Returns
    -------
    DesignSpec
        The validated spec.

    Raises
    ------
    DesignError
        One line naming the table and key: unknown key, empty bounds, an unknown material or
        shape, a requirement that does not exist or is not supported yet.

    Examples
    --------
    >>> from fcrm.design import DesignError, parse_design_spec
    >>> try:
    ...     parse_design_spec({"variables": {"beam.thickness": [0.01, 0.001]}})
    ... except DesignError as exc:
    ...     print(exc)
    variables.beam.thickness: empty bounds [0.01, 0.001] (need lo < hi)
    """
    if not isinstance(data, dict):
        data = read_toml(data, "spec", DesignError)
    for table in data:
        if table not in ("arm", "variables", "requirements", "objectives"):
            raise DesignError(f"{table}: unknown table (arm, variables, requirements, "
                              f"objectives)")
    arm = dict(data.get("arm", {}))
    try:
        base = load_config(overrides=arm)
    except ConfigError as exc:
        raise DesignError(f"arm: {exc}") from None
    raw_vars = data.get("variables", {})
    if not raw_vars:
        raise DesignError("variables: give at least one design variable")
    variables = tuple(_variable(k, v) for k, v in raw_vars.items())
    for var in variables:  # every key and value is one the config takes
        _check_variable(base, var)
    req = dict(data.get("requirements", {}))
    for name in req:
        if name in NOT_YET:
            raise DesignError(f"requirement {name}: not supported yet")
        if name not in REQUIREMENTS and name not in RANGES:
            raise DesignError(f"requirements.{name}: unknown requirement (known: "
                              f"{', '.join([*REQUIREMENTS, *RANGES])})")
    limits = {}
    for name in REQUIREMENTS:
        if name in req:
            v = req[name]
            if isinstance(v, bool) or not isinstance(v, int | float) or not (
                    math.isfinite(v) and v > 0):
                raise DesignError(f"requirements.{name}: must be a number > 0 (got {v!r})")
            limits[name] = float(v)
    if "min_ripple_margin" in limits and not limits["min_ripple_margin"] < MARGIN_CAP:
        raise DesignError(f"requirements.min_ripple_margin: must be below the envelope's "
                          f"margin cap {MARGIN_CAP:g} (got {limits['min_ripple_margin']:g})")
    payloads = _grid("payloads", req["payloads"]) if "payloads" in req else (
        base.payload.mass,)
    speeds = _grid("speeds", req["speeds"]) if "speeds" in req else (
        base.drive.traverse_speed,)
    if "min_ripple_margin" in limits and min(speeds) <= 0:
        raise DesignError(f"requirements.speeds: traverse speeds must be > 0 m/s for the "
                          f"ripple margin (got {min(speeds):g})")
    move = req.get("move", {})
    if not isinstance(move, dict) or set(move) - {"distance_m", "max_accel_m_s2",
                                                  "max_speed_m_s", "direction_deg"}:
        raise DesignError(f"requirements.move: must be {{distance_m, max_accel_m_s2}} "
                          f"(optional max_speed_m_s, direction_deg) (got {move!r})")
    for k, v in move.items():
        lo_ok = (lambda x: 0 <= x <= 90) if k == "direction_deg" else (lambda x: x > 0)
        if isinstance(v, bool) or not isinstance(v, int | float) or not (
                math.isfinite(v) and lo_ok(v)):
            want = "in [0, 90] deg" if k == "direction_deg" else "a number > 0"
            raise DesignError(f"requirements.move.{k}: must be {want} (got {v!r})")
    if move.get("direction_deg", 0.0) != 0.0 and base.model.planes != 2:
        raise DesignError("requirements.move.direction_deg: a move out of the plane needs "
                          "the arm in both planes ([arm] \"model.planes\" = 2)")
    if base.model.twist:
        raise DesignError("arm.model.twist: the design takes both bending planes "
                          "(\"model.planes\" = 2) but not the twist; leave it false")
    if base.model.planes == 2 and base.gravity.active:
        raise DesignError("arm.gravity: the design in both planes runs without gravity so far "
                          "(the turned arm's sag would act in the wrong plane)")
    objectives = data.get("objectives", {}).get("minimise", ["mass"])
    if not (isinstance(objectives, list) and 1 <= len(objectives) <= 2
            and all(o in OBJECTIVES for o in objectives) and len(set(objectives)) ==
            len(objectives)):
        raise DesignError(f"objectives.minimise: one or two of {', '.join(OBJECTIVES)} "
                          f"(got {objectives!r})")
    band = req.get("settling_band_mm")
    if band is not None and (isinstance(band, bool) or not isinstance(band, int | float)
                             or not (math.isfinite(band) and band > 0)):
        raise DesignError(f"requirements.settling_band_mm: must be a number > 0 (got {band!r})")
    needs_move = ("max_residual_mm" in limits or "cycle_time" in objectives
                  or "min_stress_safety_factor" in limits or "max_settling_time_s" in limits)
    if needs_move and not {"distance_m", "max_accel_m_s2"} <= set(move):
        raise DesignError("requirements.move: give distance_m and max_accel_m_s2 (the "
                          "residual, the settling time, the stress and the cycle time are "
                          "those of the move)")
    return DesignSpec(arm, variables, limits, payloads, speeds,
                      {k: float(v) for k, v in move.items()}, tuple(objectives), base,
                      None if band is None else float(band))


def _check_variable(base: Config, var: Variable) -> None:
    parts = var.key.split(".")
    if len(parts) != 2 or parts[0] not in Config.model_fields or parts[1] not in (
            Config.model_fields[parts[0]].annotation.model_fields):
        raise DesignError(f"variables.{var.key}: unknown config key")
    for val in (var.bounds or var.choices):
        if var.key == "beam.section":
            if val not in SHAPES:
                raise DesignError(f"variables.beam.section: unknown section shape {val!r} "
                                  f"(one of {', '.join(SHAPES)})")
            continue
        if parts[0] == "beam" and parts[1] in _ALL_DIMS:
            if isinstance(val, bool) or not isinstance(val, int | float) or not val > 0:
                raise DesignError(f"variables.{var.key}: dimensions must be numbers > 0 "
                                  f"(got {val!r})")
            continue
        try:
            base.with_overrides({var.key: val})
        except ConfigError as exc:
            msg = str(exc)
            if msg.startswith(var.key):
                raise DesignError(f"variables.{msg}") from None
            raise DesignError(f"variables.{var.key} = {val!r}: {msg}") from None
