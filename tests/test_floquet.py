"""Floquet charts: against solve_ivp, Hill's determinant (damped Mathieu), first-order theory,
combination tongues, convergence of every grid point, periodic multi-harmonic excitation."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from fcrm import floquet as fq
from fcrm.errors import FcrmInputError
from fcrm.rom_types import ReducedOrderModel


def hand_rom(omegas_hz, zetas, g, mass=None) -> ReducedOrderModel:
    w = 2 * np.pi * np.asarray(omegas_hz, float)
    n = w.size
    m = np.eye(n) if mass is None else np.asarray(mass, float)
    return ReducedOrderModel(mass=m, damping=np.diag(2 * np.asarray(zetas) * w) @ m,
                             stiffness=np.diag(w**2) @ m, parametric=np.asarray(g, float),
                             forcing=np.zeros(n), cubic=np.zeros((n,) * 4),
                             inertia=np.zeros((n,) * 4), tip_shape=np.ones(n), length=1.0)


def ivp_monodromy(rom, f, a, rtol=1e-11, harmonics=None):
    """Reference: DOP853 on the first-order matrix ODE of the full (non-transformed) model."""
    n = rom.modes
    mi = np.linalg.inv(rom.mass)
    a0 = np.zeros((2 * n, 2 * n))
    a0[:n, n:] = np.eye(n)
    a0[n:, :n] = -mi @ rom.stiffness
    a0[n:, n:] = -mi @ rom.damping
    b = np.zeros_like(a0)
    b[n:, :n] = mi @ rom.parametric
    period = 1.0 / f
    if harmonics is None:
        harmonics = [(1, a, 0.0)]

    def rhs(t, y):
        e = sum(ak * np.cos(2 * np.pi * k * t / period + ph) for k, ak, ph in harmonics)
        return ((a0 + e * b) @ y.reshape(2 * n, 2 * n)).ravel()

    s = solve_ivp(rhs, (0, period), np.eye(2 * n).ravel(), method="DOP853", rtol=rtol,
                  atol=rtol * 1e-3)
    return s.y[:, -1].reshape(2 * n, 2 * n)


def _scaled_err(rom, m, r):
    s = np.diag(np.r_[np.ones(rom.modes), 1 / rom.natural_frequencies])
    si = np.linalg.inv(s)
    return np.abs(si @ (m - r) @ s).max() / np.abs(si @ r @ s).max()


@pytest.fixture(scope="module")
def mathieu():
    return hand_rom([5.0], [0.02], [[1.0]])


@pytest.fixture(scope="module")
def three_mode():
    # non-identity mass and coupled G: exercises the M0 transform
    m = np.array([[1.0, 0.1, 0.0], [0.1, 1.2, 0.05], [0.0, 0.05, 0.9]])
    g = np.array([[3.9, 1.1, -2.7], [1.1, 21.6, -4.7], [-2.7, -4.7, 62.4]])
    w = 2 * np.pi * np.array([7.0, 44.0, 124.0])
    return ReducedOrderModel(mass=m, damping=np.diag(2 * 0.01 * w), stiffness=np.diag(w**2),
                             parametric=g, forcing=np.zeros(3), cubic=np.zeros((3,) * 4),
                             inertia=np.zeros((3,) * 4), tip_shape=np.ones(3), length=0.4)


@pytest.mark.parametrize("f,a", [(14.0, 20.0), (3.0, 50.0), (90.0, 300.0), (250.0, 800.0)])
def test_monodromy_matches_solve_ivp(three_mode, f, a):
    m = fq.monodromy(three_mode, f, a)
    r = ivp_monodromy(three_mode, f, a)
    assert _scaled_err(three_mode, m, r) < 1e-8
    assert abs(fq.max_multiplier(three_mode, f, a) - np.abs(np.linalg.eigvals(r)).max()) < 1e-8


def test_unforced_monodromy_is_matrix_exponential(three_mode):
    # a0 = 0: Phi(T) = expm(A0 T) exactly
    n = 3
    mi = np.linalg.inv(three_mode.mass)
    a0 = np.block([[np.zeros((n, n)), np.eye(n)],
                   [-mi @ three_mode.stiffness, -mi @ three_mode.damping]])
    m = fq.monodromy(three_mode, 5.0, 0.0)
    assert _scaled_err(three_mode, m, scipy.linalg.expm(a0 * 0.2)) < 1e-10
    mu = fq.floquet_multipliers(three_mode, 5.0, 0.0)
    lam = np.linalg.eigvals(a0)
    assert np.allclose(np.sort(np.abs(mu)), np.sort(np.abs(np.exp(lam * 0.2))), rtol=1e-10)
    # largest exponent = -min(zeta w) for the unforced model
    assert fq.max_exponent(three_mode, 5.0, 0.0) == pytest.approx(
        np.max(lam.real), rel=1e-8)


def hill_transition_a0(w0, zeta, g, f_exc, odd: bool, nmax: int = 41) -> float:
    """Lowest a0 > 0 with a periodic (odd: period 2T, even: period T) solution of
    x'' + 2 zeta w0 x' + (w0^2 - a0 g cos W t) x = 0: Hill's infinite determinant as a
    generalized eigenvalue problem in a0 over x = sum c_n exp(i n W t / 2)."""
    big_w = 2 * np.pi * f_exc
    ns = np.arange(-nmax, nmax + 1)
    ns = ns[(ns % 2 == 1)] if odd else ns[(ns % 2 == 0)]
    d = np.diag(w0**2 - (ns * big_w / 2) ** 2 + 2j * zeta * w0 * ns * big_w / 2)
    s = np.zeros((ns.size, ns.size))
    for i in range(ns.size - 1):
        s[i, i + 1] = s[i + 1, i] = g / 2
    ev = scipy.linalg.eigvals(d, s.astype(complex))
    ev = ev[np.isfinite(ev)]
    real = ev[(np.abs(ev.imag) < 1e-8 * np.abs(ev)) & (ev.real > 0)].real
    return float(real.min()) if real.size else np.inf


def test_damped_mathieu_matches_hill_determinant(mathieu):
    w0, zeta = 2 * np.pi * 5.0, 0.02
    freqs = np.array([4.9, 5.0, 5.05, 9.6, 9.9, 10.0, 10.2, 10.5])
    a = np.linspace(0.0, 700.0, 15)
    chart = fq.stability_chart(mathieu, freqs, a, critical_rtol=1e-7)
    for f, c in zip(freqs, chart.critical_a0, strict=True):
        hill = min(hill_transition_a0(w0, zeta, 1.0, f, True),
                   hill_transition_a0(w0, zeta, 1.0, f, False))
        assert np.isfinite(hill) and hill < 700.0
        assert c == pytest.approx(hill, rel=1e-4)
    # the principal tongue bottom: first order 4 zeta w0^2 / g
    assert chart.critical_a0[5] == pytest.approx(4 * zeta * w0**2, rel=0.02)
    wide = fq.stability_chart(mathieu, np.linspace(3.0, 12.0, 37), a, refine=False)
    assert [r.label for r in wide.regions] == ["2f1/3", "2f1/2", "2f1"]
    for r in wide.regions:
        # Hill's determinant confirms each tongue reaches below the top of the grid there
        assert hill_transition_a0(w0, zeta, 1.0, r.frequency_hz, r.order % 2 == 1) < 700.0
        assert r.frequency_hz == pytest.approx(r.resonance_hz, rel=0.05)


def test_chart_grid_converged(three_mode):
    # every grid point of a small chart against a twice-refined, higher-order chart
    f = np.linspace(4.0, 260.0, 9)
    a = np.linspace(0.0, 400.0, 7)
    c1 = fq.stability_chart(three_mode, f, a, refine=False)
    c2 = fq.stability_chart(three_mode, f, a, refine=False, order=30, step_factor=2.0)
    assert np.max(np.abs(c1.max_multiplier - c2.max_multiplier)) < 1e-9
    assert np.array_equal(c1.stable, c2.stable)
    assert c1.max_multiplier.shape == (9, 7)
    # and a sample of points against solve_ivp
    for i, j in [(0, 6), (4, 3), (8, 6)]:
        r = ivp_monodromy(three_mode, f[i], a[j])
        assert abs(c1.max_multiplier[i, j] - np.abs(np.linalg.eigvals(r)).max()) < 1e-8


def test_combination_tongue_only_with_coupling():
    fz = [3.0, 7.0]
    freqs = np.linspace(9.0, 11.0, 21)
    a = np.linspace(0.0, 100.0, 11)
    coupled = fq.stability_chart(hand_rom(fz, [0.01, 0.01], [[1.0, 1.0], [1.0, 1.0]]),
                                 freqs, a)
    uncoupled = fq.stability_chart(hand_rom(fz, [0.01, 0.01], [[1.0, 0.0], [0.0, 1.0]]),
                                   freqs, a)
    assert not np.any(~uncoupled.stable) and uncoupled.regions == ()
    assert [r.label for r in coupled.regions] == ["f1+f2"]
    # first-order combination threshold 4 zeta w1 w2 / |G12| at Omega = w1 + w2
    w1, w2 = 2 * np.pi * 3.0, 2 * np.pi * 7.0
    i = np.argmin(np.abs(freqs - 10.0))
    assert coupled.critical_a0[i] == pytest.approx(4 * 0.01 * w1 * w2, rel=0.03)


def test_periodic_excitation_matches_cos_and_ivp(three_mode):
    # a single harmonic k = 1 is the cos chart point
    assert fq.periodic_max_multiplier(three_mode, 1 / 14.0, [(1, 20.0, 0.0)]) == pytest.approx(
        fq.max_multiplier(three_mode, 14.0, 20.0), abs=1e-12)
    h = [(1, 15.0, 0.3), (2, 10.0, -1.0), (5, 30.0, 2.0)]
    ref = np.abs(np.linalg.eigvals(ivp_monodromy(three_mode, 7.0, 0.0, harmonics=h))).max()
    assert fq.periodic_max_multiplier(three_mode, 1 / 7.0, h) == pytest.approx(ref, abs=1e-8)
    batch = fq.periodic_max_multiplier_batch(three_mode, [1 / 7.0, 1 / 14.0], h)
    assert batch[0] == pytest.approx(ref, abs=1e-12)
    assert batch[1] == pytest.approx(fq.periodic_max_multiplier(three_mode, 1 / 14.0, h),
                                     abs=1e-12)


def test_unbounded_is_reported_not_nan():
    rom = hand_rom([5.0], [0.0], [[1.0]])
    mu = fq.max_multiplier(rom, 10.0, 1e7)
    assert mu == np.inf or (np.isfinite(mu) and mu > 1e3)


@pytest.mark.parametrize("kw", [dict(frequencies_hz=[1.0, np.nan], a0_m_s2=[0.0, 1.0]),
                                dict(frequencies_hz=[-1.0, 2.0], a0_m_s2=[0.0, 1.0]),
                                dict(frequencies_hz=[2.0, 1.0], a0_m_s2=[0.0, 1.0]),
                                dict(frequencies_hz=[1.0, 2.0], a0_m_s2=[-1.0, 1.0])])
def test_bad_grid_raises(mathieu, kw):
    with pytest.raises(FcrmInputError):
        fq.stability_chart(mathieu, **kw)
    with pytest.raises(FcrmInputError):
        fq.periodic_max_multiplier(mathieu, 0.1, [(1.5, 1.0, 0.0)])


def test_paper_arm_matches_first_order_boundary_at_small_a0():
    from fcrm.config import load_config
    from fcrm.rom import build_rom

    rom = build_rom(load_config(), modes=3)
    for p in (0, 1):
        w, z = rom.natural_frequencies[p], rom.damping_ratios[p]
        g = rom.parametric[p, p] / rom.mass[p, p]
        f = 2 * w / (2 * np.pi) * np.array([1 - 0.01, 1.0, 1 + 0.01])
        ac = 4 * z * w**2 / g
        chart = fq.stability_chart(rom, f, np.linspace(0, 3 * ac, 7))
        dw = 2 * np.pi * f - 2 * w
        first = 2 * w / g * np.sqrt(dw**2 + (2 * z * w) ** 2)
        np.testing.assert_allclose(chart.critical_a0, first, rtol=0.02)
        assert all(r.label == f"2f{p + 1}" for r in chart.regions)


def test_cli_json_keys_and_bad_grid(capsys, tmp_path):
    import json

    import fcrm.cli

    with pytest.raises(SystemExit) as e:
        fcrm.cli.main(["floquet", "--omega", "12", "16", "5", "--a0", "0", "40", "5", "--json",
                       "--set", "model.modes=2", "--out", str(tmp_path / "c.nc"),
                       "--plot", str(tmp_path / "c.png")])
    assert e.value.code == 0
    assert (tmp_path / "c.png").stat().st_size > 1000
    d = json.loads(capsys.readouterr().out)
    assert {"frequency_hz", "a0_m_s2", "max_multiplier", "critical_a0_m_s2"} <= set(d)
    assert np.array(d["max_multiplier"], dtype=float).shape == (5, 5)
    assert len(d["critical_a0_m_s2"]) == 5 and d["critical_a0_m_s2"][0] is None
    import xarray as xr

    ds = xr.open_dataset(tmp_path / "c.nc", engine="scipy")
    assert ds["max_multiplier"].shape == (5, 5)
    for bad in (["--omega", "16", "12", "5"], ["--omega", "0", "12", "5"],
                ["--omega", "1", "12", "1"], ["--omega", "1", "12", "nan"]):
        with pytest.raises(SystemExit) as e:
            fcrm.cli.main(["floquet", *bad, "--a0", "0", "40", "5"])
        assert e.value.code == 2
        err = capsys.readouterr().err
        assert err.startswith("error: --omega") and err.count("\n") == 1
    with pytest.raises(SystemExit) as e:
        fcrm.cli.main(["floquet", "--omega", "1", "12", "5", "--a0", "-1", "40", "5"])
    assert e.value.code == 2


def test_critical_below_first_grid_value_is_refined(mathieu):
    # the grid starts inside the tongue: the bracket [0, a0[0]] is refined, not clamped
    w0, zeta = 2 * np.pi * 5.0, 0.02
    chart = fq.stability_chart(mathieu, [10.0], [200.0, 300.0], critical_rtol=1e-7)
    assert chart.critical_a0[0] == pytest.approx(
        hill_transition_a0(w0, zeta, 1.0, 10.0, True), rel=1e-4)
    empty = fq.stability_chart(mathieu, [7.5], [0.0, 50.0])
    assert np.isnan(empty.critical_a0[0]) and empty.regions == ()
    assert empty.to_json_dict()["critical_a0_m_s2"] == [None]


def test_compiled_spectral_radius_matches_lapack(three_mode):
    from fcrm.floquet._kernels import spectral_radius

    rng = np.random.default_rng(3)
    mats = [rng.standard_normal((n, n)) for n in (2, 3, 6, 12) for _ in range(50)]
    # badly scaled (balancing) and orthogonal (equal-modulus complex pairs) cases
    mats += [(m * d[:, None]) / d[None, :] for m, d in
             ((rng.standard_normal((8, 8)), 10.0 ** rng.uniform(-4, 4, 8)) for _ in range(50))]
    mats += [0.97 * scipy.linalg.expm(s - s.T) for s in rng.standard_normal((50, 12, 12))]
    mats += [fq.monodromy(three_mode, f, a) for f, a in ((14.0, 20.0), (88.0, 300.0))]
    for m in mats:
        ref = np.abs(np.linalg.eigvals(m)).max()
        assert spectral_radius(m, np.empty_like(m)) == pytest.approx(ref, rel=1e-11)
    bad = np.eye(3)
    bad[1, 2] = np.inf
    assert spectral_radius(bad, np.empty_like(bad)) == np.inf


@pytest.mark.heavy
def test_amplitude_polynomial_path_matches_taylor_every_point(three_mode):
    # rows of >= POLY_MIN_LANES lanes take the amplitude-polynomial path; every point against
    # the per-lane Taylor integration at twice the steps and order 30 (deep into the tongues:
    # several sub-intervals per period, multipliers up to ~1e3)
    from fcrm.floquet import _core

    p = _core.prepare(three_mode)
    f = np.linspace(3.0, 260.0, 11)
    a = np.linspace(0.0, 900.0, 40)
    harm = [np.array([[2 * np.pi * x, 1.0, 0.0]]) for x in f]
    sc = np.broadcast_to(a, (f.size, a.size))
    mu, mono, _ = _core.evaluate(p, 1 / f, harm, sc, keep=True, method="poly")
    assert _core.LAST_PLAN.count.max() > 1
    ref, ref_mono, _ = _core.evaluate(p, 1 / f, harm, sc, order=30, step_factor=2.0, keep=True,
                                      method="taylor")
    assert np.all(np.abs(mu - ref) <= 1e-10 * np.maximum(1.0, ref))
    assert np.array_equal(mu > 1 + 1e-9, ref > 1 + 1e-9) and np.any(ref > 1.5)
    s = np.r_[p.omega, np.ones(3)]
    err = np.abs((mono - ref_mono) * s[:, None] / s[None, :]).max(axis=(2, 3))
    assert np.all(err <= 1e-10 * np.maximum(1.0, np.abs(ref_mono).max(axis=(2, 3))))
    # the public chart uses this path for wide rows
    chart = fq.stability_chart(three_mode, f, a, refine=False)
    assert np.array_equal(chart.max_multiplier, mu)


def test_polynomial_tail_check_subdivides(three_mode, monkeypatch):
    # an a priori interval length far too long: the a posteriori tail check must subdivide
    from fcrm.floquet import _core

    p = _core.prepare(three_mode)
    f = np.array([5.0, 40.0])
    a = np.linspace(0.0, 600.0, 32)
    harm = [np.array([[2 * np.pi * x, 1.0, 0.0]]) for x in f]
    sc = np.broadcast_to(a, (2, a.size))
    ref, _ = _core.evaluate(p, 1 / f, harm, sc, method="taylor")
    monkeypatch.setattr(_core, "POLY_REACH", 1e3)
    mu, _ = _core.evaluate(p, 1 / f, harm, sc, method="poly")
    assert _core.LAST_PLAN.count[0] > 1
    assert np.all(np.abs(mu - ref) <= 1e-10 * np.maximum(1.0, ref))


def test_lane_batched_spectral_radius_matches_lapack(three_mode):
    # lanes that do not deflate within the sweep limit are flagged (the caller falls back to
    # the scalar routine); every other lane must match LAPACK
    from fcrm.floquet._kernels import batch_radius

    rng = np.random.default_rng(5)
    for m2 in (2, 4, 6, 12):
        lanes = 16
        mats = rng.standard_normal((lanes, m2, m2))
        mats[1] = 0.97 * scipy.linalg.expm(mats[1] - mats[1].T)  # equal-modulus pairs
        mats[2] = np.diag(np.arange(1.0, m2 + 1))  # exactly split
        h = np.ascontiguousarray(np.moveaxis(mats, 0, 2))
        res, failed = np.empty(lanes), np.empty(lanes, bool)
        batch_radius(h, res, failed, 30)
        ref = np.abs(np.linalg.eigvals(mats)).max(axis=1)
        assert (~failed).sum() >= lanes // 2
        np.testing.assert_allclose(res[~failed], ref[~failed], rtol=1e-12)
    # monodromies (scaled coordinates) deflate without fallback
    p = fq._core.prepare(three_mode)
    s = np.r_[p.omega, np.ones(3)]
    t = np.zeros((6, 6))
    t[:3, :3] = t[3:, 3:] = p.vinv
    ti = np.zeros((6, 6))
    ti[:3, :3] = ti[3:, 3:] = p.v
    mats = np.array([s[:, None] * (t @ fq.monodromy(three_mode, f, a) @ ti) / s[None, :]
                     for f in (5.0, 14.0, 60.0, 88.0) for a in (30.0, 150.0, 300.0, 600.0)])
    h = np.ascontiguousarray(np.moveaxis(mats, 0, 2))
    res, failed = np.empty(16), np.empty(16, bool)
    batch_radius(h, res, failed, 30)
    assert not failed.any()
    np.testing.assert_allclose(res, np.abs(np.linalg.eigvals(mats)).max(axis=1), rtol=1e-12)


def test_unconverged_qr_points_go_to_lapack(three_mode):
    # the kernels flag a non-converged QR iteration with -1; those points are recomputed
    from fcrm.floquet import _core

    p = _core.prepare(three_mode)
    f = np.array([14.0, 60.0])
    harm = [np.array([[2 * np.pi * x, 1.0, 0.0]]) for x in f]
    mu, mono, _ = _core.evaluate(p, 1 / f, harm, np.array([[20.0, 300.0]] * 2), keep=True,
                                 method="taylor")
    res = mu.copy()
    res[0, 1] = res[1, 0] = -1.0
    _core._lapack_unconverged(res, mono, p)
    np.testing.assert_allclose(res, mu, rtol=1e-12)
    assert res[0, 1] == pytest.approx(np.abs(np.linalg.eigvals(mono[0, 1])).max(), rel=1e-12)


def test_polynomial_path_single_mode_every_point(mathieu):
    # one mode, strong pumping: many sub-intervals and all 16 powers (the regime where the
    # amplitude powers need the strict step bound); tolerance set by multiplier collisions
    from fcrm.floquet import _core

    p = _core.prepare(mathieu)
    f = np.linspace(3.0, 12.0, 19)
    a = np.linspace(0.0, 700.0, 40)
    harm = [np.array([[2 * np.pi * x, 1.0, 0.0]]) for x in f]
    sc = np.broadcast_to(a, (f.size, a.size))
    mu, _ = _core.evaluate(p, 1 / f, harm, sc, method="poly")
    assert _core.LAST_PLAN.npow.max() == _core.POLY_TERMS
    ref, _ = _core.evaluate(p, 1 / f, harm, sc, order=30, step_factor=2.0, method="taylor")
    assert np.all(np.abs(mu - ref) <= 1e-9 * np.maximum(1.0, ref))
    assert np.array_equal(mu > 1 + 1e-9, ref > 1 + 1e-9) and np.any(ref > 1.5)


def test_huge_amplitudes_on_wide_rows_fall_back_to_per_lane_path():
    # a0 so large that the polynomial propagators would need ~5e6 sub-intervals: the grid is
    # evaluated lane by lane instead, and overflow is reported as unbounded, not NaN
    from fcrm.floquet import _core

    rom = hand_rom([5.0], [0.0], [[1.0]])
    a = np.linspace(0.0, 1e9, 40)
    mu = fq.max_multiplier_grid(rom, [10.0], a)
    assert not np.any(np.isnan(mu)) and mu[0, -1] > 1e3
    assert mu[0, 0] == pytest.approx(1.0, abs=1e-9)
    with pytest.raises(FcrmInputError):
        _core.evaluate(_core.prepare(rom), np.array([0.1]), [np.array([[20 * np.pi, 1.0, 0.0]])],
                       a[None, :], method="poly")


def test_higher_order_tongues_are_named_by_their_order():
    """A Mathieu oscillator pumped hard opens the tongues near 2 f / k; each is named k."""
    from fcrm.floquet._chart import _candidates

    fn = np.array([4.0, 30.0])
    names = {c[0]: c[4] for c in _candidates(fn)}
    for k in range(1, 7):
        lab = "2f1" if k == 1 else f"2f1/{k}"
        assert names[lab] == pytest.approx(8.0 / k)


def test_half_period_mirror_only_for_odd_excitation(three_mode):
    # rows whose excitation is odd under a half-period shift reuse the first half's
    # propagators at the opposite amplitude; an even harmonic breaks the symmetry. Both kinds
    # against the per-lane Taylor integration over the whole period, every point
    from fcrm.floquet import _core

    p = _core.prepare(three_mode)
    w = 2 * np.pi * 14.0  # near the principal tongue of the first mode
    f = np.array([14.0, 14.0, 14.0, 7.0])
    harm = [np.array([[w, 1.0, 0.3]]),
            np.array([[w, 0.8, 0.0], [3 * w, 0.4, 1.0]]),
            np.array([[w, 0.8, 0.0], [2 * w, 0.4, 1.0]]),
            np.array([[w, 0.8, 0.0], [1.5 * w, 0.4, 1.0]])]
    a = np.linspace(0.0, 500.0, 40)
    sc = np.broadcast_to(a, (f.size, a.size))
    mu, _ = _core.evaluate(p, 1 / f, harm, sc, method="poly")
    assert _core.LAST_PLAN.mirror.tolist() == [True, True, False, False]
    ref, _ = _core.evaluate(p, 1 / f, harm, sc, order=30, step_factor=2.0, method="taylor")
    assert np.all(np.abs(mu - ref) <= 1e-10 * np.maximum(1.0, ref))
    assert np.any(ref > 1 + 1e-9)
    hf = np.array([[2 * np.pi * 9.0, 0.0], [2 * np.pi, 6 * np.pi], [2 * np.pi, 4 * np.pi]])
    ha = np.array([[1.0, 0.0], [1.0, 0.5], [1.0, 0.5]])
    assert _core.half_period_odd(hf, ha, np.array([1 / 9.0, 1.0, 1.0])).tolist() == \
        [True, True, False]


def test_static_balance_deals_sorted_units_round_robin(monkeypatch):
    # numba's static prange split gives each thread one contiguous block: after re-dealing,
    # the blocks of a falling cost list carry nearly equal work
    import numba

    from fcrm.floquet import _core

    cost = np.sort(np.random.default_rng(3).pareto(1.5, 401))[::-1]
    order = np.arange(cost.size)
    for t in (1, 2):
        monkeypatch.setattr(numba, "get_num_threads", lambda t=t: t)
        dealt = _core.static_balance(order)
        assert np.array_equal(np.sort(dealt), order)
        blocks = np.array_split(cost[dealt], t)
        share = np.array([b.sum() for b in blocks]) / cost.sum()
        assert share.max() - share.min() <= cost[0] / cost.sum() + 1e-12


@settings(max_examples=12, deadline=None)
@given(st.integers(0, 2**31 - 1))
def test_polynomial_path_random_models_and_odd_excitations(seed):
    # random coupled two-mode models, random odd harmonics and phases (mirrored rows): every
    # point of a wide row against the per-lane Taylor integration over the whole period
    from fcrm.floquet import _core

    rng = np.random.default_rng(seed)
    w = 2 * np.pi * np.sort(rng.uniform(3.0, 60.0, 2))
    g = rng.uniform(-1.0, 1.0, (2, 2))
    g = (g + g.T) * w[None, :] * w[:, None] / w[0] ** 2 * rng.uniform(0.5, 3.0)
    rom = hand_rom(w / (2 * np.pi), rng.uniform(0.005, 0.05, 2), g)
    p = _core.prepare(rom)
    f = rng.uniform(0.5, 2.5) * w[0] / np.pi
    harm = np.array([[2 * np.pi * f * k, rng.uniform(0.2, 1.0), rng.uniform(0, 2 * np.pi)]
                     for k in (1, 3)])
    a = np.linspace(0.0, rng.uniform(50.0, 800.0), 32)
    mu, _ = _core.evaluate(p, np.array([1 / f]), [harm], a[None, :], method="poly")
    assert _core.LAST_PLAN.mirror.tolist() == [True]
    ref, _ = _core.evaluate(p, np.array([1 / f]), [harm], a[None, :], order=30,
                            step_factor=2.0, method="taylor")
    assert np.all(np.abs(mu - ref) <= 1e-9 * np.maximum(1.0, ref))
