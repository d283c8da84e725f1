"""Gravity (issue 21): the sag-driven primary resonance about the static equilibrium.

Reference: the harmonic-balance solution of the linear periodic problem about the
equilibrium (one complex linear solve, independent of the time integrators), against the
nonlinear time simulation started at the equilibrium.
"""

import numpy as np
import pytest

from fcrm.config import load_config
from fcrm.gravity.sag import (
    linear_periodic_response,
    sag_model,
    simulate_about_equilibrium,
    steady_about_equilibrium,
)
from fcrm.gravity.statics import static_equilibrium
from fcrm.rom import build_rom


@pytest.fixture(scope="module")
def horizontal():
    c = load_config(overrides={"payload.mass": 0.05, "gravity.orientation": "horizontal",
                               "model.modes": 3})
    return c, sag_model(c), build_rom(c)


def test_expansion_reproduces_the_full_equations(horizontal):
    """r-equation terms of the SagModel == the full ROM's forces at q0 + r minus those at q0
    (random state, exact algebra: agreement to rounding)."""
    c, sm, rom = horizontal
    rng = np.random.default_rng(3)
    r, rd, rdd = (1e-3 * rng.standard_normal(3) for _ in range(3))
    q = sm.q0 + r
    ax = sm.axial_m_s2

    def full(q, qd, qdd):
        return (rom.mass_matrix(q) @ qdd + rom.stiffness @ q - ax * rom.parametric @ q
                + sm.lateral_m_s2 * rom.forcing + rom.nonlinear_force(q, qd))

    lhs = full(q, rd, rdd) - full(sm.q0, np.zeros(3), np.zeros(3))
    mine = sm.mass @ rdd + sm.stiffness @ r + sm.nonlinear_force(r, rd, rdd)
    assert np.allclose(mine, lhs, rtol=0, atol=1e-12 * np.abs(lhs).max())
    assert sm.static_tip_m == pytest.approx(static_equilibrium(c, modes=3).tip_m, rel=1e-12)


def test_sag_driven_resonance_matches_linear_periodic_solution(horizontal):
    """At Omega = omega_1 (about the sag) a small axial ripple drives the sagged arm
    directly; steady amplitude about the equilibrium vs harmonic balance: 1 %."""
    c, sm, rom = horizontal
    f1 = sm.natural_frequencies_hz[0]
    hb = linear_periodic_response(sm, f1, 0.2)
    assert hb.truncation < 1e-12
    assert linear_periodic_response(sm, f1, 0.2, harmonics=4).tip_amplitude_m == \
        pytest.approx(hb.tip_amplitude_m, rel=1e-10)
    ss = steady_about_equilibrium(rom, c, f1, 0.2)
    assert ss.converged and ss.period_multiple == 1
    assert 1e-3 * ss.tip_amplitude_mm == pytest.approx(hb.tip_amplitude_m, rel=1e-2)
    # the modal estimate: |d_1| a / (2 zeta), d_1 the static tip per unit ripple
    est = abs(sm.direct_gains()[0]) * 0.2 / (2 * rom.damping_ratios[0])
    assert hb.tip_amplitude_m == pytest.approx(est, rel=0.05)


def test_without_gravity_the_same_excitation_leaves_the_arm_at_rest(horizontal):
    c, sm, _ = horizontal
    c0 = c.with_overrides({"gravity.orientation": "none"})
    rom0 = build_rom(c0)
    f1 = sm.natural_frequencies_hz[0]
    ss = steady_about_equilibrium(rom0, c0, f1, 0.2, initial_tip_m=0.0)
    assert ss.converged and ss.tip_amplitude_mm == 0.0
    res, tip0 = simulate_about_equilibrium(rom0, c0, 2.0, axial=(0.2, f1), initial_tip_m=0.0)
    assert tip0 == 0.0 and res.bounded and np.all(res.tip_deflection_m == 0.0)


def test_simulation_starts_and_stays_at_the_equilibrium(horizontal):
    """No excitation: the arm released at its equilibrium does not move (to 1e-9 of the sag)."""
    c, sm, rom = horizontal
    res, tip0 = simulate_about_equilibrium(rom, c, 1.0)
    assert tip0 == pytest.approx(sm.static_tip_m, rel=1e-12)
    assert res.static_tip_m == tip0
    assert np.max(np.abs(res.tip_deflection_m)) < 1e-9 * abs(tip0)


def test_equilibrium_chart_tongues_move_and_primary_band_appears():
    """Hanging arm: the principal tongue sits at 2 f1 of the prestressed arm (not of the
    straight one); horizontal arm: a primary band at f1 about the sag, where the HB response
    peaks, beside the parametric tongue; no band without gravity."""
    from fcrm.gravity.charts import equilibrium_chart
    from fcrm.gravity.modes import modes_about_equilibrium

    f = np.linspace(7.9, 9.1, 49)
    a = np.linspace(0.0, 20.0, 11)
    hang = load_config(overrides={"payload.mass": 0.05, "gravity.orientation": "hanging"})
    ch = equilibrium_chart(hang, f, a)
    f1 = modes_about_equilibrium(hang, "fem", count=1).frequencies_hz[0]
    i = int(np.nanargmin(ch.critical_a0))
    assert abs(ch.frequency_hz[i] - 2 * f1) <= 0.025 + 1e-9  # one grid step
    assert ch.primary_bands == ()  # axial gravity: no sag, no direct forcing
    straight = load_config(overrides={"payload.mass": 0.05})
    f1s = modes_about_equilibrium(straight, "fem", count=1).frequencies_hz[0]
    assert abs(2 * f1 - 2 * f1s) > 0.15  # the shift is several grid steps

    hor = load_config(overrides={"payload.mass": 0.05, "gravity.orientation": "horizontal",
                                 "model.modes": 3})
    fp = np.linspace(3.8, 4.6, 81)
    ch = equilibrium_chart(hor, fp, np.array([0.0, 0.2]))
    band = ch.primary_bands[0]
    assert band["mode"] == 1
    k = int(np.argmax(ch.tip_amplitude_mm[:, 1]))
    assert band["frequency_min_hz"] <= ch.frequency_hz[k] <= band["frequency_max_hz"]
    assert np.all(ch.tip_amplitude_mm[:, 0] == 0.0)
    ax = ch.plot()
    assert ax.get_xlabel().startswith("axial ripple frequency")


def test_envelope_shows_the_sag_driven_primary_band():
    """One axial drive harmonic (0.2 m/s^2 at the rotation frequency): at the speed where it
    meets f1 about the sag, the envelope's forced tip response equals the harmonic balance
    of the linear periodic problem (1 %), inside the reported primary band; none without
    gravity."""
    from fcrm.envelope import operating_envelope

    harm = [{"order": 1, "direction": "axial", "acceleration": 0.2}]
    hor = load_config(overrides={"payload.mass": 0.05, "gravity.orientation": "horizontal",
                                 "model.modes": 3, "drive.harmonics": harm})
    sm = sag_model(hor)
    f1 = sm.natural_frequencies_hz[0]
    v1 = f1 * hor.drive.screw_lead  # rotation frequency v / lead = f1
    env = operating_envelope(hor, [0.9 * v1, v1, 1.1 * v1], [0.05])
    (band,) = [b for b in env.primary_bands if b["mode"] == [1]]
    assert band["speed_min_m_s"] < v1 < band["speed_max_m_s"]
    hb = linear_periodic_response(sm, f1, 0.2)
    assert env.tip_linear_mm[1, 0] == pytest.approx(1e3 * hb.tip_amplitude_m, rel=1e-2)
    assert band["tip_at_resonance_mm"] == pytest.approx(1e3 * hb.tip_amplitude_m, rel=5e-2)
    straight = hor.with_overrides({"gravity.orientation": "none"})
    env0 = operating_envelope(straight, [0.9 * v1, v1, 1.1 * v1], [0.05])
    assert env0.primary_bands == () and np.all(env0.tip_linear_mm == 0.0)


def test_chart_labels_tongues_at_the_frequencies_about_the_equilibrium():
    """Under gravity the Floquet chart reports (and labels its tongues with) the natural
    frequencies of the linearisation about the equilibrium, checked against the prestressed FE
    (independent: 40 Hermite elements with the axial load N(x)); without gravity the bare ones."""
    from fcrm import floquet
    from fcrm.gravity.modes import modes_about_equilibrium

    hang = load_config(overrides={"payload.mass": 0.05, "gravity.orientation": "hanging"})
    rom = build_rom(hang, modes=2)
    f1 = modes_about_equilibrium(hang, "fem", count=2).frequencies_hz
    ch = floquet.stability_chart(rom, np.linspace(8.0, 9.0, 21), np.array([0.0, 20.0]))
    np.testing.assert_allclose(ch.natural_frequencies_hz, f1, rtol=1e-4)
    assert abs(ch.natural_frequencies_hz[0] - rom.natural_frequencies_hz[0]) > 0.05  # +2.3 %
    (region,) = [r for r in ch.regions if r.label == "2f1"]
    assert region.resonance_hz == pytest.approx(2 * f1[0], rel=1e-4)
    bare = build_rom(load_config(overrides={"payload.mass": 0.05}), modes=2)
    chb = floquet.stability_chart(bare, np.linspace(8.0, 9.0, 21), np.array([0.0, 20.0]))
    np.testing.assert_array_equal(chb.natural_frequencies_hz, bare.natural_frequencies_hz)
