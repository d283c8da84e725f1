"""The zarr store of a sweep: created once (atomically), then filled chunk by chunk.

Layout (xarray Dataset, zarr format 3, consolidated metadata):
  <quantity>(axes..., extra...) float64, NaN where a point has no value
  error(axes...) int8 status: 0 ok, 1 unbounded, 2 invalid input, 3 failed, 4 not converged,
    5 capped (value beyond a search cap, stored as the cap)
  chunk_messages(chunk.<axis>...) string, sparse: per chunk with a non-zero status a JSON
    table {message: [flat indices in the chunk, C order]}, "" (no file) elsewhere
  done(chunk.<axis>...) bool, one element per chunk, written after the chunk's data
Every data array is chunked exactly like the sweep, so a chunk's write touches only its own
zarr chunks, each written atomically by zarr's local store (temporary file + rename). A
SIGKILL therefore loses at most the chunks in flight: a chunk without its done marker is
recomputed on resume, and its files are overwritten with the same bytes. The metadata never
changes after creation; it is consolidated when the store is created and after every run.
"""

from __future__ import annotations

import datetime as _dt
import json
import os
import shutil
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from fcrm.errors import FcrmInputError
from fcrm.sweep.chunks import ChunkResult
from fcrm.sweep.quantities import MESSAGE_CHARS, STATUS_MEANINGS, Quantity
from fcrm.sweep.spec import FORMAT, SweepSpec

_ZARR_KW = {"consolidated": False}
DONE_CHUNK = 65536  # done markers per zarr chunk (one small file rewritten per finished chunk)


def _xr():
    import xarray as xr

    return xr


def chunk_dims(spec: SweepSpec) -> tuple[str, ...]:
    return tuple(f"chunk.{a.key}" for a in spec.axes)


def _template(spec: SweepSpec, quantity: Quantity, started: str):
    import dask.array as da

    import fcrm

    xr = _xr()
    extra = quantity.coords(spec.base, spec.params)
    dims = tuple(a.key for a in spec.axes)
    shape, cs = spec.shape, spec.chunk_shape
    eshape = tuple(len(c) for c in extra.values())
    coords: dict[str, Any] = {}
    for a in spec.axes:
        coords[a.key] = xr.Variable(a.key, np.asarray(a.values),
                                    attrs={"units": a.units, "long_name": a.key})
    for d, c in extra.items():
        coords[d] = xr.Variable(d, c, attrs={"units": "-"})
    from fcrm.sweep.spec import chunk_shape

    value = da.full(shape + eshape, np.nan, chunks=cs + eshape, dtype=np.float64)
    status = da.zeros(shape, chunks=cs, dtype=np.int8)
    dcs = chunk_shape(spec.chunk_grid, DONE_CHUNK)
    done = da.zeros(spec.chunk_grid, chunks=dcs, dtype=bool)
    messages = da.full(spec.chunk_grid, "", chunks=1, dtype=np.dtypes.StringDType())
    ds = xr.Dataset(
        {
            spec.quantity: (dims + tuple(extra), value,
                            {"units": quantity.units, "long_name": quantity.description,
                             "quantity_params": json.dumps(spec.params, sort_keys=True)}),
            "error": (dims, status, {"flag_values": [0, 1, 2, 3, 4, 5],
                                     "flag_meanings": STATUS_MEANINGS}),
            "chunk_messages": (chunk_dims(spec), messages,
                               {"max_chars": MESSAGE_CHARS,
                                "description": "JSON {message: [flat index in the chunk]} of "
                                               "the chunk's points with a non-zero error; "
                                               "fcrm.sweep.error_messages reads them"}),
            "done": (chunk_dims(spec), done,
                     {"chunk_shape": list(cs),
                      "description": "chunk finished and stored (written after its data)"}),
        },
        coords=coords,
        attrs={
            "format": FORMAT,
            "quantity": spec.quantity,
            "spec": spec.canonical_json(),
            "spec_sha256": spec.sha256,
            "fcrm_version": fcrm.__version__,
            "start_time": started,
            "chunk_shape": list(cs),
        },
    )
    enc = {spec.quantity: {"chunks": cs + eshape}, "error": {"chunks": cs},
           "chunk_messages": {"chunks": (1,) * len(cs)}, "done": {"chunks": dcs}}
    return ds, enc


def check_store(out: Path, spec: SweepSpec) -> bool:
    """True if `out` is a store of this spec, False if it does not exist; else FcrmInputError.

    Reads metadata only: a store of another spec is never touched.
    """
    if not out.exists():
        return False
    try:
        import zarr

        g = zarr.open_group(str(out), mode="r")
        attrs = dict(g.attrs)
    except Exception:  # noqa: BLE001 - anything unreadable is "not a sweep store"
        raise FcrmInputError(f"out {out}: exists and is not an fcrm sweep store") from None
    if str(attrs.get("format", "")).startswith("fcrm-sweep/") and attrs["format"] != FORMAT:
        raise FcrmInputError(f"out {out}: store of another store format ({attrs['format']}, "
                             f"this fcrm writes {FORMAT}); use a new --out")
    if attrs.get("format") != FORMAT or "spec_sha256" not in attrs:
        raise FcrmInputError(f"out {out}: exists and is not an fcrm sweep store")
    if attrs["spec_sha256"] != spec.sha256:
        raise FcrmInputError(f"out {out}: store was written by a different spec "
                             f"(hash {attrs['spec_sha256'][:12]} != {spec.sha256[:12]}); "
                             "use a new --out")
    return True


def create_store(out: Path, spec: SweepSpec, quantity: Quantity) -> None:
    """Write the empty store (metadata and coordinates) next to `out`, then rename into place,
    so a store either exists completely or not at all."""
    started = _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds")
    ds, enc = _template(spec, quantity, started)
    tmp = out.with_name(f".{out.name}.creating-{os.getpid()}")
    if tmp.exists():
        shutil.rmtree(tmp)
    out.parent.mkdir(parents=True, exist_ok=True)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", category=RuntimeWarning)
        ds.to_zarr(str(tmp), mode="w-", compute=False, encoding=enc, **_ZARR_KW)
    consolidate(tmp)
    try:
        os.rename(tmp, out)
    except OSError:
        shutil.rmtree(tmp, ignore_errors=True)
        raise FcrmInputError(f"out {out}: appeared while the store was being created") from None


def consolidate(out: Path) -> None:
    """Write the consolidated metadata, so xarray.open_zarr reads one file and does not warn."""
    import zarr

    with warnings.catch_warnings():
        # zarr notes that consolidation is not (yet) in the format 3 spec; xarray reads it
        warnings.filterwarnings("ignore", message="Consolidated metadata")
        zarr.consolidate_metadata(str(out))


def read_done(out: Path) -> np.ndarray:
    """The chunk grid's done markers."""
    import zarr

    return np.asarray(zarr.open_array(str(out / "done"), mode="r")[...], dtype=bool)


class StoreWriter:
    """Direct zarr writes of finished chunks into an existing store (client process only)."""

    def __init__(self, out: Path, spec: SweepSpec) -> None:
        import zarr

        self.out, self.spec = out, spec
        self._value = zarr.open_array(str(out / spec.quantity), mode="r+")
        self._error = zarr.open_array(str(out / "error"), mode="r+")
        self._msgs = zarr.open_array(str(out / "chunk_messages"), mode="r+")
        self._done = zarr.open_array(str(out / "done"), mode="r+")

    def write(self, res: ChunkResult) -> None:
        region = self.spec.chunk_slices(res.index)
        self._value[region] = res.values
        self._error[region] = res.status
        groups: dict[str, list[int]] = {}
        for flat in sorted(res.messages):
            groups.setdefault(res.messages[flat], []).append(int(flat))
        # always written: a recomputed chunk must not keep a stale message of an earlier run
        self._msgs[res.index] = json.dumps(groups, sort_keys=True) if groups else ""
        # the marker goes last: a chunk counts as done only once its data is on disk
        self._done[res.index] = True


def error_messages(ds, spec: SweepSpec | None = None) -> dict[tuple[int, ...], str]:
    """{grid index: message} of every point with a non-zero error, from a store's Dataset."""
    cs = tuple(ds.attrs["chunk_shape"])
    shape = tuple(ds.sizes[d] for d in ds["error"].dims)
    raw = np.asarray(ds["chunk_messages"].values)
    out: dict[tuple[int, ...], str] = {}
    for cidx in zip(*np.nonzero(raw != ""), strict=True):
        cidx = tuple(int(i) for i in cidx)
        ext = tuple(min(c, n - i * c) for i, c, n in zip(cidx, cs, shape, strict=True))
        for text, flats in json.loads(str(raw[cidx])).items():
            for flat in flats:
                loc = np.unravel_index(flat, ext)
                out[tuple(int(i * c + j) for i, c, j in zip(cidx, cs, loc, strict=True))] = text
    return out


def open_results(out: str | Path):
    """Open a sweep store as an xarray Dataset (lazy)."""
    p = Path(out)
    if not p.exists():
        raise FcrmInputError(f"{p}: no such store")
    try:
        return _xr().open_zarr(str(p))
    except Exception as exc:  # noqa: BLE001
        raise FcrmInputError(f"{p}: not a readable zarr store ({type(exc).__name__})") from None
