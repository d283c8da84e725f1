"""`fcrm continue`: JSON keys as in issue 7, the plot and netCDF outputs, bad input -> exit 2."""

import json

import pytest
import xarray as xr

import fcrm.cli as cli

BASE = ["continue", "--set", "payload.mass=0.05", "--set", "model.modes=2", "--set",
        "excitation.axial_amplitude=12.5", "--points", "61"]


def run(args, capsys):
    with pytest.raises(SystemExit) as e:
        cli.main(args)
    out = capsys.readouterr()
    return e.value.code, out.out, out.err


def test_json_keys_trivial_branch_and_files(capsys, tmp_path):
    png, nc = tmp_path / "b.png", tmp_path / "b.nc"
    code, out, _ = run(BASE + ["--mode", "1", "--parameter", "excitation.axial_frequency",
                               "--range", "8.2", "8.6", "--harmonics", "3", "--json",
                               "--plot", str(png), "--out", str(nc)], capsys)
    assert code == 0
    d = json.loads(out)
    assert {"branches", "special_points"} <= set(d)
    for b in d["branches"]:
        assert {"parameter", "tip_amplitude_mm", "stable"} <= set(b)
        assert len(b["parameter"]) == len(b["tip_amplitude_mm"]) == len(b["stable"])
    assert d["branches"][0]["kind"] == "trivial"
    assert all(a == 0 for a in d["branches"][0]["tip_amplitude_mm"])
    assert len(d["branches"]) == 3
    types = {s["type"] for s in d["special_points"]}
    assert types == {"branch_point"}
    for s in d["special_points"]:
        assert {"type", "parameter", "tip_amplitude_mm"} <= set(s)
        assert 8.2 < s["parameter"] < 8.6
    assert png.stat().st_size > 1000
    ds = xr.open_dataset(nc)
    assert set(ds["branch"].values) == {0, 1, 2} and "tip_amplitude_mm" in ds
    ds.close()


@pytest.mark.parametrize("args,flag", [
    (["--range", "8.6", "8.2"], "--range"),
    (["--range", "nan", "8.2"], "--range"),
    (["--parameter", "beam.length"], "--parameter"),
    (["--harmonics", "0"], "--harmonics"),
    (["--mode", "5"], "--mode"),
    (["--method", "magic"], "--method"),
    (["--parameter", "payload.mass"], "--range"),
    (["--out", "x.zarr"], "--out"),
])
def test_bad_input_exits_2(capsys, args, flag):
    code, _, err = run(BASE + args, capsys)
    assert code == 2 and err.startswith("error:") and flag in err and err.count("\n") == 1
