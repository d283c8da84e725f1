"""CLI: fcrm shaper JSON keys, plot, record path, fcrm simulate --shaper, input errors."""

from __future__ import annotations

import json

import numpy as np
import pytest

import fcrm
import fcrm.cli  # noqa: F401  (registers the commands)
from fcrm.cli import main

KEYS = {"type", "frequencies_hz", "damping", "pulses", "duration_s", "residual", "smoothing",
        "max_accel_mm_s2"}


def _run(capsys, args):
    with pytest.raises(SystemExit) as exc:
        main(args)
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err


def test_shaper_json_model(capsys):
    code, out, _ = _run(capsys, ["shaper", "--set", "payload.mass=0.05", "--types",
                                 "zv,mzv,ei", "--move-acceleration", "5", "--json"])
    assert code == 0
    d = json.loads(out)
    assert KEYS <= set(d["recommended"]) and set(d["recommended"]["pulses"]) == {"t_s", "a"}
    assert [c["type"] for c in d["candidates"]] == ["zv", "mzv", "ei"]
    assert all(KEYS <= set(c) for c in d["candidates"])
    assert d["recommended"]["type"] == "zv" and d["robust"] is None
    assert d["payload_schedule"] == []
    assert d["klipper_config"].startswith("[input_shaper]\nshaper_type_x: zv\nshaper_freq_x: ")
    f1 = fcrm.modal.modal_analysis(fcrm.load_config(overrides={"payload.mass": 0.05}),
                                   3).frequencies_hz[0]
    assert d["recommended"]["frequencies_hz"][0] == pytest.approx(f1, rel=1e-9)
    r1 = d["recommended"]["residual"][0]
    assert r1["mode"] == 1 and r1["vibration"] < 1e-9
    cases = d["axial_load"]["cases"]
    assert cases[0]["shift_percent"][0] < 0 < cases[1]["shift_percent"][0]
    assert isinstance(d["axial_load"]["holds"], bool)


def test_shaper_fixed_type_and_payload_range(capsys, tmp_path):
    png = tmp_path / "p.png"
    code, out, _ = _run(capsys, ["shaper", "--type", "zvd", "--frequency", "4.0", "--damping",
                                 "0.02", "--payloads", "0", "0.1", "3", "--plot", str(png),
                                 "--json"])
    assert code == 0
    d = json.loads(out)
    rec = d["recommended"]
    assert rec["type"] == "zvd" and rec["frequencies_hz"] == [4.0] and rec["damping"] == [0.02]
    assert len(d["payload_schedule"]) == 3 and d["robust"] is not None
    assert [p["payload_kg"] for p in d["payload_schedule"]] == [0.0, 0.05, 0.1]
    assert png.stat().st_size > 0


def test_shaper_text_output(capsys):
    code, out, _ = _run(capsys, ["shaper", "--set", "payload.mass=0.05", "--types", "zv,zvd"])
    assert code == 0 and "recommended: zv" in out and "[input_shaper]" in out
    # the bare arm: mode 2 has 1.4 % of the tip participation, so it matters too and the
    # recommendation is a two-mode shaper, which no firmware config expresses
    code, out, _ = _run(capsys, ["shaper", "--types", "zv"])
    assert code == 0 and "zv @ 7.086 Hz * zv @ 44.41 Hz" in out and "[input_shaper]" not in out


def test_simulate_with_shaper(capsys):
    base = ["simulate", "--move", "0.1", "0.5", "5", "--move-direction", "lateral",
            "--set", "payload.mass=0.05", "--set", "drive.harmonics=[]", "--initial-tip", "0",
            "--duration", "1.75", "--json"]
    code, out, _ = _run(capsys, base)
    assert code == 0
    plain = json.loads(out)
    assert plain["shaper"] is None and plain["residual_tip_mm"] > 1.0
    code, out, _ = _run(capsys, base + ["--shaper", "recommended"])
    assert code == 0
    shaped = json.loads(out)
    assert shaped["shaper"]["type"] == "zv"
    assert plain["residual_tip_mm"] / shaped["residual_tip_mm"] >= 20
    w0, w1 = shaped["residual_window_s"]
    assert w1 - w0 == pytest.approx(5 / 4.18971, rel=1e-4)
    code, out, _ = _run(capsys, base[:-3] + ["--duration", "0.5", "--json",
                                              "--shaper", "mzv@4.19"])
    d = json.loads(out)
    assert d["residual_tip_mm"] is None and "--duration" in d["residual_note"]


@pytest.fixture(scope="module")
def tap_file(tmp_path_factory):
    from fcrm.measure.synthetic import tap_record

    cfg = fcrm.load_config(overrides={"payload.mass": 0.05})
    rec = tap_record(cfg, duration_s=2.5, rate_hz=500.0, modes=3)
    return rec.write_klipper(tmp_path_factory.mktemp("rec") / "tap.csv")


@pytest.mark.heavy
def test_shaper_from_record_calibrates_the_model(capsys, tap_file):
    code, out, _ = _run(capsys, ["shaper", "--record", str(tap_file), "--set",
                                 "payload.mass=0.05", "--types", "zv", "--json"])
    assert code == 0
    d = json.loads(out)
    assert d["source"] == "record+model" and d["record"]["modes"]
    # the synthetic record was made from the model: the identified mode 1 matches it
    f1 = fcrm.modal.modal_analysis(fcrm.load_config(overrides={"payload.mass": 0.05}),
                                   3).frequencies_hz[0]
    assert d["recommended"]["frequencies_hz"][0] == pytest.approx(f1, rel=1e-3)
    code, out, _ = _run(capsys, ["shaper", "--record", str(tap_file), "--types", "zv,zvd",
                                 "--json"])
    assert code == 0 and json.loads(out)["source"] == "record"


@pytest.mark.parametrize("args,flag", [
    (["--types", "zv,bogus"], "--types"),
    (["--type", "bogus", "--frequency", "3"], "--type"),
    (["--type", "zv", "--frequency", "0"], "--frequency"),
    (["--type", "zv", "--frequency", "-2"], "--frequency"),
    (["--type", "zv", "--frequency", "3", "--damping", "1"], "--damping"),
    (["--type", "zv", "--frequency", "3", "--damping", "-0.1"], "--damping"),
    (["--vibration-tolerance", "0"], "--vibration-tolerance"),
    (["--vibration-tolerance", "1"], "--vibration-tolerance"),
    (["--vibration-tolerance", "nan"], "--vibration-tolerance"),
    (["--payloads", "0.1", "0", "3"], "--payloads"),
    (["--max-smoothing", "0"], "--max-smoothing"),
])
def test_shaper_bad_input(capsys, args, flag):
    code, out, err = _run(capsys, ["shaper"] + args)
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and flag in err and "Traceback" not in err


def test_payload_range_outside_the_record_band(capsys, tap_file):
    code, _, err = _run(capsys, ["shaper", "--record", str(tap_file), "--set",
                                 "payload.mass=0.05", "--payloads", "2", "3", "3"])
    assert code == 2 and len(err.strip().splitlines()) == 1 and "--payloads" in err


@pytest.mark.parametrize("value", ["bogus@3", "zv@0", "zv@-1", "zv", "zv@x"])
def test_simulate_bad_shaper(capsys, value):
    code, _, err = _run(capsys, ["simulate", "--move", "0.1", "0.5", "5", "--duration", "0.2",
                                 "--shaper", value])
    assert code == 2 and len(err.strip().splitlines()) == 1 and "--shaper" in err


def test_simulate_shaper_needs_a_move(capsys):
    code, _, err = _run(capsys, ["simulate", "--duration", "0.2", "--shaper", "zv@3"])
    assert code == 2 and "--shaper" in err


def test_frequencies_in_json_are_finite(capsys):
    code, out, _ = _run(capsys, ["shaper", "--types", "zv", "--json"])
    d = json.loads(out)
    assert np.all(np.isfinite(d["modes"][0]["frequencies_hz"]))


def test_forbidden_traverse_speeds(capsys):
    # an axial impact harmonic of order 1 drives mode 1's principal parametric resonance at
    # motor rotation 2 f1: v* = 2 f1 lead = 2 x 4.1897 Hz x 0.01 m = 0.0838 m/s
    code, out, _ = _run(capsys, ["shaper", "--set", "payload.mass=0.05", "--types", "zv",
                                 "--speeds", "0.07", "0.1", "13", "--set",
                                 "drive.harmonics=[{order=1, acceleration=40.0}]", "--json"])
    assert code == 0
    bands = json.loads(out)["forbidden_speeds"]
    assert len(bands) == 1
    assert bands[0]["speed_min_m_s"] < 2 * 4.18971 * 0.01 < bands[0]["speed_max_m_s"]


def test_shaper_si_for_a_given_band(capsys):
    code, out, _ = _run(capsys, ["shaper", "--set", "payload.mass=0.05", "--band", "3.5", "4.9",
                                 "--json"])
    assert code == 0
    rec = json.loads(out)["recommended"]
    assert rec["type"] == "si" and json.loads(out)["klipper_config"] is None
    from fcrm.shaping import residual_vibration

    f = np.linspace(3.5, 4.9, 1401)
    v = residual_vibration(rec["pulses"]["t_s"], rec["pulses"]["a"], f, 0.01)
    assert np.max(v) <= 0.05 * (1 + 1e-4)
    code, _, err = _run(capsys, ["shaper", "--band", "3", "-1"])
    assert code == 2 and "--band" in err
