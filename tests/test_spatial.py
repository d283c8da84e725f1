"""fcrm.spatial: coupled bending-bending-twist modes with an offset payload (docs/spatial.md).

Independent references: fcrm.modal's planar analytic modes (zero offset decouples the planes),
St Venant's closed form of the twist, its transcendental equation with a tip inertia, and an
own 3D frame-element model (validation/spatial_fe.py) with a mesh study.
"""

import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq

import fcrm.cli
from fcrm import load_config, modal_analysis
from fcrm.config import ConfigError, section_properties
from fcrm.spatial import SpatialArm, mode_count, spatial_modes

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "validation"))
from load import load  # noqa: E402

_fe = load("spatial_fe")

STRIP = {"model.planes": 2, "beam.width": 0.03, "beam.thickness": 0.004}


def _kinds_pure(res):
    assert np.allclose(res.participation.sum(axis=1), 1.0, atol=1e-12)
    assert np.all((res.participation < 1e-10) | (res.participation > 1 - 1e-10))


def test_strip_without_offset_reproduces_the_planar_modes_in_both_planes():
    cfg = load_config(overrides=STRIP | {"payload.mass": 0.05, "payload.rotary_inertia": 2e-6,
                                         "payload.inertia_zz": 3e-6, "model.modes": 8})
    res = spatial_modes(cfg)
    _kinds_pure(res)
    b = cfg.beam
    p = section_properties("rect", width=0.03, thickness=0.004)
    planar_in = modal_analysis(cfg, 8).frequencies_hz
    # the out-of-plane bending is the planar model with the other second moment and I_zz
    out_cfg = load_config(overrides={"beam.area": p["area"],
                                     "beam.second_moment": 0.004 * 0.03**3 / 12,
                                     "beam.density": b.density,
                                     "beam.youngs_modulus": b.youngs_modulus,
                                     "payload.mass": 0.05, "payload.rotary_inertia": 3e-6})
    planar_out = modal_analysis(out_cfg, 8).frequencies_hz
    kinds = np.array(res.kinds)
    f_in, f_out = res.frequencies_hz[kinds == "bending_in"], res.frequencies_hz[kinds ==
                                                                                "bending_out"]
    assert len(f_in) + len(f_out) == 8 and len(f_out) >= 1
    np.testing.assert_allclose(f_in, planar_in[:len(f_in)], rtol=1e-10)
    np.testing.assert_allclose(f_out, planar_out[:len(f_out)], rtol=1e-10)
    # and the first 8 of the union, in order: nothing missed, nothing duplicated
    union = np.sort(np.concatenate([planar_in, planar_out]))[:8]
    np.testing.assert_allclose(res.frequencies_hz, union, rtol=1e-10)
    # the in-plane shapes are the planar ones (mass-normalised, same sign at the tip)
    x = np.linspace(0.0, b.length, 9)
    w = res.shapes(x)[1][kinds == "bending_in"]
    np.testing.assert_allclose(w, modal_analysis(cfg, len(f_in)).shapes(x), atol=1e-8)
    np.testing.assert_allclose(res.mass_matrix(), np.eye(8), atol=1e-10)


def test_twist_of_a_bare_strip_is_st_venants():
    cfg = load_config(overrides=STRIP | {"model.twist": True, "model.modes": 12})
    res = spatial_modes(cfg)
    _kinds_pure(res)
    b, bw, h = cfg.beam, 0.03, 0.004
    gj = b.shear_modulus * section_properties("rect", width=bw, thickness=h)["torsion_constant"]
    rho_ip = b.density * bw * h * (bw**2 + h**2) / 12.0
    twist = res.frequencies_hz[np.array(res.kinds) == "twist"]
    n = np.arange(1, len(twist) + 1)
    assert len(twist) >= 2
    closed = (2 * n - 1) * math.pi / (2 * b.length) * math.sqrt(gj / rho_ip) / (2 * math.pi)
    np.testing.assert_allclose(twist, closed, rtol=1e-10)


def test_twist_with_a_tip_inertia_solves_kappa_tan_kappa():
    ixx = 4e-6
    cfg = load_config(overrides=STRIP | {"model.twist": True, "payload.mass": 0.02,
                                         "payload.inertia_xx": ixx, "model.modes": 10})
    arm = SpatialArm.from_config(cfg)
    res = spatial_modes(cfg)
    twist = res.omega_rad_s[np.array(res.kinds) == "twist"]
    r = arm.polar_inertia_per_length * arm.length / ixx
    kappa = [brentq(lambda k: k * math.tan(k) - r, (j - 1) * math.pi + 1e-9,
                    (j - 0.5) * math.pi - 1e-9, xtol=1e-15) for j in range(1, len(twist) + 1)]
    closed = np.array(kappa) / arm.length * math.sqrt(arm.gj / arm.polar_inertia_per_length)
    np.testing.assert_allclose(twist, closed, rtol=1e-10)


def test_square_tube_bends_alike_in_both_planes():
    over = {"model.planes": 2, "beam.section": "rect_tube", "beam.width": 0.02,
            "beam.height": 0.02, "beam.wall": 0.0015, "beam.material": "steel",
            "payload.mass": 0.1, "payload.rotary_inertia": 1e-5, "payload.inertia_zz": 1e-5,
            "model.modes": 6}
    res = spatial_modes(load_config(overrides=over))
    planar = modal_analysis(load_config(overrides=over), 3).frequencies_hz
    np.testing.assert_allclose(res.frequencies_hz, np.repeat(planar, 2), rtol=1e-10)
    assert res.multiplicity.tolist() == [2] * 6
    _kinds_pure(res)
    assert sorted(res.kinds) == ["bending_in"] * 3 + ["bending_out"] * 3
    np.testing.assert_allclose(res.mass_matrix(), np.eye(6), atol=1e-10)


def test_offset_payload_against_the_3d_finite_elements():
    cfg = _fe.case()
    count = 8
    res = spatial_modes(cfg, count)
    assert "coupled" in res.kinds  # the offset couples bending and twist
    fe = _fe.converged(cfg, count, elements=8)  # 8, 16, 32 elements, Richardson
    assert np.all(fe["error"] < 1e-4)
    np.testing.assert_allclose(res.omega_rad_s, fe["estimate"], rtol=1e-3)  # measured ~1e-6
    # shapes: nodal v, w, theta of the finest mesh, mass-normalised, to 0.1 % of the peak
    omega, x, shapes = _fe.fe_modes(cfg, 32, count)
    ana = res.shapes(x)  # (3, n, nodes)
    for k in range(count):
        a, f = ana[:, k], shapes[k]
        f = f * np.sign(np.sum(a * f))
        assert np.max(np.abs(a - f)) < 1e-3 * np.max(np.abs(a)), k
    np.testing.assert_allclose(res.participation.sum(axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(res.mass_matrix(), np.eye(count), atol=1e-9)
    # the Wittrick-Williams count agrees with the FE spectrum between its frequencies
    mids = 0.5 * (fe["estimate"][:-1] + fe["estimate"][1:])
    assert [mode_count(res.arm, w) for w in mids] == list(range(1, count))


def test_torsionally_rigid_offset_couples_the_planes_through_the_slopes():
    over = {"model.planes": 2, "beam.section": "rect_tube", "beam.width": 0.02,
            "beam.height": 0.02, "beam.wall": 0.0015, "payload.mass": 0.2,
            "payload.offset_y": 0.05, "payload.offset_z": 0.05, "model.modes": 4}
    cfg = load_config(overrides=over)
    res = spatial_modes(cfg)
    omega, _, _ = _fe.fe_modes(cfg, 24, 4, twist=False)
    np.testing.assert_allclose(res.omega_rad_s, omega, rtol=1e-4)
    assert res.kinds.count("coupled") >= 2  # e_y e_z couples v' and w' at the tip


@pytest.mark.parametrize(("over", "key"), [
    ({"payload.inertia_xx": -1e-6}, "payload.inertia_xx"),
    ({"payload.offset_z": 0.5}, "payload.offset_z"),
    ({"model.planes": 3}, "model.planes"),
    ({"model.twist": True}, "model.twist"),
    ({"payload.mass": 0.1, "payload.offset_z": 0.1, "payload.rotary_inertia": 1e-4},
     "payload.rotary_inertia"),
    ({"model.planes": 2, "beam.area": 1e-4, "beam.second_moment": 1e-10}, "model.planes"),
])
def test_bad_input_names_the_key(over, key):
    with pytest.raises(ConfigError) as exc:
        load_config(overrides=over)
    assert str(exc.value).startswith(key) and "\n" not in str(exc.value)


def test_payload_inertias_resolve_by_parallel_axes():
    p = load_config(overrides={"payload.mass": 0.2, "payload.offset_z": 0.03,
                               "payload.inertia_yy": 1e-5}).payload
    assert p.rotary_inertia == pytest.approx(1e-5 + 0.2 * 0.03**2, rel=1e-14)
    cfg = load_config(overrides={"payload.mass": 0.2, "payload.offset_z": 0.03})
    assert cfg.payload.rotary_inertia == pytest.approx(0.2 * 0.03**2)  # a point mass
    moved = cfg.with_overrides({"payload.offset_z": 0.01})
    assert moved.payload.rotary_inertia == pytest.approx(0.2 * 0.01**2)
    assert load_config().payload.rotary_inertia == 0.0


def _run(args, capsys):
    with pytest.raises(SystemExit) as exc:
        fcrm.cli.main(args)
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err


def test_cli_modes_planes_2(capsys):
    code, out, _ = _run(["modes", "--json", "--set", "model.planes=2", "--set",
                         "model.twist=true", "--set", "model.modes=4"], capsys)
    assert code == 0
    d = json.loads(out)
    assert d["planes"] == 2 and d["twist"] is True
    for m in d["modes"]:
        assert m["kind"] in ("bending_in", "bending_out", "twist", "coupled")
        assert set(m["participation"]) == {"bending_in", "bending_out", "twist"}
        assert sum(m["participation"].values()) == pytest.approx(1.0, abs=1e-12)
    assert [m["kind"] for m in d["modes"]][2] == "twist"
    planar = modal_analysis(load_config(), 2).frequencies_hz
    np.testing.assert_allclose([m["frequency_hz"] for m in d["modes"][:2]], planar, rtol=1e-10)
    code, out, _ = _run(["modes", "--set", "model.planes=2", "--set", "model.modes=2"], capsys)
    assert code == 0 and "bending_in" in out and "twist [%]" in out
    code, _, err = _run(["modes", "--set", "model.planes=3"], capsys)
    assert code == 2 and err.strip().count("\n") == 0 and "model.planes" in err
