"""fcrm.simulate.frequency_sweep in parallel: speculative lanes give exactly the sequential
sweep, which is checked against a plain loop over steady_state (the public one-point API)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))
from test_simulate_models import mathieu_duffing  # noqa: E402

from fcrm.errors import FcrmInputError  # noqa: E402
from fcrm.simulate import frequency_sweep, steady_state  # noqa: E402
from fcrm.simulate.sweep import last_sweep_stats  # noqa: E402

W, ZETA, TIP = 2 * np.pi * 5.0, 0.005, 1.5
A0 = 8 * ZETA * W * W  # twice the threshold of the 2w tongue
KW = dict(samples_per_period=40, max_periods=1500, method="rk4")


def _frequencies(n):
    D = np.sqrt((A0 / (2 * W)) ** 2 - 4 * (ZETA * W) ** 2)
    return (2 * W + np.linspace(-2.5, 2.5, n) * D) / (2 * np.pi)


def _sequential(rom, fr, initial_tip=1e-3, floor_tip=1e-6):
    """The documented continuation rule, one steady_state call per frequency."""
    y0 = np.array([initial_tip / TIP, 0.0])
    y, amp = y0.copy(), []
    for f in fr:
        om = 2 * np.pi * f
        if np.hypot(y[0], y[1] / om) < floor_tip / TIP:
            y = y0 * (floor_tip / TIP) / np.hypot(y0[0], y0[1] / om)
        st = steady_state(rom, f, A0, q0=y[:1], qd0=y[1:], tol=1e-5, atol_tip_m=1e-8,
                          max_multiple=4, **KW)
        amp.append(st.tip_amplitude_mm if st.bounded else np.nan)
        y = st.final_state if st.bounded else y0.copy()
    return np.array(amp)


@pytest.mark.parametrize("K3", [2720.0 * 8 * W / 3, 0.0])  # hardening / linear (diverges)
def test_parallel_sweep_identical_to_sequential(K3):
    rom = mathieu_duffing(W, ZETA, 1.0, K3, 0.0, tip=TIP)
    fr = _frequencies(12)
    one = frequency_sweep(rom, fr, A0, direction="up", threads=1, **KW)
    assert last_sweep_stats["lanes"] == 0 and last_sweep_stats["computed"] == fr.size
    two = frequency_sweep(rom, fr, A0, direction="up", threads=2, **KW)
    # one chain, two threads: the idle thread must have speculated
    assert last_sweep_stats["threads"] == 2 and last_sweep_stats["lanes"] >= 1
    assert last_sweep_stats["computed"] - last_sweep_stats["discarded"] >= fr.size
    np.testing.assert_array_equal(one.tip_amplitude_mm, two.tip_amplitude_mm)
    np.testing.assert_array_equal(one.converged, two.converged)
    ref = _sequential(rom, fr)
    np.testing.assert_allclose(one.branch("up"), ref, rtol=1e-9, atol=1e-12)
    if K3 == 0.0:
        assert np.any(~one.bounded) and np.any(one.bounded)  # diverges inside the tongue only
    else:
        assert np.all(one.bounded) and np.max(one.branch("up")) > 1.0


def test_parallel_dopri5_sweep_identical():
    # dopri5 carries its step size along a chain; a re-seeded point restarts it, so lanes
    # join there too and the result is again independent of the thread count
    rom = mathieu_duffing(W, ZETA, 1.0, 2720.0 * 8 * W / 3, 0.0, tip=TIP)
    fr = _frequencies(8)
    kw = dict(KW, method="dopri5", rtol=1e-8)
    one = frequency_sweep(rom, fr, A0, direction="down", threads=1, **kw)
    two = frequency_sweep(rom, fr, A0, direction="down", threads=2, **kw)
    assert last_sweep_stats["lanes"] >= 1
    np.testing.assert_array_equal(one.tip_amplitude_mm, two.tip_amplitude_mm)
    rk = frequency_sweep(rom, fr, A0, direction="down", threads=1, **KW)
    np.testing.assert_allclose(one.tip_amplitude_mm, rk.tip_amplitude_mm, rtol=1e-3,
                               atol=1e-5)


def test_threads_must_be_positive():
    rom = mathieu_duffing(W, ZETA, 1.0, 0.0, 0.0, tip=TIP)
    with pytest.raises(FcrmInputError, match="threads"):
        frequency_sweep(rom, [9.0, 10.0], 1.0, threads=0)
    with pytest.raises(FcrmInputError, match="initial_tip"):
        frequency_sweep(rom, [9.0, 10.0], 1.0, initial_tip_m=0.0)
