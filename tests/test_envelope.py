"""fcrm.envelope: drive spectrum, multi-harmonic Floquet envelope, margin, bands, tip response.

Independent references: closed forms (spectrum mapping, linear FRF, multiple-scales threshold
a0_crit = 4 zeta omega^2 M0/G), a scipy solve_ivp monodromy written here, the Floquet chart of
fcrm.floquet (one harmonic at a time) and a solve_ivp Duffing simulation.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from fcrm.config import Config, Drive, Harmonic, load_config
from fcrm.envelope import (
    common_period_s,
    drive_spectrum,
    harmonic_multiples,
    lateral_tip_response,
    operating_envelope,
)
from fcrm.errors import FcrmInputError
from fcrm.rom_types import ReducedOrderModel

F_P = 10.0  # Hz, natural frequency of the hand-built single-mode models
W_P = 2 * math.pi * F_P


def mathieu_rom(zeta: float = 0.002, cubic: float = 0.0) -> ReducedOrderModel:
    """q'' + 2 zeta w q' + (w^2 - Rx'' g) q + Ry'' + k3 q^3 = 0 with g = 1, unit tip shape."""
    z4 = np.zeros((1, 1, 1, 1))
    return ReducedOrderModel(mass=[[1.0]], damping=[[2 * zeta * W_P]], stiffness=[[W_P**2]],
                             parametric=[[1.0]], forcing=[1.0], cubic=z4 + cubic, inertia=z4,
                             tip_shape=[1.0], length=1.0)


def drive(*harmonics: Harmonic, lead: float = 0.01, pole_pairs: int = 1) -> Config:
    return Config(drive=Drive(screw_lead=lead, pole_pairs=pole_pairs, harmonics=harmonics))


def ivp_max_multiplier(rom: ReducedOrderModel, period: float, spec) -> float:
    """Largest |multiplier| of M q'' + C q' + (K - a(t) G) q = 0 by solve_ivp (DOP853)."""
    n = rom.modes
    minv = np.linalg.inv(rom.mass)
    spec = np.asarray(spec, float)

    def rhs(t, y):
        x = y.reshape(2 * n, 2 * n)
        a = np.sum(spec[:, 1] * np.cos(2 * np.pi * spec[:, 0] * t / period + spec[:, 2]))
        top = x[n:]
        bot = -minv @ ((rom.stiffness - a * rom.parametric) @ x[:n] + rom.damping @ x[n:])
        return np.concatenate([top, bot]).ravel()

    sol = solve_ivp(rhs, (0.0, period), np.eye(2 * n).ravel(), method="DOP853", rtol=1e-11,
                    atol=1e-13)
    return float(np.max(np.abs(np.linalg.eigvals(sol.y[:, -1].reshape(2 * n, 2 * n)))))


# --- spectrum -----------------------------------------------------------------------------------

def test_default_drive_spectrum_closed_form():
    cfg = load_config()
    v, lead, pp = 0.1, cfg.drive.screw_lead, cfg.drive.pole_pairs
    f_rot = v / lead
    h = drive_spectrum(cfg, v)
    assert [x.direction for x in h] == ["axial", "axial", "lateral"]
    assert h[0].frequency_hz == pytest.approx(f_rot)
    assert h[1].frequency_hz == pytest.approx(2 * pp * f_rot)
    # speed ripple eps: velocity eps v at f -> acceleration eps v 2 pi f
    assert h[0].amplitude_m_s2 == pytest.approx(0.01 * v * 2 * math.pi * f_rot)
    assert h[1].amplitude_m_s2 == pytest.approx(0.005 * v * 2 * math.pi * 2 * pp * f_rot)
    assert h[2].amplitude_m_s2 == 0.2
    assert common_period_s(cfg, v) == pytest.approx(1 / f_rot)
    fr, amp, direction, phase, order, ref = h[1]
    assert (direction, order, ref) == ("axial", 2.0, "electrical")


def test_rational_orders_common_period_and_irrational_rejected():
    cfg = drive(Harmonic(order=1.5, acceleration=1.0), Harmonic(order=2.25, acceleration=1.0),
                Harmonic(order=1, reference="electrical", acceleration=1.0), pole_pairs=3)
    den, mult = harmonic_multiples(cfg)
    assert den == 4 and mult.tolist() == [6, 9, 12]
    assert common_period_s(cfg, 0.05) == pytest.approx(4 * 0.01 / 0.05)
    with pytest.raises(FcrmInputError, match="order"):
        harmonic_multiples(drive(Harmonic(order=math.pi, acceleration=1.0)))
    for bad in (0.0, -1.0, float("nan")):
        with pytest.raises(FcrmInputError, match="^speed_m_s: "):
            drive_spectrum(cfg, bad)


# --- single harmonic: the Floquet chart mapped through Omega = k v / lead --------------------

@pytest.mark.heavy
def test_single_harmonic_envelope_is_the_floquet_chart_mapped_to_speed():
    from fcrm import floquet
    from fcrm.rom import build_rom

    k, a, lead = 2, 40.0, 0.01  # twice the mode-1 threshold (~20 m/s^2) of the paper's arm
    cfg = drive(Harmonic(order=k, acceleration=a), lead=lead).with_overrides(
        {"model.modes": 2})
    rom = build_rom(cfg)
    speeds = np.linspace(0.060, 0.080, 41)
    env = operating_envelope(cfg, speeds, [0.0], rom_builder=lambda c: rom)
    chart = floquet.stability_chart(rom, k * speeds / lead, np.linspace(0.0, 80.0, 9))
    # one monodromy over the rotation period = k periods of the harmonic: mu_env = mu_chart^k
    mu_chart = chart.max_multiplier[:, 4]
    assert chart.a0_m_s2[4] == a
    np.testing.assert_allclose(env.max_multiplier[:, 0], mu_chart**k, rtol=1e-8)
    assert np.array_equal(env.max_multiplier[:, 0] > 1, chart.max_multiplier[:, 4] > 1)
    # margin = critical / actual amplitude, the chart's refined critical a0 per frequency
    crit = chart.critical_a0
    ok = np.isfinite(crit)
    np.testing.assert_allclose(env.margin[ok, 0], crit[ok] / a, rtol=2e-4)
    # exactly one band: principal 2 f1 by that harmonic, edges on |mu| = 1 of the chart
    (band,) = env.forbidden_bands
    assert (band["kind"], band["mode"], band["harmonic"], band["order"]) == \
        ("principal", [1], [1], 1)
    for v in (band["speed_min_m_s"], band["speed_max_m_s"]):
        assert floquet.max_multiplier(rom, k * v / lead, a) == pytest.approx(1.0, abs=1e-6)
    v_star = 2 * rom.natural_frequencies_hz[0] * lead / k
    assert band["speed_min_m_s"] < v_star < band["speed_max_m_s"]
    # independent solve_ivp monodromy inside and outside the band
    for i in (np.argmax(env.max_multiplier[:, 0]), 0):
        ref = ivp_max_multiplier(rom, lead / speeds[i], [(k, a, 0.0)])
        assert env.max_multiplier[i, 0] == pytest.approx(ref, rel=1e-7)


# --- two harmonics: a sum-tone band that neither opens alone ---------------------------------

def test_second_harmonic_opens_a_combination_band_neither_opens_alone():
    """Harmonics 2 f_rot and 3 f_rot with g a / w^2 = 0.2 on a Mathieu oscillator: their sum
    tone 5 f_rot meets 2 f_p at v* = 2 f_p lead / 5 = 0.04 m/s (second order in the ripple);
    alone, 2 f_rot and 3 f_rot only have tongues at v = 0.05 and 0.0333 m/s."""
    a = 0.2 * W_P**2
    rom = mathieu_rom()
    speeds = np.linspace(0.036, 0.044, 33)
    h2, h3 = Harmonic(order=2, acceleration=a), Harmonic(order=3, acceleration=a)
    both = operating_envelope(drive(h2, h3), speeds, [0.0], rom_builder=lambda c: rom)
    (band,) = both.forbidden_bands
    assert band["harmonic"] == [1, 2] and band["tone"] == "sum" and band["order"] == 2
    assert band["kind"] == "principal" and band["mode"] == [1]
    assert band["speed_min_m_s"] < 0.04 < band["speed_max_m_s"]
    for alone in (h2, h3):
        env = operating_envelope(drive(alone), speeds, [0.0], rom_builder=lambda c: rom)
        assert env.forbidden_bands == () and env.max_multiplier.max() < 1.0
    # independent check at v* = 0.04 m/s (period 0.25 s)
    assert ivp_max_multiplier(rom, 0.25, [(2, a, 0.0), (3, a, 0.0)]) > 1.05
    assert ivp_max_multiplier(rom, 0.25, [(2, a, 0.0)]) < 1.0
    assert ivp_max_multiplier(rom, 0.25, [(3, a, 0.0)]) < 1.0


# --- margin against the multiple-scales threshold ----------------------------------------------

@pytest.mark.parametrize("ratio", [5.0, 0.5])
def test_margin_is_critical_over_actual_amplitude(ratio):
    zeta = 0.002
    rom = mathieu_rom(zeta)
    a_crit = 4 * zeta * W_P**2 * 1.0 / 1.0  # 4 zeta w^2 M0 / G, exact 2 w_p resonance
    a = a_crit / ratio
    v = 2 * F_P * 0.01  # f_rot = 2 f_p
    env = operating_envelope(drive(Harmonic(order=1, acceleration=a)), [v], [0.0],
                             rom_builder=lambda c: rom)
    assert env.margin[0, 0] == pytest.approx(ratio, rel=0.02)
    assert (env.max_multiplier[0, 0] > 1) == (ratio < 1)
    # at the margin the independent monodromy sits on |mu| = 1
    mu = ivp_max_multiplier(rom, 1 / (2 * F_P), [(1, env.margin[0, 0] * a, 0.0)])
    assert mu == pytest.approx(1.0, abs=1e-5)
    # the same acceleration given as a speed-ripple fraction has the same margin
    eps = a / (v * 2 * math.pi * 2 * F_P)
    env2 = operating_envelope(drive(Harmonic(order=1, speed_ripple=eps)), [v], [0.0],
                              rom_builder=lambda c: rom)
    assert env2.margin[0, 0] == pytest.approx(env.margin[0, 0], rel=1e-6)


def test_margin_paper_arm_matches_multiple_scales_threshold():
    from fcrm.perturbation import critical_a0
    from fcrm.rom import build_rom

    cfg = load_config(overrides={"drive.harmonics": [{"order": 1, "speed_ripple": 0.15}]})
    rom = build_rom(cfg)
    v = 2 * rom.natural_frequencies_hz[0] * cfg.drive.screw_lead
    a = 0.15 * v * 2 * math.pi * (v / cfg.drive.screw_lead)
    env = operating_envelope(cfg, [v], [0.0])
    assert env.margin[0, 0] == pytest.approx(critical_a0(rom, 1) / a, rel=0.02)
    no_axial = cfg.with_overrides({"drive.harmonics": [
        {"order": 1, "direction": "lateral", "acceleration": 0.2}]})
    assert np.isinf(operating_envelope(no_axial, [v], [0.0]).margin[0, 0])


# --- lateral forced response --------------------------------------------------------------------

def test_lateral_response_linear_closed_form_and_multi_harmonic_peak():
    rom = mathieu_rom(zeta=0.02)
    b1, b3 = 0.3, 0.2
    cfg = drive(Harmonic(order=1, direction="lateral", acceleration=b1),
                Harmonic(order=3, direction="lateral", acceleration=b3, phase=0.7))
    v = np.array([0.05, 0.1, 0.2])
    lin, bound, best, flag = lateral_tip_response(rom, cfg, v, nonlinear=False)
    th = np.linspace(0.0, 2 * np.pi, 200001)
    for i, vi in enumerate(v):
        w1 = 2 * np.pi * vi / 0.01
        h = [1e3 / abs(W_P**2 - (k * w1) ** 2 + 2j * 0.02 * W_P * k * w1) for k in (1, 3)]
        ph = [np.angle(-1 / (W_P**2 - (k * w1) ** 2 + 2j * 0.02 * W_P * k * w1)) for k in (1, 3)]
        sig = (b1 * h[0] * np.cos(th + ph[0]) + b3 * h[1] * np.cos(3 * th + ph[1] + 0.7))
        assert lin[i] == pytest.approx(0.5 * (sig.max() - sig.min()), rel=1e-6)
        assert bound[i] == pytest.approx(b1 * h[0] + b3 * h[1], rel=1e-12)
    assert not flag.any() and np.array_equal(best, lin)


def test_lateral_nonlinear_near_resonance_against_simulation():
    """Hardening Duffing at its linear resonance: multiple scales vs solve_ivp steady state."""
    zeta, k3, ay = 0.01, 4e4 * W_P**2, 0.5
    rom = mathieu_rom(zeta, cubic=k3)
    cfg = drive(Harmonic(order=1, direction="lateral", acceleration=ay))
    lin, _, best, flag = lateral_tip_response(rom, cfg, np.array([0.1, 0.3]))
    assert flag.tolist() == [True, False]
    assert lin[0] == pytest.approx(1e3 * ay / (2 * zeta * W_P**2), rel=1e-12)

    def rhs(t, y):
        return [y[1], -(2 * zeta * W_P * y[1] + W_P**2 * y[0] + k3 * y[0] ** 3
                        + ay * math.cos(W_P * t))]

    sol = solve_ivp(rhs, (0.0, 30.0), [0.0, 0.0], method="DOP853", rtol=1e-9, atol=1e-12,
                    dense_output=True)
    q = sol.sol(np.linspace(25.0, 30.0, 20001))[0]
    sim = 1e3 * 0.5 * (q.max() - q.min())
    assert sim < 0.5 * lin[0]  # the nonlinearity matters here
    assert best[0] == pytest.approx(sim, rel=0.01)


# --- paper arm, outputs --------------------------------------------------------------------------

def test_paper_arm_band_labels_and_outputs():
    cfg = load_config(overrides={"drive.harmonics": [
        {"order": 1, "acceleration": 40.0},
        {"order": 1, "direction": "lateral", "acceleration": 0.2}]})
    env = operating_envelope(cfg, np.linspace(0.12, 0.16, 17), [0.0, 0.01])
    assert env.max_multiplier.shape == (17, 2) and len(env.forbidden_bands) == 2
    for b, f1 in zip(env.forbidden_bands, env.natural_frequencies_hz[:, 0], strict=True):
        assert (b["kind"], b["mode"], b["harmonic"]) == ("principal", [1], [1])
        assert b["speed_min_m_s"] < 2 * f1 * 0.01 < b["speed_max_m_s"]
    inside = env.max_multiplier > 1
    assert np.all(np.isnan(env.tip_amplitude_mm[inside])) and not env.bounded[inside].any()
    assert np.all(env.margin[inside] < 1) and np.all(env.margin[~inside] > 1)
    d = env.to_json_dict()
    assert set(d) >= {"speed_m_s", "payload_kg", "max_multiplier", "tip_amplitude_mm",
                      "forbidden_bands", "margin"}
    assert set(d["forbidden_bands"][0]) >= {"payload_kg", "speed_min_m_s", "speed_max_m_s",
                                            "mode", "harmonic", "kind"}
    ds = env.to_xarray()
    assert ds["max_multiplier"].dims == ("speed_m_s", "payload_kg")
    assert ds.sizes["mode"] == 3


def test_bad_grids_raise():
    cfg = load_config()
    for speeds in ([0.0, 0.1], [0.1, float("nan")], [0.2, 0.1], []):
        with pytest.raises(FcrmInputError, match="^speeds_m_s: "):
            operating_envelope(cfg, speeds, [0.0])
    with pytest.raises(FcrmInputError, match="^payloads_kg: "):
        operating_envelope(cfg, [0.1, 0.2], [-0.1])
