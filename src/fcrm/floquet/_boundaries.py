"""Tongue boundaries drawn over a stability chart: the multiple-scales transition curves of
the principal resonances (first-order closed form where those are not available)."""

from __future__ import annotations

import numpy as np

from fcrm.rom_types import ReducedOrderModel


def _first_order_boundary(rom: ReducedOrderModel, mode: int, a0: np.ndarray):
    """Fallback: Omega = 2 w_p +- sqrt((a0 G_pp/(2 w_p M_pp))^2 - (2 zeta_p w_p)^2) [Hz]."""
    p = mode - 1
    w = float(rom.natural_frequencies[p])
    z = float(rom.damping_ratios[p])
    g = float(rom.parametric[p, p]) / float(rom.mass[p, p])
    with np.errstate(invalid="ignore"):
        s = np.sqrt((a0 * abs(g) / (2 * w)) ** 2 - (2 * z * w) ** 2)
    return a0, (2 * w - s) / (2 * np.pi), (2 * w + s) / (2 * np.pi)


def _transition(rom: ReducedOrderModel, mode: int, a0: np.ndarray):
    try:
        from fcrm.perturbation import transition_curve

        tc = transition_curve(rom, mode, a0)
        return (np.asarray(tc.a0_m_s2), np.asarray(tc.frequency_lower_hz),
                np.asarray(tc.frequency_upper_hz), "multiple scales")
    except Exception:  # not available or no coupling for this mode: use the closed form
        a, lo, hi = _first_order_boundary(rom, mode, a0)
        return a, lo, hi, "first order"


def tongue_boundaries(chart, rom: ReducedOrderModel) -> list[tuple]:
    """(a0 [m/s^2], lower [Hz], upper [Hz], kind) of each principal tongue 2 f_p inside the
    chart's frequency range (up to 1.2 x its top)."""
    f, a = chart.frequency_hz, chart.a0_m_s2
    aa = np.linspace(0.0, float(a[-1]), 200)
    return [_transition(rom, p, aa) for p in range(1, rom.modes + 1)
            if 2 * rom.natural_frequencies_hz[p - 1] <= 1.2 * f[-1]]
