"""Root stress (`fcrm stress`) against the cantilever's closed form, computed here."""

import json
import math

import pytest

import fcrm.cli
from fcrm import load_config
from fcrm.statics import arm_stress


def _closed_form(rho, area, length, m_t, a, s):
    # cantilever under a uniform body force rho A a and a tip force m_t a: M = integral of
    # the load times its arm, int_0^L rho A a x dx + m_t a L
    moment = rho * area * a * length**2 / 2 + m_t * a * length
    return moment / s


def test_round_tube_under_move_and_lateral_gravity():
    d, t, L, m_t, a = 0.025, 0.002, 0.6, 0.3, 8.0
    cfg = load_config(overrides={"beam.section": "round_tube", "beam.diameter": d,
                                 "beam.wall": t, "beam.length": L, "beam.material": "steel",
                                 "payload.mass": m_t, "gravity.orientation": "horizontal"})
    area = math.pi * (d**2 - (d - 2 * t) ** 2) / 4
    s = math.pi * (d**4 - (d - 2 * t) ** 4) / (32 * d)
    want = _closed_form(7850.0, area, L, m_t, a + 9.80665, s)
    res = arm_stress(cfg, a, required_safety_factor=2.0)
    assert res.max_stress_pa == pytest.approx(want, rel=1e-12)
    assert res.allowable_pa == 235e6
    assert res.safety_factor == pytest.approx(235e6 / want, rel=1e-12)
    assert res.meets is (235e6 / want >= 2.0)


def test_standing_arm_adds_axial_stress_and_cli_json(capsys):
    b, h, L, m_t = 0.03, 0.004, 0.5, 0.2
    cfg_over = {"beam.width": b, "beam.thickness": h, "beam.length": L,
                "beam.material": "aluminium_6061", "payload.mass": m_t,
                "gravity.orientation": "standing"}
    a = 4.0
    sb = _closed_form(2700.0, b * h, L, m_t, a, b * h**2 / 6)
    sa = 9.80665 * (2700.0 * b * h * L + m_t) / (b * h)
    with pytest.raises(SystemExit) as exc:
        fcrm.cli.main(["stress", "--accel", str(a), "--json"]
                      + [x for k, v in cfg_over.items() for x in ("--set", f"{k}={v}")])
    assert exc.value.code == 0
    out = json.loads(capsys.readouterr().out)
    assert out["max_stress_pa"] == pytest.approx(sb + sa, rel=1e-12)
    assert out["allowable_pa"] == 276e6
    assert out["safety_factor"] == pytest.approx(276e6 / (sb + sa), rel=1e-12)


def test_stress_needs_a_shape_and_good_input(capsys):
    for args in (["--set", "beam.area=1e-4", "--set", "beam.second_moment=1e-11"],
                 ["--accel", "nan"], ["--safety-factor", "-1"], ["--dynamic-factor", "0.5"]):
        with pytest.raises(SystemExit) as exc:
            fcrm.cli.main(["stress", *args])
        err = capsys.readouterr().err.strip()
        assert exc.value.code == 2 and len(err.splitlines()) == 1, (args, err)
