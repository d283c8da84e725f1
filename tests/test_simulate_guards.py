"""Issue 17: the one RK4 stability guard of the fixed-step callers, and no false convergence
of a slowly growing state in a frequency sweep."""

from __future__ import annotations

import numpy as np
import pytest

from fcrm import build_rom, load_config
from fcrm.errors import FcrmInputError
from fcrm.simulate import frequency_sweep, steady_state


def _rk4_gain(z: complex) -> float:
    # |R(z)| of classical RK4, R(z) = sum_k z^k / k!, k <= 4 (its stability function)
    return abs(1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24)


def test_guard_limit_is_inside_rk4_stability_region():
    from fcrm.runge_kutta import RK4_MAX_WH

    # on the imaginary axis |R(i x)| <= 1 iff x <= 2 sqrt(2): the guard keeps a margin
    assert _rk4_gain(1j * RK4_MAX_WH) < 1.0
    assert _rk4_gain(1j * 2 * np.sqrt(2) * 1.001) > 1.0
    assert RK4_MAX_WH < 2 * np.sqrt(2)


def test_sweep_refuses_rk4_past_the_stability_limit_like_steady_state():
    # 3 modes with a 0.05 kg payload: the third mode at 103 Hz; 50 steps per period at
    # 4.19 Hz give w h = 3.1 (past 2.83)
    rom = build_rom(load_config(None, {"payload.mass": 0.05}))
    f3 = float(rom.natural_frequencies_hz[-1])
    assert 2 * np.pi * f3 / (50 * 4.19) > 2 * np.sqrt(2)
    kw = dict(lateral_amplitude_m_s2=0.05, method="rk4", samples_per_period=50)
    with pytest.raises(FcrmInputError, match="samples_per_period") as sweep_err:
        frequency_sweep(rom, [4.19, 14.0], 0.0, **kw)
    with pytest.raises(FcrmInputError) as steady_err:
        steady_state(rom, 4.19, 0.0, **kw)
    # one guard: the same one-line message for the same (lowest) frequency
    assert str(sweep_err.value) == str(steady_err.value)
    assert "\n" not in str(sweep_err.value)
    need = int(str(sweep_err.value).split(">= ")[1].split()[0])
    assert 2 * np.pi * f3 / (need * 4.19) <= 2.0 + 1e-12
    # the step it asks for is accepted (validation only: no period budget spent)
    with pytest.raises(FcrmInputError, match="max_periods"):
        frequency_sweep(rom, [4.19], 0.0, **dict(kw, samples_per_period=need),
                        min_periods=5, max_periods=4)


def test_exact_model_sweep_has_the_same_guard():
    from fcrm.exact import build_exact_model

    model = build_exact_model(load_config(None, {"payload.mass": 0.05}), modes=3)
    with pytest.raises(FcrmInputError, match="samples_per_period"):
        frequency_sweep(model, [4.19, 14.0], 0.0, lateral_amplitude_m_s2=0.05,
                        method="rk4", samples_per_period=50)


def test_slowly_growing_point_is_not_reported_converged():
    # 1 mode, 14.17 Hz inside the 2 f1 tongue at a0 = 25 m/s^2: from the state re-seeded
    # after the decayed 13.5 Hz point (1 um tip) the response grows by ~0.35 % a period;
    # at its turning point the period-2 differences fell below the absolute floor and the
    # sweep used to report a converged 8.8e-4 mm (steady_state: 201.4 mm)
    rom = build_rom(load_config(), modes=1)
    ref = steady_state(rom, 14.17, 25.0)
    assert ref.converged and ref.tip_amplitude_mm > 150.0
    fs = frequency_sweep(rom, [13.5, 14.17], 25.0, direction="up")
    assert fs.bounded.all()
    assert fs.converged[0, 0, 0] and fs.tip_amplitude_mm[0, 0, 0] < 1e-3  # decayed: at rest
    assert not fs.converged[0, 0, 1] and fs.period_multiple[0, 0, 1] == 0
    # given the periods to grow, the same chain finds steady_state's orbit
    long = frequency_sweep(rom, [13.5, 14.17], 25.0, direction="up", max_periods=8000)
    assert long.converged[0, 0, 1] and long.period_multiple[0, 0, 1] == 2
    assert long.tip_amplitude_mm[0, 0, 1] == pytest.approx(ref.tip_amplitude_mm, rel=1e-2)
