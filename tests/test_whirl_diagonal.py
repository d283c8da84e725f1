"""Diagonal moves in the y-z plane: one shaper for both planes against one per axis.

Checked independently of fcrm's move and shaper code: the shaped path from the closed-form
triangular move (positions piecewise quadratic), the residual vibration ratio V of the
impulse sequences, and the unshaped residual by solve_ivp on each plane's first mode.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from fcrm import build_rom, load_config
from fcrm.errors import FcrmInputError
from fcrm.shaping.verify import RESIDUAL_PERIODS
from fcrm.whirl import build_spatial_rom
from fcrm.whirl.diagonal import diagonal_shapers
from fcrm.whirl.planes import plane_rom, turned_section

TUBE = {"beam.section": "rect_tube", "beam.width": 0.03, "beam.height": 0.02,
        "beam.wall": 0.0015, "beam.material": "aluminium_6061", "beam.length": 0.5,
        "payload.mass": 0.1, "model.modes": 1}
D, A = 0.2, 5.0  # m, m/s^2: a triangular move


def _triangle(t):
    """Position [m] of the rest-to-rest triangular move (accel +A then -A, T = 2 sqrt(D/A))."""
    th = math.sqrt(D / A)
    t = np.clip(t, 0.0, 2 * th)
    return np.where(t < th, 0.5 * A * t**2, D - 0.5 * A * (2 * th - t) ** 2)


def _shaped(t, shaper):
    return sum(a * _triangle(t - ti) for ti, a in zip(shaper.t_s, shaper.a, strict=True))


def _v(shaper, f, z):
    w = 2 * np.pi * f
    wd = w * math.sqrt(1 - z * z)
    s = np.sum(shaper.a * np.exp(z * w * shaper.t_s) * np.exp(1j * wd * shaper.t_s))
    return abs(s) * math.exp(-z * w * shaper.t_s[-1])


def test_per_axis_path_deviation_and_the_common_shaper():
    cfg = load_config(overrides=TUBE)
    d = diagonal_shapers(cfg, D, A, 45.0)
    fi, fo = d.frequencies_hz["in_plane"][0], d.frequencies_hz["out_of_plane"][0]
    assert fo > 1.3 * fi  # 30 mm wide, 20 mm high: the out-of-plane bending is stiffer
    t = np.linspace(0.0, d.cycle_time_s["per_axis"], 20001)
    dev = 0.5e3 * np.max(np.abs(_shaped(t, d.shapers["out_of_plane"])
                                - _shaped(t, d.shapers["in_plane"])))
    assert abs(d.path_deviation_mm["per_axis"] / dev - 1) < 1e-3, (d.path_deviation_mm, dev)
    z = 0.01
    for f in (fi, fo):
        assert _v(d.shapers["common"], f, z) < 0.05
    assert _v(d.shapers["in_plane"], fi, z) < 0.05 and _v(d.shapers["out_of_plane"], fo, z) < 0.05
    assert d.cycle_time_s["common"] > d.cycle_time_s["per_axis"] > d.cycle_time_s["unshaped"]
    assert abs(d.cycle_time_s["unshaped"] - 2 * math.sqrt(D / A)) < 1e-9


def _sdof_residual_mm(rom, share):
    """solve_ivp of the first mode under the triangular move; half peak-to-peak [mm] of the
    tip over RESIDUAL_PERIODS periods after the move."""
    w, z = rom.natural_frequencies[0], rom.damping_ratios[0]
    f, phi = rom.forcing[0] / rom.mass[0, 0], rom.tip_shape[0]
    th = math.sqrt(D / A)

    def rhs(t, y):
        acc = A if t < th else (-A if t < 2 * th else 0.0)
        return [y[1], -2 * z * w * y[1] - w * w * y[0] - f * acc * share]

    end = 2 * th + RESIDUAL_PERIODS * 2 * np.pi / w
    s = solve_ivp(rhs, (0, end), [0.0, 0.0], method="DOP853", rtol=1e-11, atol=1e-14,
                  t_eval=np.linspace(2 * th, end, 4001), max_step=2 * np.pi / w / 50,
                  first_step=1e-6)
    return 0.5e3 * np.ptp(s.y[0] * phi)


def test_unshaped_residual_per_plane_against_an_independent_integration():
    cfg = load_config(overrides=TUBE)
    d = diagonal_shapers(cfg, D, A, 30.0)
    c, s = math.cos(math.radians(30.0)), math.sin(math.radians(30.0))
    rom_in = build_rom(cfg, 1)
    rom_out = build_rom(turned_section(cfg), 1)  # the out-of-plane bending, independently
    assert abs(rom_out.natural_frequencies_hz[0] / d.frequencies_hz["out_of_plane"][0] - 1) \
        < 1e-9
    got = d.residual_tip_mm["unshaped"]
    for value, rom, share in ((got[0], rom_in, c), (got[1], rom_out, s)):
        # fcrm samples 40 points per period: a peak up to 1 - cos(pi / 40) = 0.3 % low
        assert abs(value / _sdof_residual_mm(rom, share) - 1) < 5e-3


def test_square_arm_needs_one_shaper_and_bad_input():
    sq = load_config(overrides=TUBE | {"beam.width": 0.02})
    d = diagonal_shapers(sq, D, A, 45.0)
    assert d.path_deviation_mm["per_axis"] < 1e-9
    assert np.allclose(d.residual_tip_mm["per_axis"], d.residual_tip_mm["common"], rtol=1e-6)
    rom3_out = plane_rom(build_spatial_rom(sq, 1), "out_of_plane")
    assert abs(rom3_out.natural_frequencies[0] / build_rom(sq, 1).natural_frequencies[0]
               - 1) < 1e-12
    with pytest.raises(FcrmInputError, match="^angle_deg"):
        diagonal_shapers(sq, D, A, 120.0)
    with pytest.raises(FcrmInputError, match="^distance_m"):
        diagonal_shapers(sq, -1.0, A, 45.0)


def _shaper_json(capsys, overrides, *extra):
    import json

    from fcrm.cli import main

    sets = [x for k, v in overrides.items() for x in ("--set", f"{k}={v}")]
    with pytest.raises(SystemExit) as ok:
        main(["shaper", *sets, "--json", *extra])
    assert ok.value.code in (0, None)
    return json.loads(capsys.readouterr().out)


def test_shaper_command_in_both_planes(capsys):
    """Each plane's design is the planar design of the arm (turned by 90 degrees for the
    out-of-plane one, an independent config); the shaper for both suppresses both planes'
    first modes (V by the impulse sequence, computed here)."""
    arm = {k: v for k, v in TUBE.items() if k != "model.modes"}
    two = _shaper_json(capsys, arm | {"model.planes": 2})
    flat = _shaper_json(capsys, arm)
    turned = _shaper_json(capsys, arm | {"beam.width": 0.02, "beam.height": 0.03})
    assert two["by_plane"]["in_plane"]["recommended"] == flat["recommended"]
    assert two["by_plane"]["out_of_plane"]["recommended"] == turned["recommended"]
    assert two["klipper_config_by_plane"][1].splitlines()[1].startswith("shaper_type_y")
    rec = two["both_planes"]["recommended"]
    from fcrm.shaping import Shaper

    s = Shaper(rec["type"], np.asarray(rec["pulses"]["t_s"]), np.asarray(rec["pulses"]["a"]),
               tuple(rec["frequencies_hz"]), tuple(rec["damping"]))
    for f in (two["natural_frequencies_by_plane_hz"][0][0],
              two["natural_frequencies_by_plane_hz"][1][0]):
        assert _v(s, f, 0.01) < 0.05
    from fcrm.cli import main

    with pytest.raises(SystemExit) as bad:
        main(["shaper", "--set", "model.planes=2", "--set", "beam.section=rect_tube",
              "--set", "beam.width=0.03", "--set", "beam.height=0.02", "--set",
              "beam.wall=0.0015", "--speeds", "0.1", "1", "5"])
    assert bad.value.code == 2 and "--speeds" in capsys.readouterr().err
