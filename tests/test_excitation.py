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
