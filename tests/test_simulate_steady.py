"""fcrm.simulate steady state and sweeps against closed forms derived here."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))
from test_simulate_models import mathieu_duffing  # noqa: E402

from fcrm.errors import FcrmInputError  # noqa: E402
from fcrm.simulate import frequency_sweep, steady_state  # noqa: E402

W = 2 * np.pi * 5.0
ZETA = 0.005
TIP = 1.5


def _closed_form(a0, sigma, K3, E, G=1.0):
    """Multiple scales (derived independently) for unit-mass
    (1 + E q^2) q'' + 2 mu q' + w^2 q - a0 cos(Omega t) G q + K3 q^3 + E q q'^2 = 0,
    Omega = 2 w + sigma: q ~ a cos(Omega t / 2 - gamma / 2),
    kappa = 3 K3 / (8 w) - E w / 4 (the E terms average to -E w^2 a^3 / 2),
    a^2 = (sigma + sqrt((h / (2 w))^2 - 4 mu^2)) / (2 kappa), h = a0 G."""
    mu = ZETA * W
    h = a0 * G
    kappa = 3 * K3 / (8 * W) - E * W / 4
    return np.sqrt((sigma + np.sqrt((h / (2 * W)) ** 2 - 4 * mu**2)) / (2 * kappa))


@pytest.mark.parametrize("E, s", [(100.0, -0.5), (100.0, 0.0), (100.0, 0.5), (0.0, 0.0)])
def test_parametric_amplitude_matches_multiple_scales(E, s):
    mu = ZETA * W
    a0 = 2 * 4 * mu * W  # twice the threshold h_c = 4 mu w
    K3 = (2720.0 + 785.0 * (E > 0) + E * W / 4) * 8 * W / 3  # kappa ~ 3e3: a ~ 1e-2
    D = np.sqrt((a0 / (2 * W)) ** 2 - 4 * mu**2)
    sigma = s * D
    a = _closed_form(a0, sigma, K3, E)
    rom = mathieu_duffing(W, ZETA, 1.0, K3, E, tip=TIP)
    f = (2 * W + sigma) / (2 * np.pi)
    st = steady_state(rom, f, a0, initial_tip_m=TIP * a)
    assert st.bounded and st.converged
    assert st.period_multiple == 2 and not st.period_doubling  # the subharmonic of 2w
    assert abs(st.period_s - 2 / f) < 1e-12
    assert abs(st.tip_amplitude_mm / (1e3 * TIP * a) - 1) < 0.05
    assert st.warning is None


def test_rk4_and_dopri5_steady_agree():
    mu = ZETA * W
    a0 = 8 * mu * W
    K3 = 2720.0 * 8 * W / 3
    rom = mathieu_duffing(W, ZETA, 1.0, K3, 0.0, tip=TIP)
    f = 2 * W / (2 * np.pi)
    s1 = steady_state(rom, f, a0, method="dopri5", rtol=1e-10)
    s2 = steady_state(rom, f, a0, method="rk4", samples_per_period=200)
    assert abs(s1.tip_amplitude_mm / s2.tip_amplitude_mm - 1) < 1e-5


def test_below_threshold_decays_to_zero():
    rom = mathieu_duffing(W, ZETA, 1.0, 3e5, 0.0, tip=TIP)
    st = steady_state(rom, 10.0, 0.5 * 4 * ZETA * W * W)
    assert st.bounded and st.converged and st.tip_amplitude_mm < 1e-3  # from 1 mm


def test_forced_duffing_period_one():
    # lateral forcing far from resonance: linear response amplitude f a_l / |w^2 - W^2|
    rom = mathieu_duffing(W, ZETA, 1.0, 0.0, 0.0, tip=TIP, f=1.0)
    Om = 2 * np.pi * 2.0
    st = steady_state(rom, 2.0, 0.0, lateral_amplitude_m_s2=1.0)
    amp = TIP * 1.0 / np.hypot(W**2 - Om**2, 2 * ZETA * W * Om)
    assert st.converged and st.period_multiple == 1
    assert abs(st.tip_amplitude_mm / (1e3 * amp) - 1) < 1e-4


def test_unbounded_steady_state_has_no_amplitude():
    rom = mathieu_duffing(W, ZETA, 1.0, 0.0, 0.0, tip=TIP)  # linear Mathieu inside tongue
    st = steady_state(rom, 10.0, 3 * 4 * ZETA * W * W)
    assert not st.bounded and st.tip_amplitude_mm is None and "unbounded" in st.warning


def test_sweep_hysteresis_and_divergence():
    mu = ZETA * W
    a0 = 8 * mu * W
    K3 = 2720.0 * 8 * W / 3
    D = np.sqrt((a0 / (2 * W)) ** 2 - 4 * mu**2)
    sig = np.array([-2.0, -0.5, 0.0, 0.5, 1.0, 1.5, 2.0]) * D
    fr = (2 * W + sig) / (2 * np.pi)
    rom = mathieu_duffing(W, ZETA, 1.0, K3, 0.0, tip=TIP)
    sw = frequency_sweep(rom, fr, a0, direction="both", initial_tip_m=1e-3, max_periods=4000,
                         samples_per_period=60)
    up, down = sw.branch("up"), sw.branch("down")
    with np.errstate(invalid="ignore"):  # no nontrivial branch below the tongue
        pred = 1e3 * TIP * _closed_form(a0, sig, K3, 0.0)
    inside = np.abs(sig) < D
    # inside the tongue both sweeps sit on the nontrivial branch
    np.testing.assert_allclose(up[inside], pred[inside], rtol=0.05)
    np.testing.assert_allclose(down[inside], pred[inside], rtol=0.05)
    # hardening: above the tongue the up-sweep stays on the branch, the down-sweep at rest
    assert abs(up[4] / pred[4] - 1) < 0.05 and down[4] < 1e-2
    assert up[0] < 1e-2 and down[0] < 1e-2  # below the tongue nothing grows
    # a linear Mathieu model diverges inside the tongue; the batch goes on around it
    lin = mathieu_duffing(W, ZETA, 1.0, 0.0, 0.0, tip=TIP)
    sl = frequency_sweep(lin, fr[[0, 2, 6]], a0, direction="up", max_periods=3000)
    assert list(sl.bounded[0, 0]) == [True, False, True]
    # unbounded: NaN with bounded False, never inf (README convention)
    assert np.isnan(sl.tip_amplitude_mm[0, 0, 1]) and not np.any(np.isinf(sl.tip_amplitude_mm))
    assert sl.tip_amplitude_mm[0, 0, 2] < 1e-2
    ds = sw.to_xarray()
    assert ds["tip_amplitude_mm"].shape == (2, 1, fr.size)


def test_paper_arm_onset_matches_perturbation_boundaries():
    from fcrm.config import load_config
    from fcrm.perturbation import frequency_response
    from fcrm.rom import build_rom

    arm = build_rom(load_config(), modes=3)
    fr = frequency_response(arm, 1, 25.0, np.linspace(13.9, 14.4, 6))
    (f_lo, kind_lo), (f_hi, _) = sorted(fr.bifurcations)
    assert kind_lo == "supercritical"
    # just outside the first-order tongue the trivial response decays, just inside it grows
    out = steady_state(arm, f_lo - 0.03, 25.0, method="rk4", max_periods=6000)
    assert out.converged and out.tip_amplitude_mm < 1e-3
    inn = steady_state(arm, f_lo + 0.01, 25.0, method="rk4", max_periods=20000)
    assert inn.converged and 10.0 < inn.tip_amplitude_mm < 200.0


def test_steady_input_errors():
    rom = mathieu_duffing(W, ZETA, 1.0, 0.0, 0.0)
    with pytest.raises(FcrmInputError, match="frequency"):
        steady_state(rom, float("nan"), 1.0)
    with pytest.raises(FcrmInputError, match="direction"):
        frequency_sweep(rom, [9.0, 10.0], 1.0, direction="sideways")
    with pytest.raises(FcrmInputError, match="lateral_frequency"):
        steady_state(rom, 10.0, 1.0, lateral_amplitude_m_s2=1.0, lateral_frequency_hz=np.pi)
