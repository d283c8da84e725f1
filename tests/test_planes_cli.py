"""The commands with model.planes = 2: which take it (the others refuse it in one line), fcrm
floquet's chart of each plane, fcrm simulate in both planes with --direction-deg."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
import typer
import xarray as xr

from fcrm import build_rom, load_config
from fcrm.cli import main
from fcrm.cli.app import app
from fcrm.cli.common import PLANES_2_COMMANDS, TWIST_COMMANDS, planes_2_commands
from fcrm.config import PAPER_THICKNESS, PAPER_WIDTH

STRIP = ["--set", "beam.section=rect", "--set", f"beam.width={PAPER_WIDTH}",
         "--set", f"beam.thickness={PAPER_THICKNESS}"]


def tube(width: float, height: float, wall: float = 0.0015, length: float | None = None,
         mass: float | None = None) -> list[str]:
    out = ["--set", "beam.section=rect_tube", "--set", f"beam.width={width}",
           "--set", f"beam.height={height}", "--set", f"beam.wall={wall}"]
    if length is not None:
        out += ["--set", f"beam.length={length}", "--set", "beam.material=aluminium_6061"]
    if mass is not None:
        out += ["--set", f"payload.mass={mass}"]
    return out


def cli(capsys, *args: str) -> tuple[int, str, str]:
    with pytest.raises(SystemExit) as exc:
        main(list(args))
    cap = capsys.readouterr()
    return exc.value.code, cap.out, cap.err


def config_commands() -> list[str]:
    """Every registered command that reads an arm config (has --set)."""
    group = typer.main.get_command(app)
    return sorted(name for name, cmd in group.commands.items()
                  if any("--set" in p.opts for p in cmd.params))


# the quick arguments under which a supported command runs
RUNS = {"modes": [], "floquet": ["--omega", "13.9", "14.5", "4", "--a0", "0", "30", "3"],
        "simulate": ["--duration", "0.05"], "rom": [],
        "sweep-frequency": ["--points", "2", "--max-periods", "20"],
        "continue": ["--points", "11", "--harmonics", "1"],
        "whirl": ["--omega", "40", "41", "2", "--a0", "100", "200", "2"]}


def test_every_command_takes_planes_2_or_refuses_it_in_one_line(capsys):
    names = config_commands()
    supported = planes_2_commands()
    assert supported[:len(PLANES_2_COMMANDS)] == PLANES_2_COMMANDS and set(supported) <= set(names)
    assert "frc" in names and "rom" in names
    square = tube(0.02, 0.02) + ["--set", "model.modes=1"]
    for name in names:
        code, out, err = cli(capsys, name, *RUNS.get(name, []), "--set", "model.planes=2",
                             *square)
        if name in RUNS:
            assert code == 0, (name, err)
        elif name in supported:  # a two-plane analysis: whatever it says, not the refusal
            assert "is not supported by" not in err, (name, err)
        else:
            assert code == 2 and err.count("\n") == 1, (name, err)
            assert err.startswith(f"error: model.planes: 2 is not supported by fcrm {name} "
                                  f"yet (it is by: {', '.join(supported)})"), err
        # the twist: only the linear modes take it
        code, out, err = cli(capsys, name, *RUNS.get(name, []), "--set", "model.planes=2",
                             "--set", "model.twist=true", *square)
        if name in TWIST_COMMANDS:
            assert code == 0, (name, err)
        else:
            assert code == 2 and err.count("\n") == 1 and "model." in err, (name, err)
            if name in supported:
                assert "model.twist: true is not supported" in err, (name, err)


def test_sweep_spec_in_both_planes_is_refused(capsys, tmp_path):
    spec = tmp_path / "spec.toml"
    spec.write_text('[base.model]\nplanes = 2\n[axes]\n"payload.mass" = [0.0, 0.05]\n'
                    '[quantity]\nname = "natural_frequencies"\nmodes = 1\n')
    code, _, err = cli(capsys, "sweep", str(spec), "--out", str(tmp_path / "s.zarr"),
                       "--executor", "serial", "--quiet")
    assert code == 2 and err.count("\n") == 1
    assert "model.planes: 2 is not supported by fcrm sweep" in err


def chart_json(capsys, *args: str) -> dict:
    code, out, err = cli(capsys, "floquet", *args, "--json")
    assert code == 0, err
    return json.loads(out)


def same(a, b, rtol: float = 1e-10) -> bool:
    a = np.array(a, dtype=float)  # None -> nan
    b = np.array(b, dtype=float)
    return a.shape == b.shape and bool(np.all(np.isnan(a) == np.isnan(b))) and bool(
        np.allclose(np.nan_to_num(a), np.nan_to_num(b), rtol=rtol, atol=0.0))


def test_floquet_strip_in_plane_chart_is_the_planar_one(capsys):
    grid = ["--omega", "13.8", "14.6", "9", "--a0", "0", "40", "5", "--set", "model.modes=2"]
    planar = chart_json(capsys, *grid, *STRIP)
    both = chart_json(capsys, *grid, *STRIP, "--set", "model.planes=2")
    assert both["plane"] == ["in_plane", "out_of_plane"]
    assert same(both["max_multiplier_by_plane"][0], planar["max_multiplier"])
    assert same(both["critical_a0_by_plane_m_s2"][0], planar["critical_a0_m_s2"])
    assert same(both["natural_frequencies_by_plane_hz"][0], planar["natural_frequencies_hz"])
    # the strip's out-of-plane modes are sqrt(I_out / I_in) = width / thickness times higher,
    # far from the window: stable there; the union is the in-plane chart
    ratio = np.array(both["natural_frequencies_by_plane_hz"][1]) / planar[
        "natural_frequencies_hz"]
    assert np.allclose(ratio, PAPER_WIDTH / PAPER_THICKNESS, rtol=1e-10)
    assert same(both["max_multiplier"], planar["max_multiplier"])
    assert [(r["plane"], r["label"]) for r in both["regions"]] == [
        ("in_plane", r["label"]) for r in planar["regions"]] != []
    assert "no combination tongue" in both["note"]


def test_floquet_tube_out_of_plane_chart_is_the_turned_tubes_planar_one(capsys, tmp_path):
    arm = ["--set", "model.modes=1", "--set", "beam.length=0.8", "--set", "payload.mass=0.1",
           "--set", "beam.material=aluminium_6061"]
    grid = ["--omega", "42", "68", "27", "--a0", "0", "3000", "4"]
    nc = tmp_path / "chart.nc"
    both = chart_json(capsys, *grid, *arm, *tube(0.03, 0.02), "--set", "model.planes=2",
                      "--out", str(nc))
    turned = chart_json(capsys, *grid, *arm, *tube(0.02, 0.03))  # width <-> height
    planar = chart_json(capsys, *grid, *arm, *tube(0.03, 0.02))
    assert same(both["max_multiplier_by_plane"][1], turned["max_multiplier"])
    assert same(both["critical_a0_by_plane_m_s2"][1], turned["critical_a0_m_s2"])
    assert same(both["max_multiplier_by_plane"][0], planar["max_multiplier"])
    # both principal tongues, one per plane, at 2 f_w,1 and 2 f_v,1
    assert [(r["plane"], r["label"]) for r in both["regions"]] == [
        ("in_plane", "2f1"), ("out_of_plane", "2f1")]
    assert both["regions"][1]["resonance_hz"] == pytest.approx(
        2 * turned["natural_frequencies_hz"][0], rel=1e-10)
    ds = xr.open_dataset(nc, engine="scipy")
    assert ds["max_multiplier"].dims == ("plane", "frequency_hz", "a0_m_s2")
    assert list(ds["plane"].values) == ["in_plane", "out_of_plane"]
    assert same(ds["critical_a0"].values[1], turned["critical_a0_m_s2"])
    ds.close()


def test_plane_charts_union_is_the_chart_of_the_model_in_both_planes():
    """A second computation: the whole 2N model's monodromy (planes not split)."""
    from fcrm.floquet import stability_chart
    from fcrm.whirl import build_spatial_rom
    from fcrm.whirl.planes import plane_charts

    cfg = load_config(overrides={"beam.section": "rect_tube", "beam.width": 0.03,
                                 "beam.height": 0.02, "beam.wall": 0.0015, "beam.length": 0.8,
                                 "payload.mass": 0.1, "model.planes": 2})
    rom3 = build_spatial_rom(cfg, 1)
    f, a = np.linspace(27.0, 44.0, 18), np.linspace(0.0, 1000.0, 4)
    whole = stability_chart(rom3, f, a)
    split = plane_charts(rom3, f, a)
    assert np.allclose(split.max_multiplier, whole.max_multiplier, rtol=1e-9, atol=0.0)
    assert same(split.critical_a0, whole.critical_a0, rtol=1e-4)


def history(capsys, tmp_path: Path, name: str, *args: str) -> tuple[dict, xr.Dataset]:
    nc = tmp_path / f"{name}.nc"
    code, out, err = cli(capsys, "simulate", *args, "--out", str(nc), "--json")
    assert code == 0, err
    ds = xr.open_dataset(nc, engine="scipy").load()
    return json.loads(out), ds


MOVE = ["--move", "0.1", "0.5", "5.0", "--move-direction", "lateral", "--initial-tip", "0"]


def test_simulate_strip_direction_0_is_the_planar_simulation(capsys, tmp_path):
    run = [*MOVE, "--duration", "0.6", "--method", "rk4", "--set", "model.modes=2", *STRIP]
    p1, h1 = history(capsys, tmp_path, "planar", *run)
    p2, h2 = history(capsys, tmp_path, "both", *run, "--set", "model.planes=2")
    w1, wv = h1["tip_deflection_mm"].values, h2["tip_deflection_by_plane_mm"].values
    assert np.max(np.abs(w1)) > 0.1
    assert np.allclose(wv[:, 0], w1, rtol=0.0, atol=1e-10 * np.max(np.abs(w1)))
    assert np.allclose(h2["tip_deflection_mm"].values, w1, rtol=0.0,
                       atol=1e-10 * np.max(np.abs(w1)))
    assert np.all(wv[:, 1] == 0.0)
    for key in p1:  # every planar key is kept, with the planar value
        if key not in ("out", "samples", "duration_s") and isinstance(p1[key], float):
            assert p2[key] == pytest.approx(p1[key], rel=1e-9, abs=1e-12), key
    assert p2["max_tip_by_plane_mm"][1] == 0.0 and p2["plane"] == ["in_plane", "out_of_plane"]


def test_simulate_square_tube_at_45_degrees_moves_both_planes_alike(capsys, tmp_path):
    run = [*MOVE, "--duration", "0.6", "--direction-deg", "45", "--set", "model.modes=2",
           "--set", "model.planes=2", *tube(0.02, 0.02, length=0.8, mass=0.1)]
    p, h = history(capsys, tmp_path, "square", *run)
    w, v = h["tip_deflection_by_plane_mm"].values.T
    assert np.max(np.abs(w)) > 0.1
    assert np.allclose(v, w, rtol=0.0, atol=1e-10 * np.max(np.abs(w)))
    assert p["residual_tip_by_plane_mm"][1] == pytest.approx(p["residual_tip_by_plane_mm"][0],
                                                             rel=1e-9)


def residual_closed_form(rom, share: float, t: np.ndarray, window, acc: float,
                         t_acc: float) -> float:
    """Half peak-to-peak tip deflection [mm] in `window` of the first mode of `rom` under the
    trapezoidal move's lateral acceleration share * (+acc on [0, t_acc), -acc on
    [t_acc, 2 t_acc)): the sum of the damped step responses of the modal oscillator."""
    om, z = float(rom.natural_frequencies[0]), float(rom.damping_ratios[0])
    g = share * float(rom.forcing[0]) / float(rom.mass[0, 0])
    od = om * math.sqrt(1 - z * z)
    x = np.zeros_like(t)
    for tau, step in ((0.0, acc), (t_acc, -2 * acc), (2 * t_acc, acc)):
        s = np.clip(t - tau, 0.0, None)
        x -= (g * step / om ** 2) * np.where(t >= tau, 1 - np.exp(-z * om * s) * (
            np.cos(od * s) + z / math.sqrt(1 - z * z) * np.sin(od * s)), 0.0)
    sel = (t >= window[0]) & (t <= window[1] * (1 + 1e-12))
    return 0.5e3 * float(np.ptp(float(rom.tip_shape[0]) * x[sel]))


def test_simulate_near_square_tube_residual_per_plane_against_the_modal_closed_form(
        capsys, tmp_path):
    """19.5 x 20 x 1.5 mm aluminium tube, L = 0.8 m, 0.1 kg, a lateral move at 45 degrees:
    each plane's residual vibration against its first mode's closed-form response (the
    out-of-plane one from the planar model of the tube turned by 90 degrees)."""
    acc, vmax, dist = 2.0, 0.2, 0.02  # triangular profile: +acc for 0.1 s, -acc for 0.1 s
    base = {"beam.section": "rect_tube", "beam.wall": 0.0015, "beam.length": 0.8,
            "beam.material": "aluminium_6061", "payload.mass": 0.1, "model.modes": 1}
    sets = [x for k, v in base.items() for x in ("--set", f"{k}={v}")]
    run = ["--move", str(dist), str(vmax), str(acc), "--move-direction", "lateral",
           "--initial-tip", "0", "--duration", "0.5", "--direction-deg", "45",
           "--set", "drive.harmonics=[]", "--set", "model.planes=2", *sets,
           "--set", "beam.width=0.0195", "--set", "beam.height=0.02"]
    p, h = history(capsys, tmp_path, "near", *run)
    t = h["time_s"].values
    w_rom = build_rom(load_config(overrides=dict(base, **{"beam.width": 0.0195,
                                                          "beam.height": 0.02})), 1)
    v_rom = build_rom(load_config(overrides=dict(base, **{"beam.width": 0.02,
                                                          "beam.height": 0.0195})), 1)
    share = math.sqrt(0.5)
    for i, rom in enumerate((w_rom, v_rom)):
        win = (2 * vmax / acc, 2 * vmax / acc + 5.0 / float(rom.natural_frequencies_hz[0]))
        ref = residual_closed_form(rom, share, t, win, acc, vmax / acc)
        assert ref > 1e-3  # mm: well above round-off, far below the nonlinear range
        # measured 2e-6 (nonlinear terms at 3 um, the integrator); asked: 1 %
        assert p["residual_tip_by_plane_mm"][i] == pytest.approx(ref, rel=1e-4), i
    # the two planes differ: 20 / 19.5 in frequency
    r = p["residual_tip_by_plane_mm"]
    assert abs(r[0] - r[1]) > 1e-3 * r[0]


def test_direction_needs_both_planes_and_a_lateral_acceleration(capsys):
    code, _, err = cli(capsys, "simulate", "--duration", "0.05", "--direction-deg", "30")
    assert code == 2 and err.startswith("error: --direction-deg: needs model.planes = 2")
    code, _, err = cli(capsys, "simulate", "--duration", "0.05", "--direction-deg", "30",
                       "--set", "model.planes=2", *tube(0.02, 0.02))
    assert code == 2 and err.startswith("error: --direction-deg: turns a lateral")
    # a strip out of its plane: its twist is not far above the bending (one line)
    code, _, err = cli(capsys, "simulate", *MOVE, "--duration", "0.05", "--direction-deg",
                       "30", "--set", "model.planes=2", *STRIP)
    assert code == 2 and err.startswith("error: beam.section: the first twist frequency")
