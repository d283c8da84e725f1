"""The sweep store at real chunk sizes: consolidated metadata (xarray opens it without a
warning), a bounded number of files, sparse error messages, the 2 GiB chunk limit."""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from fcrm.cli import main
from fcrm.errors import FcrmInputError
from fcrm.sweep import UNBOUNDED, error_messages, parse_spec, run_sweep

# the sweep: 20 payloads x 400 axial frequencies x 50 amplitudes, 4 modes
BIG = {"base": {"model.modes": 4, "damping.ratio": 0.01},
       "axes": {"payload.mass": {"start": 0.0, "stop": 0.2, "num": 20},
                "excitation.axial_frequency": {"start": 1.0, "stop": 80.0, "num": 400},
                "excitation.axial_amplitude": {"start": 1.0, "stop": 300.0, "num": 50,
                                               "log": True}}}


def open_strict(path: Path) -> xr.Dataset:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        return xr.open_zarr(str(path))


def n_files(root: Path) -> int:
    return sum(1 for p in root.rglob("*") if p.is_file())


def test_default_chunks_of_the_big_sweep_are_few_and_large():
    s = parse_spec({**BIG, "quantity": {"name": "max_multiplier"}})
    assert s.n_points == 400_000
    # whole frequency x amplitude rows (one batched chart call per payload) in few chunks
    assert s.chunk_shape[1:] == (400, 50)
    assert 8 * math.prod(s.chunk_shape) >= 64 * 1024
    assert 4 <= s.n_chunks <= 40


def test_big_store_file_count_and_strict_open(tmp_path):
    # the max_multiplier chunking of the big sweep, filled by a quantity that is cheap on
    # it (critical_a0: one ROM per payload), so every data file of the store is written
    chunks = parse_spec({**BIG, "quantity": {"name": "max_multiplier"}}).chunk_shape
    s = parse_spec({**BIG, "quantity": {"name": "critical_a0"},
                    "chunks": dict(zip(BIG["axes"], chunks, strict=True))})
    out = tmp_path / "big.zarr"
    res = run_sweep(s, out, executor="serial", progress=False)
    assert res.chunks_computed == s.n_chunks and res.n_errors == 0
    assert n_files(out) <= 2000
    assert n_files(out / "critical_a0") <= s.n_chunks + 1  # one per chunk + metadata
    assert not any((out / "chunk_messages").rglob("c/*"))  # no errors: no message files
    ds = open_strict(out)
    a0c = ds["critical_a0"].isel({"excitation.axial_frequency": 0,
                                  "excitation.axial_amplitude": 0}).values
    assert (np.diff(a0c) != 0).all()  # one model per payload


def test_messages_are_sparse_and_resumed_store_opens_strictly(tmp_path):
    # max_multiplier overflows at 1 Hz, 1e6 m/s^2: one unbounded point in one chunk
    spec = {"base": {"model.modes": 2},
            "axes": {"excitation.axial_frequency": [1.0, 7.0, 14.0, 20.0],
                     "excitation.axial_amplitude": [10.0, 1e6]},
            "chunks": {"excitation.axial_frequency": 1},
            "quantity": {"name": "max_multiplier"}}
    s = parse_spec(spec)
    full = tmp_path / "full.zarr"
    run_sweep(s, full, executor="serial", progress=False)
    ds = open_strict(full).load()
    assert list(zip(*np.nonzero(ds["error"].values), strict=True)) == [(0, 1)]
    assert ds["error"].values[0, 1] == UNBOUNDED
    assert set(error_messages(ds)) == {(0, 1)}
    msg_files = [p for p in (full / "chunk_messages").rglob("*") if p.is_file()
                 and p.name != "zarr.json"]
    assert len(msg_files) == 1  # the chunk with the error, nothing for the others

    class Stop(Exception):
        pass

    def stop(res, n, total):
        if n == 2:
            raise Stop

    part = tmp_path / "part.zarr"
    with pytest.raises(Stop):
        run_sweep(s, part, executor="serial", progress=False, on_chunk=stop)
    open_strict(part)  # an interrupted store opens without warnings too
    run_sweep(s, part, executor="serial", progress=False, resume=True)
    a, b = open_strict(full).load(), open_strict(part).load()
    for k in a.variables:
        assert a[k].values.tobytes() == b[k].values.tobytes() if a[k].dtype.kind in "fiub" \
            else np.array_equal(a[k].values, b[k].values), k


HUGE = {"axes": {"payload.mass": {"start": 0.0, "stop": 0.2, "num": 3000},
                 "beam.length": {"start": 0.3, "stop": 0.6, "num": 3000}},
        "quantity": {"name": "natural_frequencies", "modes": 40}}


def test_chunk_over_2_gib_is_refused():
    big = {**HUGE, "chunks": {"payload.mass": 3000, "beam.length": 3000}}
    with pytest.raises(FcrmInputError, match=r"^chunks: .*exceeds 2 GiB"):
        parse_spec(big)
    with pytest.raises(FcrmInputError, match=r"^chunk_points: .*exceeds 2 GiB"):
        parse_spec({**HUGE, "chunk_points": 9_000_000})
    ok = parse_spec({**HUGE, "chunks": {"payload.mass": 100}})  # 100 x 3000 x 40 x 8 B
    assert ok.chunk_shape[0] == 100


def test_cli_chunk_over_2_gib_exit_2(tmp_path, capsys):
    spec = tmp_path / "huge.toml"
    spec.write_text('[axes]\n"payload.mass" = { start = 0.0, stop = 0.2, num = 3000 }\n'
                    '"beam.length" = { start = 0.3, stop = 0.6, num = 3000 }\n'
                    '[chunks]\n"payload.mass" = 3000\n"beam.length" = 3000\n'
                    '[quantity]\nname = "natural_frequencies"\nmodes = 40\n')
    with pytest.raises(SystemExit) as exc:
        main(["sweep", str(spec), "--out", str(tmp_path / "h.zarr")])
    err = capsys.readouterr().err
    assert exc.value.code == 2 and "chunks" in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1
    assert not (tmp_path / "h.zarr").exists()


@pytest.mark.parametrize("chunks, msg", [({"payload.mas": 1}, "chunks.payload.mas: not an axis"),
                                         ({"payload.mass": 0}, "chunks.payload.mass: must be"),
                                         ([1, 2], "chunks: must be a table")])
def test_bad_chunks(chunks, msg):
    with pytest.raises(FcrmInputError, match=msg):
        parse_spec({"axes": {"payload.mass": [0.0, 0.1]}, "chunks": chunks,
                    "quantity": {"name": "critical_a0"}})
