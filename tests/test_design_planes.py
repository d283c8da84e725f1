"""`fcrm design` with the arm in both planes: the requirements hold in the weaker plane and
for a move at an angle; checked against the planar model of the arm and of the same arm
turned by 90 degrees (configs written here)."""

import pytest
from scipy.optimize import brentq

from fcrm.design import optimise_design, parse_design_spec
from fcrm.design.evaluate import first_frequency_hz, requirement_values
from fcrm.design.spec import DesignError

ARM = {"beam.section": "rect_tube", "beam.width": 0.02, "beam.height": 0.02,
       "beam.wall": 0.0015, "beam.material": "aluminium_6061", "beam.length": 0.5,
       "payload.mass": 0.1}
F_MIN = 35.0  # Hz


def _spec(planes, extra_req=None, move=None, **arm):
    req = {"min_frequency_hz": F_MIN, "payloads": [0.0, 0.1, 3]} | (extra_req or {})
    if move is not None:
        req["move"] = move
    return parse_design_spec({"arm": ARM | ({"model.planes": 2} if planes == 2 else {}) | arm,
                              "variables": {"beam.width": [0.01, 0.03]},
                              "requirements": req})


def test_first_frequency_is_the_weaker_planes():
    two, flat = _spec(2), _spec(1)
    for width in (0.012, 0.02, 0.028):
        got = requirement_values(two, two.config({"beam.width": width}))["values"]
        f_in = requirement_values(flat, flat.config({"beam.width": width}))["values"]
        turned = parse_design_spec({"arm": ARM | {"beam.height": width, "beam.width": 0.02},
                                    "variables": {"beam.wall": [0.001, 0.002]},
                                    "requirements": {"min_frequency_hz": 1.0,
                                                     "payloads": [0.0, 0.1, 3]}})
        f_out = first_frequency_hz(turned.config({"beam.wall": 0.0015}).with_overrides(
            {"payload.mass": 0.1}))
        assert got["min_frequency_hz"] == pytest.approx(min(f_in["min_frequency_hz"], f_out),
                                                        rel=1e-12)


def test_lightest_width_is_set_by_the_out_of_plane_bending():
    """A narrow tube bends most easily across its width: the lightest width meeting f1 is
    where the out-of-plane frequency (the turned tube's planar one) reaches F_MIN."""
    spec = _spec(2)

    def f_out(width):
        cfg = spec.config({"beam.width": width}).with_overrides(
            {"beam.width": 0.02, "beam.height": width, "model.planes": 1,
             "payload.mass": 0.1})
        return first_frequency_hz(cfg) - F_MIN

    want = brentq(f_out, 0.01, 0.03, xtol=1e-12)
    best = optimise_design(spec, verify=False).best
    assert best["variables"]["beam.width"] == pytest.approx(want, rel=1e-6)
    planar = optimise_design(_spec(1), verify=False).best["variables"]["beam.width"]
    assert planar < 0.9 * want  # the planar model would build a narrower, too soft arm


@pytest.mark.parametrize("deg", [0.0, 90.0])
def test_move_along_one_plane_is_that_planes_planar_residual(deg):
    move = {"distance_m": 0.2, "max_accel_m_s2": 5.0, "direction_deg": deg}
    req = {"max_residual_mm": 1.0}
    two = _spec(2, req, move)
    got = requirement_values(two, two.config({"beam.width": 0.015}))["values"]
    plain = {k: v for k, v in move.items() if k != "direction_deg"}
    if deg == 0.0:
        flat = _spec(1, req, plain)
        ref = requirement_values(flat, flat.config({"beam.width": 0.015}))["values"]
    else:  # the turned tube: 20 mm across, 15 mm in the plane
        flat = _spec(1, req, plain, **{"beam.height": 0.015})
        ref = requirement_values(flat, flat.config({"beam.width": 0.02}))["values"]
    assert got["max_residual_mm"] == pytest.approx(ref["max_residual_mm"], rel=1e-9)


def test_bad_specs():
    with pytest.raises(DesignError, match="^requirements.move.direction_deg: a move out"):
        _spec(1, {"max_residual_mm": 1.0},
              {"distance_m": 0.2, "max_accel_m_s2": 5.0, "direction_deg": 30.0})
    with pytest.raises(DesignError, match="^requirements.move.direction_deg: must be in"):
        _spec(2, {"max_residual_mm": 1.0},
              {"distance_m": 0.2, "max_accel_m_s2": 5.0, "direction_deg": 120.0})
    with pytest.raises(DesignError, match="^arm.gravity"):
        _spec(2, **{"gravity.orientation": "horizontal"})


def test_design_command_in_both_planes(tmp_path, capsys):
    import json

    from fcrm.cli import main

    spec = tmp_path / "spec.toml"
    arm = "\n".join(f'"{k}" = {v!r}'.replace("'", '"') for k, v in ARM.items())
    spec.write_text(f'[arm]\n{arm}\n"model.planes" = 2\n[variables]\n"beam.width" = [0.01, 0.03]'
                    f'\n[requirements]\nmin_frequency_hz = {F_MIN}\npayloads = [0.0, 0.1, 3]\n')
    with pytest.raises(SystemExit) as ok:
        main(["design", str(spec), "--json"])
    assert ok.value.code in (0, None)
    best = json.loads(capsys.readouterr().out)["best"]
    assert best["verified"] and best["requirements"]["min_frequency_hz"]["active"]
    spec.write_text(spec.read_text().replace('"model.planes" = 2', '"model.twist" = true\n'
                                             '"model.planes" = 2'))
    with pytest.raises(SystemExit) as bad:
        main(["design", str(spec)])
    assert bad.value.code == 2 and "model.twist" in capsys.readouterr().err
