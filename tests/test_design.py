"""`fcrm design`: closed-form optima (each solved here independently with brentq) and bad
specs (exit 2, one line)."""

import json
import math

import pytest
from scipy.optimize import brentq

import fcrm.cli
from fcrm.design import DesignError, optimise_design, parse_design_spec

G = 9.80665


def _lambda1(m_bar):
    # the cantilever's frequency equation with a tip mass, first root
    f = lambda x: (1 + math.cos(x) * math.cosh(x)  # noqa: E731
                   + m_bar * x * (math.cos(x) * math.sinh(x) - math.sin(x) * math.cosh(x)))
    return brentq(f, 0.3, 1.8752, xtol=1e-15)


def test_lightest_rectangle_for_a_first_frequency():
    b, L, rho, E, m_t, f_min = 0.0675, 0.4, 2030.0, 25e9, 0.1, 8.0

    def f1(h):
        lam = _lambda1(m_t / (rho * b * h * L))
        return lam**2 / (2 * math.pi * L**2) * math.sqrt(E * h**2 / (12 * rho))

    want = brentq(lambda h: f1(h) - f_min, 1e-3, 1e-2, xtol=1e-16, rtol=1e-15)
    spec = parse_design_spec({"variables": {"beam.thickness": [0.001, 0.01]},
                              "requirements": {"min_frequency_hz": f_min,
                                               "payloads": [0.0, m_t, 5]}})
    res = optimise_design(spec)
    got = res.best["variables"]["beam.thickness"]
    assert got == pytest.approx(want, rel=1e-6)
    assert res.best["requirements"]["min_frequency_hz"]["active"] and res.best["verified"]


def test_lightest_round_tube_for_a_sag_limit():
    d, L, m_t, limit = 0.02, 0.5, 0.5, 0.5  # steel, horizontal arm: lateral gravity

    def sag_mm(t):
        a = math.pi * (d**2 - (d - 2 * t) ** 2) / 4
        i = math.pi * (d**4 - (d - 2 * t) ** 4) / 64
        return 1e3 * (7850 * a * G * L**4 / 8 + m_t * G * L**3 / 3) / (210e9 * i)

    want = brentq(lambda t: sag_mm(t) - limit, 2e-4, 0.004, xtol=1e-16, rtol=1e-15)
    spec = parse_design_spec({
        "arm": {"beam.section": "round_tube", "beam.diameter": d, "beam.wall": 0.001,
                "beam.length": L, "beam.material": "steel", "gravity.orientation": "horizontal"},
        "variables": {"beam.wall": [2e-4, 0.004]},
        "requirements": {"max_sag_mm": limit, "payloads": [m_t, m_t, 1]}})
    res = optimise_design(spec)
    t_tube_m = res.best["variables"]["beam.wall"]  # the tube's wall thickness [m]
    assert t_tube_m == pytest.approx(want, rel=1e-6)
    assert res.best["verified"]  # the FE sag (with the axial load: none here) agrees


def test_stress_limited_rectangle(capsys, tmp_path):
    b, L, rho, m_t, a, n, allow = 0.03, 0.5, 2700.0, 1.0, 20.0, 2.0, 276e6

    def factor(h):
        moment = a * (rho * b * h * L**2 / 2 + m_t * L)
        return allow / (moment / (b * h**2 / 6))

    want = brentq(lambda h: factor(h) - n, 1e-4, 0.02, xtol=1e-16, rtol=1e-15)
    p = tmp_path / "spec.toml"
    p.write_text(f'[arm]\n"beam.width" = {b}\n"beam.length" = {L}\n'
                 f'"beam.material" = "aluminium_6061"\n'
                 f'[variables]\n"beam.thickness" = [0.0001, 0.02]\n'
                 f'[requirements]\nmin_stress_safety_factor = {n}\npayloads = [0.0, {m_t}, 3]\n'
                 f'move = {{ distance_m = 0.2, max_accel_m_s2 = {a} }}\n')
    out_cfg = tmp_path / "best.toml"
    with pytest.raises(SystemExit) as exc:
        fcrm.cli.main(["design", str(p), "--json", "--write-config", str(out_cfg)])
    assert exc.value.code == 0
    out = json.loads(capsys.readouterr().out)
    best = out["best"]
    assert best["variables"]["beam.thickness"] == pytest.approx(want, rel=1e-6)
    assert set(best["objectives"]) == {"mass_kg", "cycle_time_s"}
    assert set(best["requirements"]["min_stress_safety_factor"]) == {"value", "limit", "margin",
                                                                      "active"}
    assert out["designs"][0]["verified"] is True and out["evaluations"] > 0 and out["method"]
    from fcrm import load_config

    assert load_config(out_cfg).beam.thickness == pytest.approx(want, rel=1e-6)


BAD = [
    ({"variables": {"beam.thickness": [0.01, 0.01]}}, "empty bounds"),
    ({"variables": {"beam.material": ["steel", "unobtainium"]}}, "beam.material"),
    ({"variables": {"beam.section": ["rect", "hexagon"]}}, "hexagon"),
    ({"variables": {"beam.thickness": [0.001, 0.01]}, "requirements": {"max_colour": 3.0}},
     "max_colour"),
    ({"variables": {"beam.thickness": [0.001, 0.01]},
      "requirements": {"max_settling_time_s": 0.1}}, "requirements.move: give distance_m"),
    ({"variables": {"beam.thickness": [0.001, 0.01]},
      "requirements": {"max_settling_time_s": 0.1, "settling_band_mm": -1.0}},
     "requirements.settling_band_mm: must be a number > 0"),
    ({"variables": {"beam.thickness": [0.001, 0.01]},
      "requirements": {"min_frequency_hz": 1000.0}},
     "min_frequency_hz cannot be met"),
]


def _toml(d):
    lines = []
    for table, body in d.items():
        lines.append(f"[{table}]")
        for k, v in body.items():
            lines.append(f'"{k}" = {json.dumps(v)}')
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("spec,msg", BAD)
def test_bad_specs_exit_2_one_line(spec, msg, tmp_path, capsys):
    p = tmp_path / "spec.toml"
    p.write_text(_toml(spec))
    with pytest.raises(SystemExit) as exc:
        fcrm.cli.main(["design", str(p)])
    err = capsys.readouterr().err.strip()
    assert exc.value.code == 2 and len(err.splitlines()) == 1 and msg in err, err
    if "cannot be met" in msg:
        assert "against 1000 Hz" in err and "margin" in err


def test_infeasible_says_how_far():
    spec = parse_design_spec({"variables": {"beam.thickness": [0.001, 0.01]},
                              "requirements": {"min_frequency_hz": 100.0}})
    # the stiffest design (10 mm) of the paper's arm: f1 = 7.086 Hz x 5 = 35.4 Hz
    with pytest.raises(DesignError, match=r"reaches 35\.4\d* Hz against 100 Hz"):
        optimise_design(spec)
