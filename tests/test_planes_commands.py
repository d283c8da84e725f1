"""fcrm rom, sweep-frequency and continue with model.planes = 2: each plane's values against
the planar model (a strip's in-plane plane) and the planar model of the arm turned by 90
degrees (written by hand: width and height swapped), and the planar branch's whirl
instability in the model in both planes against fcrm.whirl.whirl_multipliers."""

from __future__ import annotations

import json

import numpy as np
import pytest

from fcrm.cli import main
from fcrm.config import PAPER_THICKNESS, PAPER_WIDTH

STRIP = ["--set", "beam.section=rect", "--set", f"beam.width={PAPER_WIDTH}",
         "--set", f"beam.thickness={PAPER_THICKNESS}"]
BOTH = ["--set", "model.planes=2"]


def tube(width: float, height: float) -> list[str]:
    return ["--set", "beam.section=rect_tube", "--set", f"beam.width={width}",
            "--set", f"beam.height={height}", "--set", "beam.wall=0.0015",
            "--set", "beam.length=0.8", "--set", "beam.material=aluminium_6061",
            "--set", "payload.mass=0.1"]


def run_json(capsys, *args: str) -> dict:
    with pytest.raises(SystemExit) as exc:
        main([*args, "--json"])
    cap = capsys.readouterr()
    assert exc.value.code == 0, cap.err
    return json.loads(cap.out)


def close(a, b, rtol: float = 1e-10) -> bool:
    """a == b to rtol of the largest |b| (None -> nan, equal where both are)."""
    a, b = np.array(a, dtype=float), np.array(b, dtype=float)
    if a.shape != b.shape or not np.array_equal(np.isnan(a), np.isnan(b)):
        return False
    scale = float(np.nanmax(np.abs(b), initial=0.0)) or 1.0
    return bool(np.all(np.abs(np.nan_to_num(a - b)) <= rtol * scale))


def same_rom(d: dict, planar: dict) -> None:
    """A plane's `fcrm rom` values (modes summary, quadrature, tensors) are the planar ones."""
    for key in ("frequency_hz", "damping_ratio", "parametric_gain", "backbone_coefficient"):
        assert close([m[key] for m in d["modes"]], [m[key] for m in planar["modes"]]), key
    assert [m["character"] for m in d["modes"]] == [m["character"] for m in planar["modes"]]
    for key, t in planar["tensors"].items():
        assert close(d["tensors"][key], t), key
    assert d["time_scale"] == pytest.approx(planar["time_scale_s"], rel=1e-10)
    # the quadrature check: both below round-off level changes of the coefficients
    assert d["quadrature"] == pytest.approx(planar["quadrature_relative_change"], abs=1e-10)


def plane_of(d: dict, i: int) -> dict:
    return {"modes": d["modes_by_plane"][i], "tensors": d["tensors_by_plane"][i],
            "time_scale": d["time_scale_by_plane_s"][i],
            "quadrature": d["quadrature_relative_change_by_plane"][i]}


@pytest.mark.parametrize("extra", [[], ["--dimensionless"]])
def test_rom_strip_in_plane_is_the_planar_rom(capsys, extra):
    args = ["rom", *extra, "--set", "model.modes=2", *STRIP]
    planar = run_json(capsys, *args)
    both = run_json(capsys, *args, *BOTH)
    assert both["plane"] == ["in_plane", "out_of_plane"]
    same_rom(plane_of(both, 0), planar)
    for key in planar:  # every planar key, with the planar (in-plane) value
        if key == "tensors":
            continue
        assert close(both[key], planar[key]) if isinstance(planar[key], float) else (
            key == "modes" or both[key] == planar[key]), key
    # out of the plane: sqrt(I_out / I_in) = width / thickness times higher, same g and kappa
    # (the shapes are the same; g and kappa do not depend on EI)
    f_in, f_out = (np.array(f) for f in both["natural_frequencies_by_plane_hz"])
    assert np.allclose(f_out / f_in, PAPER_WIDTH / PAPER_THICKNESS, rtol=1e-10)
    assert "whirl --method multiple-scales" in both["nonlinear_coupling"]


@pytest.mark.parametrize("extra", [[], ["--dimensionless"]])
def test_rom_tube_out_of_plane_is_the_turned_tubes_planar_rom(capsys, extra):
    args = ["rom", *extra, "--set", "model.modes=2"]
    both = run_json(capsys, *args, *tube(0.03, 0.02), *BOTH)
    turned = run_json(capsys, *args, *tube(0.02, 0.03))  # width <-> height, by hand
    planar = run_json(capsys, *args, *tube(0.03, 0.02))
    same_rom(plane_of(both, 1), turned)
    same_rom(plane_of(both, 0), planar)
    assert close(both["natural_frequencies_by_plane_hz"][1],
                 [m["frequency_hz"] for m in turned["modes"]])


def test_rom_text_shows_both_planes(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["rom", "--set", "model.modes=1", *tube(0.03, 0.02), *BOTH])
    out = capsys.readouterr().out
    assert exc.value.code == 0
    assert "in-plane" in out and "out-of-plane" in out and "one-to-one" in out


def test_sweep_frequency_strip_in_plane_is_the_planar_sweep(capsys):
    args = ["sweep-frequency", "--points", "7", "--range", "13.9", "14.4", "--a0", "30",
            "--max-periods", "300", "--set", "model.modes=1", *STRIP]
    planar = run_json(capsys, *args)
    both = run_json(capsys, *args, *BOTH)
    assert both["plane"] == ["in_plane", "out_of_plane"]
    for d in ("up", "down"):
        w = planar[d]["tip_amplitude_mm"]
        assert np.nanmax(np.array(w, dtype=float)) > 1.0  # inside the tongue somewhere
        assert close(both[d]["tip_amplitude_mm"], w)
        assert close(both[d]["tip_amplitude_by_plane_mm"][0], w)
        assert both[d]["out_of_plane_tip_amplitude_mm"] == [0.0] * 7
        for key in ("bounded", "converged", "period_multiple"):
            assert both[d][key] == planar[d][key], key
    assert both["resonance_by_plane_hz"][0] == pytest.approx(
        2 * both["natural_frequencies_by_plane_hz"][0][0], rel=1e-12)


def test_sweep_frequency_out_of_plane_seed_needs_both_planes_and_a_torsionally_stiff_arm(
        capsys):
    def err(*args: str) -> str:
        with pytest.raises(SystemExit) as exc:
            main(["sweep-frequency", "--points", "3", *args])
        e = capsys.readouterr().err
        assert exc.value.code == 2 and e.count("\n") == 1, e
        return e

    assert err("--out-of-plane-tip", "1").startswith(
        "error: --out-of-plane-tip: needs model.planes = 2")
    assert err("--out-of-plane-tip", "1", *STRIP, *BOTH).startswith(
        "error: beam.section: the first twist frequency")


NEAR_SQUARE = [*tube(0.0195, 0.02), "--set", "model.modes=1", "--set", "damping.ratio=0.003",
               "--set", "excitation.axial_amplitude=300"]


def test_continue_strip_in_plane_branch_is_the_planar_branch(capsys):
    args = ["continue", "--harmonics", "3", "--points", "41", "--set", "model.modes=1",
            "--set", "excitation.axial_amplitude=30", *STRIP]
    planar = run_json(capsys, *args)
    both = run_json(capsys, *args, *BOTH)
    assert both["meta"]["plane"] == ["in_plane", "out_of_plane"]
    p1 = [b for b in planar["branches"] if b["kind"] == "periodic"]
    p2 = [b for b in both["branches"] if b["kind"] == "periodic"]
    assert p1 and [b["plane"] for b in p2] == ["in_plane"] * len(p1)
    for b1, b2 in zip(p1, p2, strict=True):
        assert close(b2["parameter"], b1["parameter"], rtol=1e-8)
        assert close(b2["tip_amplitude_mm"], b1["tip_amplitude_mm"], rtol=1e-8)
        assert close(b2["tip_amplitude_by_plane_mm"][0], b1["tip_amplitude_mm"], rtol=1e-8)
        assert b2["out_of_plane_tip_amplitude_mm"] == [0.0] * len(b1["parameter"])
        assert b2["stable"] == b1["stable"]
    # a strip's condensed twist is not far above its bending: no out-of-plane stability
    assert both["meta"]["stability"].startswith("in-plane branches only")


def whirl_onset_hz(lo: float, hi: float) -> float:
    """The frequency [Hz] where the planar orbit's out-of-plane multiplier crosses 1
    (fcrm.whirl.whirl_multipliers: the steady planar orbit's monodromy), by bisection."""
    from fcrm import load_config
    from fcrm.config import parse_assignments
    from fcrm.whirl import whirl_multipliers

    cfg = load_config(overrides=parse_assignments(NEAR_SQUARE[1::2]))

    def g(f: float) -> float:
        return whirl_multipliers(cfg, f, 300.0, modes=1)["max_multiplier"] - 1.0

    assert g(lo) < 0.0 < g(hi)
    for _ in range(7):  # to 1/128 of the bracket
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if g(mid) < 0.0 else (lo, mid)
    return 0.5 * (lo + hi)


def test_continue_near_square_planar_branch_whirls_at_the_floquet_onset(capsys, tmp_path):
    """19.5 x 20 x 1.5 mm aluminium tube: the upper in-plane branch of the principal tongue
    turns unstable in the model in both planes where whirl_multipliers' out-of-plane
    multiplier crosses 1; the planar model calls the same branch stable."""
    args = ["continue", "--range", "40.0", "40.6", "--points", "61", *NEAR_SQUARE]
    planar = run_json(capsys, *args)
    nc = tmp_path / "branches.nc"
    both = run_json(capsys, *args, *BOTH, "--out", str(nc))
    (b1,) = [b for b in planar["branches"] if b["kind"] == "periodic"]
    (b2,) = [b for b in both["branches"] if b["plane"] == "in_plane"]
    f, mu = np.array(b2["parameter"]), np.array(b2["max_multiplier"])
    assert close(f, b1["parameter"], rtol=1e-8)
    assert close(b2["tip_amplitude_mm"], b1["tip_amplitude_mm"], rtol=1e-8)
    i0 = int(np.argmax(mu < 1.0))  # past the branch point on the trivial branch (mu = 1)
    k = i0 + int(np.argmax(mu[i0:] > 1.0))  # the first unstable point
    assert k > i0 and np.all(mu[k:] > 1.0) and not any(b2["stable"][k:])
    assert all(b2["stable"][i0:k])
    crossing = f[k - 1] + (1.0 - mu[k - 1]) / (mu[k] - mu[k - 1]) * (f[k] - f[k - 1])
    step = f[k] - f[k - 1]
    onset = whirl_onset_hz(f[k - 1] - 0.5 * step, f[k] + 0.5 * step)
    assert onset == pytest.approx(40.149, abs=2e-3)
    assert abs(crossing - onset) <= f[k] - f[k - 1]  # the continuation's step there
    # the planar model: stable over the same stretch
    assert all(b1["stable"][k - 1:k + 3])
    # its branch point (the whirl) on the branch, at the onset
    bp = [s["parameter"] for s in b2["special_points"] if s["type"] == "branch_point"]
    assert len(bp) == 1 and bp[0] == pytest.approx(onset, abs=f[k] - f[k - 1])
    import xarray as xr

    ds = xr.open_dataset(nc)
    assert ds["tip_amplitude_by_plane_mm"].dims == ("point", "plane")
    ds.close()
