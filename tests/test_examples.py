"""Every gallery example (examples/plot_*.py) runs, and the numbers it states agree with
values obtained independently: closed forms, literature values, or a second method.

The examples run in-process with runpy under tmp_path (matplotlib's Agg backend); each test
reads the example's module-level results from the namespace it returns.
"""

from __future__ import annotations

import math
import runpy
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from scipy.integrate import solve_bvp  # noqa: E402
from scipy.optimize import brentq  # noqa: E402

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

# The paper's arm from its raw data (Ju et al. 2017; I from the 67.5 mm x 2 mm section)
L0, RHO0, E0, B0, H0 = 0.4, 2030.0, 25e9, 0.0675, 0.002
EI0 = E0 * B0 * H0**3 / 12.0
RHOA0 = RHO0 * B0 * H0


def run_example(name: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> dict:
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(plt, "show", lambda *a, **k: None)
    try:
        return runpy.run_path(str(EXAMPLES / name), run_name="__gallery__")
    finally:
        plt.close("all")


def tip_mass_roots(n: int, m_bar: float, j_bar: float = 0.0) -> np.ndarray:
    """beta L roots of the closed-form clamped-free frequency equation with tip mass and
    rotary inertia, scaled by cosh to stay finite (independent of fcrm.modal)."""

    def eq(lam: float) -> float:
        c, s, ch, sh = math.cos(lam), math.sin(lam), math.cosh(lam), math.sinh(lam)
        v = (1 + c * ch + m_bar * lam * (c * sh - s * ch) - j_bar * lam**3 * (ch * s + sh * c)
             + m_bar * j_bar * lam**4 * (1 - c * ch))
        return v / ch

    grid = np.arange(0.05, 3.5 * n + 3.0, 0.01)
    vals = np.array([eq(x) for x in grid])
    idx = np.nonzero(np.sign(vals[:-1]) != np.sign(vals[1:]))[0][:n]
    return np.array([brentq(eq, grid[i], grid[i + 1], xtol=1e-15) for i in idx])


def frequencies_hz(n, length, ei, rho_a, m_t=0.0, j_t=0.0) -> np.ndarray:
    lam = tip_mass_roots(n, m_t / (rho_a * length), j_t / (rho_a * length**3))
    return lam**2 / (2 * math.pi * length**2) * math.sqrt(ei / rho_a)


def static_tip(length, ei, rho_a, m_t, a) -> float:
    """Linear static tip deflection of a cantilever under its weight and a tip load [m]."""
    return a * (rho_a * length**4 / (8 * ei) + m_t * length**3 / (3 * ei))


def elastica_tip(length, ei, rho_a, m_t, a) -> float:
    """Tip deflection of the inextensible elastica under dead loads a (rho A ds, m_t) [m]."""

    def f(s, y):
        return np.vstack([y[1], -(rho_a * (length - s) + m_t) * a * np.cos(y[0]) / ei,
                          np.sin(y[0])])

    s = np.linspace(0.0, length, 201)
    sol = solve_bvp(f, lambda ya, yb: np.array([ya[0], yb[1], ya[2]]), s, np.zeros((3, s.size)),
                    tol=1e-10, max_nodes=100000)
    assert sol.success
    return float(sol.sol(length)[2])


TESTED = set()


def covers(name):
    def deco(fn):
        TESTED.add(name)
        return fn
    return deco


def test_every_example_has_a_test():
    scripts = {p.name for p in EXAMPLES.glob("plot_*.py")}
    assert scripts, "no gallery examples found"
    assert scripts == TESTED


@covers("plot_01_paper_arm_table1.py")
def test_table1(tmp_path, monkeypatch):
    ns = run_example("plot_01_paper_arm_table1.py", tmp_path, monkeypatch)
    paper = ns["TABLE1_HZ"]
    for m_t in (0.0, 0.05, 0.1):
        ref = frequencies_hz(3, L0, EI0, RHOA0, m_t)
        np.testing.assert_allclose(ns["analytic_hz"][m_t], ref, rtol=1e-9)
        np.testing.assert_allclose(ns["fem_hz"][m_t], ref, rtol=2e-5)
    # literature: the bare arm within 0.3 % of the paper's ANSYS values
    np.testing.assert_allclose(ns["analytic_hz"][0.0], paper[0.0], rtol=3e-3)
    # the fitted payload reproduces each published row (closed form, this file) to 0.3 %
    for m_t in (0.05, 0.1):
        fit = frequencies_hz(3, L0, EI0, RHOA0, ns["fitted_kg"][m_t])
        np.testing.assert_allclose(fit, paper[m_t], rtol=3e-3)
        assert ns["fitted_kg"][m_t] > 1.5 * m_t


@pytest.mark.heavy
@covers("plot_02_floquet_chart.py")
def test_floquet_chart(tmp_path, monkeypatch):
    ns = run_example("plot_02_floquet_chart.py", tmp_path, monkeypatch)
    rom = ns["rom"]
    f1, f2, _ = frequencies_hz(3, L0, EI0, RHOA0, 0.05)
    # first-order threshold 4 zeta omega^2 M11 / |G11| from the model matrices
    w1 = 2 * math.pi * f1
    a0c = 4 * 0.005 * w1**2 * rom.mass[0, 0] / abs(rom.parametric[0, 0])
    assert ns["floquet_a0c"] == pytest.approx(a0c, rel=1e-3)
    assert ns["floquet_f_at_min"] == pytest.approx(2 * f1, rel=3e-3)
    regions = {r.label: r for r in ns["chart"].regions}
    assert {"2f1", "f1+f2", "2f2"} <= set(regions)
    assert regions["2f1"].frequency_hz == pytest.approx(2 * f1, rel=0.02)
    assert regions["f1+f2"].frequency_hz == pytest.approx(f1 + f2, rel=0.02)


@covers("plot_03_frc_vs_continuation.py")
def test_frc_vs_continuation(tmp_path, monkeypatch):
    ns = run_example("plot_03_frc_vs_continuation.py", tmp_path, monkeypatch)
    rom, a0 = ns["rom"], ns["a0"]
    w, z = rom.natural_frequencies[0], rom.damping_ratios[0]
    g = rom.parametric[0, 0] / rom.mass[0, 0]
    s = math.sqrt((a0 * g / (2 * w)) ** 2 - 4 * (z * w) ** 2)  # first-order tongue half-width
    edges = [(2 * w - s) / (2 * math.pi), (2 * w + s) / (2 * math.pi)]
    np.testing.assert_allclose(ns["ms_boundaries_hz"], edges, rtol=5e-4)
    np.testing.assert_allclose(ns["hb_boundaries_hz"], edges, rtol=5e-4)
    # two methods: within 20 % at 95..155 mm, closer nearer the boundary (smaller amplitude)
    rel = np.abs(ns["ms_tip_mm"] / ns["hb_tip_mm"] - 1)
    assert np.all(rel < 0.2) and np.all(np.diff(rel) < 0)


@covers("plot_04_move_with_servo_ripple.py")
def test_move_with_ripple(tmp_path, monkeypatch):
    ns = run_example("plot_04_move_with_servo_ripple.py", tmp_path, monkeypatch)
    z = 0.01
    static = static_tip(L0, EI0, RHOA0, 0.05, ns["accel_m_s2"])
    overshoot = 1 + math.exp(-math.pi * z / math.sqrt(1 - z * z))  # step response, 1 DOF
    assert ns["peak_accel_mm"] == pytest.approx(1e3 * static * overshoot, rel=0.03)
    v, lead, r = ns["speed_m_s"], ns["lead_m"], ns["ripple"]
    assert ns["ripple_amplitude_m_s2"] == pytest.approx(2 * math.pi * r * v * v / lead, rel=5e-3)
    assert ns["ripple_frequency_hz"] == pytest.approx(v / lead, rel=2e-3)
    f1 = frequencies_hz(1, L0, EI0, RHOA0, 0.05)[0]
    assert ns["residual_frequency_hz"] == pytest.approx(f1 * math.sqrt(1 - z * z), rel=2e-3)


@covers("plot_05_operating_envelope.py")
def test_operating_envelope(tmp_path, monkeypatch):
    ns = run_example("plot_05_operating_envelope.py", tmp_path, monkeypatch)
    from fcrm.config import load_config
    from fcrm.rom import build_rom

    lead, a = 0.01, 40.0
    assert set(ns["bands"]) == {0.0, 0.05, 0.1}
    for m_t, (lo, hi) in ns["bands"].items():
        f1 = frequencies_hz(1, L0, EI0, RHOA0, m_t)[0]
        v_star = 2 * f1 * lead  # the knock (order 1) at twice f1
        assert 0.5 * (lo + hi) == pytest.approx(v_star, rel=5e-3)
        rom = build_rom(load_config(overrides={"payload.mass": m_t}))
        w, z = rom.natural_frequencies[0], rom.damping_ratios[0]
        g = rom.parametric[0, 0] / rom.mass[0, 0]
        half = math.sqrt((a * g / (4 * w)) ** 2 - (z * w) ** 2) / w  # first-order estimate
        assert 0.5 * (hi - lo) / v_star == pytest.approx(half, rel=0.1)


@covers("plot_06_large_deflection_cubic_vs_exact.py")
def test_large_deflection(tmp_path, monkeypatch):
    ns = run_example("plot_06_large_deflection_cubic_vs_exact.py", tmp_path, monkeypatch)
    loads = ns["loads_m_s2"]
    ref = np.array([elastica_tip(L0, EI0, RHOA0, 0.05, a) for a in loads])
    np.testing.assert_allclose(ns["tip_m"]["exact"], ref, rtol=1e-3)
    lin = np.array([static_tip(L0, EI0, RHOA0, 0.05, a) for a in loads])
    np.testing.assert_allclose(ns["linear_m"], lin, rtol=1e-12)
    cubic = ns["tip_m"]["cubic"]
    assert cubic[0] == pytest.approx(ref[0], rel=2e-3)  # small deflection: models agree
    assert cubic[-1] > 1.1 * ref[-1]  # at 0.64 L the cubic model overestimates by > 10 %


@covers("plot_07_resumable_sweep_zarr.py")
def test_resumable_sweep(tmp_path, monkeypatch):
    ns = run_example("plot_07_resumable_sweep_zarr.py", tmp_path, monkeypatch)
    assert ns["chunks_skipped"] == 2
    assert ns["chunks_computed"] + ns["chunks_skipped"] == ns["again"].n_chunks
    f = ns["f"]
    assert f.sizes == {"beam.length": 5, "payload.mass": 4, "mode": 2}
    assert np.all(np.isfinite(f.values))
    lam1 = 1.8751040687119611  # first root of 1 + cos x cosh x = 0
    ref = lam1**2 / (2 * math.pi * ns["lengths_m"] ** 2) * math.sqrt(EI0 / RHOA0)
    np.testing.assert_allclose(ns["bare_f1_hz"], ref, rtol=1e-9)
    # with payload: spot checks against the closed-form equation
    for length in (0.3, 0.5):
        for m_t in (0.1,):
            got = f.sel(mode=1, **{"beam.length": length, "payload.mass": m_t}).item()
            assert got == pytest.approx(frequencies_hz(1, length, EI0, RHOA0, m_t)[0],
                                        rel=1e-9)


@covers("plot_08_user_arm_from_toml.py")
def test_user_arm(tmp_path, monkeypatch):
    ns = run_example("plot_08_user_arm_from_toml.py", tmp_path, monkeypatch)
    length, rho, e, b, h, m_t, j_t = 0.6, 7850.0, 200e9, 0.03, 0.004, 0.2, 2e-4
    ei, rho_a = e * b * h**3 / 12, rho * b * h
    ref = frequencies_hz(3, length, ei, rho_a, m_t, j_t)
    np.testing.assert_allclose(ns["analytic_hz"], ref, rtol=1e-9)
    np.testing.assert_allclose(ns["fem_hz"], ref, rtol=2e-5)
    # threshold 4 zeta omega1^2 M11 / |G11| with zeta = 0.02 from the file
    rom = ns["rom"]
    a0c = 4 * 0.02 * (2 * math.pi * ref[0]) ** 2 * rom.mass[0, 0] / abs(rom.parametric[0, 0])
    assert ns["critical_a0_m_s2"] == pytest.approx(a0c, rel=1e-9)


@covers("plot_09_user_sweep_quantity.py")
def test_user_quantity(tmp_path, monkeypatch):
    ns = run_example("plot_09_user_sweep_quantity.py", tmp_path, monkeypatch)
    sag = ns["sag"]
    assert ns["res"].n_errors == 0 and sag.attrs["units"] == "mm"
    for i, length in enumerate(ns["lengths_m"]):
        for j, m_t in enumerate(ns["payloads_kg"]):
            ref = 1e3 * static_tip(length, EI0, RHOA0, m_t, 9.80665)
            assert sag.values[i, j] == pytest.approx(ref, rel=3e-3)


@covers("plot_10_growth_inside_the_tongue.py")
def test_growth_rate(tmp_path, monkeypatch):
    ns = run_example("plot_10_growth_inside_the_tongue.py", tmp_path, monkeypatch)
    rom, a0 = ns["rom"], ns["a0_m_s2"]
    w, z = rom.natural_frequencies[0], rom.damping_ratios[0]
    g = rom.parametric[0, 0] / rom.mass[0, 0]
    ms_rate = a0 * g / (4 * w) - z * w  # first-order multiple scales at exact resonance
    assert ns["floquet_rate"] == pytest.approx(ms_rate, rel=2e-3)
    assert ns["simulated_rate"] == pytest.approx(ns["floquet_rate"], rel=1e-3)


@covers("plot_11_fem_convergence.py")
def test_fem_convergence(tmp_path, monkeypatch):
    ns = run_example("plot_11_fem_convergence.py", tmp_path, monkeypatch)
    ref = frequencies_hz(3, L0, EI0, RHOA0, 0.05, 1e-5)
    np.testing.assert_allclose(ns["exact_hz"], ref, rtol=1e-9)
    order = ns["observed_order"]
    assert np.all(np.abs(order[1:] - 4.0) < 0.15)  # h^4 from 4 elements on
    assert np.all(ns["errors"] > 0)  # FE frequencies converge from above (Rayleigh-Ritz)


@covers("plot_12_lateral_resonance.py")
def test_lateral_resonance(tmp_path, monkeypatch):
    ns = run_example("plot_12_lateral_resonance.py", tmp_path, monkeypatch)
    np.testing.assert_allclose(ns["ms_mm"], ns["simulated_mm"], rtol=1e-2)
    rom, a = ns["rom"], ns["a_m_s2"]
    w, z = rom.natural_frequencies[0], rom.damping_ratios[0]
    linear_mm = 1e3 * abs(rom.tip_shape[0] * rom.forcing[0]) * a / (2 * z * w * w)
    assert ns["peak_mm"] == pytest.approx(linear_mm, rel=5e-3)
    f1 = frequencies_hz(1, L0, EI0, RHOA0, 0.05)[0]
    assert ns["peak_hz"] == pytest.approx(f1, rel=1e-3)


API_MODULES = ("fcrm.errors", "fcrm.config", "fcrm.modal", "fcrm.fem", "fcrm.rom", "fcrm.models",
               "fcrm.excitation", "fcrm.statics", "fcrm.identify", "fcrm.paper",
               "fcrm.perturbation", "fcrm.simulate", "fcrm.floquet", "fcrm.continuation",
               "fcrm.exact", "fcrm.envelope", "fcrm.sweep", "fcrm.report", "fcrm.measure",
               "fcrm.shaping", "fcrm.gravity", "fcrm.spatial",
               "fcrm.whirl", "fcrm.design")


def docstring_examples():
    """(name, object, API module) of every public API function, class and compiled (numba)
    function of the modules the API pages document, each under the first API module that
    exports it; their methods and properties are found by doctest."""
    import importlib
    import inspect

    found = {}
    for modname in API_MODULES:
        try:
            mod = importlib.import_module(modname)
        except ImportError:  # a subpackage another issue has not landed yet
            continue
        names = getattr(mod, "__all__", None) or [n for n in vars(mod) if not n.startswith("_")]
        for n in names:
            obj = getattr(mod, n, None)
            compiled = hasattr(obj, "py_func")  # a numba dispatcher: __doc__ is py_func's
            if not (inspect.isfunction(obj) or inspect.isclass(obj) or compiled):
                continue
            if obj.__module__.startswith("fcrm"):
                found.setdefault(f"{obj.__module__}.{obj.__qualname__}", (obj, modname))
    return sorted((name, obj, modname) for name, (obj, modname) in found.items())


def _doctests(modname: str | None = None) -> dict:
    import doctest

    finder = doctest.DocTestFinder(recurse=True)  # into classes: methods and properties
    tests = {}
    for name, obj, owner in docstring_examples():
        if modname is None or owner == modname:
            for test in finder.find(obj, name, globs={}):
                if test.examples:
                    tests.setdefault(test.name, test)
    return tests


def test_docstring_examples_cover_the_api():
    assert len(_doctests()) >= 300


# one test per API module, so that xdist spreads the ~1 750 examples over its workers; the
# simulation's examples (about a minute of integration on 2 cores) and the shaping ones (the
# spectrum designs, 13 s) run in the heavy tier
HEAVY_EXAMPLE_MODULES = ("fcrm.simulate", "fcrm.shaping")


@pytest.mark.parametrize("modname", [
    pytest.param(m, marks=pytest.mark.heavy) if m in HEAVY_EXAMPLE_MODULES else m
    for m in API_MODULES])
def test_docstring_examples_run(modname, tmp_path, monkeypatch):
    """The Examples sections of the API docstrings (functions, classes, their methods and
    properties) run, and print what they state (ELLIPSIS for the digits they do not)."""
    import doctest

    monkeypatch.chdir(tmp_path)  # examples that write files write them here
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    for test in _doctests(modname).values():
        runner.run(test)
        plt.close("all")
    failed, _ = runner.summarize(verbose=False)
    assert failed == 0


@covers("plot_13_identify_from_klipper_record.py")
def test_identify_from_record(tmp_path, monkeypatch):
    ns = run_example("plot_13_identify_from_klipper_record.py", tmp_path, monkeypatch)
    m_true = ns["TRUE_PAYLOAD_KG"]
    truth = frequencies_hz(3, L0, EI0, RHOA0, m_true)
    np.testing.assert_allclose(ns["frequencies_hz"], truth, rtol=2e-4)
    np.testing.assert_allclose(ns["damping_ratios"], 0.01, atol=5e-4)
    assert ns["fitted_payload_kg"] == pytest.approx(m_true, rel=1e-3)
    # the stated SDs cover the actual errors
    err = np.abs(np.array(ns["frequencies_hz"]) - truth)
    assert np.all(err < 5 * np.array(ns["frequency_sd_hz"]) + 1e-9 * truth)


def percentage_vibration(t, a, f_hz, zeta):
    """Singer & Seering's residual vibration of a pulse train (t [s], a), written out here."""
    t, a = np.asarray(t, float), np.asarray(a, float)
    w = 2 * np.pi * np.asarray(f_hz, float)[..., None]
    wd = w * math.sqrt(1 - zeta**2)
    s = np.sum(a * np.exp(zeta * w * t) * np.exp(1j * wd * t), axis=-1)
    return np.exp(-zeta * w[..., 0] * t[-1]) * np.abs(s) / a.sum()


@covers("plot_14_input_shaper_payload_range.py")
def test_input_shaper(tmp_path, monkeypatch):
    ns = run_example("plot_14_input_shaper_payload_range.py", tmp_path, monkeypatch)
    z = 0.01
    dense = np.linspace(0.0, 0.1, 21)
    f = np.array([frequencies_hz(2, L0, EI0, RHOA0, m) for m in dense])  # (21, 2)
    robust = ns["robust"]
    for k in range(2):  # modes 1 and 2 matter over the range
        v = percentage_vibration(robust.t_s, robust.a, f[:, k], z)
        assert np.max(v) <= 0.05 + 1e-3
    # the ZV shaper is Singer & Seering's closed form at 0.05 kg
    f1 = frequencies_hz(1, L0, EI0, RHOA0, 0.05)[0]
    kk = math.exp(-z * math.pi / math.sqrt(1 - z * z))
    zv = ns["zv"]
    np.testing.assert_allclose(zv.a, [1 / (1 + kk), kk / (1 + kk)], rtol=1e-12)
    np.testing.assert_allclose(zv.t_s, [0.0, 1 / (2 * f1 * math.sqrt(1 - z * z))], rtol=1e-9)
    worst = np.max(percentage_vibration(zv.t_s, zv.a, f[:, 0], z))
    assert ns["zv_worst"] == pytest.approx(worst, rel=1e-6) and worst > 0.5
    # the nonlinear arm's residual is cut by V of mode 1 at 0.05 kg (mode 1 carries 99.7 %)
    ratio = ns["residual_mm"]["shaped"] / ns["residual_mm"]["unshaped"]
    assert ratio == pytest.approx(percentage_vibration(robust.t_s, robust.a, f1, z), rel=0.15)


def buckling_multiplier(length, ei, rho_a, m_t, g) -> float:
    """Factor on the load g (rho A (L - x) + m_t) that buckles a standing cantilever: shooting
    on EI theta'' + N(x) theta = 0, theta(0) = 0, theta'(L) = 0 (dead vertical loads)."""
    from scipy.integrate import solve_ivp

    def end_moment(lam):
        def rhs(x, y):
            return [y[1], -lam * g * (rho_a * (length - x) + m_t) * y[0] / ei]

        sol = solve_ivp(rhs, (0.0, length), [0.0, 1.0], method="DOP853", rtol=1e-11,
                        atol=1e-13)
        return sol.y[1, -1]

    # Dunkerley's lower bound from Euler (tip load) and Greenhill (own weight) brackets it
    est = 1.0 / (g * m_t / (math.pi**2 * ei / (4 * length**2))
                 + g * rho_a * length**3 / (7.837 * ei))
    lo, hi = 0.9 * est, 1.3 * est
    assert end_moment(lo) > 0 > end_moment(hi)
    return brentq(end_moment, lo, hi, xtol=1e-12, rtol=1e-12)


@covers("plot_15_hanging_vs_standing_arm.py")
def test_hanging_vs_standing(tmp_path, monkeypatch):
    ns = run_example("plot_15_hanging_vs_standing_arm.py", tmp_path, monkeypatch)
    g, m_t = 9.80665, ns["PAYLOAD_KG"]
    # buckling by shooting (this file) against the FE buckling of fcrm.gravity
    assert ns["load_factor"] == pytest.approx(buckling_multiplier(L0, EI0, RHOA0, m_t, g),
                                              rel=1e-3)
    crit = brentq(lambda m: buckling_multiplier(L0, EI0, RHOA0, m, g) - 1.0, 1.0, 3.0,
                  xtol=1e-8)
    assert ns["critical_payload_kg"] == pytest.approx(crit, rel=1e-3)
    # Greenhill: the bare standing arm buckles under its own weight at q L^3 / EI = 7.837
    assert buckling_multiplier(L0, EI0, RHOA0, 0.0, g) * g * RHOA0 * L0**3 / EI0 \
        == pytest.approx(7.837, rel=1e-3)
    # two methods, and the first-order symmetry of the shift
    for o in ("none", "hanging", "standing"):
        np.testing.assert_allclose(ns["galerkin_hz"][o], ns["fem_hz"][o], rtol=2e-6)
    np.testing.assert_allclose(ns["galerkin_hz"]["none"], frequencies_hz(3, L0, EI0, RHOA0, m_t),
                               rtol=1e-9)
    f2 = {o: ns["galerkin_hz"][o] ** 2 for o in ns["galerkin_hz"]}
    np.testing.assert_allclose(f2["hanging"] - f2["none"], f2["none"] - f2["standing"],
                               rtol=0.02)
    assert 1 - f2["standing"][0] / f2["none"][0] == pytest.approx(1 / ns["load_factor"], rel=0.05)
    assert np.all(np.diff(ns["f1_standing"]) < 0)


@covers("plot_16_nearly_square_arm_whirl.py")
def test_nearly_square_arm_whirl(tmp_path, monkeypatch):
    ns = run_example("plot_16_nearly_square_arm_whirl.py", tmp_path, monkeypatch)
    # the out-of-plane frequency from the section's other second moment (closed form ratio)
    cfg = ns["cfg"]
    p = cfg.beam.properties()
    ratio = np.sqrt(p["second_moment_out_of_plane"] / p["second_moment"])
    assert ns["f_out"] / ns["f_in"] == pytest.approx(ratio, rel=1e-12)
    # both sides of the multiple-scales onset by the integrated orbit's Floquet multipliers
    assert ns["below"]["max_multiplier"] < 1.0 < ns["above"]["max_multiplier"]
    assert ns["chart"].whirls.any() and not ns["chart"].whirls.all()
