"""`max_settling_time_s`: the envelope of the linear tip response after the move against an
independent one-mode solution (scipy's integrator through the move, the damped oscillation's
amplitude in closed form), and a design whose settling time is checked the same way."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import fcrm
from fcrm.design import optimise_design, parse_design_spec
from fcrm.design.fast import modal_settling_time
from fcrm.excitation import point_to_point
from fcrm.rom import build_rom


def _settling_one_mode(rom, seg, band):
    """m q'' + c q' + k q = -f a(t) through the move (DOP853 segment by segment, the
    acceleration a_k + j_k (t - t_k) of each), then the free vibration's amplitude
    A = |phi_tip| sqrt(q^2 + ((q' + zeta w q) / w_d)^2) and t_s = ln(A / band) / (zeta w)."""
    m, c, k = rom.mass[0, 0], rom.damping[0, 0], rom.stiffness[0, 0]
    f, phi = rom.forcing[0], rom.tip_shape[0]
    y = np.zeros(2)
    for row, t1 in zip(seg[:-1], seg[1:, 0], strict=True):
        t0, a0, jerk = row[0], row[3], row[4]
        if t1 <= t0:
            continue

        def rhs(t, y, t0=t0, a0=a0, jerk=jerk):
            return [y[1], (-f * (a0 + jerk * (t - t0)) - c * y[1] - k * y[0]) / m]

        y = solve_ivp(rhs, (t0, t1), y, method="DOP853", rtol=1e-12, atol=1e-15).y[:, -1]
    w = math.sqrt(k / m)
    z = c / (2 * m * w)
    wd = w * math.sqrt(1 - z * z)
    amp = abs(phi) * math.hypot(y[0], (y[1] + z * w * y[0]) / wd)
    return max(math.log(amp / band) / (z * w), 0.0)


@pytest.mark.parametrize("payload,band", [(0.05, 1e-3), (0.0, 2e-4)])
def test_envelope_settling_against_an_independent_one_mode_solution(payload, band):
    rom = build_rom(fcrm.load_config(overrides={"model.modes": 1, "payload.mass": payload}))
    seg = point_to_point(0.1, 0.5, 5.0, direction="lateral").move.segments
    want = _settling_one_mode(rom, seg, band)
    assert want > 1.0
    assert modal_settling_time(rom, seg, band) == pytest.approx(want, rel=1e-6)


@pytest.mark.heavy  # the shaped settling time is not smooth in the design: SLSQP grinds (~60 s)
def test_design_meets_the_settling_time_on_an_independent_check():
    spec = parse_design_spec({
        "arm": {"model.modes": 1}, "variables": {"beam.thickness": [0.001, 0.006]},
        "requirements": {"max_settling_time_s": 0.5, "settling_band_mm": 0.02,
                         "payloads": [0.0, 0.1, 2],
                         "move": {"distance_m": 0.1, "max_accel_m_s2": 5.0}}})
    res = optimise_design(spec, first_look=8)
    best = res.best
    assert best["verified"]
    h = best["variables"]["beam.thickness"]
    from fcrm.design.evaluate import _shaper
    from fcrm.design.fast import RomCache
    from fcrm.shaping.verify import apply_shaper

    cache = RomCache(spec.config({"beam.thickness": h}))
    seg = apply_shaper(point_to_point(0.1, 1.01 * math.sqrt(0.1 * 5.0), 5.0,
                                      direction="lateral"), _shaper(spec, cache)).move.segments
    worst = max(_settling_one_mode(cache.rom(p), seg, 2e-5) for p in (0.0, 0.1))
    assert worst <= 0.5 * (1 + 1e-6)
    assert best["requirements"]["max_settling_time_s"]["value"] == pytest.approx(worst,
                                                                                 abs=1e-6)
