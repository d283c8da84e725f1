"""fcrm.simulate: integrator accuracy against independent references."""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

sys.path.insert(0, str(Path(__file__).parent))
from test_simulate_models import two_mode  # noqa: E402

from fcrm.config import load_config  # noqa: E402
from fcrm.errors import FcrmInputError  # noqa: E402
from fcrm.rom import build_rom  # noqa: E402
from fcrm.simulate import (  # noqa: E402
    harmonic_axial,
    harmonic_lateral,
    point_to_point,
    simulate,
)


@pytest.fixture(scope="module")
def arm():
    return build_rom(load_config(), modes=3)


def _scipy_reference(rom, motion, y0, t, rtol=1e-10, atol=1e-13):
    """Independent reference: solve_ivp DOP853 on the numpy RHS with a numpy excitation."""
    n = rom.modes
    harm = list(motion.harmonics)

    def exc(tt):
        ax = sum(a * np.cos(2 * np.pi * f * tt + p) for d, a, f, p in harm if d == "axial")
        ay = sum(a * np.cos(2 * np.pi * f * tt + p) for d, a, f, p in harm if d == "lateral")
        return ax, ay

    def fun(tt, y):
        ax, ay = exc(tt)
        return np.concatenate([y[n:], rom.acceleration(y[:n], y[n:], ax, ay)])

    sol = solve_ivp(fun, (t[0], t[-1]), y0, method="DOP853", t_eval=t, rtol=rtol, atol=atol)
    assert sol.success
    return sol.y.T


ADAPTIVE = pytest.mark.parametrize("method", ["dop853", "dopri5"])


@ADAPTIVE
def test_adaptive_agrees_with_solve_ivp_two_mode(method):
    rom = two_mode(damped=True)
    mot = harmonic_axial(30.0, 7.3) + harmonic_lateral(2.0, 4.1)
    q0 = np.array([0.02, -0.01])
    r = simulate(rom, 4.0, motion=mot, q0=q0, rtol=1e-10, atol=1e-13, dt_s=1e-2,
                 method=method)
    assert r.method == method
    ref = _scipy_reference(rom, mot, np.r_[q0, 0, 0], r.t)
    err = np.max(np.abs(np.c_[r.q, r.qd] - ref), axis=0) / np.max(np.abs(ref), axis=0)
    assert r.bounded
    assert np.max(err) < 1e-6


@ADAPTIVE
def test_adaptive_agrees_with_solve_ivp_paper_arm(arm, method):
    # above the first-mode parametric threshold (~20 m/s^2), so the nonlinearity matters
    mot = harmonic_axial(25.0, 14.1) + harmonic_lateral(0.5, 14.1)
    r = simulate(arm, 3.0, motion=mot, initial_tip_m=5e-3, rtol=1e-10, dt_s=5e-3,
                 method=method)
    y0 = np.r_[r.q[0], r.qd[0]]
    ref = _scipy_reference(arm, mot, y0, r.t, atol=1e-14)
    assert np.max(np.abs(r.tip_deflection_m - ref[:, :3] @ arm.tip_shape)) < 1e-6 * np.max(
        np.abs(r.tip_deflection_m))
    err = np.max(np.abs(r.q - ref[:, :3]), axis=0) / np.max(np.abs(ref[:, :3]), axis=0)
    assert np.max(err) < 1e-6


def _energy_drift(rom, q0, periods, f1, method):
    r = simulate(rom, periods / f1, q0=q0, rtol=1e-12, atol=1e-15, dt_s=1.0 / f1,
                 method=method)
    e = np.array([rom.energy(q, qd) for q, qd in zip(r.q, r.qd, strict=True)])
    assert r.bounded
    return np.max(np.abs(e - e[0])) / e[0]


@ADAPTIVE
def test_energy_conserved_two_mode_nonlinear(method):
    rom = two_mode(damped=False)
    q0 = np.array([0.03, 0.015])
    # the nonlinear terms are not negligible at this amplitude
    lin = 0.5 * q0 @ rom.stiffness @ q0
    assert abs(rom.energy(q0, np.zeros(2)) - lin) / lin > 1e-3
    assert _energy_drift(rom, q0, 1000, 4.0, method) < 1e-8


@ADAPTIVE
def test_energy_conserved_paper_arm(method):
    # two modes keep the step count (set by the fastest mode) affordable
    arm = build_rom(load_config(), modes=2)
    rom = dataclasses.replace(arm, damping=np.zeros((2, 2)))
    q0 = 0.08 / arm.tip_shape[0] * np.array([1.0, 0.05])  # 80 mm tip: energy 3 % nonlinear
    lin = 0.5 * q0 @ rom.stiffness @ q0
    assert abs(rom.energy(q0, np.zeros(2)) - lin) / lin > 1e-2
    assert _energy_drift(rom, q0, 1000, arm.natural_frequencies_hz[0], method) < 1e-8


def test_rk4_fourth_order():
    rom = two_mode(damped=True)
    mot = harmonic_axial(30.0, 7.3) + harmonic_lateral(2.0, 4.1)
    q0 = np.array([0.02, -0.01])
    T = 1.0
    ref = simulate(rom, T, motion=mot, q0=q0, rtol=1e-13, atol=1e-16, dt_s=T)
    hs = np.array([T / 100, T / 200, T / 400, T / 800])
    errs = []
    for h in hs:
        r = simulate(rom, T, motion=mot, q0=q0, method="rk4", dt_s=h)
        errs.append(np.max(np.abs(np.r_[r.q[-1], r.qd[-1]] - np.r_[ref.q[-1], ref.qd[-1]])))
    slope = np.polyfit(np.log(hs), np.log(errs), 1)[0]
    assert 3.8 < slope < 4.2


def test_move_returns_to_rest_with_damping_rate(arm):
    # lateral S-curve move: the arm rings after the base stops, mode 1 dominating
    mot = point_to_point(0.2, 0.5, 5.0, profile="s-curve", direction="lateral",
                         ripple=((1.0, 0.01), (8.0, 0.005)))
    t_end = mot.move.duration_s
    assert abs(t_end - (0.2 / 0.5 + 0.5 / 5.0 + 5.0 / (20 * 25 / 0.5))) < 1e-12
    r = simulate(arm, t_end + 6.0, motion=mot, initial_tip_m=0.0, dt_s=1e-3)
    assert r.bounded
    # the base ends at rest at the commanded distance
    assert abs(r.base_position_m[-1] - 0.2) < 1e-12 and r.base_speed_m_s[-1] == 0.0
    after = r.t > t_end + 1.0
    t, w = r.t[after], r.tip_deflection_m[after]
    pk = np.where((w[1:-1] > w[:-2]) & (w[1:-1] >= w[2:]))[0] + 1
    slope = np.polyfit(t[pk], np.log(w[pk]), 1)[0]
    rate = arm.damping_ratios[0] * arm.natural_frequencies[0]
    assert abs(-slope / rate - 1) < 0.02
    # the decayed response is much smaller than during the move
    assert np.max(np.abs(w[-200:])) < 0.1 * np.max(np.abs(r.tip_deflection_m))


def test_trapezoid_kinematics():
    mot = point_to_point(0.1, 1.0, 2.0)  # too short to reach 1 m/s: triangular
    vp = np.sqrt(0.1 * 2.0)
    assert abs(mot.move.duration_s - 2 * vp / 2.0) < 1e-9
    t = np.linspace(0, mot.move.duration_s, 2001)
    ev = mot.evaluate(t)
    assert abs(np.max(ev["speed_m_s"]) - vp) < 1e-6
    assert abs(ev["position_m"][-1] - 0.1) < 1e-9
    np.testing.assert_allclose(np.trapezoid(ev["axial_acceleration_m_s2"], t), 0, atol=1e-2)


def test_ripple_is_derivative_of_speed_ripple():
    lead = 0.01
    mot = point_to_point(0.3, 0.2, 1.0, ripple=((2.0, 0.02),), screw_lead_m=lead)
    base = point_to_point(0.3, 0.2, 1.0, screw_lead_m=lead)
    t = np.linspace(0.5, 1.2, 20001)  # cruise: v = 0.2 m/s
    x = base.evaluate(t)["position_m"]
    dv_expected = 0.02 * 0.2 * np.sin(2.0 * 2 * np.pi * x / lead)
    ripple_acc = mot.evaluate(t)["axial_acceleration_m_s2"] - base.evaluate(t)[
        "axial_acceleration_m_s2"]
    np.testing.assert_allclose(ripple_acc, np.gradient(dv_expected, t), atol=2e-3 * np.max(
        np.abs(ripple_acc)))


def test_divergence_reported_unbounded_without_nan():
    from test_simulate_models import mathieu_duffing

    w = 2 * np.pi * 5
    rom = mathieu_duffing(w, 0.005, 1.0, K3=0.0, E=0.0)  # linear Mathieu inside the tongue
    r = simulate(rom, 60.0, axial=(60.0, 10.0), initial_tip_m=1e-3)
    assert not r.bounded and "limit" in r.status
    assert np.all(np.isfinite(r.q)) and np.all(np.isfinite(r.tip_deflection_m))
    assert r.t[-1] < 60.0


def test_allocation_free_rhs():
    import numba
    from numba.core.runtime import _nrt_python, rtsys

    from fcrm.simulate.rhs import model_tuple, state_derivative

    rom = two_mode()
    mdl = model_tuple(rom)
    exc = (harmonic_axial(2.0, 5.0) + point_to_point(0.1, 0.5, 2.0, ripple=((1, 0.1),))).pack()

    @numba.njit
    def loop(y, dy, mw, n):
        for i in range(n):
            state_derivative(1e-3 * i, y, mdl, exc, dy, mw)

    y, dy, mw = np.full(4, 0.01), np.empty(4), np.empty((2, 3))
    loop(y, dy, mw, 1)
    _nrt_python.memsys_enable_stats()
    counts = []
    for n in (10, 10000):
        s0 = rtsys.get_allocation_stats().alloc
        loop(y, dy, mw, n)
        counts.append(rtsys.get_allocation_stats().alloc - s0)
    assert counts[0] == counts[1]  # only the call boundary allocates, never the loop


def test_input_errors(arm):
    with pytest.raises(FcrmInputError, match="duration"):
        simulate(arm, -1.0)
    with pytest.raises(FcrmInputError, match="method"):
        simulate(arm, 1.0, method="euler")
    with pytest.raises(FcrmInputError, match="move.distance"):
        point_to_point(float("nan"), 1.0, 1.0)
    with pytest.raises(FcrmInputError, match="axial_amplitude"):
        harmonic_axial(-1.0, 3.0)


def test_to_xarray_roundtrip(arm, tmp_path):
    import xarray as xr

    r = simulate(arm, 0.5, axial=(1.5, 14.0))
    p = tmp_path / "run.nc"
    r.to_xarray().to_netcdf(p, engine="scipy")
    ds = xr.open_dataset(p, engine="scipy")
    np.testing.assert_allclose(ds["tip_deflection_mm"].values, r.tip_deflection_mm)
    assert ds.attrs["bounded"] == 1
