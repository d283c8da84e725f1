"""fcrm.shaping pulse definitions against the published closed forms and tables, residual
vibration, SI shapers, Klipper's smoothing (issue 20). Reference values are typed here."""

import math

import numpy as np
import pytest

from fcrm.errors import FcrmInputError
from fcrm.shaping import Shaper, convolve, si_shaper, standard_shaper


def v_ref(t, a, f, z):
    """Singer & Seering's percentage vibration, written out independently of the module."""
    w = 2 * math.pi * f
    wd = w * math.sqrt(1 - z * z)
    s = sum(ai * math.exp(z * w * ti) * math.sin(wd * ti) for ti, ai in zip(t, a, strict=True))
    c = sum(ai * math.exp(z * w * ti) * math.cos(wd * ti) for ti, ai in zip(t, a, strict=True))
    return math.exp(-z * w * t[-1]) * math.hypot(s, c) / sum(a)


@pytest.mark.parametrize("z", [0.0, 0.05, 0.1, 0.3])
def test_zv_zvd_mzv_closed_forms(z):
    f = 7.3
    k = math.exp(-z * math.pi / math.sqrt(1 - z * z))
    td = 1 / (f * math.sqrt(1 - z * z))
    zv = standard_shaper("zv", f, z)
    np.testing.assert_allclose(zv.a, [1 / (1 + k), k / (1 + k)], rtol=1e-14)
    np.testing.assert_allclose(zv.t_s, [0, td / 2], rtol=1e-14)
    zvd = standard_shaper("zvd", f, z)
    np.testing.assert_allclose(zvd.a, np.array([1, 2 * k, k * k]) / (1 + k) ** 2, rtol=1e-14)
    np.testing.assert_allclose(zvd.t_s, [0, td / 2, td], rtol=1e-14)
    km = math.exp(-0.75 * z * math.pi / math.sqrt(1 - z * z))
    a1 = 1 - 1 / math.sqrt(2)
    raw = np.array([a1, (math.sqrt(2) - 1) * km, a1 * km * km])
    mzv = standard_shaper("mzv", f, z)
    np.testing.assert_allclose(mzv.a, raw / raw.sum(), rtol=1e-14)
    np.testing.assert_allclose(mzv.t_s, [0, 0.375 * td, 0.75 * td], rtol=1e-14)
    # zero vibration at the design frequency, by the independent formula and the module
    for s in (zv, zvd, mzv):
        assert v_ref(s.t_s, s.a, f, z) < 1e-12
        assert s.vibration(f, z) < 1e-12


def test_zv_at_zeta_0_1_typed_values():
    # K = exp(-0.1 pi / sqrt(0.99)) = 0.729248..., A1 = 1 / (1 + K), t2 = 1 / (2 f sqrt(0.99))
    s = standard_shaper("zv", 10.0, 0.1)
    np.testing.assert_allclose(s.a, [0.578285, 0.421715], atol=2e-6)
    np.testing.assert_allclose(s.t_s, [0.0, 0.0502519], atol=1e-7)


def test_ei_family_undamped_closed_forms():
    # Singhose et al.: EI (1+V)/4, (1-V)/2, (1+V)/4 at 0, T/2, T; 2-hump with
    # X = (V^2 (sqrt(1-V^2)+1))^(1/3), a1 = (3X^2+2X+3V^2)/(16X); 3-hump a1 = (1+3V+2
    # sqrt(2V(V+1)))/16, a2 = (1-V)/4, a3 = (1+V)/2 - 2 a1; V = 0.05. The polynomial fits
    # reproduce them to ~1e-3 at zeta = 0.
    f = 20.0
    ei = standard_shaper("ei", f, 0.0)
    np.testing.assert_allclose(ei.a, [0.2625, 0.475, 0.2625], atol=1e-3)
    np.testing.assert_allclose(ei.t_s * f, [0, 0.5, 1.0], atol=2e-4)
    h2 = standard_shaper("2hump_ei", f, 0.0)
    np.testing.assert_allclose(h2.a, [0.159787, 0.340213, 0.340213, 0.159787], atol=1.5e-3)
    np.testing.assert_allclose(h2.t_s * f, [0, 0.5, 1.0, 1.5], atol=3e-3)
    h3 = standard_shaper("3hump_ei", f, 0.0)
    np.testing.assert_allclose(h3.a, [0.112380, 0.2375, 0.300241, 0.2375, 0.112380], atol=1e-3)
    np.testing.assert_allclose(h3.t_s * f, [0, 0.5, 1.0, 1.5, 2.0], atol=2e-3)


def test_ei_family_published_fits_at_zeta_0_1():
    # the published damping fits (Singhose, Seering & Singer 1997) evaluated by hand at
    # zeta = 0.1; amplitudes normalised to sum 1 (the fits sum to 1 within 5e-4)
    td = 1 / math.sqrt(0.99)
    ei = standard_shaper("ei", 1.0, 0.1)
    np.testing.assert_allclose(ei.a, [0.354882, 0.452997, 0.192121], atol=2e-5)
    np.testing.assert_allclose(ei.t_s, [0, 0.504698 * td, td], atol=2e-5)
    h2 = standard_shaper("2hump_ei", 1.0, 0.1)
    raw = np.array([0.258667, 0.360119, 0.272903, 0.108821])
    np.testing.assert_allclose(h2.a, raw / raw.sum(), atol=2e-6)
    np.testing.assert_allclose(h2.t_s, [0, 0.515906, 1.008206, 1.488926], atol=2e-6)
    h3 = standard_shaper("3hump_ei", 1.0, 0.1)
    np.testing.assert_allclose(h3.a, [0.220854, 0.277211, 0.259699, 0.167055, 0.075179],
                               atol=2e-6)
    np.testing.assert_allclose(h3.t_s, [0, 0.540502, 1.028051, 1.505899, 1.982927], atol=2e-6)


@pytest.mark.parametrize("kind,humps", [("ei", 1), ("2hump_ei", 2), ("3hump_ei", 3)])
@pytest.mark.parametrize("z", [0.0, 0.1])
def test_hump_shapers_reach_the_tolerance(kind, humps, z):
    # the defining property: `humps` local maxima of V at the tolerable 5 % (the fits are
    # accurate to ~10 % of it), zeros between them
    s = standard_shaper(kind, 1.0, z)
    r = np.linspace(0.4, 1.7, 13001)
    v = np.array([v_ref(s.t_s, s.a, x, z) for x in r[::10]])
    inner = v[1:-1]
    mx = np.flatnonzero((inner > v[:-2]) & (inner > v[2:])) + 1
    assert len(mx) == humps
    np.testing.assert_allclose(v[mx], 0.05, atol=0.006)
    mn = np.flatnonzero((inner < v[:-2]) & (inner < v[2:])) + 1
    assert len(mn) >= humps + 1 and np.all(v[mn] < 0.01)


def test_ei_band_edges_equal_the_tolerance():
    # undamped closed-form EI: V(r) = |(1-V)/2 + (1+V)/2 cos(pi r)| equals V where
    # cos(pi r) = (3V - 1)/(1 + V): r = 0.800275 and 1.199725 for V = 0.05
    s = standard_shaper("ei", 12.0, 0.0)
    v = s.vibration(12.0 * np.array([0.800275, 1.199725]), 0.0)
    np.testing.assert_allclose(v, 0.05, atol=2e-3)
    inside = s.vibration(12.0 * np.linspace(0.81, 1.19, 200), 0.0)
    assert np.all(inside <= 0.05)


def test_residual_vibration_matches_reference_formula():
    s = standard_shaper("2hump_ei", 5.0, 0.07)
    for f, z in [(3.0, 0.0), (5.5, 0.07), (9.0, 0.2)]:
        assert s.vibration(f, z) == pytest.approx(v_ref(s.t_s, s.a, f, z), rel=1e-12)
    assert Shaper("custom", [0.0], [1.0], (1.0,), (0.0,)).vibration(3.0, 0.05) == 1.0


def test_convolution_multiplies_the_vibration():
    a = standard_shaper("zv", 4.0, 0.02)
    b = standard_shaper("mzv", 30.0, 0.02)
    ab = convolve([a, b])
    assert ab.duration_s == pytest.approx(a.duration_s + b.duration_s)
    for f in (3.0, 4.0, 17.0, 30.0, 55.0):
        assert ab.vibration(f, 0.02) == pytest.approx(
            float(a.vibration(f, 0.02) * b.vibration(f, 0.02)), abs=1e-14)
    assert ab.vibration(4.0, 0.02) < 1e-12 and ab.vibration(30.0, 0.02) < 1e-12


def test_si_shaper_meets_its_constraint_on_a_dense_grid():
    s = si_shaper([(9.0, 11.0, 0.0)], 0.05, nominal=[(10.0, 0.0)])
    f = np.linspace(9.0, 11.0, 4001)
    assert np.max(s.vibration(f, 0.0)) <= 0.05 * (1 + 1e-4)
    assert s.vibration(10.0, 0.0) < 1e-8
    assert np.all(s.a >= 0) and s.a.sum() == pytest.approx(1.0)
    # ZVD at 10 Hz (V = cos^2(pi r / 2) <= 2.5 % on 9..11 Hz, zero at 10 Hz) is feasible,
    # so the least-duration shaper is no longer than its 0.1 s (grid / bisection slack 1 %)
    assert s.duration_s <= 0.1 * 1.01
    # a damped band without a nominal zero
    s2 = si_shaper([(5.0, 8.0, 0.05)], 0.03)
    assert np.max(s2.vibration(np.linspace(5.0, 8.0, 3001), 0.05)) <= 0.03 * (1 + 1e-4)


def test_zv_smoothing_by_hand():
    # ZV at f = 40 Hz, zeta = 0: pulses 1/2, 1/2 at 0 and 1/(2f); centre ts = 1/(4f).
    # 180-degree offset: A/2 (1/(4f))^2 = 5000 / (32 f^2) = 0.09765625 mm
    # 90-degree offset: sqrt(2) / 2 (scv + A/2 / (4f)) / (4f) = 0.0911483 mm
    s = standard_shaper("zv", 40.0, 0.0)
    assert s.smoothing(5000.0, 5.0) == pytest.approx(0.09765625, rel=1e-12)
    # with scv = 20 mm/s the 90-degree offset dominates: sqrt(2)/2 (20 + 15.625) / 160
    assert s.smoothing(5000.0, 20.0) == pytest.approx(math.sqrt(2) / 2 * 35.625 / 160,
                                                       rel=1e-12)
    # max accel: 0.12 / (1 / (32 f^2)) = 6144 mm/s^2 (the 180-degree limit binds); checked
    # against a bisection of the smoothing itself
    assert s.max_accel(5.0, 0.12) == pytest.approx(6144.0, rel=1e-12)
    lo, hi = 1.0, 1e6
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if s.smoothing(mid, 5.0) <= 0.12 else (lo, mid)
    assert s.max_accel() == pytest.approx(lo, rel=1e-9)
    # a low-frequency shaper whose square-corner term alone exceeds the limit: 0
    assert standard_shaper("zv", 2.0, 0.0).max_accel() == 0.0


@pytest.mark.parametrize("args,word", [
    (("bogus", 5.0, 0.0), "type"), (("zv", 0.0, 0.0), "frequency"),
    (("zv", -3.0, 0.0), "frequency"), (("zv", 5.0, 1.0), "damping"),
    (("zv", 5.0, -0.1), "damping")])
def test_bad_shaper_arguments(args, word):
    with pytest.raises(FcrmInputError, match=word):
        standard_shaper(*args)


def test_bad_si_tolerance():
    for tol in (0.0, 1.0, float("nan")):
        with pytest.raises(FcrmInputError, match="tolerance"):
            si_shaper([(5.0, 6.0, 0.0)], tol)


def _klipper_closed_form_ei(kind, f, z, v=0.05):
    # the undamped EI-family closed forms with the damping factor K that Klipper used when
    # its documentation's example was made (Singhose's shapers, K-scaled amplitudes)
    df = math.sqrt(1 - z * z)
    k = math.exp(-z * math.pi / df)
    td = 1 / (f * df)
    if kind == "ei":
        a1 = 0.25 * (1 + v)
        return [a1, 0.5 * (1 - v) * k, a1 * k * k], [0, 0.5 * td, td]
    if kind == "2hump_ei":
        x = (v * v * (math.sqrt(1 - v * v) + 1)) ** (1 / 3)
        a1 = (3 * x * x + 2 * x + 3 * v * v) / (16 * x)
        a2 = (0.5 - a1) * k
        return [a1, a2, a2 * k, a1 * k**3], [0, 0.5 * td, td, 1.5 * td]
    a1 = 0.0625 * (1 + 3 * v + 2 * math.sqrt(2 * (v + 1) * v))
    a2 = 0.25 * (1 - v) * k
    a3 = (0.5 * (1 + v) - 2 * a1) * k * k
    return [a1, a2, a3, a2 * k * k, a1 * k**4], [0, 0.5 * td, td, 1.5 * td, 2 * td]


@pytest.mark.parametrize("kind,f,smoothing,max_accel", [
    ("zv", 34.4, 0.132, 4500), ("mzv", 34.6, 0.170, 3500), ("ei", 41.4, 0.188, 3200),
    ("2hump_ei", 51.8, 0.201, 3000), ("3hump_ei", 61.8, 0.215, 2800)])
def test_smoothing_and_max_accel_match_klipper_documentation(kind, f, smoothing, max_accel):
    # Klipper's docs/Measuring_Resonances.md example output ("Fitted shaper 'zv' frequency =
    # 34.4 Hz (..., smoothing ~= 0.132) ... suggested max_accel <= 4500 mm/sec^2"), damping
    # 0.1, printed as %.3f and rounded to 100 mm/s^2
    if kind in ("zv", "mzv"):
        s = standard_shaper(kind, f, 0.1)
    else:
        a, t = _klipper_closed_form_ei(kind, f, 0.1)
        s = Shaper(kind, t, a, (f,), (0.1,))
    assert round(s.smoothing(), 3) == pytest.approx(smoothing, abs=1e-9)
    assert round(s.max_accel() / 100) * 100 == max_accel


def test_design_result_api(tmp_path):
    import json

    import matplotlib

    matplotlib.use("Agg")
    import fcrm
    from fcrm.shaping import design_shapers, model_modes

    cfg = fcrm.load_config(overrides={"payload.mass": 0.05})
    d = design_shapers([model_modes(cfg)], types=("zv", "zvd", "si"))
    out = json.loads(json.dumps(d.to_dict()))  # JSON-ready
    assert out["recommended"]["type"] == "zv" and out["modes_that_matter"] == [1]
    ds = d.to_xarray()
    assert ds["vibration"].dims == ("candidate", "frequency_hz")
    assert ds["frequency_hz"].attrs["units"] == "Hz" and ds.sizes["candidate"] == 3
    assert np.all(np.isfinite(ds["vibration"].values))
    ax = d.plot()
    assert ax.get_xlabel() == "mode frequency [Hz]"
    # the least duration wins; SI (zero at mode 1, 5 % elsewhere) ties with ZV within 0.5 %
    # and the standard type is preferred
    durations = {c.shaper.type: c.shaper.duration_s for c in d.candidates}
    assert durations["si"] == pytest.approx(durations["zv"], rel=5e-3)
