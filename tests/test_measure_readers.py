"""fcrm.measure readers: every format written here by an independent writer (plain text, npTDMS's
TdmsWriter, pyuff's writer) from known signals and read back; the shared real records in place;
the time base (gaps bridged, rate from the stamps, jitter) and clipping; bad input is one line."""

from pathlib import Path

import numpy as np
import pytest

from fcrm.measure import RecordError, read_record, record_from_arrays

G0 = 9.80665  # standard gravity, m/s^2 per g (the SI definition, not fcrm's constant)
REAL = Path(__file__).resolve().parents[2] / "shared" / "real"
LVM_REAL = REAL / "cantilever" / "PujaChowdhury-steel-cantilever" / "timeseries_data.lvm"
KLIPPER_REAL = REAL / "klipper" / "rootiest-zippy-klipper_config"


def _real(path: Path) -> Path:
    if not path.exists():
        pytest.skip(f"../shared/real absent: {path} not found (real records are read in place)")
    return path


def _move(n, fs, t0=0.0):
    """A move's ringing (30 Hz, heavily damped) plus a second axis: known signals [mm/s^2]."""
    t = t0 + np.arange(n) / fs
    s = t - t0
    x = 1500.0 * np.exp(-0.2 * 2 * np.pi * 30 * s) * np.sin(2 * np.pi * 30 * s)
    y = 200.0 * np.sin(2 * np.pi * 7.5 * s)
    return t, x, y


# ---------------------------------------------------------------- Klipper files

def test_klipper_raw_2020_header_short_move(tmp_path):
    """The 2020 format (a ## statistics line before #time,...), a comment after the header,
    1.1 s of a single move: rate, values (printed to 1e-6 mm/s^2) and the printer axis."""
    fs = 3200.0
    t, x, y = _move(int(1.1 * fs), fs, t0=1234.5)
    rows = "".join(f"{a:.6f},{b:.6f},{c:.6f},9806.650000\n"
                   for a, b, c in zip(t, x, y, strict=True))
    p = tmp_path / "raw_data_y_20200105_120000.csv"
    p.write_text("##drops=0,overflows=0,time_per_sample=0.00031250,start_range=0.00001,"
                 "end_range=0.00001\n#time,accel_x,accel_y,accel_z\n# a comment line\n" + rows)
    rec = read_record(p)
    assert rec.format == "klipper-raw" and rec.samples == t.size
    # stamps printed to 1 us (SD 0.29 us): the least-squares rate of 3520 stamps over 1.1 s
    # has an SD of 0.29 us * sqrt(12 / 3520) / 1.1 s = 1.5e-8 relative
    assert rec.rate_hz == pytest.approx(fs, rel=1e-7)
    assert rec.time_offset_s == pytest.approx(1234.5, abs=1e-9)
    np.testing.assert_allclose(rec.channels["x"], 1e-3 * x, rtol=0, atol=1e-9)
    assert rec.axis_name == "y" and rec.summary()["axis_name"] == "y"
    assert rec.units_source == "default" and rec.mask is None and rec.gaps_s == ()
    # the header without '#', and the axis name given
    q = tmp_path / "move.csv"
    q.write_text("time,accel_x,accel_y,accel_z\n" + rows)
    rec = read_record(q, axis_name="X")
    assert rec.format == "klipper-raw" and rec.axis_name == "x"
    np.testing.assert_allclose(rec.channels["y"], 1e-3 * y, rtol=0, atol=1e-9)


def test_klipper_psd_with_shaper_columns(tmp_path):
    f = np.arange(0.0, 200.0, 1.5625)
    psd = np.column_stack([1e3 / (1 + ((f - 50) / 5) ** 2), 1e2 + 0 * f, 1e1 + 0 * f])
    head = "freq,psd_x,psd_y,psd_z,psd_xyz,zv(64.8),mzv(56.6),ei(72.0)\n"
    rows = "".join(f"{a:.1f},{b:.4e},{c:.4e},{d:.4e},{b + c + d:.4e},0.5,0.4,0.3\n"
                   for a, (b, c, d) in zip(f, psd, strict=True))
    p = tmp_path / "calibration_data_x_20240101_101010.csv"
    p.write_text(head + rows)
    rec = read_record(p, axis="xyz")
    assert rec.format == "klipper-psd" and rec.samples == f.size and rec.axis_name == "x"
    np.testing.assert_allclose(rec.channels["x"], 1e-6 * psd[:, 0], rtol=5e-4)  # 4 digits
    np.testing.assert_allclose(rec.channels["xyz"], 1e-6 * psd.sum(axis=1), rtol=5e-4)
    assert any("zv(64.8)" in n for n in rec.notes)
    # without the shaper columns: the same PSD
    q = tmp_path / "resonances_y_1.csv"
    q.write_text("\n".join(",".join(ln.split(",")[:5]) for ln in (head + rows).splitlines()))
    back = read_record(q)
    np.testing.assert_array_equal(back.channels["x"], rec.channels["x"])
    assert back.axis_name == "y"


def test_real_klipper_resonance_files():
    for name, axis in (("resonances_x_20220317_143228.csv", "x"),
                       ("resonances_y_20220317_143943.csv", "y")):
        p = _real(KLIPPER_REAL / name)
        rec = read_record(p)
        rows = [ln for ln in p.read_text().splitlines()[1:] if ln.strip()]
        assert rec.format == "klipper-psd" and rec.samples == len(rows) == 131
        assert rec.axis_name == axis
        first = [float(v) for v in rows[1].split(",")]
        assert rec.channels["x"][1] == pytest.approx(1e-6 * first[1], rel=1e-12)


# ---------------------------------------------------------------- LabVIEW

def test_real_lvm_cantilever():
    """The steel cantilever's LabVIEW file, in place: 81 920 samples in g. Its X column runs
    to 49.599395 s at sample 81 919 (the NI-9234's 51.2 kHz / 31 = 1651.613 Hz); the header's
    Delta_X 0.000605 s is that interval rounded to six decimals (1652.9 Hz)."""
    p = _real(LVM_REAL)
    rec = read_record(p)
    lines = p.read_text().splitlines()
    last = [ln for ln in lines if ln.strip()][-1].split("\t")
    first = lines[lines.index("X_Value\tAcceleration\tComment") + 1].split("\t")
    assert rec.format == "lvm" and rec.samples == 81920
    assert rec.rate_hz == pytest.approx(81919 / float(last[0]), rel=1e-6)
    assert rec.rate_hz == pytest.approx(51200 / 31, rel=1e-4)
    assert 1 / rec.rate_hz == pytest.approx(0.000605, abs=5e-7)  # Delta_X to its digits
    assert rec.units_source == "file"
    assert rec.channels["Acceleration"][0] == pytest.approx(float(first[1]) * G0, rel=1e-12)
    assert rec.gaps_s == () and rec.clipped_s == ()


def _lvm(unit, channels, dx):
    """A LabVIEW measurement file (one X column for all channels), written as text."""
    names = [f"ch{k}" for k in range(len(channels))]
    n = len(channels[0])
    tab = "\t"
    head = ["LabVIEW Measurement\t", "Writer_Version\t2", "Reader_Version\t2", "Separator\tTab",
            "Decimal_Separator\t.", "Multi_Headings\tNo", "X_Columns\tOne",
            "Time_Pref\tRelative", "Operator\tfcrm", "***End_of_Header***\t", "\t",
            f"Channels\t{len(names)}\t", "Samples\t" + tab.join([str(n)] * len(names)) + "\t",
            "Y_Unit_Label\t" + tab.join([unit] * len(names)) + "\t",
            "X_Dimension\t" + tab.join(["Time"] * len(names)) + "\t",
            "X0\t" + tab.join(["0.0000000000000000E+0"] * len(names)) + "\t",
            "Delta_X\t" + tab.join([f"{dx:.9g}"] * len(names)) + "\t",
            "***End_of_Header***\t" + tab * len(names),
            "X_Value\t" + tab.join(names) + "\tComment"]
    rows = [f"{k * dx:.9f}\t" + tab.join(f"{c[k]:.9e}" for c in channels) for k in range(n)]
    return "\n".join(head + rows) + "\n"


def test_lvm_two_channels_units(tmp_path):
    fs = 2048.0
    _, x, y = _move(2048, fs)
    p = tmp_path / "rig_z_test.lvm"
    p.write_text(_lvm("m/s^2", [x, y], 1 / fs))
    rec = read_record(p)
    assert set(rec.channels) == {"ch0", "ch1"} and rec.axis_name == "z"
    assert rec.rate_hz == pytest.approx(fs, rel=1e-9)
    np.testing.assert_allclose(rec.channels["ch1"], y, rtol=1e-9)
    assert rec.units_source == "file"
    assert read_record(p, units="mm/s2").channels["ch0"] == pytest.approx(1e-3 * x, rel=1e-9)
    v = tmp_path / "volts.lvm"
    v.write_text(_lvm("V", [x], 1 / fs))
    with pytest.raises(RecordError) as exc:
        read_record(v)
    assert "volts.lvm" in str(exc.value) and "'V'" in str(exc.value)
    assert exc.value.param == "units" and len(str(exc.value).splitlines()) == 1
    rec = read_record(v, units="g")
    assert rec.units_source == "given"
    np.testing.assert_allclose(rec.channels["ch0"], G0 * x, rtol=1e-9)


# ---------------------------------------------------------------- TDMS and UFF 58

def test_tdms_waveform_channels(tmp_path):
    from nptdms import ChannelObject, GroupObject, TdmsWriter

    fs = 2560.0
    _, x, y = _move(3000, fs)
    p = tmp_path / "impact.tdms"
    props = {"wf_increment": 1 / fs, "wf_start_offset": 0.25, "unit_string": "g"}
    with TdmsWriter(str(p)) as w:
        w.write_segment([GroupObject("Meta"),
                         ChannelObject("Meta", "temperature", np.array([21.0, 21.5]),
                                       properties={"unit_string": "degC"}),
                         GroupObject("Accelerometer"),
                         ChannelObject("Accelerometer", "ax", x, properties=props),
                         ChannelObject("Accelerometer", "ay", y, properties=props)])
    rec = read_record(p)
    assert rec.format == "tdms" and set(rec.channels) == {"ax", "ay"}
    assert rec.rate_hz == pytest.approx(fs, rel=1e-9) and rec.time_offset_s == 0.25
    np.testing.assert_allclose(rec.channels["ax"], G0 * x, rtol=1e-12)
    assert rec.units_source == "file" and rec.axis == "ay"  # the larger variance
    one = read_record(p, columns="ay")
    assert list(one.channels) == ["ay"]
    with pytest.raises(RecordError, match="'nope' not found"):
        read_record(p, columns="nope")


def test_uff58_time_responses(tmp_path):
    import pyuff

    fs = 3200.0  # abscissa increment 3.125e-4 s: exact in UFF's printed digits
    t, x, y = _move(4000, fs)
    p = tmp_path / "tap.uff"
    common = dict(func_type=1, rsp_node=7, ref_node=0, ref_dir=0, x=t - t[0], id1="tap",
                  ordinate_spec_data_type=12, abscissa_spec_data_type=17,
                  ordinate_axis_units_lab="m/s^2", abscissa_axis_units_lab="s",
                  orddenom_spec_data_type=0, z_axis_spec_data_type=0, abscissa_spacing=1,
                  abscissa_min=0.0, abscissa_inc=1 / fs, num_pts=t.size, binary=0)
    pyuff.UFF(str(p)).write_sets([pyuff.prepare_58(rsp_dir=1, data=x, **common),
                                  pyuff.prepare_58(rsp_dir=3, data=y, **common)],
                                 mode="overwrite")
    rec = read_record(p)
    assert rec.format == "uff58" and set(rec.channels) == {"x", "z"}
    assert rec.rate_hz == pytest.approx(fs, rel=1e-12)
    np.testing.assert_allclose(rec.channels["z"], y, rtol=1e-10, atol=1e-9)
    assert rec.units_source == "file"


# ---------------------------------------------------------------- generic tables

def test_generic_csv_variants(tmp_path):
    """BOM, CRLF, ';' with decimal commas, comments, blank lines and an empty ';;' row; tab
    without a header; units in the header; the trailing ',' row of the issue."""
    fs = 500.0
    t, x, y = _move(600, fs)
    body = "".join(f"{a:.6f};{b:.6f};{c:.6f}\r\n".replace(".", ",")
                   for a, b, c in zip(t, x, y, strict=True))
    p = tmp_path / "euro.csv"
    p.write_bytes(("\ufeff# exported by a logger\r\n\r\ntime;acc_x;acc_y\r\n" + body
                   + ";;\r\n").encode("utf-8"))
    rec = read_record(p)
    assert rec.format == "generic" and set(rec.channels) == {"acc_x", "acc_y"}
    np.testing.assert_allclose(rec.channels["acc_x"], x, rtol=0, atol=1e-6)
    assert rec.rate_hz == pytest.approx(fs, rel=1e-9)
    q = tmp_path / "tabs.txt"
    q.write_text("".join(f"{a:.6f}\t{b:.6f}\n" for a, b in zip(t, x, strict=True)))
    rec = read_record(q)
    assert list(rec.channels) == ["1"] and rec.samples == t.size
    g = tmp_path / "units.csv"
    g.write_text("t [ms],acc [g]\n"
                 + "".join(f"{1e3 * a:.4f},{b:.6f}\n" for a, b in zip(t, x, strict=True)) + ",\n")
    rec = read_record(g)
    assert rec.units_source == "file" and rec.rate_hz == pytest.approx(fs, rel=1e-9)
    np.testing.assert_allclose(rec.channels["acc"], G0 * np.round(x, 6), rtol=1e-12)
    assert any("empty row" in n for n in rec.notes)
    # a spreadsheet's quoted header; a row of units under it; spaces; a prose comment
    for name, text, unit in (
            ("quoted.csv", '"Time (s)","Acc (mg)"\n' + "".join(
                f'"{a:.4f}","{b:.6f}"\n' for a, b in zip(t, x, strict=True)), 1e-3 * G0),
            ("unitrow.csv", "time,acc\ns,g\n" + "".join(
                f"{a:.4f},{b:.6f}\n" for a, b in zip(t, x, strict=True)), G0),
            ("spaces.txt", "# Sensor: ADXL345, range 16 g\ntime  acc\n" + "".join(
                f"{a:.4f}   {b:.6f}\n" for a, b in zip(t, x, strict=True)), 1.0)):
        (tmp_path / name).write_text(text)
        rec = read_record(tmp_path / name)
        assert list(rec.channels) == ["Acc" if name == "quoted.csv" else "acc"], name
        np.testing.assert_allclose(rec.channels[list(rec.channels)[0]], unit * np.round(x, 6),
                                   rtol=1e-12, err_msg=name)


# ---------------------------------------------------------------- time base

def _stalls(fs, seconds, seed, drift=0.0, jitter=0.0):
    """Sample times of a MEMS sensor on a busy bus: 5-8 ms stalls every 200-400 ms, a clock
    off nominal by `drift` (relative), stamp jitter `jitter` intervals (uniform)."""
    rng = np.random.default_rng(seed)
    n = int(seconds * fs)
    keep = np.ones(n, dtype=bool)
    gaps, k = [], int(0.2 * fs)
    while True:
        length = int(rng.uniform(0.005, 0.008) * fs)  # samples lost
        if k + length >= n - 100:
            break
        keep[k:k + length] = False
        gaps.append((k - 1, length))
        k += length + int(rng.uniform(0.2, 0.4) * fs)
    h = 1.0 / (fs * (1 + drift))
    idx = np.flatnonzero(keep)
    t = 50.0 + h * idx + jitter * h * rng.uniform(-1, 1, idx.size)
    return t, idx, h, gaps


def test_gaps_bridged_rate_from_stamps():
    """4 kHz, 6 s, stalls of 5-8 ms every 200-400 ms, the clock 30 ppm fast: the rate is the
    clock's to 1e-6, every gap found with its length, the measured samples kept in their
    slots, the bridged ones masked and close to the signal."""
    fs = 4000.0
    t, idx, h, gaps = _stalls(fs, 6.0, seed=3, drift=3e-5)
    f0 = 9.0
    full = np.sin(2 * np.pi * f0 * h * np.arange(idx[-1] + 1))
    rec = record_from_arrays(t, {"x": full[idx]})
    assert rec.rate_hz == pytest.approx(1 / h, rel=1e-6)
    assert len(rec.gaps_s) == len(gaps) >= 15
    for (start, length), (k, lost) in zip(rec.gaps_s, gaps, strict=True):
        assert start == pytest.approx(k * h, rel=1e-9) and length == pytest.approx(
            (lost + 1) * h, rel=1e-9)
    assert rec.samples == idx[-1] + 1 and int((~rec.mask).sum()) == sum(g[1] for g in gaps)
    np.testing.assert_array_equal(np.flatnonzero(rec.mask), idx)
    np.testing.assert_array_equal(rec.channels["x"][rec.mask], full[idx])
    # a cubic spline across 8 ms of a 9 Hz sine: error about (w L)^4 / 384 = 1.1e-4
    assert np.max(np.abs(rec.channels["x"] - full)) < 3e-4
    assert any(f"{len(gaps)} gaps" in n for n in rec.notes)
    summary = rec.summary()
    assert summary["gaps"]["count"] == len(gaps)
    assert summary["gaps"]["longest_s"] == pytest.approx(max(g[1] + 1 for g in gaps) * h)
    # with stamp jitter of 0.3 intervals as well: resampled, the same gaps and rate
    t, idx, h, gaps = _stalls(fs, 6.0, seed=4, drift=-2e-5, jitter=0.3)
    rec = record_from_arrays(t, {"x": np.sin(2 * np.pi * f0 * (t - 50.0))})
    assert rec.resampled and len(rec.gaps_s) == len(gaps)
    assert rec.rate_hz == pytest.approx(1 / h, rel=1e-6)


def test_gaps_refused_only_when_bridging_cannot_be_trusted():
    fs = 1000.0
    t = np.arange(4000) / fs
    v = np.sin(2 * np.pi * 5 * t)
    keep = (t < 1.0) | (t >= 2.2)  # 1.2 s of 4 s missing: over a quarter
    with pytest.raises(RecordError, match="longer than 0.25 of the record"):
        record_from_arrays(t[keep], {"x": v[keep]}, name="stall.csv")
    sparse = np.flatnonzero(np.arange(4000) % 25 < 10)  # 10 samples, then 15 lost, ...
    with pytest.raises(RecordError, match="more than 0.5 of the record"):
        record_from_arrays(t[sparse], {"x": v[sparse]})


# ---------------------------------------------------------------- clipping

def _adxl(a_m_s2):
    """ADXL345 full resolution: 3.9 mg steps, saturating at +-2 g (the +-2 g range)."""
    q = 0.0039 * G0
    return np.clip(np.round(a_m_s2 / q), -512, 511) * q


def test_clipping_found_quantisation_not():
    fs = 1600.0
    t = np.arange(int(6 * fs)) / fs
    w, z = 2 * np.pi * 8.0, 0.03
    decay = 45.0 * np.exp(-z * w * t) * np.cos(w * t)  # released from 4.6 g: clipped at first
    rec = record_from_arrays(t, {"x": _adxl(decay), "y": _adxl(0.3 * np.sin(2 * np.pi * t))})
    over = np.abs(decay) > 511 * 0.0039 * G0
    assert rec.clipped_s and rec.mask is not None
    # every sample beyond the range is masked; no masked sample is far inside it
    assert not np.any(rec.mask[over])
    assert np.all(np.abs(decay[~rec.mask]) > 0.9 * 511 * 0.0039 * G0)
    assert rec.clipped_s[-1][1] < 1.0 and any("clipped" in n for n in rec.notes)
    assert rec.summary()["clipped"]["count"] == len(rec.clipped_s)
    # quantised, slow and small: long runs of equal values (even at the peaks), not clipping
    quiet = _adxl(0.5 * np.sin(2 * np.pi * 2.0 * t) + 0.02 * np.sin(2 * np.pi * 31 * t))
    runs = np.diff(np.flatnonzero(np.diff(quiet) != 0))
    assert runs.max() >= 10  # many equal consecutive values
    rec = record_from_arrays(t, {"x": quiet})
    assert rec.clipped_s == () and rec.mask is None


# ---------------------------------------------------------------- bad input

def _raw(n, t0=1234.57, fs=1000.0):
    t = t0 + np.arange(n) / fs
    return ["#time,accel_x,accel_y,accel_z"] + [f"{a:.6f},{np.sin(a):.6f},0,9806.65"
                                                 for a in t]


def _with(rows, k, text):
    rows = list(rows)
    rows[k] = text
    return rows


BAD = {
    "empty.csv": ([], "empty file"),
    "header_only.csv": (["#time,accel_x,accel_y,accel_z"], "no data rows"),
    "nan.csv": (_with(_raw(500), 50, "1234.7,nan,0,0"), "accel_x: NaN"),
    "missing.csv": (_with(_raw(500), 60, "1234.7,0.1,0"), "line 61: 3 fields"),
    "word.csv": (_with(_raw(500), 70, "1234.7,0.1,zero,0"), "'zero' is not a number"),
    "unit.csv": (["t [s],a [V]"] + [f"{k / 100},{k % 7}" for k in range(200)], "'V'"),
    "short.csv": (_raw(40), "40 samples; at least 64"),
    "repeated.csv": (_with(_raw(500), 3, _raw(500)[2]), "(1234.571 then 1234.571)"),
}


@pytest.mark.parametrize("name", sorted(BAD))
def test_bad_input_one_line_naming_the_file(name, tmp_path):
    rows, needle = BAD[name]
    p = tmp_path / name
    p.write_text("\n".join(rows) + ("\n" if rows else ""))
    with pytest.raises(RecordError) as exc:
        read_record(p)
    msg = str(exc.value)
    assert len(msg.splitlines()) == 1 and name in msg and needle in msg, msg
    assert "np.float64" not in msg


def test_bad_daq_files_one_line(tmp_path):
    for name in ("broken.lvm", "broken.tdms", "broken.uff"):
        p = tmp_path / name
        p.write_text("not what the suffix says\n1,2,3\n")
        with pytest.raises(RecordError) as exc:
            read_record(p)
        assert name in str(exc.value) and len(str(exc.value).splitlines()) == 1
        (tmp_path / ("empty" + p.suffix)).write_bytes(b"")
        with pytest.raises(RecordError, match="empty file"):
            read_record(tmp_path / ("empty" + p.suffix))
