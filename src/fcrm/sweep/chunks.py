"""The chunk kernel: evaluates one chunk of a sweep on a worker, by blocks or point by point.

A quantity with a block function gets the chunk split into its *vector* axes (the config keys
its block vectorises, e.g. the excitation frequency and amplitude of a Floquet chart) and the
*outer* axes (everything else: the keys that change the model, and any excitation key the
block cannot vectorise). For every combination of outer values the config is built and
validated once and the block is called on the whole sub-grid of vector values. A block that
declines (returns None) or raises is replaced by point evaluation of its sub-grid, so a block
can lose speed but never give other values or statuses than the point function would.
With the environment variable FCRM_SWEEP_STRICT_BLOCKS set, a raising block is an error
instead (the tests use it, so a broken block cannot hide behind its fallback).
"""

from __future__ import annotations

import importlib
import itertools
import os
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from fcrm.config import Config, ConfigError
from fcrm.errors import FcrmInputError
from fcrm.sweep._docs import doc
from fcrm.sweep.quantities import (
    FAILED,
    INVALID,
    MESSAGE_CHARS,
    UNBOUNDED,
    Block,
    Flagged,
    Unbounded,
)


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
    block: Callable[..., Any] | str | None = None
    vector_keys: tuple[str, ...] = ()

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(v) for v in self.values)

    @property
    def n_points(self) -> int:
        return int(np.prod(self.shape))


@doc.result
class ChunkResult:
    """One computed chunk: its values, status codes and messages.

    Parameters
    ----------
    index : tuple of int
        Position in the chunk grid.
    values : numpy.ndarray
        Chunk shape + extra shape, in the quantity's units.
    status : numpy.ndarray
        Status codes (chunk shape).
    messages : dict
        {flat index in the chunk (C order): text} of the points with a non-zero status.
    elapsed_s : float
        Compute time of the chunk [s].

    %(ex_two_payloads)s
    >>> done = []
    >>> res = run_sweep(spec, tempfile.mkdtemp() + "/f.zarr", executor="serial",
    ...                 progress=False, on_chunk=lambda c, i, n: done.append(c))
    >>> done[0].status.tolist()
    [0]
    """

    index: tuple[int, ...]
    values: np.ndarray
    status: np.ndarray
    messages: dict[int, str]
    elapsed_s: float


def message(exc: BaseException) -> str:
    """One line of at most MESSAGE_CHARS characters: 'ExceptionType: text'."""
    text = " ".join(f"{type(exc).__name__}: {exc}".split())
    return text[:MESSAGE_CHARS]


def resolve(fn: Callable | str) -> Callable:
    """A callable, or 'module:function' imported on first use (keeps workers' imports lazy)."""
    if callable(fn):
        return fn
    mod, _, name = fn.partition(":")
    return getattr(importlib.import_module(mod), name)


def _eval_point(func: Callable, cfg: Config, params: dict, extra_shape: tuple[int, ...]
                ) -> tuple[np.ndarray | None, int, str]:
    """(value, status, message) of one point; per-point errors are recorded, never raised."""
    try:
        out = func(cfg, **params)
        flag = out if isinstance(out, Flagged) else None
        v = np.asarray(flag.value if flag else out, dtype=float)
        if v.shape != extra_shape:
            raise ValueError(f"quantity returned shape {v.shape}, expected {extra_shape}")
        if not np.all(np.isfinite(v)):
            raise FloatingPointError("non-finite value")
        if flag is not None:
            return v, flag.code, flag.message[:MESSAGE_CHARS]
        return v, 0, ""
    except Unbounded as exc:
        return None, UNBOUNDED, message(exc)
    except FcrmInputError as exc:
        return None, INVALID, message(exc)
    except Exception as exc:  # noqa: BLE001 - a failing point must not stop the sweep
        return None, FAILED, message(exc)


def _points(task: ChunkTask, values: np.ndarray, status: np.ndarray, msgs: dict,
            combo: tuple[int, ...], outer: list[int], free: list[int]) -> None:
    """Point evaluation of the sub-grid spanned by the chunk axes `free`, the `outer` axes
    held at the indices `combo`."""
    shape = task.shape
    for sub in np.ndindex(*(shape[a] for a in free)):
        idx = _full(combo, outer, sub, free, len(shape))
        over = {k: task.values[a][i] for a, (k, i) in enumerate(zip(task.keys, idx,
                                                                     strict=True))}
        try:
            cfg = task.base.with_overrides(over)
        except (ConfigError, FcrmInputError) as exc:
            status[idx], msgs[idx] = INVALID, message(exc)
            continue
        v, code, text = _eval_point(task.func, cfg, task.params, task.extra_shape)
        if v is not None:
            values[idx] = v
        if code:
            status[idx], msgs[idx] = code, text


def _check_block(out: Block, shape: tuple[int, ...], extra: tuple[int, ...]) -> None:
    if not isinstance(out, Block):
        raise TypeError(f"block returned {type(out).__name__}, expected Block or None")
    if out.values.shape != shape + extra or out.status.shape != shape:
        raise ValueError(f"block returned shapes {out.values.shape}, {out.status.shape}; "
                         f"expected {shape + extra}, {shape}")
    ok = out.status == 0
    if not np.all(np.isfinite(out.values[ok])):
        raise FloatingPointError("block returned a non-finite value with status ok")


def compute_chunk(task: ChunkTask) -> ChunkResult:
    """Evaluate every point of a chunk (by blocks where the quantity has one)."""
    t0 = time.perf_counter()
    shape = task.shape
    values = np.full(shape + task.extra_shape, np.nan)
    status = np.zeros(shape, dtype=np.int8)
    msgs: dict[tuple[int, ...], str] = {}
    nax = len(shape)
    if task.block is None:
        _points(task, values, status, msgs, (), [], list(range(nax)))
    else:
        block = resolve(task.block)
        vec = [a for a in range(nax) if task.keys[a] in task.vector_keys]
        outer = [a for a in range(nax) if a not in vec]
        for combo in itertools.product(*(range(shape[a]) for a in outer)):
            fixed = {task.keys[a]: task.values[a][i] for a, i in zip(outer, combo, strict=True)}
            sel: list[Any] = [slice(None)] * nax
            for a, i in zip(outer, combo, strict=True):
                sel[a] = i
            sel = tuple(sel)
            try:
                cfg = task.base.with_overrides(fixed)
            except (ConfigError, FcrmInputError) as exc:
                status[sel] = INVALID
                text = message(exc)
                for sub in np.ndindex(*(shape[a] for a in vec)):
                    msgs[_full(combo, outer, sub, vec, nax)] = text
                continue
            grid = {task.keys[a]: np.asarray(task.values[a]) for a in vec}
            try:
                out = block(cfg, grid, **task.params)
                if out is not None:
                    _check_block(out, tuple(shape[a] for a in vec), task.extra_shape)
            except Exception:  # noqa: BLE001 - the points tell what is wrong, one by one
                if os.environ.get("FCRM_SWEEP_STRICT_BLOCKS"):  # tests: a block bug fails
                    raise
                out = None
            if out is None:  # the block declined: point evaluation, same values by definition
                _points(task, values, status, msgs, combo, outer, vec)
                continue
            values[sel] = out.values
            status[sel] = out.status
            for flat, text in out.messages.items():
                sub = np.unravel_index(flat, tuple(shape[a] for a in vec))
                msgs[_full(combo, outer, sub, vec, nax)] = text[:MESSAGE_CHARS]
    flat_msgs = {int(np.ravel_multi_index(k, shape)): v for k, v in msgs.items()
                 if status[k] != 0}
    return ChunkResult(task.index, values, status, flat_msgs, time.perf_counter() - t0)


def _full(combo, outer, sub, vec, nax) -> tuple[int, ...]:
    idx = [0] * nax
    for a, i in zip(outer, combo, strict=True):
        idx[a] = i
    for a, i in zip(vec, sub, strict=True):
        idx[a] = int(i)
    return tuple(idx)


def failed_chunk(task: ChunkTask, text: str) -> ChunkResult:
    """Every point of a chunk FAILED (its worker died repeatedly): recorded, not raised."""
    shape = task.shape
    n = int(np.prod(shape))
    return ChunkResult(task.index, np.full(shape + task.extra_shape, np.nan),
                       np.full(shape, FAILED, dtype=np.int8),
                       dict.fromkeys(range(n), text[:MESSAGE_CHARS]), 0.0)
