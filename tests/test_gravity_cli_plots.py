"""`fcrm floquet` and `fcrm modes --plot` under gravity.

* fcrm floquet with lateral gravity reports (JSON) and draws (--plot) the sag-driven
  primary-resonance bands beside the parametric tongues; their centres are the natural
  frequencies of the linearisation about the equilibrium that `fcrm modes` reports (1e-3).
* fcrm modes --plot draws the shapes of the linearisation about the equilibrium: the drawn
  arrays are the loaded Galerkin shapes exactly, agree with the prestressed FE (geometric
  stiffness of N(x) = (rho A (L - x) + m_t) g, an independent discretisation), and differ
  from the unloaded shapes for a hanging arm with a heavy payload.
"""

from __future__ import annotations

import json
import math

import matplotlib
import numpy as np
import pytest
from scipy.linalg import eigh

import fcrm.cli
from fcrm.config import load_config

matplotlib.use("Agg")

ARM = ["--set", "payload.mass=0.05", "--set", "model.modes=2"]


def run(args, capsys):
    with pytest.raises(SystemExit) as exc:
        fcrm.cli.main(args)
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err


def test_floquet_reports_and_draws_the_primary_bands(capsys, tmp_path):
    grav = ["--set", "gravity.orientation=horizontal"] + ARM
    code, out, err = run(["modes", "--json"] + grav, capsys)
    assert code == 0, err
    f_modes = [m["frequency_hz"] for m in json.loads(out)["modes"]]
    # an independent discretisation: the corotational FE about its sagged state (measured
    # 1.3e-4, 4.1e-4 from the 2-mode Galerkin model)
    code, out, err = run(["modes", "--json", "--method", "fem"] + grav, capsys)
    assert code == 0, err
    f_fem = [m["frequency_hz"] for m in json.loads(out)["modes"]]
    png = tmp_path / "chart.png"
    code, out, err = run(["floquet", "--omega", "3", "10", "36", "--a0", "0", "20", "3",
                          "--json", "--plot", str(png)] + grav, capsys)
    assert code == 0, err
    d = json.loads(out)
    bands = d["primary_bands"]
    assert [b["mode"] for b in bands] == [1, 2]
    for b, f, ff in zip(bands, f_modes, f_fem, strict=True):
        assert abs(b["resonance_hz"] / f - 1) < 1e-3
        assert abs(b["resonance_hz"] / ff - 1) < 1e-3
        assert b["frequency_min_hz"] < b["resonance_hz"] < b["frequency_max_hz"]
        assert b["tip_per_ripple_m_s2"] > 0
    assert bands[0]["in_range"] and not bands[1]["in_range"]
    assert "m per m/s^2" in d["primary_band_measure"]
    assert png.stat().st_size > 0
    # the parametric tongue 2 f1 is still there, beside the primary band at f1
    assert any(r["label"] == "2f1" for r in d["regions"])
    # without gravity: no bands (and no key)
    code, out, _ = run(["floquet", "--omega", "3", "10", "4", "--a0", "0", "20", "2",
                        "--json"] + ARM, capsys)
    assert code == 0 and "primary_bands" not in json.loads(out)


def test_floquet_plot_shades_the_band_at_f1():
    from fcrm.cli.floquet_cmds import floquet_figure, primary_bands_of
    from fcrm.floquet import stability_chart
    from fcrm.rom import build_rom

    cfg = load_config(overrides={"gravity.orientation": "horizontal", "payload.mass": 0.05,
                                 "model.modes": 2})
    rom = build_rom(cfg)
    bands = primary_bands_of(cfg)
    chart = stability_chart(rom, np.linspace(3.0, 10.0, 15), [0.0, 20.0])
    fig = floquet_figure(chart, rom, bands)
    (ax,) = [a for a in fig.axes if a.get_xlabel().startswith("axial")]
    shaded = [p for p in ax.patches if (p.get_gid() or "").startswith("primary_band_")]
    assert [p.get_gid() for p in shaded] == ["primary_band_1"]  # f2 ~ 34 Hz: off the chart
    x = np.asarray(shaded[0].get_path().transformed(shaded[0].get_patch_transform()).vertices)
    lo, hi = float(x[:, 0].min()), float(x[:, 0].max())
    assert lo == pytest.approx(bands[0]["frequency_min_hz"], rel=1e-12)
    assert hi == pytest.approx(bands[0]["frequency_max_hz"], rel=1e-12)
    assert ax.get_xlim() == (3.0, 10.0)
    matplotlib.pyplot.close(fig)
    cfg0 = cfg.with_overrides({"gravity.orientation": "none"})
    assert primary_bands_of(cfg0) == []
    # hanging: q0 = 0, the ripple does not force the straight arm
    assert primary_bands_of(cfg.with_overrides({"gravity.orientation": "hanging"})) == []


def _fe_shapes(cfg, count: int, elements: int = 40):
    """Mass-normalised FE shapes w(x_nodes) of the prestressed arm (hanging: axial only)."""
    from fcrm.fem import assemble
    from fcrm.statics import axial_force, static_acceleration

    ax, ay = static_acceleration(cfg)
    assert ay == 0.0
    fe = assemble(cfg, elements, axial_force=axial_force(cfg, ax))
    w2, v = eigh(fe.K - fe.Kg, fe.M, subset_by_index=[0, count - 1])
    return fe.x[1:], v[0::2], np.sqrt(w2)


def test_modes_plot_draws_the_loaded_shapes(capsys, tmp_path):
    from fcrm.cli.modal_cmds import mode_shape_figure
    from fcrm.gravity.modes import modes_about_equilibrium
    from fcrm.modal import modal_analysis

    # 5 kg hanging: tension ~ 50 N, seven times EI / L^2; 8 Galerkin modes (the FE
    # difference falls ~3x from 6 to 8 modes: 6.2e-4 -> 2.1e-4 for mode 3)
    cfg = load_config(overrides={"gravity.orientation": "hanging", "payload.mass": 5.0,
                                 "model.modes": 8})
    fig = mode_shape_figure(cfg, "galerkin")
    gm = modes_about_equilibrium(cfg, "galerkin", count=3)
    loaded = gm.shapes()
    bare = modal_analysis(cfg, 8)
    s = math.sqrt(bare.mass_per_length * bare.length)  # the plot's dimensionless scale
    xf, wf, omega_fe = _fe_shapes(cfg, 3)
    assert np.allclose(gm.omega_rad_s / omega_fe, 1, rtol=1e-5)  # the same loaded problem
    for k in (1, 2, 3):
        line = fig.axes[k - 1].lines[0]
        x, y = 1e-3 * np.asarray(line.get_xdata()), np.asarray(line.get_ydata())
        # exactly the loaded shapes
        assert np.allclose(y, s * loaded.mode_shape(k, x), rtol=1e-12, atol=1e-12)
        # the prestressed FE (independent): same shape, mass-normalised, to 5e-4 of the peak
        # (measured 1.6e-5, 7.7e-5, 2.1e-4 for modes 1-3)
        yf = s * loaded.mode_shape(k, xf)
        fe = s * wf[:, k - 1] * np.sign(wf[:, k - 1] @ yf)
        assert np.abs(yf - fe).max() < 5e-4 * np.abs(fe).max()
        # and not the unloaded shape of the same arm (measured 3.7e-2, 1.4e-2, 1.7e-2)
        y0 = s * bare.mode_shape(k, x)
        y0 = y0 * np.sign(y0 @ y)
        assert np.abs(y - y0).max() > 1e-2 * np.abs(y).max()
    matplotlib.pyplot.close(fig)
    png = tmp_path / "modes.png"
    code, _, err = run(["modes", "--plot", str(png), "--set", "gravity.orientation=hanging",
                        "--set", "payload.mass=5.0"], capsys)
    assert code == 0, err
    assert png.stat().st_size > 0
