"""Gravity (issue 21): a model built under [gravity] runs every analysis about its static
equilibrium (fcrm.simulate, fcrm.floquet, fcrm.perturbation), with nothing to pass by hand;
without gravity every number is unchanged."""

import numpy as np
import pytest

from fcrm.config import load_config
from fcrm.errors import FcrmInputError
from fcrm.gravity import linear_periodic_response, sag_model
from fcrm.gravity.modes import modes_about_equilibrium
from fcrm.rom import build_rom


def _cfg(orientation, **kw):
    return load_config(overrides={"payload.mass": 0.05, "gravity.orientation": orientation,
                                  "model.modes": 3, **kw})


def test_default_rom_is_untouched():
    a, b = build_rom(load_config()), build_rom(_cfg("none").with_overrides(
        {"payload.mass": 0.0}))
    assert "static_acceleration_m_s2" not in a.meta
    for name in ("mass", "stiffness", "parametric", "cubic", "inertia", "forcing"):
        assert np.array_equal(getattr(a, name), getattr(b, name))


def test_simulate_and_steady_state_run_about_the_equilibrium():
    from fcrm.simulate import frequency_sweep, simulate, steady_state

    c = _cfg("horizontal")
    rom = build_rom(c)
    res = simulate(rom, 1.0, initial_tip_m=0.0)
    assert res.static_tip_m == pytest.approx(rom.meta["static_tip_m"]) and res.bounded
    assert np.max(np.abs(res.tip_deflection_m)) < 1e-9 * abs(res.static_tip_m)
    assert np.max(np.abs(res.base_lateral_acceleration_m_s2)) == 0.0  # excitation only
    sm = sag_model(c)
    f1 = sm.natural_frequencies_hz[0]
    ss = steady_state(rom, f1, 0.2)
    hb = linear_periodic_response(sm, f1, 0.2)
    assert 1e-3 * ss.tip_amplitude_mm == pytest.approx(hb.tip_amplitude_m, rel=1e-2)
    with pytest.raises(FcrmInputError, match="^gravity: frequency_sweep"):
        frequency_sweep(rom, [4.0, 4.2], 0.2)


def test_exact_model_is_released_at_its_equilibrium():
    from fcrm.exact import build_exact_model
    from fcrm.simulate import simulate

    model = build_exact_model(_cfg("horizontal"))
    res = simulate(model, 0.5, initial_tip_m=0.0)
    assert res.bounded and res.static_tip_m < -0.016
    assert np.max(np.abs(res.tip_deflection_m)) < 1e-8 * abs(res.static_tip_m)


def test_floquet_and_multiple_scales_about_the_prestressed_arm():
    """Hanging arm: the multiple-scales threshold (4 zeta w^2 M / G about the equilibrium)
    against the Floquet chart's lowest critical a0 (two methods), both at 2 f1 of the FE."""
    from fcrm.floquet import stability_chart
    from fcrm.perturbation import critical_a0, mode_coefficients

    c = _cfg("hanging")
    rom = build_rom(c)
    f1 = modes_about_equilibrium(c, "fem", count=1).frequencies_hz[0]
    coef = mode_coefficients(rom, 1)
    assert coef.frequency_hz == pytest.approx(f1, rel=1e-4)
    f = np.linspace(2 * f1 - 0.05, 2 * f1 + 0.05, 21)
    ch = stability_chart(rom, f, np.linspace(0.0, 12.0, 13))
    i = int(np.nanargmin(ch.critical_a0))
    assert ch.frequency_hz[i] == pytest.approx(2 * f1, abs=0.006)
    assert critical_a0(rom, 1) == pytest.approx(ch.critical_a0[i], rel=3e-3)
    # a0* = 4 zeta w^2 M / G with the damping matrix C = 2 zeta w0 M fixed: a0* ~ w
    straight = build_rom(_cfg("none"))
    f1s = modes_about_equilibrium(_cfg("none"), "fem", count=1).frequencies_hz[0]
    assert critical_a0(rom, 1) / critical_a0(straight, 1) == pytest.approx(f1 / f1s, rel=1e-3)


def test_standing_overload_stops_every_analysis():
    from fcrm.config import ConfigError

    with pytest.raises(ConfigError, match="^gravity: the arm buckles"):
        build_rom(_cfg("standing", **{"payload.mass": 1.8}))
