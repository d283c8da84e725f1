"""Every result object follows one set of conventions (README, "Results"):

* ``to_xarray()``: units in the attrs, dimensions named frequency_hz, a0_m_s2, payload_kg,
  speed_m_s, time_s, mode (curves along ``point``); the values are the object's own fields;
* ``to_dict()``: JSON-ready after fcrm.jsonable.to_jsonable (json.dumps(allow_nan=False));
  ``to_json_dict()`` is a deprecated alias giving the same dict;
* ``plot(ax=None)`` returns a matplotlib Axes (the given one when passed);
* unbounded: ``bounded`` False, NaN in arrays / None in scalars and dicts, never inf or an
  exception.
"""

from __future__ import annotations

import functools
import json
import re
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

sys.path.insert(0, str(Path(__file__).parent))
from test_simulate_models import mathieu_duffing  # noqa: E402

import fcrm  # noqa: E402
from fcrm.jsonable import to_jsonable  # noqa: E402

SHARED_DIMS = {"frequency_hz", "a0_m_s2", "payload_kg", "speed_m_s", "time_s", "mode",
               "point", "backbone_point", "state", "direction", "x_m", "multiplier"}
W, ZETA, TIP = 2 * np.pi * 5.0, 0.005, 1.5


@functools.cache
def rom():
    return fcrm.build_rom(fcrm.load_config(overrides={"payload.mass": 0.05}), modes=2)


@functools.cache
def results() -> dict:
    """One small instance of every result type (cached: built once for all tests)."""
    from fcrm import continuation, exact, floquet, perturbation, simulate
    from fcrm.envelope import operating_envelope
    from fcrm.modal import modal_analysis

    r = rom()
    f1 = float(r.natural_frequencies_hz[0])
    a0c = perturbation.critical_a0(r, mode=1)
    out = {"modal": modal_analysis(fcrm.load_config()),
           "coefficients": perturbation.mode_coefficients(r, 1),
           "transition": perturbation.transition_curve(r, 1),
           "frequency_response": perturbation.frequency_response(r, 1, 2 * a0c),
           "excitation_response": perturbation.excitation_response(r, 1, 2 * f1),
           "primary": perturbation.primary_resonance(r, 1, 0.05)}
    out["branch"] = out["frequency_response"].branches[-1]
    out["chart"] = floquet.stability_chart(r, np.linspace(1.8, 2.2, 5) * f1,
                                           np.linspace(0.0, 3.0, 4) * a0c)
    out["simulation"] = simulate.simulate(r, 0.2, axial=(1.0, 2 * f1))
    mu = ZETA * W
    a0 = 8 * mu * W
    sig = np.array([-2.0, 0.0, 2.0]) * np.sqrt((a0 / (2 * W)) ** 2 - 4 * mu**2)
    lin = mathieu_duffing(W, ZETA, 1.0, 0.0, 0.0, tip=TIP)  # linear Mathieu: diverges at 0
    out["sweep"] = simulate.frequency_sweep(lin, (2 * W + sig) / (2 * np.pi), a0,
                                            direction="up", max_periods=3000)
    out["steady"] = simulate.steady_state(lin, (2 * W + sig[0]) / (2 * np.pi), a0)
    out["steady_unbounded"] = simulate.steady_state(lin, 2 * W / (2 * np.pi), a0,
                                                    max_periods=3000)
    osc = mathieu_duffing(2 * np.pi, 0.01, 1.0, 0.3 * (2 * np.pi) ** 2, 0.0, tip=1.0,
                          length=1.0, f=1.0)
    out["continuation"] = continuation.continuation_diagram(
        osc, continuation.HarmonicBalance(3), "excitation.lateral_frequency", (0.9, 1.1),
        amplitude_m_s2=0.05)
    out["continued_branch"] = out["continuation"].branches[-1]
    cfg = fcrm.load_config(overrides={"drive.harmonics": [
        {"order": 1, "acceleration": 40.0}, {"order": 1, "direction": "lateral",
                                             "acceleration": 0.2}]})
    out["envelope"] = operating_envelope(cfg, [0.12, 0.1412, 0.16], [0.0], refine_bands=False)
    ex = exact.build_exact_model(fcrm.load_config(), modes=1)
    out["exact_simulation"] = exact.simulate_exact(ex, 0.05, axial=(1.0, 8.0))
    out["exact_steady"] = exact.steady_exact(ex, axial=(1.0, 8.0), settle_periods=2,
                                             shooting_iterations=2)
    from fcrm.identify import identify_payload

    out["identification"] = identify_payload(fcrm.load_config(), [3.479, 33.199, 103.314])
    return out


NAMES = ["modal", "coefficients", "transition", "frequency_response", "excitation_response",
         "primary", "branch", "chart", "simulation", "sweep", "steady", "steady_unbounded",
         "continuation", "continued_branch", "envelope", "exact_simulation", "exact_steady",
         "identification"]


@pytest.mark.parametrize("name", NAMES)
def test_to_dict_is_json_ready(name):
    res = results()[name]
    d = res.to_dict()
    assert isinstance(d, dict) and d
    json.dumps(to_jsonable(d), allow_nan=False)
    if hasattr(type(res), "to_json_dict"):
        with pytest.warns(DeprecationWarning):
            old = res.to_json_dict()
        assert json.dumps(to_jsonable(old)) == json.dumps(to_jsonable(d))


@pytest.mark.parametrize("name", NAMES)
def test_to_xarray_dims_and_units(name):
    ds = results()[name].to_xarray()
    assert set(ds.dims) <= SHARED_DIMS, ds.dims
    for k in ds.coords:
        if ds[k].dtype.kind == "f" and k != "parameter_value":
            assert "units" in ds[k].attrs, k
    float_vars = [k for k in ds.data_vars if ds[k].dtype.kind == "f"]
    assert float_vars and all("units" in ds[k].attrs for k in float_vars)
    json.dumps(to_jsonable({k: v for k, v in ds.attrs.items()}))  # attrs: plain values


@pytest.mark.parametrize("name", NAMES)
def test_plot_returns_axes(name):
    from matplotlib.axes import Axes

    res = results()[name]
    ax = res.plot()
    assert isinstance(ax, Axes) and ax.has_data()
    fig, given = plt.subplots()
    assert res.plot(ax=given) is given
    plt.close("all")


def test_xarray_values_are_the_fields():
    r = results()
    ds = r["chart"].to_xarray()
    np.testing.assert_array_equal(ds["max_multiplier"].values, r["chart"].max_multiplier)
    np.testing.assert_array_equal(ds["a0_m_s2"].values, r["chart"].a0_m_s2)
    sim = r["simulation"]
    ds = sim.to_xarray()
    np.testing.assert_array_equal(ds["time_s"].values, sim.t)
    np.testing.assert_array_equal(ds["q"].values, sim.q)
    assert ds["tip_deflection_mm"].attrs["units"] == "mm"
    sw = r["sweep"]
    ds = sw.to_xarray()
    assert ds["tip_amplitude_mm"].dims == ("direction", "a0_m_s2", "frequency_hz")
    np.testing.assert_array_equal(ds["frequency_hz"].values, sw.frequencies_hz)
    np.testing.assert_array_equal(ds["tip_amplitude_mm"].values, sw.tip_amplitude_mm)
    fr = r["frequency_response"]
    ds = fr.to_xarray()
    for i, b in enumerate(fr.branches):
        sel = ds["branch"].values == i
        np.testing.assert_array_equal(ds["frequency_hz"].values[sel], b.x)
        np.testing.assert_array_equal(ds["tip_amplitude_mm"].values[sel], b.tip_amplitude_mm)
        np.testing.assert_array_equal(ds["stable"].values[sel], b.stable)
        assert ds.attrs["branch_names"][i] == b.name
    er = r["excitation_response"].to_xarray()
    assert "a0_m_s2" in er.coords and er["a0_m_s2"].attrs["units"] == "m/s^2"
    m = r["modal"]
    ds = m.to_xarray()
    np.testing.assert_array_equal(ds["frequency_hz"].values, m.frequencies_hz)
    np.testing.assert_array_equal(ds["shape"].values, m.shapes(ds["x_m"].values))
    env = r["envelope"]
    ds = env.to_xarray()
    np.testing.assert_array_equal(ds["max_multiplier"].values, env.max_multiplier)
    assert ds["speed_m_s"].attrs["units"] == "m/s" and ds["payload_kg"].attrs["units"] == "kg"
    c = r["continuation"]
    ds = c.to_xarray()
    np.testing.assert_array_equal(ds["frequency_hz"].values,
                                  np.concatenate([b.parameter for b in c.branches]))
    tc = r["transition"].to_xarray()
    np.testing.assert_array_equal(tc["frequency_upper_hz"].values,
                                  r["transition"].frequency_upper_hz)
    co = r["coefficients"]
    assert float(co.to_xarray()["kappa"]) == co.kappa
    st = r["steady"]
    assert float(st.to_xarray()["tip_amplitude_mm"]) == st.tip_amplitude_mm


def test_unbounded_convention():
    """bounded False; NaN in arrays, None in scalars and dicts; no inf, no exception."""
    r = results()
    sw = r["sweep"]
    assert list(sw.bounded[0, 0]) == [True, False, True]
    assert np.isnan(sw.tip_amplitude_mm[0, 0, 1]) and not np.isinf(sw.tip_amplitude_mm).any()
    assert to_jsonable(sw.to_dict())["tip_amplitude_mm"][0][0][1] is None
    st = r["steady_unbounded"]
    assert not st.bounded and st.tip_amplitude_mm is None
    assert st.to_dict()["tip_amplitude_mm"] is None
    assert np.isnan(float(st.to_xarray()["tip_amplitude_mm"]))
    env = r["envelope"]
    unstable = env.max_multiplier > 1
    assert unstable.any() and (~unstable).any()
    np.testing.assert_array_equal(env.bounded, ~unstable)
    assert np.isnan(env.tip_amplitude_mm[unstable]).all()
    assert np.isfinite(env.tip_amplitude_mm[~unstable]).all()
    assert not np.isinf(env.tip_amplitude_mm).any()
    # the exact model's shooting: unbounded when the transient folds the arm over
    from fcrm import exact

    ex = exact.build_exact_model(fcrm.load_config(), modes=1)
    se = exact.steady_exact(ex, axial=(1.0, 8.0), qd0=[400.0], settle_periods=2)
    assert not se.bounded and se.tip_amplitude_mm is None and se.residual is None
    json.dumps(to_jsonable(se.to_dict()), allow_nan=False)
    # a multiplier that overflows within one period: inf (not an amplitude), no exception
    from fcrm import floquet

    f1 = float(rom().natural_frequencies_hz[0])
    assert floquet.max_multiplier(rom(), 2 * f1, 1e8) == np.inf
    assert np.all(np.abs(floquet.floquet_multipliers(rom(), 2 * f1, 1e8)) == np.inf)


def test_readme_python_example_runs():
    """The README's Python blocks run as written (the docs' example cannot rot)."""
    text = (Path(__file__).parents[1] / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert blocks
    for code in blocks:
        exec(compile(code, "README.md", "exec"), {"__name__": "readme"})
    plt.close("all")


def test_plots_is_the_bottom_layer():
    """fcrm.plots draws results duck-typed: it imports nothing of fcrm but itself and errors."""
    import ast

    for path in (Path(__file__).parents[1] / "src" / "fcrm" / "plots").glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import) else
                     [node.module or ""] if isinstance(node, ast.ImportFrom) else [])
            for n in names:
                if n == "fcrm" or n.startswith("fcrm."):
                    assert n.startswith(("fcrm.plots", "fcrm.errors")), (path.name, n)


def test_library_errors_name_parameters_and_the_cli_its_flags(capsys):
    """The library names API parameters; fcrm.cli.main maps them to the flags."""
    from fcrm.cli import main
    from fcrm.cli.common import cli_message
    from fcrm.envelope import operating_envelope
    from fcrm.errors import FcrmInputError

    with pytest.raises(FcrmInputError, match="^speeds_m_s: ") as exc:
        operating_envelope(fcrm.load_config(), [0.2, 0.1], [0.0])
    assert cli_message(str(exc.value)).startswith("--speeds: ")
    assert cli_message("method: use method='shooting'") == "--method: use --method shooting"
    assert cli_message("a0_m_s2: must be >= 0") == "a0_m_s2: must be >= 0"  # not a flag
    with pytest.raises(SystemExit) as code:
        main(["identify", "--frequencies", "5", "3"])
    err = capsys.readouterr().err
    assert code.value.code == 2 and err.startswith("error: --frequencies: ")
    assert len(err.strip().splitlines()) == 1
