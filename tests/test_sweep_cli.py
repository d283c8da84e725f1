"""`fcrm sweep` / `fcrm plot`: SIGKILL mid-run and resume, bad specs (exit 2), heat maps."""

from __future__ import annotations

import json
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import zarr

from fcrm.cli import main
from fcrm.sweep import load_spec, run_sweep

CLI = [sys.executable, "-c", "from fcrm.cli import main; main()"]

SPEC = """
[base]
"damping.ratio" = 0.01
[axes]
"payload.mass" = { start = 0.0, stop = 0.1, num = 12 }
"beam.length" = [0.3, 0.35, 0.4, 0.45, 0.5]
[quantity]
name = "natural_frequencies"
modes = 2
"""


def write_spec(tmp_path: Path, text: str = SPEC, extra: str = "chunk_points = 2\n") -> Path:
    p = tmp_path / "spec.toml"
    p.write_text(extra + text)
    return p


def cli(capsys, *args) -> tuple[int, str, str]:
    with pytest.raises(SystemExit) as exc:
        main(list(args))
    cap = capsys.readouterr()
    return exc.value.code, cap.out, cap.err


def snapshot(root: Path) -> dict:
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*"))
            if p.is_file()}


def load(path: Path) -> xr.Dataset:
    return xr.open_zarr(str(path), consolidated=False).load()


def test_sigkill_mid_run_then_resume_is_bitwise_equal(tmp_path):
    spec = write_spec(tmp_path)
    out = tmp_path / "killed.zarr"
    proc = subprocess.Popen([*CLI, "sweep", str(spec), "--out", str(out), "--executor",
                             "serial", "--quiet"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE)
    n_chunks = load_spec(spec).n_chunks
    # wait on a condition (a first chunk is on disk), then freeze the process (SIGSTOP) so the
    # store read below is exactly the state the SIGKILL leaves: no race between count and kill
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        try:
            done = int(np.count_nonzero(zarr.open_array(str(out / "done"), mode="r")[...]))
        except Exception:  # noqa: BLE001 - store not created yet
            done = 0
        if done >= 1:
            proc.send_signal(signal.SIGSTOP)
            break
        time.sleep(0.01)
    assert proc.poll() is None, "the sweep ended before it could be stopped mid-run"
    at_kill = int(np.count_nonzero(zarr.open_array(str(out / "done"), mode="r")[...]))
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)
    assert proc.returncode == -signal.SIGKILL, proc.stderr.read().decode()
    assert 1 <= at_kill < n_chunks  # killed mid-run, finished chunks kept

    r = subprocess.run([*CLI, "sweep", str(spec), "--out", str(out), "--executor", "serial",
                        "--resume", "--json"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    summary = json.loads(r.stdout)
    assert summary["chunks_skipped"] == at_kill
    assert summary["chunks_computed"] == n_chunks - at_kill

    ref = tmp_path / "ref.zarr"
    run_sweep(load_spec(spec), ref, executor="serial", progress=False)
    a, b = load(ref), load(out)
    assert set(a.variables) == set(b.variables)
    for k in a.variables:
        if a[k].dtype.kind in "fiub":
            assert a[k].values.tobytes() == b[k].values.tobytes(), k
        else:
            assert np.array_equal(a[k].values, b[k].values), k
    assert a.attrs["spec"] == b.attrs["spec"]
    # mode 1 falls as the payload grows (Rayleigh: more tip mass, same stiffness)
    f1 = b["natural_frequencies"].sel(mode=1).values
    assert (np.diff(f1, axis=0) < 0).all()


@pytest.fixture(scope="module")
def good_store(tmp_path_factory):
    d = tmp_path_factory.mktemp("good")
    out = d / "s.zarr"
    run_sweep(load_spec(write_spec(d)), out, executor="serial", progress=False)
    return out


@pytest.mark.parametrize("body, msg", [
    ('[axes]\n"payload.mas" = [0.1]\n[quantity]\nname = "natural_frequencies"\n',
     "payload.mas: unknown key"),
    ('[axes]\n"payload.mass" = []\n[quantity]\nname = "natural_frequencies"\n',
     "must not be empty"),
    ('[axes]\n"payload.mass" = ["heavy"]\n[quantity]\nname = "natural_frequencies"\n',
     "values must be numbers"),
    ('[axes]\n"payload.mass" = [0.1]\n[quantity]\nname = "natural_frequency"\n',
     "unknown quantity"),
    ('[axes\n', "invalid TOML"),
    (SPEC.replace("[0.3, 0.35,", "[0.3, 0.36,"), "different spec"),
])
def test_bad_spec_exit_2_one_line_store_untouched(tmp_path, capsys, good_store, body, msg):
    out = tmp_path / "s.zarr"
    shutil.copytree(good_store, out)
    before = snapshot(out)
    bad = tmp_path / "bad.toml"
    bad.write_text(("chunk_points = 2\n" if "different" in msg else "") + body)
    code, stdout, err = cli(capsys, "sweep", str(bad), "--out", str(out), "--quiet")
    assert code == 2 and msg in err and err.count("\n") == 1 and err.startswith("error: ")
    assert snapshot(out) == before
    if "different" not in msg:  # a bad spec never creates a store either
        code, _, err = cli(capsys, "sweep", str(bad), "--out", str(tmp_path / "new.zarr"))
        assert code == 2 and not (tmp_path / "new.zarr").exists()


def test_flag_errors(tmp_path, capsys):
    spec = write_spec(tmp_path)
    out = str(tmp_path / "x.zarr")
    for args, msg in [(["--scheduler", "tcp://a:1", "--dask-workers", "2"], "exclusive"),
                      (["--scheduler", "localhost:8786"], "--scheduler: expected an address"),
                      (["--executor", "threads"], "--executor: unknown executor"),
                      (["--dask-workers", "0"], "--dask-workers: must be >= 1"),
                      (["--workers", "0"], "--workers: must be >= 1"),
                      (["--resume"], "--resume: no sweep store")]:
        code, _, err = cli(capsys, "sweep", str(spec), "--out", out, *args)
        assert code == 2 and msg in err, (args, err)
    assert not Path(out).exists()


@pytest.mark.heavy
def test_cli_dask_workers_then_plot(tmp_path, capsys):
    spec = write_spec(tmp_path, extra="chunk_points = 10\n")
    out = tmp_path / "r.zarr"
    code, stdout, _ = cli(capsys, "sweep", str(spec), "--out", str(out), "--dask-workers",
                          "2", "--quiet", "--json")
    assert code == 0
    s = json.loads(stdout)
    assert s["executor"] == "dask" and s["chunks_computed"] == 6 and s["n_errors"] == 0
    ref = tmp_path / "ref.zarr"
    run_sweep(load_spec(spec), ref, executor="serial", progress=False)
    assert (load(ref)["natural_frequencies"].values.tobytes()
            == load(out)["natural_frequencies"].values.tobytes())

    png = tmp_path / "map.png"
    code, _, err = cli(capsys, "plot", str(out), "--x", "beam.length", "--y", "payload.mass",
                       "--sel", "mode=2", "--out", str(png))
    assert code == 0 and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    import matplotlib.image as mpimg

    img = mpimg.imread(png)
    assert img.shape[0] > 200 and img.shape[1] > 200 and img[..., :3].std() > 0.05
    for args, msg in [(["--x", "beam.length", "--y", "payload.mass"], "--sel mode=VALUE"),
                      (["--x", "beam.lenght", "--y", "payload.mass"], "--x"),
                      (["--x", "mode", "--y", "mode"], "--y"),
                      (["--x", "mode", "--y", "payload.mass", "--var", "nope"], "--var")]:
        code, _, err = cli(capsys, "plot", str(out), *args, "--out", str(tmp_path / "b.png"))
        assert code == 2 and msg in err, (args, err)
    code, _, err = cli(capsys, "plot", str(tmp_path / "missing.zarr"), "--x", "a", "--y", "b",
                       "--out", str(png))
    assert code == 2 and "no such store" in err


def test_progress_bar_on_stderr_and_quiet(tmp_path, capsys):
    spec = write_spec(tmp_path, extra="chunk_points = 20\n")
    code, out, err = cli(capsys, "sweep", str(spec), "--out", str(tmp_path / "a.zarr"),
                         "--executor", "serial")
    assert code == 0 and out == ""
    assert "60/60" in err and "pts/s" in err and "ETA" in err and "3 chunks" in err
    code, out, err = cli(capsys, "sweep", str(spec), "--out", str(tmp_path / "a.zarr"),
                         "--executor", "serial", "--quiet")
    assert code == 0 and out == "" and err == ""  # complete store: nothing to do, silent
