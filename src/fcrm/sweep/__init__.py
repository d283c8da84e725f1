"""Resumable parameter sweeps: a TOML spec, a grid of config points, a zarr store.

    from fcrm.sweep import load_spec, run_sweep
    res = run_sweep(load_spec("spec.toml"), "results.zarr", executor="processes")
    ds = res.open()          # xarray Dataset labelled by config keys, with units

Chunks are evaluated by an executor (serial, local processes, Dask) and written into their
region of the pre-created store as they arrive; rerunning into the same store computes only
the chunks not marked done.
"""

from __future__ import annotations

__all__ = ["Axis", "SweepSpec", "SweepResult", "load_spec", "parse_spec", "run_sweep",
           "register_quantity", "quantity_names", "open_results", "Unbounded",
           "SerialExecutor", "ProcessExecutor", "DaskExecutor", "ChunkResult",
           "Flagged", "Block", "error_messages", "OK", "UNBOUNDED", "INVALID", "FAILED",
           "NOT_CONVERGED", "CAPPED"]

import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from fcrm.errors import FcrmInputError
from fcrm.sweep._docs import doc
from fcrm.sweep.chunks import ChunkResult, ChunkTask, compute_chunk
from fcrm.sweep.executors import DaskExecutor, ProcessExecutor, SerialExecutor, make_executor
from fcrm.sweep.quantities import (
    CAPPED,
    FAILED,
    INVALID,
    NOT_CONVERGED,
    OK,
    UNBOUNDED,
    Block,
    Flagged,
    Unbounded,
    get_quantity,
    quantity_names,
    register_quantity,
)
from fcrm.sweep.spec import Axis, SweepSpec, load_spec, parse_spec


@doc.result
class SweepResult:
    """Summary of one run_sweep call; `open()` gives the stored Dataset.

    Parameters
    ----------
    path : Path
        The zarr store.
    quantity : str
        The quantity evaluated.
    n_points : int
        Grid points of the sweep.
    n_chunks : int
        Chunks of the sweep.
    chunks_computed : int
        Chunks computed in this call.
    chunks_skipped : int
        Chunks already done (resumed), not recomputed.
    points_computed : int
        Points computed in this call.
    n_errors : int
        Points with a non-zero status among those computed in this call.
    elapsed_s : float
        Wall time of the call [s].
    executor : str
        ``"serial"``, ``"processes"`` or ``"dask"``.

    %(ex_two_payloads, ran)s
    >>> res.n_points, res.chunks_computed, res.n_errors
    (2, 2, 0)
    """

    path: Path
    quantity: str
    n_points: int
    n_chunks: int
    chunks_computed: int
    chunks_skipped: int
    points_computed: int
    n_errors: int  # points with a non-zero status among those computed in this call
    elapsed_s: float
    executor: str

    @property
    def points_per_second(self) -> float:
        """Throughput of this call [points/s] (computed points over wall time).

        Returns
        -------
        float
            points_computed / elapsed_s [1/s]; NaN when no time elapsed.

        Examples
        --------
        >>> from pathlib import Path
        >>> from fcrm.sweep import SweepResult
        >>> SweepResult(Path("f.zarr"), "natural_frequencies", n_points=40, n_chunks=4,
        ...             chunks_computed=4, chunks_skipped=0, points_computed=40, n_errors=0,
        ...             elapsed_s=2.0, executor="serial").points_per_second
        20.0
        """
        return self.points_computed / self.elapsed_s if self.elapsed_s > 0 else float("nan")

    def open(self):
        """Open the store as an xarray Dataset.

        Returns
        -------
        xarray.Dataset
            Lazy; coordinates named by the config keys, units as attributes.

        Examples
        --------
        The bare arm's f1 scales as 1 / L^2: 7.0862 Hz at 0.4 m, 7.0862 (0.4 / 0.3)^2
        = 12.5977 Hz at 0.3 m.

        >>> import tempfile
        >>> from fcrm.sweep import parse_spec, run_sweep
        >>> by_length = parse_spec({"axes": {"beam.length": [0.3, 0.4]},
        ...                         "quantity": {"name": "natural_frequencies", "modes": 1}})
        >>> store = tempfile.mkdtemp() + "/lengths.zarr"
        >>> ds = run_sweep(by_length, store, executor="serial", progress=False).open()
        >>> ds.natural_frequencies.sel(mode=1).values.round(4).tolist()
        [12.5977, 7.0862]
        """
        return open_results(self.path)

    def to_dict(self) -> dict[str, Any]:
        return {"path": str(self.path), "quantity": self.quantity, "n_points": self.n_points,
                "n_chunks": self.n_chunks, "chunks_computed": self.chunks_computed,
                "chunks_skipped": self.chunks_skipped, "points_computed": self.points_computed,
                "n_errors": self.n_errors, "elapsed_s": self.elapsed_s,
                "points_per_second": self.points_per_second, "executor": self.executor}


@doc
def open_results(out: str | Path):
    """Open a sweep store as an xarray Dataset (lazy).

    Parameters
    ----------
    out : str or Path
        The zarr store written by `run_sweep`.

    Returns
    -------
    xarray.Dataset
        The quantity over the axes (coordinates named by the config keys, units as
        attributes), its ``status`` codes and ``error`` flags.

    %(ex_two_payloads, ran)s
    >>> from fcrm.sweep import open_results
    >>> ds = open_results(tmp + "/f.zarr")
    >>> print(f"{float(ds['natural_frequencies'].sel(mode=1)[0]):.3f} Hz")
    7.086 Hz
    """
    from fcrm.sweep.store import open_results as _open

    return _open(out)


@doc
def error_messages(ds) -> dict[tuple[int, ...], str]:
    """Collect the messages of the points with a non-zero `error` in a sweep Dataset.

    The store keeps them sparsely, per chunk.

    Parameters
    ----------
    ds : xarray.Dataset
        A Dataset from `open_results` / `SweepResult.open`.

    Returns
    -------
    dict
        {grid index (tuple of int): message}.

    %(ex_two_payloads, ran)s
    >>> from fcrm.sweep import error_messages
    >>> error_messages(res.open())
    {}
    """
    from fcrm.sweep.store import error_messages as _msgs

    return _msgs(ds)


def _tasks(spec: SweepSpec, indices: list[tuple[int, ...]], quantity,
           extra_shape: tuple[int, ...]):
    """Chunk tasks, generated lazily (a 10^7-point sweep has 10^5 chunks)."""
    keys = tuple(a.key for a in spec.axes)
    for idx in indices:
        sl = spec.chunk_slices(idx)
        yield ChunkTask(
            index=idx, start=tuple(s.start for s in sl),
            values=tuple(a.values[s] for a, s in zip(spec.axes, sl, strict=True)),
            keys=keys, base=spec.base, func=quantity.func, params=dict(spec.params),
            extra_shape=extra_shape, block=quantity.block,
            vector_keys=quantity.vector_keys)


def run_sweep(spec: SweepSpec | str | Path, out: str | Path,
              executor: str | Any = "processes", resume: bool = False,
              progress: bool = True,
              on_chunk: Callable[[ChunkResult, int, int], None] | None = None) -> SweepResult:
    """Evaluate the spec's quantity on its grid into the zarr store `out`.

    Parameters
    ----------
    spec : SweepSpec or str or Path
        The sweep (`parse_spec`, `load_spec`) or the path of its TOML file.
    out : str or Path
        The zarr store (a directory).
    executor : str or executor
        'serial', 'processes' (all cores), 'dask' (LocalCluster on all cores) or an executor
        instance (e.g. DaskExecutor(address="tcp://HOST:PORT")).
    resume : bool
        Require `out` to exist already. Without it a missing store is created; an existing
        store of the same spec is continued either way (only chunks not marked done run), one
        of another spec raises FcrmInputError before anything is written.
    progress : bool
        Rich progress bar on stderr (points, rate, ETA).
    on_chunk : callable, optional
        ``on_chunk(result, chunks_done, chunks_total)``, called after each chunk is stored.

    Returns
    -------
    SweepResult
        Counts of the chunks computed and skipped, errors, timing; ``open()`` gives the
        stored xarray Dataset (coordinates named by the config keys, units as attributes).

    Examples
    --------
    >>> import tempfile
    >>> from fcrm.sweep import parse_spec, run_sweep
    >>> spec = parse_spec({"axes": {"payload.mass": [0.0, 0.05, 0.1]},
    ...                    "quantity": {"name": "natural_frequencies", "modes": 2}})
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     res = run_sweep(spec, tmp + "/f.zarr", executor="serial", progress=False)
    ...     ds = res.open().load()
    """
    from fcrm.sweep.store import StoreWriter, check_store, consolidate, create_store, read_done

    if not isinstance(spec, SweepSpec):
        spec = load_spec(spec)
    out = Path(out)
    quantity = get_quantity(spec.quantity)
    exists = check_store(out, spec)
    if resume and not exists:
        raise FcrmInputError(f"resume: no sweep store at {out}")
    ex = make_executor(executor)
    if not exists:
        create_store(out, spec, quantity)
    done = read_done(out)
    todo = [i for i in spec.chunk_indices() if not done[i]]
    extra_shape = tuple(len(c) for c in quantity.coords(spec.base, spec.params).values())
    tasks = _tasks(spec, todo, quantity, extra_shape)
    writer = StoreWriter(out, spec)
    n_done = spec.n_chunks - len(todo)
    pts_before = sum(int(np.prod([s.stop - s.start for s in spec.chunk_slices(i)]))
                     for i in spec.chunk_indices() if done[i])
    t0 = time.perf_counter()
    computed = points = errors = 0
    bar = _Bar(spec.n_points, pts_before, spec.quantity) if progress and todo else None
    try:
        with ex:
            for res in ex.imap_unordered(compute_chunk, tasks):
                writer.write(res)
                computed += 1
                n = int(res.status.size)
                points += n
                errors += int(np.count_nonzero(res.status))
                if bar is not None:
                    bar.advance(n)
                if on_chunk is not None:
                    on_chunk(res, n_done + computed, spec.n_chunks)
    finally:
        if bar is not None:
            bar.stop()
    consolidate(out)  # metadata is unchanged by the run; rewritten so every run ends with it
    return SweepResult(path=out, quantity=spec.quantity, n_points=spec.n_points,
                       n_chunks=spec.n_chunks, chunks_computed=computed,
                       chunks_skipped=n_done, points_computed=points, n_errors=errors,
                       elapsed_s=time.perf_counter() - t0, executor=getattr(ex, "name", "?"))


class _Bar:
    """Rich progress bar on stderr: points done, rate [points/s], elapsed, ETA."""

    def __init__(self, total: int, completed: int, label: str) -> None:
        from rich.console import Console
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            ProgressColumn,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )
        from rich.text import Text

        class Rate(ProgressColumn):
            def render(self, task):  # noqa: ANN001
                s = task.speed
                return Text("-- pts/s" if s is None else f"{s:.3g} pts/s")

        self._p = Progress(TextColumn("[bold]{task.description}"), BarColumn(),
                           MofNCompleteColumn(), Rate(), TimeElapsedColumn(),
                           TextColumn("ETA"), TimeRemainingColumn(),
                           console=Console(stderr=True), transient=False,
                           speed_estimate_period=60.0)
        self._p.start()
        self._task = self._p.add_task(label, total=total, completed=completed)

    def advance(self, n: int) -> None:
        self._p.advance(self._task, n)

    def stop(self) -> None:
        self._p.stop()
