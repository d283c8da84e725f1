"""The operating envelope of both bending planes (fcrm.envelope.operating_envelope_planes,
`fcrm envelope --set model.planes=2`) and its whirl verdict."""

from __future__ import annotations

import json

import numpy as np
import pytest

import fcrm
from fcrm.envelope import operating_envelope, operating_envelope_planes
from fcrm.errors import FcrmInputError
from fcrm.whirl import turned_section, whirl_multipliers

GAP = [{"order": 1, "acceleration": 40.0},
       {"order": 2, "reference": "electrical", "speed_ripple": 0.005},
       {"order": 1, "direction": "lateral", "acceleration": 0.2}]
TUBE = {"beam.section": "rect_tube", "beam.wall": 0.0015, "beam.length": 0.8,
        "beam.material": "aluminium_6061", "payload.mass": 0.1, "damping.ratio": 0.003,
        "model.modes": 1}
KEYS = ("max_multiplier", "margin", "tip_amplitude_mm", "tip_linear_mm", "tip_bound_mm")


def _same(a, b) -> None:
    for k in KEYS:
        x, y = np.asarray(getattr(a, k)), np.asarray(getattr(b, k))
        assert np.array_equal(np.isfinite(x), np.isfinite(y)), k
        ok = np.isfinite(x)
        np.testing.assert_allclose(x[ok], y[ok], rtol=1e-10, atol=0, err_msg=k)
    assert len(a.forbidden_bands) == len(b.forbidden_bands) >= 1
    for p, q in zip(a.forbidden_bands, b.forbidden_bands, strict=True):
        assert p["label"] == q["label"]
        np.testing.assert_allclose([p["speed_min_m_s"], p["speed_max_m_s"]],
                                   [q["speed_min_m_s"], q["speed_max_m_s"]], rtol=1e-10)


def test_strip_in_plane_is_the_planar_envelope_and_whirl_not_assessed():
    cfg = fcrm.load_config(overrides={"drive.harmonics": GAP, "model.modes": 2})
    v, m = np.linspace(0.136, 0.148, 7), [0.0]
    planar = operating_envelope(cfg, v, m, modes=2)
    env = operating_envelope_planes(cfg.with_overrides({"model.planes": 2}), v, m, modes=2)
    _same(env.in_plane, planar)
    # the strip's out-of-plane first frequency is 34 times the in-plane one: far from 2 f_v
    f = env.to_dict()["natural_frequencies_by_plane_hz"]
    assert 33 < f[1][0][0] / f[0][0][0] < 35
    assert np.all(env.margin <= env.in_plane.margin)
    w = env.to_dict()["whirl"]
    assert w["whirls"] is None and not w["assessed"]
    assert w["reason"].startswith("beam.section: the first twist frequency")


def test_tube_out_of_plane_is_the_turned_tube_planar_envelope():
    drive = [{"order": 1, "acceleration": 400.0},
             {"order": 1, "direction": "lateral", "acceleration": 0.2}]
    cfg = fcrm.load_config(overrides=dict(TUBE, **{"beam.width": 0.03, "beam.height": 0.02,
                                                   "drive.harmonics": drive}))
    turned = turned_section(cfg)
    f_v = fcrm.build_rom(turned, 1).natural_frequencies_hz[0]
    f_w = fcrm.build_rom(cfg, 1).natural_frequencies_hz[0]
    assert f_v > 1.2 * f_w  # the 30 mm side is the out-of-plane one: stiffer
    v = 2 * f_v * cfg.drive.screw_lead * np.linspace(0.98, 1.02, 9)  # across 2 f_v
    env = operating_envelope_planes(cfg.with_overrides({"model.planes": 2}), v, [0.1])
    _same(env.out_of_plane, operating_envelope(turned, v, [0.1]))
    d = env.to_dict()
    assert [b["plane"] for b in d["forbidden_bands"]] == ["out_of_plane"]
    np.testing.assert_allclose(d["margin"], np.minimum(*d["margin_by_plane"]), rtol=0)
    np.testing.assert_allclose(d["max_multiplier"], np.maximum(*d["max_multiplier_by_plane"]),
                               rtol=0)


def test_nearly_square_tube_whirls_where_floquet_confirms():
    # a 40 Hz axial harmonic of 280 m/s^2 at v = 0.402 m/s (screw 10 mm): 2 f1 of the
    # 19.5 x 20 mm tube's stiffer (in-plane) bending, 20.21 Hz
    cfg = fcrm.load_config(overrides=dict(TUBE, **{
        "model.planes": 2, "beam.width": 0.0195, "beam.height": 0.02,
        "drive.harmonics": [{"order": 1, "acceleration": 280.0}]}))
    env = operating_envelope_planes(cfg, [0.396, 0.402, 0.41], [0.1])
    assert env.whirl.whirls is True
    hot = [p for p in env.whirl.points if p["whirls"]]
    assert {(p["plane"], p["speed_m_s"]) for p in hot} == {("in_plane", 0.402)}
    p = hot[0]
    assert p["frequency_hz"] == pytest.approx(40.2, rel=1e-12)
    floquet = whirl_multipliers(cfg, p["frequency_hz"], p["a0_m_s2"], modes=1)
    assert floquet["whirls"] and floquet["max_multiplier"] > 1.03
    # multiple scales against Floquet of the integrated orbit: first order, (w/L)^2 ~ 0.04
    assert p["multiplier"] == pytest.approx(floquet["max_multiplier"], abs=0.03)
    assert p["planar_tip_amplitude_mm"] == pytest.approx(floquet["planar_tip_amplitude_mm"],
                                                         rel=0.1)
    assert env.to_dict()["whirl"]["bands"] == [
        {"payload_kg": 0.1, "plane": "in_plane", "speed_min_m_s": 0.402,
         "speed_max_m_s": 0.402}]


def test_square_tube_does_not_whirl():
    # isotropic: the angular momentum about the axis decays as exp(-2 zeta omega t)
    # (Noether), so the whirl exponent of every planar response is -2 zeta omega1
    cfg = fcrm.load_config(overrides=dict(TUBE, **{
        "model.planes": 2, "beam.width": 0.02, "beam.height": 0.02,
        "drive.harmonics": [{"order": 1, "acceleration": 150.0}]}))
    w1 = fcrm.build_rom(cfg, 1).natural_frequencies[0]
    v = 2 * w1 / (2 * np.pi) * cfg.drive.screw_lead * np.array([0.99, 1.0, 1.003])
    env = operating_envelope_planes(cfg, v, [0.1])
    assert env.whirl.whirls is False
    assert {p["plane"] for p in env.whirl.points} == {"in_plane", "out_of_plane"}
    ex = [p["whirl_exponent_1_s"] for p in env.whirl.points]
    np.testing.assert_allclose(ex, -2 * 0.003 * w1, rtol=1e-6)
    assert env.whirl.summary().startswith("whirl: no whirl")


def test_offset_payload_refused():
    cfg = fcrm.load_config(overrides=dict(TUBE, **{
        "model.planes": 2, "beam.width": 0.02, "beam.height": 0.02, "payload.offset_y": 0.01}))
    with pytest.raises(FcrmInputError, match="payload.offset_y"):
        operating_envelope_planes(cfg, [0.1], [0.1])


def test_cli_planes_2(capsys):
    from fcrm.cli import main

    args = ["envelope", "--speeds", "0.396", "0.41", "3", "--set", "model.planes=2"]
    for k, val in dict(TUBE, **{"beam.width": 0.0195, "beam.height": 0.02}).items():
        args += ["--set", f"{k}={val}"]
    args += ["--set", "drive.harmonics=[{order=1, acceleration=280.0}]"]
    with pytest.raises(SystemExit) as ex:
        main([*args, "--json"])
    assert ex.value.code in (0, None)
    d = json.loads(capsys.readouterr().out)
    assert d["plane"] == ["in_plane", "out_of_plane"] and d["whirl"]["whirls"] is True
    with pytest.raises(SystemExit):
        main(args)
    out = capsys.readouterr().out
    assert "out-of-plane bending" in out and "WHIRLS" in out
