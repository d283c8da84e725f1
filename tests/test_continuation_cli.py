"""`fcrm continue`: JSON keys as in issue 7, the plot and netCDF outputs, bad input -> exit 2."""

import json
import math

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
    # values: the trivial branch's branch points are the tongue edges at a0 = 12.5 m/s^2,
    # checked against Floquet multipliers (fcrm.floquet, brentq) to 1e-3 of the half-width
    # and the first-order closed form 2 f1 -+ (f1 / 2) sqrt(eps^2 - 16 zeta^2),
    # eps = a0 g / (L w^2), to 2 % of it (its O(eps) error is 1 % here)
    from scipy.optimize import brentq

    from fcrm import load_config
    from fcrm.floquet import max_multiplier
    from fcrm.rom import build_rom, mode_summary

    rom = build_rom(load_config(overrides={"payload.mass": 0.05}), modes=2)
    m1 = mode_summary(rom)[0]
    w, z = m1["omega_rad_s"], rom.damping_ratios[0]
    eps = 12.5 * m1["parametric_gain"] / (rom.length * w * w)
    f1 = w / (2 * math.pi)
    half = 0.5 * f1 * math.sqrt(eps**2 - 16 * z * z)
    bps = sorted(s["parameter"] for s in d["special_points"] if s["branch"] == 0)
    assert len(bps) == 2
    h = lambda f: max_multiplier(rom, f, 12.5) - 1.0  # noqa: E731
    floquet = [brentq(h, 8.2, 2 * f1, xtol=1e-12), brentq(h, 2 * f1, 8.6, xtol=1e-12)]
    for bp, fl, ms in zip(bps, floquet, (2 * f1 - half, 2 * f1 + half), strict=True):
        assert abs(bp - fl) < 1e-3 * half
        assert abs(bp - ms) < 2e-2 * half
    # the nontrivial branches grow from zero at their branch points
    for b in d["branches"][1:]:
        assert b["tip_amplitude_mm"][0] < 1e-3 * max(b["tip_amplitude_mm"])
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
