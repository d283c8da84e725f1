"""fcrm.measure: records synthesised from fcrm's modal model (known frequencies, damping and
payload), identified back. The truth is the synthesis input (fcrm.measure.synthetic: modal
superposition, each mode through its exactly discretised transfer function or in closed
form), never the identifier's output."""

import numpy as np
import pytest

import fcrm
from fcrm.identify import identify_payload
from fcrm.measure import identify_modes, read_record
from fcrm.measure.record import record_from_arrays
from fcrm.measure.synthetic import chirp_record, tap_record

ZETA = [0.01, 0.015, 0.02]
# the paper's arm with a 50 g payload (first mode 4.19 Hz) and a stiffer one (3 mm section,
# 100 g payload: 5.69, 50.4 Hz below the chirp's 150 Hz end)
ARMS = {"paper": {"payload.mass": 0.05},
        "stiff": {"payload.mass": 0.1, "beam.width": 0.0675, "beam.thickness": 0.003}}


def check_modes(ident, syn, n, f_tol, z_tol):
    """Frequencies within f_tol, damping within z_tol (relative), |z-scores| < 3."""
    assert len(ident.modes) >= n, ident.modes
    for m in ident.modes[:n]:
        f, z = syn.frequencies_hz[m.index - 1], syn.damping_ratios[m.index - 1]
        assert abs(m.frequency_hz / f - 1) < f_tol, (m, f)
        assert abs(m.damping_ratio / z - 1) < z_tol, (m, z)
        assert abs(m.frequency_hz - f) < 3 * m.frequency_sd_hz, (m, f)
        assert abs(m.damping_ratio - z) < 3 * m.damping_sd, (m, z)


def check_payload(cfg_true, ident, n):
    """The payload refitted from the identified frequencies (their SDs as weights) on the
    arm's config with a wrong initial payload: within 3 %, z-score < 3."""
    start = cfg_true.with_overrides({"payload.mass": 0.0})
    fit = identify_payload(start, list(ident.frequencies_hz[:n]),
                           frequency_sd_hz=list(ident.frequency_sds_hz[:n]))
    m_true = cfg_true.payload.mass
    assert abs(fit.mass / m_true - 1) < 0.03, fit
    assert abs(fit.mass - m_true) < 3 * fit.sd["mass"], fit
    return fit


@pytest.fixture(scope="module")
def paper_chirp():
    cfg = fcrm.load_config(overrides=ARMS["paper"])
    syn = chirp_record(cfg, damping=ZETA, seed=1)
    return cfg, syn, record_from_arrays(syn.time_s, {"x": syn.x, "y": syn.y, "z": syn.z})


def test_chirp_paper_arm(paper_chirp):
    """Klipper's test: time offset, gravity on z, 5 mg noise; three modes in the 1-150 Hz
    chirp; the first lies below 5 Hz (Klipper's own fit starts near 20 Hz). (The Klipper
    CSV path is tested on tap files: same reader, a 150 s file only costs parsing time.)"""
    cfg, syn, rec = paper_chirp
    assert rec.axis == "x" and "most dynamic" in rec.axis_reason
    assert rec.time_offset_s == pytest.approx(1234.5678)
    assert rec.rate_hz == pytest.approx(3200.0, rel=1e-9) and not rec.resampled
    assert rec.channels["z"].mean() == pytest.approx(9.80665, rel=1e-3)
    ident = identify_modes(rec, max_frequency_hz=150.0)
    assert ident.method == "spectrum" and len(ident.modes) == 3
    assert syn.frequencies_hz[0] < 5.0
    check_modes(ident, syn, 3, 0.005, 0.20)
    check_payload(cfg, ident, 3)


@pytest.mark.heavy
def test_chirp_stiffer_arm():
    cfg = fcrm.load_config(overrides=ARMS["stiff"])
    syn = chirp_record(cfg, damping=ZETA, seed=2)
    rec = record_from_arrays(syn.time_s, {"x": syn.x, "y": syn.y, "z": syn.z})
    ident = identify_modes(rec, method="spectrum")
    assert syn.frequencies_hz[2] > 150  # the third mode is above the chirp: not reported
    assert len(ident.modes) == 2
    check_modes(ident, syn, 2, 0.005, 0.20)
    check_payload(cfg, ident, 2)


@pytest.mark.parametrize("arm", sorted(ARMS))
def test_tap_records(arm, tmp_path):
    """Klipper raw CSV (time offset, mm/s^2, gravity on z, 5 mg noise) of a tip tap."""
    cfg = fcrm.load_config(overrides=ARMS[arm])
    syn = tap_record(cfg, damping=ZETA, seed=3)
    rec = read_record(syn.write_klipper(tmp_path / "raw_data_x.csv"))
    assert rec.format == "klipper-raw" and rec.axis == "x" and not rec.resampled
    assert rec.time_offset_s == pytest.approx(1234.5678)
    assert rec.rate_hz == pytest.approx(3200.0, rel=1e-6)
    assert rec.channels["z"].mean() == pytest.approx(9.80665, rel=1e-3)
    ident = identify_modes(rec)
    assert ident.method == "decay"
    check_modes(ident, syn, 3, 0.005, 0.10)
    check_payload(cfg, ident, 3)


def test_low_first_mode_heavy_payload():
    """A 150 g payload on the paper's arm: first mode at 2.75 Hz, 1.75 Hz above the chirp's
    start, where the chirp's own spectral (Fresnel) ripple distorts the narrow peak: the
    frequency is still within 0.5 %, the damping within 30 % and within 3 SDs."""
    cfg = fcrm.load_config(overrides={"payload.mass": 0.15})
    syn = chirp_record(cfg, damping=0.01, seed=4, f_stop_hz=60.0)  # 60 s: 3 bins per width
    assert syn.frequencies_hz[0] < 3.0
    rec = record_from_arrays(syn.time_s, {"x": syn.x})
    ident = identify_modes(rec, n_modes=1)
    check_modes(ident, syn, 1, 0.005, 0.30)


def test_generic_csv_in_g_and_axis_choice(tmp_path):
    cfg = fcrm.load_config(overrides=ARMS["paper"])
    syn = tap_record(cfg, damping=ZETA, seed=5, duration_s=4.0)
    path = syn.write_generic(tmp_path / "tap_g.csv", units="g")
    rec = read_record(path, columns="t,acc", units="g")
    assert rec.format == "generic" and rec.axis == "acc"
    assert np.allclose(rec.channels["acc"], syn.x, rtol=1e-6, atol=1e-6)
    check_modes(identify_modes(rec, n_modes=2), syn, 2, 0.005, 0.10)
    # motion on y: y is the channel with the most dynamic energy
    rec2 = record_from_arrays(syn.time_s, {"x": syn.y, "y": syn.x, "z": syn.z})
    assert rec2.axis == "y" and "most dynamic energy" in rec2.axis_reason


def test_klipper_psd_file(paper_chirp, tmp_path):
    """Klipper's PSD CSV (its 1.56 Hz Welch bins, its %.1f / %.3e printing): the three modes
    below the chirp's end are found within their (bin-limited) SDs."""
    from fcrm.measure import welch_psd

    _, syn, rec = paper_chirp
    psd = {a: welch_psd(rec, klipper=True, axis=a) for a in "xyz"}
    f = psd["x"].frequency_hz
    keep = f <= 200
    rows = np.column_stack([f] + [1e6 * psd[a].psd for a in "xyz"]
                           + [1e6 * sum(psd[a].psd for a in "xyz")])[keep]
    out = tmp_path / "calibration_data_x.csv"
    out.write_text("freq,psd_x,psd_y,psd_z,psd_xyz\n" + "".join(
        f"{r[0]:.1f}," + ",".join(f"{v:.3e}" for v in r[1:]) + "\n" for r in rows))
    prec = read_record(out)
    assert prec.format == "klipper-psd" and prec.axis == "x" and prec.is_psd
    ident = identify_modes(prec, max_frequency_hz=150.0)
    assert ident.method == "psd" and len(ident.modes) == 3
    for m in ident.modes:  # numbered right: the 4.19 Hz mode, under 3 bins, is found
        f_true = syn.frequencies_hz[m.index - 1]
        assert abs(m.frequency_hz / f_true - 1) < 0.02
        assert abs(m.frequency_hz - f_true) < 3 * m.frequency_sd_hz
        assert m.damping_sd >= m.damping_ratio  # a PSD file does not resolve damping
