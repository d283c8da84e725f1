"""The settling-time requirement: from the end of the (shaped) move until the tip deflection
stays within a band about the static equilibrium.

The band is ``settling_band_mm`` when the spec gives it, else 5 % of the unshaped move's
linear residual at that payload (the shaping tolerance: a shaper that leaves at most 5 % of
the vibration settles at once). The optimiser's loop uses the envelope of the linear modal
response of the arm linearised about its equilibrium (`fcrm.design.fast.modal_settling_time`:
continuous in the design, an upper bound of the tip's last exit from the band); the
verification simulates the cubic model from rest at the equilibrium under gravity and takes
the last exit of its tip from the band.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from fcrm.design.fast import RomCache, last_exit, modal_move_residual, modal_settling_time
from fcrm.design.spec import SETTLING_FRACTION, DesignSpec


def band_m(spec: DesignSpec, rom: Any, move: Any) -> float:
    """Half width of the settling band [m] at one payload (rom: that payload's arm)."""
    if spec.settling_band_mm is not None:
        return 1e-3 * spec.settling_band_mm
    return 1e-3 * SETTLING_FRACTION * modal_move_residual(rom, move.move.segments)


def settling_time_s(spec: DesignSpec, cache: RomCache, shaper: Any, full: bool) -> float:
    """Largest settling time [s] over the payload grid (full: the cubic model simulated).

    Examples
    --------
    >>> from fcrm.design import parse_design_spec
    >>> from fcrm.design.evaluate import requirement_values
    >>> spec = parse_design_spec({"variables": {"beam.thickness": [0.001, 0.01]},
    ...     "requirements": {"max_settling_time_s": 1.0, "settling_band_mm": 0.01,
    ...                      "move": {"distance_m": 0.1, "max_accel_m_s2": 5.0}}})
    >>> out = requirement_values(spec, spec.config({"beam.thickness": 0.004}))
    >>> print(f"{out['values']['max_settling_time_s']:.3f} s with {out['shaper']}")
    0.000 s with zv
    """
    from fcrm.design.evaluate import move_of
    from fcrm.shaping.verify import apply_shaper

    move = move_of(spec)
    shaped = apply_shaper(move, shaper)
    worst = 0.0
    for p in spec.payloads_kg:
        rom = cache.ripple_rom(p)
        band = band_m(spec, rom, move)
        lin = modal_settling_time(rom, shaped.move.segments, band)
        if full:
            lin = _simulated(spec, cache, p, shaped, band, lin)
        worst = max(worst, lin)
    return worst


def _simulated(spec: DesignSpec, cache: RomCache, p: float, shaped: Any, band: float,
               linear_s: float) -> float:
    """Settling time [s] of the cubic model (inf when it has not settled by the end of a run
    1.5 x the longer of the linear settling time and the limit, plus 5 mode-1 periods)."""
    from fcrm.gravity import simulate_about_equilibrium
    from fcrm.simulate import simulate

    rom, cfg = cache.rom(p), cache.config(p)
    t_end = float(shaped.move.segments[-1, 0])
    f = np.asarray(rom.natural_frequencies_hz, float)
    tail = 5.0 / f[0]
    dur = t_end + 1.5 * max(linear_s, spec.requirements["max_settling_time_s"]) + tail
    dt = 1.0 / (40.0 * f[-1])
    if cfg.gravity.active:
        res, _ = simulate_about_equilibrium(rom, cfg, dur, motion=shaped, method="dopri5",
                                            rtol=1e-9, dt_s=dt)
    else:
        res = simulate(rom, dur, motion=shaped, initial_tip_m=0.0, method="dopri5", rtol=1e-9,
                       dt_s=dt)
    if not res.bounded:
        return math.inf
    t, tip = np.asarray(res.t), np.asarray(res.tip_deflection_m)
    sel = t >= t_end
    out = last_exit(t[sel], tip[sel], band) - t_end
    return math.inf if out > dur - t_end - tail else max(out, 0.0)
