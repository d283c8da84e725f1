"""Every analysis takes the excitation as a `fcrm.excitation.BaseMotion` (issue 17): the
BaseMotion form gives the older positional forms' numbers bit for bit (the same computation),
the new multi-harmonic monodromy agrees with an independent DOP853 integration, and a move,
incommensurate frequencies or a mixed call are refused with one line naming `excitation`."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from fcrm import floquet as fq
from fcrm.errors import FcrmInputError
from fcrm.excitation import axial, lateral, periodic_axial, point_to_point
from fcrm.rom_types import ReducedOrderModel


def two_mode_rom() -> ReducedOrderModel:
    # non-identity mass and coupled G (exercises the M0 transform); 7 and 44 Hz
    m = np.array([[1.0, 0.1], [0.1, 1.2]])
    g = np.array([[3.9, 1.1], [1.1, 21.6]])
    w = 2 * np.pi * np.array([7.0, 44.0])
    return ReducedOrderModel(mass=m, damping=np.diag(2 * 0.01 * w), stiffness=np.diag(w**2),
                             parametric=g, forcing=np.array([1.0, 0.3]),
                             cubic=np.zeros((2,) * 4), inertia=np.zeros((2,) * 4),
                             tip_shape=np.ones(2), length=0.4)


@pytest.fixture(scope="module")
def two_mode() -> ReducedOrderModel:
    return two_mode_rom()


def ivp_monodromy(rom, period, harmonics, rtol=1e-11):
    """Reference: DOP853 on x' = A(t) x, x = [q, q'], of the untransformed model under
    Rx'' = sum a cos(2 pi k t / period + phase)."""
    n = rom.modes
    mi = np.linalg.inv(rom.mass)
    a0 = np.zeros((2 * n, 2 * n))
    a0[:n, n:] = np.eye(n)
    a0[n:, :n] = -mi @ rom.stiffness
    a0[n:, n:] = -mi @ rom.damping
    b = np.zeros_like(a0)
    b[n:, :n] = mi @ rom.parametric

    def rhs(t, y):
        e = sum(ak * np.cos(2 * np.pi * k * t / period + ph) for k, ak, ph in harmonics)
        return ((a0 + e * b) @ y.reshape(2 * n, 2 * n)).ravel()

    s = solve_ivp(rhs, (0, period), np.eye(2 * n).ravel(), method="DOP853", rtol=rtol,
                  atol=rtol * 1e-3)
    return s.y[:, -1].reshape(2 * n, 2 * n)


# ---- the period of a periodic axial motion ------------------------------------------------

def test_periodic_axial_period_and_orders():
    # 10 and 15 Hz: fundamental 5 Hz (T = 0.2 s), k = 2, 3; the lateral part sets nothing
    t, rows = periodic_axial(axial(20.0, 10.0) + lateral(1.0, 3.3) + axial(5.0, 15.0, 0.4))
    assert t == pytest.approx(0.2, rel=1e-15)
    assert rows.tolist() == [[2.0, 20.0, 0.0], [3.0, 5.0, 0.4]]
    # one harmonic: exactly 1 / f (the positional form's period)
    assert periodic_axial(axial(25.0, 8.38))[0] == 1.0 / 8.38
    # ratio 47/48 (denominator 48, the largest accepted): fundamental f1 / 48
    f1 = 9.6
    t, rows = periodic_axial(axial(1.0, f1) + axial(1.0, f1 * 47 / 48))
    assert rows[:, 0].tolist() == [48.0, 47.0]
    assert t * f1 == pytest.approx(48.0, rel=1e-14)


@pytest.mark.parametrize("motion, match", [
    (axial(1.0, 10.0) + axial(1.0, 10.0 * math.sqrt(2.0)), "not commensurate"),
    (axial(1.0, 10.0) + axial(1.0, 10.0 * 50 / 49), "not commensurate"),
    (point_to_point(0.2, 0.5, 5.0), "move"),
    (axial(1.0, 10.0) + point_to_point(0.2, 0.5, 5.0), "move"),
    (lateral(1.0, 10.0), "axial harmonic"),
    (axial(1.0, 0.0), "> 0 Hz"),
])
def test_non_periodic_motions_are_refused(two_mode, motion, match):
    for call in (lambda: fq.max_multiplier(two_mode, excitation=motion),
                 lambda: fq.periodic_max_multiplier(two_mode, motion),
                 lambda: fq.monodromy(two_mode, motion)):
        with pytest.raises(FcrmInputError, match=f"^excitation: .*{match}") as e:
            call()
        assert "\n" not in str(e.value)


def test_mixed_or_missing_forms_are_refused(two_mode):
    m = axial(25.0, 14.0)
    for call in (lambda: fq.max_multiplier(two_mode, 14.0, 25.0, excitation=m),
                 lambda: fq.max_multiplier(two_mode, m, 25.0),
                 lambda: fq.periodic_max_multiplier(two_mode, 0.1, [(1, 1.0, 0.0)],
                                                    excitation=m),
                 lambda: fq.max_multiplier_grid(two_mode, [14.0], [25.0], excitation=[[m]]),
                 lambda: fq.max_multiplier(two_mode, excitation="axial")):
        with pytest.raises(FcrmInputError, match="^excitation: "):
            call()
    with pytest.raises(FcrmInputError, match="^frequency_hz, a0_m_s2: "):
        fq.max_multiplier(two_mode, 14.0)
    with pytest.raises(FcrmInputError, match="^excitation: .*grid"):
        fq.max_multiplier_grid(two_mode, [[axial(1.0, 14.0), axial(1.0, 15.0)]])


# ---- single harmonic: the positional form, bit for bit ------------------------------------

@pytest.mark.parametrize("f,a", [(14.0, 20.0), (88.0, 300.0)])
def test_single_harmonic_equals_positional_form(two_mode, f, a):
    m = axial(a0_m_s2=a, frequency_hz=f)
    assert fq.max_multiplier(two_mode, excitation=m) == fq.max_multiplier(two_mode, f, a)
    assert fq.max_multiplier(two_mode, m) == fq.max_multiplier(two_mode, f, a)
    assert fq.max_exponent(two_mode, excitation=m) == fq.max_exponent(two_mode, f, a)
    np.testing.assert_array_equal(fq.monodromy(two_mode, excitation=m, step_factor=1.5),
                                  fq.monodromy(two_mode, f, a, step_factor=1.5))
    np.testing.assert_array_equal(fq.floquet_multipliers(two_mode, m),
                                  fq.floquet_multipliers(two_mode, f, a))
    # lateral components leave the variational equation unchanged: ignored
    assert fq.max_multiplier(two_mode, m + lateral(2.0, 5.0)) == fq.max_multiplier(two_mode, f, a)
    # as periodic_max_multiplier's (period, rows) form
    assert fq.periodic_max_multiplier(two_mode, excitation=m) == \
        fq.periodic_max_multiplier(two_mode, 1 / f, [(1, a, 0.0)])


def test_grid_of_motions_equals_grid_form(two_mode):
    freqs, amps = [13.0, 14.0, 15.5], [0.0, 10.0, 40.0, 80.0]
    grid = [[axial(a0_m_s2=a, frequency_hz=f) for a in amps] for f in freqs]
    ref = fq.max_multiplier_grid(two_mode, freqs, amps)
    np.testing.assert_array_equal(fq.max_multiplier_grid(two_mode, excitation=grid), ref)
    np.testing.assert_array_equal(fq.max_multiplier_grid(two_mode, grid), ref)


def test_phase_shift_leaves_the_multipliers(two_mode):
    # a time shift of the excitation makes the monodromy similar: same multipliers
    # (the phase takes the (period, rows) path, so this compares two computations)
    ref = fq.floquet_multipliers(two_mode, 14.0, 40.0)
    mu = fq.floquet_multipliers(two_mode, excitation=axial(40.0, 14.0, phase_rad=0.9))
    np.testing.assert_allclose(np.abs(mu), np.abs(ref), rtol=1e-9)


# ---- several harmonics: the (period, rows) form, bit for bit, and DOP853 -----------------

def test_multi_harmonic_equals_rows_form_and_ivp(two_mode):
    motion = axial(30.0, 14.0) + axial(12.0, 21.0, 0.3) + lateral(1.0, 9.0)
    t, rows = 1 / 7.0, [(2, 30.0, 0.0), (3, 12.0, 0.3)]
    ref = fq.periodic_max_multiplier(two_mode, t, rows)
    assert periodic_axial(motion)[0] == pytest.approx(t, rel=1e-15)
    assert fq.periodic_max_multiplier(two_mode, excitation=motion) == \
        fq.periodic_max_multiplier(two_mode, periodic_axial(motion)[0], rows)
    assert fq.periodic_max_multiplier(two_mode, excitation=motion) == pytest.approx(ref,
                                                                                    rel=1e-12)
    assert fq.max_multiplier(two_mode, excitation=motion) == \
        fq.periodic_max_multiplier(two_mode, excitation=motion)
    assert fq.max_exponent(two_mode, motion) == pytest.approx(7.0 * math.log(ref), rel=1e-12)
    # the monodromy over the common period against an independent integration
    mono = fq.monodromy(two_mode, excitation=motion)
    ivp = ivp_monodromy(two_mode, t, rows)
    s = np.diag(np.r_[np.ones(2), 1 / (2 * np.pi * np.array([7.0, 44.0]))])
    err = np.abs(np.linalg.solve(s, mono - ivp) @ s).max() / np.abs(np.linalg.solve(s, ivp)
                                                                     @ s).max()
    assert err < 1e-8
    assert np.abs(np.linalg.eigvals(mono)).max() == pytest.approx(ref, rel=1e-8)


def test_batch_of_motions_equals_batch_form(two_mode):
    motions = [axial(30.0, 14.0) + axial(12.0, 21.0), axial(50.0, 88.0),
               axial(5.0, 10.0) + axial(5.0, 15.0) + axial(1.0, 25.0)]
    split = [periodic_axial(m) for m in motions]
    ref = fq.periodic_max_multiplier_batch(two_mode, [t for t, _ in split],
                                           [r for _, r in split])
    np.testing.assert_array_equal(fq.periodic_max_multiplier_batch(two_mode, excitation=motions),
                                  ref)
    np.testing.assert_array_equal(fq.periodic_max_multiplier_batch(two_mode, motions), ref)
    # and each equals its hand-written (period, rows) form
    # 10, 15, 25 Hz: fundamental 5 Hz
    assert ref[2] == fq.periodic_max_multiplier(two_mode, 0.2, [(2, 5.0, 0.0), (3, 5.0, 0.0),
                                                                (5, 1.0, 0.0)])


# ---- envelope: the drive ripple as a BaseMotion ---------------------------------------------

@pytest.fixture(scope="module")
def arm():
    from fcrm import build_rom, load_config

    cfg = load_config(overrides={"payload.mass": 0.05})
    return cfg, build_rom(cfg, modes=2)


def test_envelope_drive_motion_equals_spec_form(arm):
    from fcrm.envelope import (
        common_period_s,
        drive_motion,
        drive_spectrum,
        harmonic_multiples,
        max_multipliers,
        ripple_margin,
    )

    cfg, rom = arm
    # 0.0838 m/s: mech x1 at 2 f1; 0.686 m/s: mech x1 at 2 f2 (finite margins, 190 and 21)
    speeds = [0.02, 0.0838, 0.1, 0.686]
    # the (periods_s, specs) form built from the public spectrum functions
    _, mult = harmonic_multiples(cfg)
    periods = np.array([common_period_s(cfg, v) for v in speeds])
    specs = [np.array([(float(m), h.amplitude_m_s2, h.phase)
                       for m, h in zip(mult, drive_spectrum(cfg, v), strict=True)
                       if h.direction == "axial"]) for v in speeds]
    motions = [drive_motion(cfg, v) for v in speeds]
    mu = max_multipliers(rom, periods, specs)
    np.testing.assert_array_equal(max_multipliers(rom, excitation=motions), mu)
    np.testing.assert_array_equal(max_multipliers(rom, excitation=motions, scale=3.0),
                                  max_multipliers(rom, periods, specs, 3.0))
    margin = ripple_margin(rom, periods, specs)
    assert np.isfinite(margin[[1, 3]]).all()
    np.testing.assert_array_equal(ripple_margin(rom, excitation=motions), margin)
    # the floquet functions take the same motion
    assert fq.max_multiplier(rom, excitation=motions[2]) == mu[2]


def test_envelope_axial_period_shorter_than_drive_period(two_mode):
    from fcrm.envelope import max_multipliers, ripple_margin

    # axial ripple at 8 f, lateral at f: the drive's period is 1/f, the axial one 1/(8 f);
    # over 8 axial periods the monodromy is the 8th power, |mu|_drive = |mu|_axial^8
    f = 1.75
    motion = axial(3.0, 8 * f) + lateral(0.2, f)
    mu_ax = max_multipliers(two_mode, excitation=[motion])
    mu_drive = max_multipliers(two_mode, [1 / f], [np.array([[8.0, 3.0, 0.0]])])
    assert mu_drive[0] == pytest.approx(mu_ax[0] ** 8, rel=1e-8)
    # the margin (scale at which |mu| reaches 1) does not depend on the period multiple
    m_ax = ripple_margin(two_mode, excitation=[motion])
    m_drive = ripple_margin(two_mode, [1 / f], [np.array([[8.0, 3.0, 0.0]])])
    assert np.isfinite(m_ax[0])
    assert m_ax[0] == pytest.approx(m_drive[0], rel=1e-6)
    with pytest.raises(FcrmInputError, match="^excitation: "):
        max_multipliers(two_mode, [1 / f], None, excitation=[motion])


# ---- continuation: Excitation from a one-harmonic BaseMotion --------------------------------

def test_continuation_excitation_from_motion():
    from fcrm.continuation import Excitation

    assert Excitation.from_motion(axial(a0_m_s2=12.6, frequency_hz=8.4)) == \
        Excitation("axial", 12.6, 8.4)
    assert Excitation.from_motion(lateral(0.3, 4.2)) == Excitation("lateral", 0.3, 4.2)
    for bad in (axial(12.6, 8.4) + lateral(0.3, 4.2), axial(1.0, 8.0) + axial(1.0, 16.0),
                point_to_point(0.2, 0.5, 5.0), axial(12.6, 8.4, phase_rad=0.5), "axial"):
        with pytest.raises(FcrmInputError, match="^excitation: ") as e:
            Excitation.from_motion(bad)
        assert "\n" not in str(e.value)


def test_continue_branch_motion_equals_old_form(arm):
    from fcrm.continuation import HarmonicBalance, continue_branch

    _, rom = arm
    kw = dict(n_scan=21, max_tip_mm=10.0)
    old = continue_branch(rom, HarmonicBalance(harmonics=3), "excitation.axial_frequency",
                          (8.2, 8.6), excitation="axial", amplitude_m_s2=12.6,
                          frequency_hz=8.4, **kw)
    new = continue_branch(rom, HarmonicBalance(harmonics=3), "excitation.axial_frequency",
                          (8.2, 8.6), excitation=axial(a0_m_s2=12.6, frequency_hz=8.4), **kw)
    assert len(old.parameter) > 3
    np.testing.assert_array_equal(new.parameter, old.parameter)
    np.testing.assert_array_equal(new.tip_amplitude_mm, old.tip_amplitude_mm)
    assert new.stop == old.stop
    with pytest.raises(FcrmInputError, match="^excitation: "):
        continue_branch(rom, HarmonicBalance(harmonics=3), "excitation.axial_frequency",
                        (8.2, 8.6), excitation=axial(12.6, 8.4) + lateral(0.3, 4.2))
    with pytest.raises(FcrmInputError, match="^excitation: "):
        continue_branch(rom, HarmonicBalance(harmonics=3), "excitation.axial_frequency",
                        (8.2, 8.6), excitation=axial(12.6, 8.4), amplitude_m_s2=12.6)


def test_lateral_tip_response_motion_equals_drive_form(arm):
    from fcrm.envelope import drive_motion, lateral_tip_response

    cfg, rom = arm
    # 0.0419 m/s: the lateral mech x1 harmonic at f1 (nonlinear correction used)
    speeds = [0.02, 0.0419, 0.3]
    ref = lateral_tip_response(rom, cfg, speeds)
    new = lateral_tip_response(rom, excitation=[drive_motion(cfg, v) for v in speeds])
    assert ref[3].any()
    for r, n in zip(ref, new, strict=True):
        np.testing.assert_array_equal(n, r)
    # two lateral harmonics 1:3, against the closed-form steady state of the linear model
    m = lateral(0.2, 3.0) + lateral(0.1, 9.0, 0.5)
    lin, bound, _, _ = lateral_tip_response(two_mode_rom(), nonlinear=False, excitation=[m])
    t = np.linspace(0.0, 1 / 3.0, 20001)
    tip = np.zeros_like(t)
    for a, f, ph in ((0.2, 3.0, 0.0), (0.1, 9.0, 0.5)):
        r = two_mode_rom()
        w = 2 * np.pi * f
        q = np.linalg.solve(r.stiffness - w**2 * r.mass + 1j * w * r.damping, -r.forcing)
        tip += 1e3 * np.real((q @ r.tip_shape) * a * np.exp(1j * (w * t + ph)))
    assert lin[0] == pytest.approx(0.5 * (tip.max() - tip.min()), rel=1e-6)
    with pytest.raises(FcrmInputError, match="^excitation: "):
        lateral_tip_response(rom, excitation=[m, lateral(0.2, 3.0)])
    with pytest.raises(FcrmInputError, match="^excitation: "):
        lateral_tip_response(rom, excitation=[lateral(0.2, 3.0) + lateral(0.1, 3.0 * 2**0.5)])
