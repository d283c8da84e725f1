"""Sweep specification: TOML in, a frozen, validated, hashable description of the grid.

A spec is a base arm config (a config file and/or dotted overrides, or the paper defaults), an
ordered list of axes over config keys and the quantity to evaluate at each grid point:

    config = "arm.toml"          # optional, relative to the spec file
    chunk_points = 16            # optional, points per stored chunk (or:)
    chunks = { "payload.mass" = 1 }   # optional, chunk extent per axis
    [base]
    "damping.ratio" = 0.01
    [axes]
    "payload.mass" = [0.0, 0.05, 0.1]
    "excitation.axial_frequency" = { start = 2.0, stop = 12.0, num = 50 }   # log = true
    [quantity]
    name = "max_multiplier"
    mode = 1

Every axis value is applied with `Config.with_overrides`, so a bad key or value is rejected by
the same validation as `--set`, before any store is touched.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from fcrm.config import Config, ConfigError, load_config, read_toml
from fcrm.errors import FcrmInputError, as_written
from fcrm.sweep._docs import doc

FORMAT = "fcrm-sweep/2"

# SI unit of every numeric config key (stored on the axis coordinates)
UNITS: dict[str, str] = {
    "beam.length": "m",
    "beam.density": "kg/m^3",
    "beam.youngs_modulus": "Pa",
    "beam.area": "m^2",
    "beam.second_moment": "m^4",
    "beam.width": "m",
    "beam.thickness": "m",
    "payload.mass": "kg",
    "payload.rotary_inertia": "kg m^2",
    "damping.ratio": "-",
    "damping.dimensionless": "-",
    "excitation.axial_amplitude": "m/s^2",
    "excitation.axial_frequency": "Hz",
    "excitation.lateral_amplitude": "m/s^2",
    "excitation.lateral_frequency": "Hz",
    "model.modes": "-",
    "model.epsilon": "-",
    "drive.screw_lead": "m",
    "drive.pole_pairs": "-",
}

_TOP_KEYS = {"config", "chunk_points", "chunks", "base", "axes", "quantity"}
MAX_CHUNK_BYTES = 2 * 1024**3  # one chunk of values must fit a zarr chunk and a worker's RAM
MIN_CHUNK_BYTES = 64 * 1024  # below this, per-file and per-task overheads dominate
_RANGE_KEYS = {"start", "stop", "num", "log"}


@dataclass(frozen=True)
class Axis:
    """One grid dimension: a config key and its values (SI units of that key).

    Parameters
    ----------
    key : str
        Dotted config key, e.g. ``"payload.mass"``.
    values : tuple of float or int
        The grid values, in the SI unit of the key (``units``).

    Examples
    --------
    >>> from fcrm.sweep import parse_spec
    >>> spec = parse_spec({"axes": {"payload.mass": [0.0, 0.05, 0.1], "beam.length": [0.3, 0.4]},
    ...                    "quantity": {"name": "natural_frequencies", "modes": 2}})
    >>> axis = spec.axes[0]
    >>> print(axis.key, axis.values, axis.units)
    payload.mass (0.0, 0.05, 0.1) kg
    """

    key: str
    values: tuple[float | int, ...]

    @property
    def units(self) -> str:
        """SI unit of the key ('-' for dimensionless).

        Returns
        -------
        str
            The unit of `key` in fcrm's config, e.g. ``"m"`` for beam.length.

        Examples
        --------
        >>> from fcrm.sweep import parse_spec
        >>> lengths = parse_spec({"axes": {"beam.length": [0.3, 0.4]},
        ...                       "quantity": {"name": "natural_frequencies"}})
        >>> lengths.axes[0].units
        'm'
        """
        return UNITS.get(self.key, "-")

    def __len__(self) -> int:
        return len(self.values)


@dataclass(frozen=True)
class SweepSpec:
    """A validated sweep: base config, axes (in order), quantity and its parameters.

    Parameters
    ----------
    base : Config
        The config every grid point starts from.
    axes : tuple of Axis
        The grid dimensions, in order.
    quantity : str
        Name of the registered quantity evaluated at each point.
    params : dict
        The quantity's parameters.
    chunks : tuple of int
        Points per chunk along each axis (empty: one chunk).

    Examples
    --------
    >>> from fcrm.sweep import parse_spec
    >>> spec = parse_spec({"axes": {"payload.mass": [0.0, 0.05, 0.1], "beam.length": [0.3, 0.4]},
    ...                    "quantity": {"name": "natural_frequencies", "modes": 2}})
    >>> spec.shape, spec.n_points, spec.chunk_grid
    ((3, 2), 6, (3, 2))
    """

    base: Config
    axes: tuple[Axis, ...]
    quantity: str
    params: dict[str, Any] = field(default_factory=dict)
    chunks: tuple[int, ...] = ()  # points per chunk along each axis (empty: one chunk)

    @property
    def shape(self) -> tuple[int, ...]:
        """Number of values per axis.

        Returns
        -------
        tuple of int
            One length per axis, in axis order.

        Examples
        --------
        A range {start, stop, num} gives num values:

        >>> from fcrm.sweep import parse_spec
        >>> ranged = parse_spec({"axes": {"payload.mass": {"start": 0.0, "stop": 0.1, "num": 5}},
        ...                      "quantity": {"name": "natural_frequencies"}})
        >>> ranged.shape
        (5,)
        """
        return tuple(len(a) for a in self.axes)

    @property
    def n_points(self) -> int:
        """Total number of grid points.

        Returns
        -------
        int
            The product of `shape`.

        Examples
        --------
        >>> from fcrm.sweep import parse_spec
        >>> grid = parse_spec({"axes": {"payload.mass": {"start": 0.0, "stop": 0.1, "num": 5},
        ...                             "beam.length": [0.3, 0.35, 0.4, 0.45]},
        ...                    "quantity": {"name": "natural_frequencies"}})
        >>> grid.n_points  # 5 x 4
        20
        """
        return math.prod(self.shape)

    @property
    def chunk_shape(self) -> tuple[int, ...]:
        """Points per chunk along each axis (one zarr chunk and one task each).

        Returns
        -------
        tuple of int
            The spec's chunks, or `shape` (one chunk) when it gives none.

        Examples
        --------
        >>> from fcrm.sweep import parse_spec
        >>> chunked = parse_spec({"axes": {"payload.mass": [0.0, 0.05, 0.1]},
        ...                       "quantity": {"name": "natural_frequencies"},
        ...                       "chunks": {"payload.mass": 2}})
        >>> chunked.chunk_shape
        (2,)
        """
        return tuple(self.chunks) or self.shape

    @property
    def chunk_grid(self) -> tuple[int, ...]:
        """Number of chunks along each axis.

        Returns
        -------
        tuple of int
            ceil(shape / chunk_shape) per axis.

        Examples
        --------
        >>> from fcrm.sweep import parse_spec
        >>> three = parse_spec({"axes": {"payload.mass": [0.0, 0.02, 0.05, 0.1, 0.2]},
        ...                     "quantity": {"name": "natural_frequencies"},
        ...                     "chunks": {"payload.mass": 2}})
        >>> three.chunk_grid  # 5 points in chunks of 2
        (3,)
        """
        return tuple(-(-n // c) for n, c in zip(self.shape, self.chunk_shape, strict=True))

    @property
    def n_chunks(self) -> int:
        return math.prod(self.chunk_grid)

    def chunk_slices(self, index: tuple[int, ...]) -> tuple[slice, ...]:
        """Grid region of the chunk at chunk-grid position `index`.

        Parameters
        ----------
        index : tuple of int
            Position in the chunk grid.

        Returns
        -------
        tuple of slice
            One slice per axis.

        Examples
        --------
        The last chunk is cut at the grid's end:

        >>> from fcrm.sweep import parse_spec
        >>> cut = parse_spec({"axes": {"payload.mass": [0.0, 0.05, 0.1], "beam.length": [0.4]},
        ...                   "quantity": {"name": "natural_frequencies"},
        ...                   "chunks": {"payload.mass": 2, "beam.length": 1}})
        >>> cut.chunk_slices((1, 0))
        (slice(2, 3, None), slice(0, 1, None))
        """
        return tuple(
            slice(i * c, min((i + 1) * c, n))
            for i, c, n in zip(index, self.chunk_shape, self.shape, strict=True)
        )

    def chunk_indices(self) -> list[tuple[int, ...]]:
        """All chunk-grid positions in C order.

        Returns
        -------
        list of tuple of int
            The positions.

        Examples
        --------
        >>> from fcrm.sweep import parse_spec
        >>> four = parse_spec({"axes": {"payload.mass": [0.0, 0.1], "beam.length": [0.3, 0.4]},
        ...                    "quantity": {"name": "natural_frequencies"},
        ...                    "chunks": {"payload.mass": 1, "beam.length": 1}})
        >>> four.chunk_indices()
        [(0, 0), (0, 1), (1, 0), (1, 1)]
        """
        return list(itertools.product(*(range(g) for g in self.chunk_grid)))

    def canonical(self) -> dict[str, Any]:
        """JSON-able canonical form: resolved base config, axes, quantity, chunking.

        Returns
        -------
        dict
            Keys format, base, axes, quantity, chunks.

        Examples
        --------
        The quantity's defaults are resolved (natural_frequencies: 3 modes):

        >>> from fcrm.sweep import parse_spec
        >>> plain = parse_spec({"axes": {"payload.mass": [0.0, 0.1]},
        ...                     "quantity": {"name": "natural_frequencies"}})
        >>> plain.canonical()["quantity"]
        {'name': 'natural_frequencies', 'modes': 3}
        """
        return {
            "format": FORMAT,
            "base": self.base.model_dump(mode="json"),
            "axes": [[a.key, list(a.values)] for a in self.axes],
            "quantity": {"name": self.quantity, **dict(sorted(self.params.items()))},
            "chunks": list(self.chunk_shape),
        }

    def canonical_json(self) -> str:
        """Canonical JSON text (sorted keys, shortest round-trip floats).

        Returns
        -------
        str
            The JSON of `canonical`.

        Examples
        --------
        >>> import json
        >>> from fcrm.sweep import parse_spec
        >>> one = parse_spec({"axes": {"beam.length": [0.4]},
        ...                   "quantity": {"name": "natural_frequencies", "modes": 1}})
        >>> json.loads(one.canonical_json()) == one.canonical()
        True
        """
        return json.dumps(self.canonical(), sort_keys=True, separators=(",", ":"))

    @property
    def sha256(self) -> str:
        """Hash of the canonical JSON; a store only resumes a spec with the same hash.

        Returns
        -------
        str
            The SHA-256 hex digest of `canonical_json`.

        Examples
        --------
        >>> import hashlib
        >>> from fcrm.sweep import parse_spec
        >>> s = parse_spec({"axes": {"payload.mass": [0.0, 0.2]},
        ...                 "quantity": {"name": "natural_frequencies", "modes": 2}})
        >>> s.sha256 == hashlib.sha256(s.canonical_json().encode()).hexdigest()
        True
        """
        return hashlib.sha256(self.canonical_json().encode()).hexdigest()

    def point_config(self, index: tuple[int, ...]) -> Config:
        """Validated config of the grid point at `index`.

        Parameters
        ----------
        index : tuple of int
            Grid index, one per axis.

        Returns
        -------
        Config
            The base config with the axes' values at `index`.

        Raises
        ------
        FcrmInputError
            When the point's config is invalid.

        Examples
        --------
        >>> from fcrm.sweep import parse_spec
        >>> at = parse_spec({"axes": {"payload.mass": [0.0, 0.05, 0.1], "beam.length": [0.3, 0.4]},
        ...                  "quantity": {"name": "natural_frequencies"}}).point_config((2, 1))
        >>> at.payload.mass, at.beam.length
        (0.1, 0.4)
        """
        return self.base.with_overrides(
            {a.key: a.values[i] for a, i in zip(self.axes, index, strict=True)}
        )


def chunk_shape(shape: tuple[int, ...], points: int,
                order: list[int] | None = None) -> tuple[int, ...]:
    """Chunk extents with about `points` points each, axes filled in `order` (default: last
    axis first, C order)."""
    out = [1] * len(shape)
    budget = max(1, points)
    for i in (reversed(range(len(shape))) if order is None else order):
        n = shape[i]
        pieces = -(-n // max(1, budget))
        out[i] = max(1, -(-n // pieces))  # equal pieces: 10 at budget 8 -> 5 + 5, not 8 + 2
        budget = max(1, budget // out[i])
    return tuple(out)


def _is_number(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)


def _axis_values(key: str, raw: Any) -> tuple[float | int, ...]:
    where = f"axes.{key}"
    if isinstance(raw, list):
        if not raw:
            raise FcrmInputError(f"{where}: must not be empty")
        for v in raw:
            if not _is_number(v):
                raise FcrmInputError(f"{where}: values must be numbers (got {as_written(v)})")
            if not math.isfinite(v):
                raise FcrmInputError(f"{where}: values must be finite (got {as_written(v)})")
        if len(set(raw)) != len(raw):
            raise FcrmInputError(f"{where}: values must be distinct")
        if all(isinstance(v, int) for v in raw):
            return tuple(int(v) for v in raw)
        return tuple(float(v) for v in raw)
    if isinstance(raw, dict):
        unknown = set(raw) - _RANGE_KEYS
        if unknown:
            raise FcrmInputError(f"{where}.{sorted(unknown)[0]}: unknown key "
                                 "(a range takes start, stop, num, log)")
        for k in ("start", "stop", "num"):
            if k not in raw:
                raise FcrmInputError(f"{where}: a range needs start, stop and num")
        start, stop, num, log = raw["start"], raw["stop"], raw["num"], raw.get("log", False)
        for k, v in (("start", start), ("stop", stop)):
            if not _is_number(v) or not math.isfinite(v):
                raise FcrmInputError(f"{where}.{k}: must be a finite number (got {as_written(v)})")
        if not isinstance(num, int) or isinstance(num, bool):
            raise FcrmInputError(f"{where}.num: must be an integer (got {num!r})")
        if num < 1:
            raise FcrmInputError(f"{where}.num: must be >= 1 (got {num}); empty axis")
        if not isinstance(log, bool):
            raise FcrmInputError(f"{where}.log: must be true or false (got {log!r})")
        if num > 1 and start == stop:
            raise FcrmInputError(f"{where}: start and stop must differ when num > 1")
        if log:
            if start <= 0 or stop <= 0:
                raise FcrmInputError(f"{where}: log range needs start > 0 and stop > 0")
            vals = np.geomspace(float(start), float(stop), num)
        else:
            vals = np.linspace(float(start), float(stop), num)
        return tuple(float(v) for v in vals)
    raise FcrmInputError(f"{where}: must be a list of numbers or a table "
                         f"{{start, stop, num[, log]}} (got {raw!r})")


@doc
def parse_spec(data: dict[str, Any], base_dir: str | Path | None = None) -> SweepSpec:
    """Validate a spec given as a dict (the parsed TOML).

    Parameters
    ----------
    data : dict
        ``axes`` ({config key: values or {start, stop, num, log}}, SI units of each key),
        ``quantity`` (name and parameters), optional ``base`` / ``config`` and ``chunks``.
    base_dir : str or Path, optional
        Folder that relative paths in the spec (the base config file) are taken from.

    %(spec_returns)s

    Examples
    --------
    >>> from fcrm.sweep import parse_spec
    >>> spec = parse_spec({"axes": {"payload.mass": [0.0, 0.05, 0.1], "beam.length": [0.3, 0.4]},
    ...                    "quantity": {"name": "natural_frequencies", "modes": 2}})
    >>> spec.n_points
    6
    """
    from fcrm.sweep.quantities import get_quantity

    if not isinstance(data, dict):
        raise FcrmInputError("spec: must be a table")
    unknown = set(data) - _TOP_KEYS
    if unknown:
        raise FcrmInputError(f"{sorted(unknown)[0]}: unknown key in sweep spec "
                             f"(allowed: {', '.join(sorted(_TOP_KEYS))})")
    base_over = data.get("base", {})
    if not isinstance(base_over, dict):
        raise FcrmInputError("base: must be a table of dotted config keys")
    cfg_path = data.get("config")
    if cfg_path is not None:
        if not isinstance(cfg_path, str):
            raise FcrmInputError("config: must be a path string")
        p = Path(cfg_path)
        if not p.is_absolute() and base_dir is not None:
            p = Path(base_dir) / p
        cfg_path = p
    try:
        base = load_config(cfg_path, _flatten(base_over))
    except ConfigError as exc:
        raise FcrmInputError(f"base: {exc}") from None

    axes_raw = data.get("axes")
    if not isinstance(axes_raw, dict) or not axes_raw:
        raise FcrmInputError("axes: at least one axis is required")
    axes = []
    for key, raw in _flatten(axes_raw, leaf_tables=True).items():
        values = _axis_values(key, raw)
        for v in values:  # the same validation as --set, value by value
            try:
                base.with_overrides({key: v})
            except ConfigError as exc:
                raise FcrmInputError(f"axes: {exc}") from None
        axes.append(Axis(key, values))

    q = data.get("quantity")
    if not isinstance(q, dict) or "name" not in q:
        raise FcrmInputError("quantity.name: required (choose from "
                             f"{', '.join(_names())})")
    q = dict(q)
    name = q.pop("name")
    quantity = get_quantity(name)
    params = quantity.validate_params(q, base, tuple(a.key for a in axes))

    chunks = _chunks(data, tuple(axes), quantity, base, params)
    spec = SweepSpec(base=base, axes=tuple(axes), quantity=name, params=params, chunks=chunks)
    # the first corner must build; other combinations are checked point by point
    try:
        spec.point_config((0,) * len(axes))
    except ConfigError as exc:
        raise FcrmInputError(f"axes: {exc}") from None
    return spec


def _fill_order(keys: tuple[str, ...], vector_keys: tuple[str, ...]) -> list[int]:
    """Axes in the order chunks grow along them: the block's vector axes first (a batched
    solver wants whole rows), then the others, each group last axis first."""
    n = len(keys)
    vec = [i for i in reversed(range(n)) if keys[i] in vector_keys]
    return vec + [i for i in reversed(range(n)) if i not in vec]


def default_chunks(axes: tuple[Axis, ...], quantity, base: Config, params: dict,
                   fixed: dict[int, int] | None = None, extra: int = 1) -> tuple[int, ...]:
    """Default chunk extents of a block quantity from its cost model (model_s per model
    build, point_s per point, one core): about 2 s of work (total / 8 for short sweeps, so
    there are ~8 chunks to share out), grown up to 4 s while a chunk holds less than 64 KiB
    of values; the vector axes are filled first, in equal pieces."""
    shape = tuple(len(a) for a in axes)
    keys = tuple(a.key for a in axes)
    model_s, point_s = quantity.cost(base, params)
    vec = {i for i, k in enumerate(keys) if k in quantity.vector_keys}
    cs = [1] * len(shape)
    fixed = fixed or {}
    for i, e in fixed.items():
        cs[i] = e

    def cost(c: list[int]) -> float:
        n_models = math.prod(c[i] for i in range(len(c)) if i not in vec)
        return n_models * model_s + math.prod(c) * point_s

    def nbytes(c: list[int]) -> int:
        return 8 * extra * math.prod(c)

    total = cost(list(shape))
    target = min(2.0, max(total / 8, 0.25))
    for i in _fill_order(keys, quantity.vector_keys):
        if i in fixed:
            continue
        n = shape[i]
        for pieces in range(1, n + 1):
            e = -(-n // pieces)
            trial = cs.copy()
            trial[i] = e
            t = cost(trial)
            if t <= target or (nbytes(cs) < MIN_CHUNK_BYTES and t <= min(4.0, total / 8)):
                cs[i] = e
                break
        if cs[i] < n:
            break  # this axis is split: the axes after it stay 1
    return tuple(cs)


def _chunks(data: dict, axes: tuple[Axis, ...], quantity, base: Config, params: dict
            ) -> tuple[int, ...]:
    """Chunk extents from the spec's chunks / chunk_points, or the quantity's default."""
    shape = tuple(len(a) for a in axes)
    keys = tuple(a.key for a in axes)
    cp, ch = data.get("chunk_points"), data.get("chunks")
    if cp is not None and ch is not None:
        raise FcrmInputError("chunks: give chunks or chunk_points, not both")
    extra = math.prod(len(c) for c in quantity.coords(base, params).values())
    fixed: dict[int, int] = {}
    if ch is not None:
        if not isinstance(ch, dict):
            raise FcrmInputError("chunks: must be a table {axis key = points per chunk}")
        for k, e in _flatten(ch).items():
            if k not in keys:
                raise FcrmInputError(f"chunks.{k}: not an axis (axes: {', '.join(keys)})")
            if not isinstance(e, int) or isinstance(e, bool) or e < 1:
                raise FcrmInputError(f"chunks.{k}: must be an integer >= 1 (got {as_written(e)})")
            fixed[keys.index(k)] = min(int(e), shape[keys.index(k)])
    if cp is not None:
        if not isinstance(cp, int) or isinstance(cp, bool) or cp < 1:
            raise FcrmInputError(f"chunk_points: must be an integer >= 1 (got {cp!r})")
        cs = chunk_shape(shape, int(cp), _fill_order(keys, quantity.vector_keys))
    elif quantity.cost is not None and quantity.block is not None:
        cs = default_chunks(axes, quantity, base, params, fixed, extra)
    else:
        pts = default_chunk_points(math.prod(shape), quantity.min_chunk_points,
                                   quantity.max_chunk_points)
        rest = [i for i in _fill_order(keys, quantity.vector_keys) if i not in fixed]
        cs = list(chunk_shape(shape, max(1, pts // math.prod(fixed.values() or [1])), rest))
        for i, e in fixed.items():
            cs[i] = e
        cs = tuple(cs)
    nbytes = 8 * extra * math.prod(cs)
    if nbytes > MAX_CHUNK_BYTES:
        src = "chunk_points" if cp is not None else "chunks"
        raise FcrmInputError(f"{src}: a chunk of {math.prod(cs)} points x {extra} values "
                             f"({nbytes / 1024**3:.1f} GiB) exceeds 2 GiB; use smaller chunks")
    return tuple(cs)


def default_chunk_points(n_points: int, min_points: int, max_points: int) -> int:
    """About 64 chunks (load balance), within [min_points, max_points] points each (enough
    work per chunk to amortise scheduling and the store write, little lost on a kill)."""
    return max(1, min(max_points, max(min_points, -(-n_points // 64))))


def _names() -> list[str]:
    from fcrm.sweep.quantities import quantity_names

    return quantity_names()


def _flatten(d: dict[str, Any], prefix: str = "", leaf_tables: bool = False) -> dict[str, Any]:
    """{"payload": {"mass": 1}} or {"payload.mass": 1} -> {"payload.mass": 1}.

    With leaf_tables, a table holding range keys is a value, not a section.
    """
    out: dict[str, Any] = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict) and not (leaf_tables and (set(v) & _RANGE_KEYS or not v)):
            out.update(_flatten(v, key + ".", leaf_tables))
        else:
            out[key] = v
    return out


@doc
def load_spec(path: str | Path) -> SweepSpec:
    """Read and validate a TOML sweep spec file.

    Parameters
    ----------
    path : str or Path
        The TOML file (see `parse_spec` for its tables).

    %(spec_returns)s

    Examples
    --------
    >>> from pathlib import Path
    >>> from fcrm.sweep import load_spec
    >>> _ = Path("spec.toml").write_text(
    ...     '[axes]\\n"payload.mass" = [0.0, 0.1]\\n[quantity]\\nname = "natural_frequencies"\\n')
    >>> load_spec("spec.toml").shape
    (2,)
    """
    return parse_spec(read_toml(path, "spec", FcrmInputError), base_dir=Path(path).parent)
