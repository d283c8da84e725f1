"""Root stress of a move at an angle in the y-z plane: both planes bend (closed forms)."""

import math

import pytest

from fcrm import load_config
from fcrm.statics.stress import arm_stress

A = 5.0  # m/s^2


def _moment(cfg, a):
    b = cfg.beam
    return a * (b.mass_per_length * b.length**2 / 2 + cfg.payload.mass * b.length)


@pytest.mark.parametrize("deg", [0.0, 30.0, 90.0])
def test_solid_rectangle_corner_stress(deg):
    b_, h_ = 0.03, 0.004  # width (across, y) and thickness (in the plane, z)
    cfg = load_config(overrides={"beam.section": "rect", "beam.width": b_,
                                 "beam.thickness": h_, "beam.material": "steel",
                                 "payload.mass": 0.2})
    th = math.radians(deg)
    s_in, s_out = b_ * h_**2 / 6, h_ * b_**2 / 6
    m = _moment(cfg, A)
    expected = m * abs(math.cos(th)) / s_in + m * abs(math.sin(th)) / s_out
    got = arm_stress(cfg, A, direction_deg=deg)
    assert got.bending_stress_pa == pytest.approx(expected, rel=1e-12)


def test_round_bar_resultant_and_square_tube_diagonal():
    rb = load_config(overrides={"beam.section": "round_bar", "beam.diameter": 0.012,
                                "payload.mass": 0.1})
    s = math.pi * 0.012**3 / 32
    assert arm_stress(rb, A, direction_deg=37.0).bending_stress_pa == pytest.approx(
        _moment(rb, A) / s, rel=1e-12)  # the resultant moment, whatever the direction
    sq = load_config(overrides={"beam.section": "rect_tube", "beam.width": 0.02,
                                "beam.height": 0.02, "beam.wall": 0.0015,
                                "payload.mass": 0.1})
    flat, diag = arm_stress(sq, A), arm_stress(sq, A, direction_deg=45.0)
    assert diag.bending_stress_pa / flat.bending_stress_pa == pytest.approx(math.sqrt(2),
                                                                            rel=1e-12)
    d = diag.to_dict()
    assert d["out_of_plane_moment_nm"] == pytest.approx(_moment(sq, A) / math.sqrt(2),
                                                        rel=1e-12)


def test_stress_command_in_both_planes(capsys):
    from fcrm.cli import main

    with pytest.raises(SystemExit) as ok:
        main(["stress", "--set", "model.planes=2", "--set", "beam.section=round_bar",
              "--set", "beam.diameter=0.012", "--accel", "5", "--direction-deg", "60",
              "--json"])
    assert ok.value.code in (0, None)
    assert '"direction_deg": 60.0' in capsys.readouterr().out
