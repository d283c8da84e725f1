"""Modes from Klipper resonance PSD files, on an independent generator and the shared real files.

The generator (not fcrm code): Klipper's TEST_RESONANCES in the time domain, at 3200 Hz (the
ADXL345 rate Klipper uses): the carriage's acceleration is a square wave of amplitude
accel_per_hz x f (75 mm/s^2 per Hz) swept from 5 Hz at 1 Hz/s to the sweep's end; the tool
head is base-driven through modes k (each mode's relative acceleration, the exact bilinear
transform of -s^2 / (s^2 + 2 zeta w s + w^2), along its own direction); the sensor is turned
(a rotation) with 3 % cross-axis leakage, sees white plus low-frequency (red) noise, and
Klipper's Welch PSD (Kaiser beta 6, segments of the next power of two >= 0.5 s, half overlap)
is written with scipy.signal.welch in Klipper's CSV format (%.1f Hz, %.3e (mm/s^2)^2/Hz).

Tolerances: a Klipper bin is 3200 / 2048 = 1.5625 Hz wide; the modal model fitted through the
window's kernel places a peak several bins wide to a fraction of a bin, so frequencies are
asked within 2 % (0.6 bin at 50 Hz, 1.3 bins at 100 Hz) and damping ratios of 0.1-0.3
(half-power widths of 6-30 bins at 50 Hz) within 30 %.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.signal import bilinear, lfilter, welch

from fcrm.measure import identify_modes, read_record

FS = 3200.0
REAL = Path(__file__).resolve().parents[2] / "shared" / "real" / "klipper" \
    / "rootiest-zippy-klipper_config"


def _rotation(yaw_deg: float, pitch_deg: float) -> np.ndarray:
    a, b = np.radians(yaw_deg), np.radians(pitch_deg)
    rz = np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])
    rx = np.array([[1, 0, 0], [0, np.cos(b), -np.sin(b)], [0, np.sin(b), np.cos(b)]])
    return rx @ rz


def klipper_file(path: Path, modes, *, f_end: float = 133.33, yaw: float = 0.0,
                 pitch: float = 0.0, seed: int = 0, shaper_columns: bool = False,
                 white: bool = False) -> Path:
    """Write a Klipper resonance CSV of a test along printer x. modes: (f [Hz], zeta,
    (cx, cy, cz)) with c the mode's relative-acceleration gain per unit base acceleration."""
    rng = np.random.default_rng(seed)
    if white:  # a broadband base excitation, cut at f_end
        n = int(60 * FS)
        spec = np.fft.rfft(rng.standard_normal(n))
        fr = np.fft.rfftfreq(n, 1 / FS)
        spec[(fr < 5) | (fr > f_end)] = 0
        ab = np.fft.irfft(spec * fr / 50.0, n)  # rising like Klipper's
    else:
        t = np.arange(0, f_end - 5.0, 1 / FS)
        freq = 5.0 + t  # 1 Hz/s
        phase = 2 * np.pi * np.cumsum(freq) / FS
        ab = 0.075 * freq * np.sign(np.sin(phase))  # m/s^2
    acc = np.zeros((3, ab.size))
    acc[0] = ab
    for f0, zeta, c in modes:
        w = 2 * np.pi * f0
        b, a = bilinear([-1.0, 0.0, 0.0], [1.0, 2 * zeta * w, w * w], FS)
        rel = lfilter(b, a, ab)
        acc += np.asarray(c, float)[:, None] * rel[None, :]
    mix = _rotation(yaw, pitch) @ (np.eye(3) + 0.03 * rng.standard_normal((3, 3)))
    sens = mix @ acc
    red = lfilter([1.0], [1.0, -0.995], rng.standard_normal((3, ab.size)), axis=1)
    sens += 0.02 * rng.standard_normal(sens.shape) + 0.01 * red
    nper = 1 << int(FS * 0.5 - 1).bit_length()
    f, p = welch(sens, FS, window=("kaiser", 6.0), nperseg=nper, noverlap=nper // 2,
                 detrend="constant", axis=-1)
    p = p * 1e6  # (mm/s^2)^2/Hz
    keep = f <= 200
    rows = np.column_stack([f[keep], p[0, keep], p[1, keep], p[2, keep], p[:, keep].sum(0)])
    head = "freq,psd_x,psd_y,psd_z,psd_xyz"
    if shaper_columns:
        head += ",zv(50.0),mzv(45.2),ei(55.1),2hump_ei(70.3),3hump_ei(88.0)"
        rows = np.column_stack([rows] + [rows[:, 4] * (0.1 + 0.1 * k) for k in range(5)])
    path.write_text(head + "\n" + "".join(
        f"{r[0]:.1f}," + ",".join(f"{v:.3e}" for v in r[1:]) + "\n" for r in rows))
    return path


def check(ident, modes, f_tol=0.02, z_tol=0.30):
    got = ident.modes
    assert len(got) == len(modes), [(m.frequency_hz, m.damping_ratio) for m in got]
    for m, (f0, zeta, _) in zip(got, sorted(modes), strict=True):
        assert abs(m.frequency_hz / f0 - 1) < f_tol, (m.frequency_hz, f0)
        assert abs(m.damping_ratio / zeta - 1) < z_tol, (m.damping_ratio, zeta)
        assert m.frequency_sd_hz > 0 and m.damping_sd > 0


def test_one_heavy_mode(tmp_path):
    modes = [(50.0, 0.2, (1.0, 0.0, 0.0))]
    ident = identify_modes(read_record(klipper_file(tmp_path / "resonances_x_1.csv", modes)))
    assert ident.method == "psd"
    check(ident, modes)


def test_two_close_modes_turned_sensor(tmp_path):
    """48 and 62 Hz (29 % apart), zeta 0.12 and 0.18, the sensor turned 35 deg and tilted
    20 deg: the x motion is spread over the three columns."""
    modes = [(48.0, 0.12, (1.0, 0.2, 0.0)), (62.0, 0.18, (0.8, -0.5, 0.3))]
    rec = read_record(klipper_file(tmp_path / "resonances_x_2.csv", modes, yaw=35, pitch=20,
                                   seed=1))
    check(identify_modes(rec), modes)


def test_three_modes_weak_one(tmp_path):
    modes = [(30.0, 0.1, (0.15, 0.0, 0.05)), (55.0, 0.25, (1.0, 0.0, 0.0)),
             (90.0, 0.12, (0.3, 0.4, 0.2))]
    rec = read_record(klipper_file(tmp_path / "resonances_x_3.csv", modes, yaw=-20, seed=2))
    check(identify_modes(rec), modes)


def test_band_end_cliff_no_mode(tmp_path):
    """A sweep ending at 100 Hz with the PSD still rising there (a mode above it): the cliff
    is not a mode, the mode inside the band is found."""
    modes = [(40.0, 0.15, (0.7, 0.0, 0.0)), (115.0, 0.1, (1.0, 0.0, 0.0))]
    rec = read_record(klipper_file(tmp_path / "resonances_x_4.csv", modes, f_end=100.0,
                                   seed=3))
    ident = identify_modes(rec)
    check(ident, modes[:1])


def test_shaper_columns_white_excitation(tmp_path):
    modes = [(45.0, 0.15, (1.0, 0.0, 0.0))]
    path = klipper_file(tmp_path / "calibration_data_x_5.csv", modes, shaper_columns=True,
                        white=True, seed=4)
    check(identify_modes(read_record(path)), modes)


@pytest.mark.parametrize("name, peak_hz", [("resonances_x_20220317_143228.csv", 58.3),
                                           ("resonances_y_20220317_143943.csv", 42.9)])
def test_real_klipper_files(name, peak_hz):
    """On the real printer files: a reported mode under the measured resonance (inside the
    half-power band of the psd_xyz peak, computed here from the file's own columns), the
    fitted model within 1.3 dB of the measured sum everywhere in the fitted band, no mode
    within the sweep's end cliff (above ~128 Hz in both files).

    A mode's frequency need not be the PSD's peak: on the X file the x column peaks at 58 Hz
    and the z column at 69 Hz, and the model reads the broad hump as one heavily damped mode at
    61.6 Hz whose interference with the direct term puts the sum's peak at 58 Hz."""
    path = REAL / name
    if not path.exists():
        pytest.skip(f"../shared/real absent: {path} not found")
    rec = read_record(path)
    ident = identify_modes(rec)
    assert ident.method == "psd" and ident.modes
    f = np.array([m.frequency_hz for m in ident.modes])
    assert np.all(np.diff(f) > 0) and [m.index for m in ident.modes] == list(range(1, f.size + 1))
    assert np.all(f < 125.0)
    assert all(0 < m.damping_ratio <= 0.3 for m in ident.modes)
    fb = rec.frequency_hz
    total = rec.channels["x"] + rec.channels["y"] + rec.channels["z"]
    k = int(np.argmax(total))
    assert abs(fb[k] - peak_hz) < 0.05  # the file is the one SOURCES.md describes
    a = b = k  # the contiguous half-power band around the peak
    while a > 0 and total[a - 1] >= total[k] / 2:
        a -= 1
    while b < total.size - 1 and total[b + 1] >= total[k] / 2:
        b += 1
    assert np.any((f >= fb[a]) & (f <= fb[b])), (f, fb[a], fb[b])
    d = ident.details
    band = (fb >= d["band_hz"][0]) & (fb <= d["band_hz"][1])
    model = d["model_psd"](d["found"][0], fb)
    assert np.max(np.abs(np.log(model[band] / d["psd"][band]))) < 0.3


def test_sub_bin_line_offset():
    """A line between bins, through the Kaiser-6 kernel computed here from its definition
    (|sum_n w_n e^{-2 pi i d n / N}|^2): its offset is recovered from the two flanking bins."""
    from fcrm.measure._psdline import line_offset

    n = 2048
    w = np.kaiser(n, 6.0)
    for delta in (-0.43, -0.1, 0.0, 0.27, 0.49):
        d = np.array([-1.0, 1.0]) - delta
        k = np.abs(np.exp(-2j * np.pi * np.outer(d, np.arange(n)) / n) @ w) ** 2
        assert abs(line_offset(3.0 * k[0], 3.0 * k[1]) - delta) < 2e-3


def test_result_independent_of_solver_tolerance(tmp_path, monkeypatch):
    """ftol/xtol 1e-5 and 1e-10 give the same modes (within a tenth of their SDs)."""
    import fcrm.measure._psdmodel as pm

    modes = [(48.0, 0.12, (1.0, 0.2, 0.0)), (62.0, 0.18, (0.8, -0.5, 0.3))]
    rec = read_record(klipper_file(tmp_path / "resonances_x_6.csv", modes, seed=5))
    got = []
    for tol in (1e-5, 1e-10):
        monkeypatch.setattr(pm, "FTOL", tol)
        got.append(identify_modes(rec).modes)
    assert len(got[0]) == len(got[1]) == 2
    for a, b in zip(*got, strict=True):
        assert abs(a.frequency_hz - b.frequency_hz) < 0.1 * a.frequency_sd_hz


def test_sub_bin_line_on_background():
    """A line through the Kaiser-6 kernel (computed here from its definition), its mirror
    image at -f folded in near 0 Hz, on a constant background of a tenth of its peak bin:
    the offset from the three bins around the peak."""
    from fcrm.measure._psdline import line_offset_background

    n = 2048
    w = np.kaiser(n, 6.0)

    def kern(d):
        return np.abs(np.exp(-2j * np.pi * np.outer(d, np.arange(n)) / n) @ w) ** 2

    j = np.array([-1.0, 0.0, 1.0])
    for i in (2, 3, 20):
        for delta in (-0.43, -0.1, 0.0, 0.27, 0.49):
            y = 3.0 * (kern(j - delta) + kern(2 * i + j + delta))
            y = y + 0.1 * y[1]
            assert abs(line_offset_background(y, i) - delta) < 2e-3
