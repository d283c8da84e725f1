"""CLI: fcrm modes / identify / rom."""

import json

import pytest

import fcrm.cli


def run(args, capsys):
    with pytest.raises(SystemExit) as exc:
        fcrm.cli.main(args)
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err


def test_modes_json_keys(capsys):
    code, out, _ = run(["modes", "--json", "--set", "model.modes=4"], capsys)
    d = json.loads(out)
    assert code == 0 and d["method"] == "analytic" and len(d["modes"]) == 4
    assert set(d["modes"][0]) >= {"index", "beta_l", "frequency_hz", "omega_rad_s", "nodes_m"}
    assert d["modes"][0]["beta_l"] == pytest.approx(1.87510, abs=1e-5)


def test_modes_fem_and_plot(capsys, tmp_path):
    code, out, _ = run(["modes", "--method", "fem", "--json"], capsys)
    assert code == 0 and json.loads(out)["method"] == "fem"
    png = tmp_path / "modes.png"
    code, _, _ = run(["modes", "--plot", str(png), "--payloads", "0", "0.05", "0.1"], capsys)
    assert code == 0 and png.stat().st_size > 10_000


def test_identify_recovers_a_known_payload(capsys):
    """Frequencies of a 0.07 kg payload computed by the FE model, fitted by the analytic one."""
    from fcrm import load_config
    from fcrm.fem import fem_modes

    f = fem_modes(load_config(overrides={"payload.mass": 0.07}), elements=80,
                  modes=3).frequencies_hz
    code, out, _ = run(["identify", "--json", "--frequencies", *[f"{v:.6f}" for v in f]], capsys)
    d = json.loads(out)
    assert code == 0 and d["payload"]["mass"] == pytest.approx(0.07, rel=1e-4)
    assert max(abs(r) for r in d["residuals"]) < 1e-5


def test_identify_bad_input(capsys):
    code, _, err = run(["identify", "--frequencies", "5", "--frequencies", "3"], capsys)
    assert code == 2 and "--frequencies" in err


def test_rom_json(capsys):
    code, out, _ = run(["rom", "--json", "--set", "model.modes=2"], capsys)
    d = json.loads(out)
    assert code == 0 and [m["character"] for m in d["modes"]] == ["hardening", "softening"]
    assert set(d["modes"][0]) >= {"index", "omega_rad_s", "parametric_gain",
                                  "backbone_coefficient", "character"}
    assert len(d["tensors"]["cubic"]) == 2


def test_mode_shape_plot_with_fem_overlay(tmp_path):
    """The FE shapes drawn over the analytic ones (the paper's Fig. 3 beside Fig. 2)."""
    from fcrm import load_config
    from fcrm.fem import fem_modes
    from fcrm.modal import modal_analysis
    from fcrm.plots.modes import plot_mode_shapes
    from fcrm.plots.style import save_figure

    cfgs = [load_config(overrides={"payload.mass": m}) for m in (0.0, 0.1)]
    fig = plot_mode_shapes([modal_analysis(c, 3) for c in cfgs], ["0", "0.1"], modes=3,
                           fem=[fem_modes(c, modes=3) for c in cfgs])
    out = save_figure(fig, tmp_path / "f.png", formats=("svg",))
    assert all(p.stat().st_size > 5_000 for p in out)
