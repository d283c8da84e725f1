"""fcrm.measure spectra against scipy.signal.welch, sampling checks, and
`fcrm identify --record` (JSON, --plot, --write-config, bad input)."""

import json

import numpy as np
import pytest
from scipy import signal as sps

import fcrm
import fcrm.cli
from fcrm.measure import read_record, welch_psd
from fcrm.measure.record import RecordError, record_from_arrays
from fcrm.measure.synthetic import tap_record


def run(args, capsys):
    with pytest.raises(SystemExit) as exc:
        fcrm.cli.main(args)
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err


@pytest.fixture(scope="module")
def tap_file(tmp_path_factory):
    cfg = fcrm.load_config(overrides={"payload.mass": 0.05})
    # 1 kHz and the 4 modes below 250 Hz (no aliasing): a small file for the CLI paths
    syn = tap_record(cfg, damping=[0.01, 0.015, 0.02], seed=11, duration_s=3.0,
                     rate_hz=1000.0, modes=4)
    return syn, syn.write_klipper(tmp_path_factory.mktemp("cli") / "raw_data_x.csv")


def _random_record(seconds=3.0, fs=3200.0, offset=4321.0):
    rng = np.random.default_rng(7)
    n = int(seconds * fs)
    t = offset + np.arange(n) / fs
    ch = {a: rng.standard_normal(n) + (9.81 if a == "z" else 0.0) for a in "xyz"}
    return record_from_arrays(t, ch), t, ch


def test_klipper_psd_equals_scipy_welch():
    """Klipper's settings (Kaiser beta 6, symmetric; next 2^k >= 0.5 s of samples; 50 %
    overlap; mean removed; one-sided density; rate N / (t_last - t_first)) against an
    independent scipy.signal.welch call, per axis and summed for xyz: 1e-10."""
    rec, t, ch = _random_record()
    fs = t.size / (t[-1] - t[0])
    m = 2048  # next power of two >= 0.5 s x 3200 Hz
    ref = {}
    for a in "xyz":
        f, ref[a] = sps.welch(ch[a], fs=fs, window=sps.windows.kaiser(m, 6.0, sym=True),
                              nperseg=m, noverlap=m // 2, detrend="constant",
                              scaling="density", return_onesided=True)
        got = welch_psd(rec, klipper=True, axis=a)
        assert got.settings["segment_samples"] == m
        np.testing.assert_allclose(got.frequency_hz, f, rtol=1e-12)
        np.testing.assert_allclose(got.psd, ref[a], rtol=1e-10, atol=0)
    xyz = welch_psd(rec, klipper=True, axis="xyz")
    np.testing.assert_allclose(xyz.psd, ref["x"] + ref["y"] + ref["z"], rtol=1e-10, atol=0)


def test_welch_options_equal_scipy():
    rec, t, ch = _random_record()
    got = welch_psd(rec, axis="y", window="hann", segment_s=0.25, overlap=0.75)
    f, p = sps.welch(ch["y"], fs=rec.rate_hz, window="hann", nperseg=800, noverlap=600)
    np.testing.assert_allclose(got.psd, p, rtol=1e-10, atol=0)
    np.testing.assert_allclose(got.frequency_hz, f, rtol=1e-12)
    assert got.to_xarray().dims == ("frequency_hz",) and "units" in got.to_xarray().attrs


def test_non_uniform_sampling_resampled_or_rejected():
    cfg = fcrm.load_config(overrides={"payload.mass": 0.05})
    syn = tap_record(cfg, damping=0.01, seed=12, duration_s=3.0)
    h = 1 / 3200.0
    rng = np.random.default_rng(1)
    t = syn.time_s + rng.uniform(-0.4, 0.4, syn.time_s.size) * h  # stamps off by 0.4 samples
    rec = record_from_arrays(t, {"x": syn.x})
    assert rec.resampled and rec.max_jitter > 0.25 and "resampled" in rec.notes[0]
    assert rec.rate_hz == pytest.approx(3200.0, rel=1e-3)
    jitter_free = record_from_arrays(syn.time_s, {"x": syn.x})
    assert not jitter_free.resampled and jitter_free.max_jitter < 0.01
    # a short gap (100 samples of 9600) is bridged and masked; one over a quarter is refused
    gap = np.concatenate([syn.time_s[:5000], syn.time_s[5100:]])
    rec = record_from_arrays(gap, {"x": np.concatenate([syn.x[:5000], syn.x[5100:]])})
    assert rec.samples == syn.time_s.size and int((~rec.mask).sum()) == 100
    assert len(rec.gaps_s) == 1 and rec.gaps_s[0] == pytest.approx((4999 * h, 101 * h), rel=1e-9)
    np.testing.assert_array_equal(rec.channels["x"][rec.mask], np.delete(syn.x, range(5000, 5100)))
    big = np.concatenate([syn.time_s[:3000], syn.time_s[6000:]])
    with pytest.raises(RecordError, match="gap"):
        record_from_arrays(big, {"x": np.concatenate([syn.x[:3000], syn.x[6000:]])})


def test_identify_record_json_plot_and_config(tap_file, tmp_path, capsys):
    syn, path = tap_file
    png, toml = tmp_path / "fit.png", tmp_path / "arm.toml"
    code, out, err = run(["identify", "--record", str(path), "--modes", "3", "--json",
                          "--plot", str(png), "--write-config", str(toml)], capsys)
    assert code == 0, err
    d = json.loads(out)
    assert set(d["record"]) >= {"format", "samples", "rate_hz", "duration_s", "axis"}
    assert d["record"]["format"] == "klipper-raw" and d["record"]["axis"] == "x"
    assert [m["index"] for m in d["modes"]] == [1, 2, 3]
    assert set(d["modes"][0]) == {"index", "frequency_hz", "frequency_sd_hz", "damping_ratio",
                                  "damping_sd"}
    assert set(d["payload"]) >= {"mass", "mass_sd", "rotary_inertia"}
    assert {"model_hz", "residuals", "measured_hz", "fitted"} <= set(d)
    assert abs(d["payload"]["mass"] - 0.05) < 3 * d["payload"]["mass_sd"]
    assert png.stat().st_size > 10_000
    cfg = fcrm.load_config(toml)
    assert cfg.payload.mass == pytest.approx(d["payload"]["mass"], rel=1e-12)
    assert cfg.damping.ratio == pytest.approx([m["damping_ratio"] for m in d["modes"]])
    # the written arm is the measured one: its modes are the measured frequencies
    code, out, _ = run(["modes", "--json", "--config", str(toml)], capsys)
    f_model = [m["frequency_hz"] for m in json.loads(out)["modes"]]
    assert f_model == pytest.approx(syn.frequencies_hz[:3], rel=1e-3)


def test_identify_record_table_and_flags(tap_file, tmp_path, capsys):
    syn, path = tap_file
    code, out, _ = run(["identify", "--record", str(path), "--modes", "2", "--axis", "xyz"],
                       capsys)
    assert code == 0 and "payload mass" in out and "decay" in out and "axis xyz" in out
    # a record without a tap: --method decay is refused, naming the flag
    rng = np.random.default_rng(3)
    noise = tmp_path / "noise.csv"
    noise.write_text("t,a\n" + "".join(f"{k / 500:.4f},{v:.5f}\n"
                                        for k, v in enumerate(rng.standard_normal(1500))))
    code, _, err = run(["identify", "--record", str(noise), "--method", "decay"], capsys)
    assert code == 2 and "--method 'decay'" in err and "noise.csv" in err
    code, _, err = run(["identify"], capsys)
    assert code == 2 and "--frequencies or --record" in err
    code, _, err = run(["identify", "--frequencies", "4", "--units", "g"], capsys)
    assert code == 2 and "--units" in err


def _lines(n, t0=100.0, fs=3200.0, bad=None):
    t = t0 + np.arange(n) / fs
    rows = [f"{ti:.6f},{1.0 * np.sin(40 * ti):.6f},0.5,9806.6" for ti in t]
    if bad:
        bad(rows)
    return "#time,accel_x,accel_y,accel_z\n" + "\n".join(rows) + "\n"


def _nan(rows):
    rows[100] = rows[100].replace(",0.5,", ",nan,")


def _inf(rows):
    rows[200] = rows[200].replace(",9806.6", ",inf")


def _swap(rows):
    rows[300], rows[301] = rows[301], rows[300]


BAD = {
    "not_a_record.csv": ("this is not\nan accelerometer record\n", None, "not a numeric"),
    "empty.csv": ("", None, "empty file"),
    "blank.csv": ("\n\n  \n", None, "empty file"),
    "nan.csv": (_lines(8000, bad=_nan), None, "accel_y"),
    "inf.csv": (_lines(8000, bad=_inf), None, "accel_z"),
    "short.csv": (_lines(40), None, "at least 64"),
    "nonmono.csv": (_lines(8000, bad=_swap), None, "not strictly increasing"),
    "generic.csv": ("t,acc\n" + "".join(f"{k / 800:.6f},{np.sin(k):.4f}\n"
                                        for k in range(2000)), ["--columns", "t,foo"], "'foo'"),
    "units.csv": (_lines(8000), ["--units", "furlong"], "--units"),
    "header_only.csv": ("##drops=0,overflows=0\n#time,accel_x,accel_y,accel_z\n", None,
                        "no data rows"),
    "repeated.csv": (_lines(800, t0=1234.57, bad=lambda r: r.__setitem__(1, r[0])), None,
                     "(1234.57 then 1234.57)"),
    "missing.csv": (_lines(800, bad=lambda r: r.__setitem__(9, "100.1,0.5")), None,
                    "line 11: 2 fields"),
    "volts.lvm": ("LabVIEW Measurement\t\nWriter_Version\t2\nReader_Version\t2\n"
                  "Separator\tTab\nDecimal_Separator\t.\nMulti_Headings\tNo\n"
                  "X_Columns\tNo\n***End_of_Header***\t\n\nChannels\t1\t\n"
                  "Samples\t1100\t\nY_Unit_Label\tV\t\nX0\t0\t\nDelta_X\t0.001\t\n"
                  "***End_of_Header***\t\t\nX_Value\tUntitled\tComment\n"
                  + "".join(f"\t{np.sin(k / 9):.6f}\n" for k in range(1100)), None,
                  "'V', not an acceleration unit: give the acceleration unit with --units"),
}


@pytest.mark.parametrize("name", sorted(BAD))
def test_bad_records_exit_2_one_line_nothing_written(name, tmp_path, capsys):
    text, extra, needle = BAD[name]
    path = tmp_path / name
    path.write_text(text)
    png, toml = tmp_path / "out.png", tmp_path / "out.toml"
    code, out, err = run(["identify", "--record", str(path), "--plot", str(png),
                          "--write-config", str(toml), *(extra or [])], capsys)
    assert code == 2, (out, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    assert name in lines[0] and needle in lines[0], lines[0]
    assert not png.exists() and not toml.exists()


def test_formats_through_the_cli(tmp_path, capsys):
    """A generic CSV whose last row is empty (',') and a LabVIEW file in g read through
    `fcrm psd`: the record's summary names the format, the unit's source and the axis."""
    rows = "".join(f"{k / 1000:.4f},{np.sin(2 * np.pi * 30 * k / 1000):.6f}\n"
                   for k in range(1100))
    csv = tmp_path / "move_y_1.csv"
    csv.write_text("t,a\n" + rows + ",\n")
    code, out, err = run(["psd", "--record", str(csv), "--json"], capsys)
    assert code == 0, err
    d = json.loads(out)["record"]
    assert d["format"] == "generic" and d["samples"] == 1100 and d["axis_name"] == "y"
    lvm = tmp_path / "rig.lvm"
    lvm.write_text(BAD["volts.lvm"][0].replace("Y_Unit_Label\tV", "Y_Unit_Label\tg"))
    code, out, err = run(["psd", "--record", str(lvm), "--json"], capsys)
    assert code == 0, err
    d = json.loads(out)["record"]
    assert d["format"] == "lvm" and d["units_source"] == "file" and d["rate_hz"] == 1000.0


def test_missing_file_and_binary(tmp_path, capsys):
    code, _, err = run(["identify", "--record", str(tmp_path / "nope.csv")], capsys)
    assert code == 2 and "nope.csv" in err and "not found" in err
    b = tmp_path / "image.png"
    b.write_bytes(bytes(range(256)) * 4)
    code, _, err = run(["identify", "--record", str(b)], capsys)
    assert code == 2 and "image.png" in err and len(err.strip().splitlines()) == 1


def test_read_record_api_errors_name_parameters(tmp_path):
    p = tmp_path / "r.csv"
    p.write_text(_lines(8000))
    with pytest.raises(RecordError) as exc:
        read_record(p, units="furlong")
    assert exc.value.param == "units" and "units" in str(exc.value)
    with pytest.raises(RecordError) as exc:
        read_record(p, axis="w")
    assert exc.value.param == "axis"
    rec = read_record(p)
    assert rec.time_offset_s == pytest.approx(100.0) and rec.axis == "x"
    assert rec.channels["z"][0] == pytest.approx(9.8066)  # mm/s^2 -> m/s^2


def test_psd_command_klipper_csv_round_trip(tap_file, tmp_path, capsys):
    _, path = tap_file
    out = tmp_path / "calibration_data_x.csv"
    code, stdout, err = run(["psd", "--record", str(path), "--klipper", "--json",
                             "--out", str(out)], capsys)
    assert code == 0, err
    d = json.loads(stdout)
    rec = read_record(path)
    ref = welch_psd(rec, klipper=True)
    n = len(d["frequency_hz"])
    np.testing.assert_allclose(d["psd_m2_s4_hz"], ref.psd[:n], rtol=1e-12)
    assert d["settings"]["segment_samples"] == 512 and d["frequency_hz"][-1] <= 200
    back = read_record(out)
    assert back.format == "klipper-psd" and back.samples == n
    # Klipper prints 4 significant digits in (mm/s^2)^2/Hz
    np.testing.assert_allclose(back.channels["x"], ref.psd[:n], rtol=6e-4)
    code, _, err = run(["psd", "--record", str(path), "--segment", "0.001"], capsys)
    assert code == 2 and "--segment" in err and len(err.strip().splitlines()) == 1
