"""fcrm.excitation: the one base-motion description and its compiled kernel (issue 17)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fcrm.errors import FcrmInputError
from fcrm.excitation import (
    BaseMotion,
    as_motion,
    axial,
    base_accel,
    harmonic_acceleration,
    lateral,
    point_to_point,
)


def test_keyword_helpers_build_the_positional_forms_object():
    a = axial(a0_m_s2=25.0, frequency_hz=14.1)
    assert a == as_motion((25.0, 14.1), "axial")
    assert lateral(amplitude_m_s2=2.0, frequency_hz=7.0, phase_rad=0.5) == as_motion(
        (2.0, 7.0, 0.5), "lateral")
    assert as_motion(a, "axial") is a and as_motion(None, "axial") == BaseMotion()
    with pytest.raises(FcrmInputError, match="axial"):
        as_motion((1.0,), "axial")


def test_kernel_matches_the_closed_form_sum_of_harmonics():
    mot = axial(3.0, 10.0, 0.3) + lateral(2.0, 7.0) + axial(1.0, 20.0)
    t = np.linspace(0.0, 0.5, 101)
    ev = mot.evaluate(t)
    ax = 3.0 * np.cos(2 * np.pi * 10.0 * t + 0.3) + np.cos(2 * np.pi * 20.0 * t)
    ay = 2.0 * np.cos(2 * np.pi * 7.0 * t)
    np.testing.assert_allclose(ev["axial_acceleration_m_s2"], ax, rtol=0, atol=1e-13)
    np.testing.assert_allclose(ev["lateral_acceleration_m_s2"], ay, rtol=0, atol=1e-13)
    # the two entry points (harmonic rows alone, the packed tuple) give the same numbers
    exc = mot.pack()
    for ti in (0.0, 0.013, 0.21):
        assert base_accel(ti, exc) == harmonic_acceleration(ti, exc[0]) == base_accel(ti, exc[0])


def test_trapezoidal_move_acceleration_is_the_commanded_profile():
    # 0.1 m, 0.5 m/s, 5 m/s^2: accelerate 0.1 s (0.025 m), cruise 0.1 s, decelerate 0.1 s
    mv = point_to_point(0.1, 0.5, 5.0)
    ev = mv.evaluate(np.array([0.05, 0.15, 0.25, 0.35]))
    np.testing.assert_allclose(ev["axial_acceleration_m_s2"], [5.0, 0.0, -5.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(ev["speed_m_s"], [0.25, 0.5, 0.25, 0.0], atol=1e-12)
    np.testing.assert_allclose(ev["position_m"][[1, 3]], [0.025 + 0.5 * 0.05, 0.1], atol=1e-12)
    assert mv.move.duration_s == pytest.approx(0.3, rel=1e-12)


def test_corotational_fe_uses_the_same_kernel():
    from fcrm.exact.corotational import _external

    mot = axial(4.0, 9.0) + lateral(1.5, 3.0, 0.2)
    harm = mot.pack()[0]
    mass = np.array([0.1, 0.2])
    fx = np.empty(6)
    t = 0.037
    _external(t, harm, mass, fx)
    ax = 4.0 * math.cos(2 * math.pi * 9.0 * t)
    ay = 1.5 * math.cos(2 * math.pi * 3.0 * t + 0.2)
    np.testing.assert_allclose(fx, [-0.1 * ax, -0.1 * ay, 0.0, -0.2 * ax, -0.2 * ay, 0.0],
                               rtol=1e-14)


def test_steady_state_takes_the_one_excitation_form():
    from fcrm.config import load_config
    from fcrm.excitation import harmonic_parts
    from fcrm.rom import build_rom
    from fcrm.simulate import steady_state

    rom = build_rom(load_config(), modes=1)
    kw = dict(max_periods=40, samples_per_period=20)
    old = steady_state(rom, 9.0, 2.0, 0.5, **kw)
    new = steady_state(rom, axial(a0_m_s2=2.0, frequency_hz=9.0) + lateral(0.5, 9.0), **kw)
    same = steady_state(rom, excitation=axial(2.0, 9.0) + lateral(0.5, 9.0), **kw)
    assert new.tip_amplitude_mm == old.tip_amplitude_mm == same.tip_amplitude_mm
    assert np.array_equal(new.final_state, old.final_state)
    assert harmonic_parts(lateral(1.0, 4.0)) == (4.0, 0.0, 1.0, 4.0)
    with pytest.raises(FcrmInputError, match="excitation"):
        harmonic_parts(axial(1.0, 4.0) + axial(1.0, 8.0))
    with pytest.raises(FcrmInputError, match="excitation"):
        harmonic_parts(point_to_point(0.1, 0.5, 5.0))


def test_exact_steady_state_shooting_is_a_method_of_steady_state():
    # one public path: Newton shooting (method="shooting") and the Poincare-section search
    # (method="dopri5") are two independent methods for the same forced orbit of the exact
    # model; the deprecated fcrm.exact.steady_exact is the same shooting code
    import fcrm
    from fcrm.exact import build_exact_model, steady_exact
    from fcrm.simulate import steady_state

    ex = build_exact_model(fcrm.load_config(), modes=1)
    shoot = steady_state(ex, lateral(0.5, 5.0), method="shooting", response_periods=1,
                         settle_periods=20)
    poinc = steady_state(ex, 5.0, 0.0, 0.5, rtol=1e-10, max_periods=3000)
    assert shoot.bounded and poinc.bounded
    assert shoot.tip_amplitude_mm == pytest.approx(poinc.tip_amplitude_mm, rel=1e-4)
    with pytest.warns(DeprecationWarning, match="method='shooting'"):
        old = steady_exact(ex, lateral=(0.5, 5.0), response_periods=1, settle_periods=20,
                           rtol=1e-9)
    assert old.tip_amplitude_mm == shoot.tip_amplitude_mm
