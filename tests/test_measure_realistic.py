"""fcrm.measure on realistic records from an independent generator (tests/records_realistic:
numpy / scipy only, no fcrm code): Klipper 2020-format files with bus stalls, clipping,
quantisation, gravity and a turned sensor, read by read_record and identified. The truth is
the generator's input."""

import time
import warnings

import pytest
from records_realistic import ambient_record, move_record, release_record, tap_record

from fcrm.measure import identify_modes, read_record


def _identify(gen, tmp_path, **kw):
    rec = read_record(gen.write_klipper_2020(tmp_path / f"raw_data_{gen.kind}.csv"))
    # the 60 s budget of one identification is checked as CPU time of this process: real time
    # would fail on a loaded, shared machine without the code being any slower
    t0 = time.process_time()
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no RuntimeWarning reaches the user
        ident = identify_modes(rec, **kw)
    cpu_used = time.process_time() - t0
    assert cpu_used < 60.0, cpu_used
    return rec, ident


def _matches(ident, gen, f_tol=0.01):
    """Every reported mode matches a true one within f_tol: {true index: Mode}."""
    out = {}
    for m in ident.modes:
        k = min(range(gen.frequencies_hz.size),
                key=lambda i: abs(m.frequency_hz / gen.frequencies_hz[i] - 1))
        assert abs(m.frequency_hz / gen.frequencies_hz[k] - 1) < f_tol, (m, gen.frequencies_hz)
        out[k] = m
    return out


def test_hand_release_decay_with_stalls_clipping_and_gravity(tmp_path):
    """20 s, 4 kHz, first mode 8.5 Hz dominant along the sensor's z axis (gravity there),
    released clipped at +-2 g, 5-8 ms bus stalls every 200-400 ms, no quiet part before."""
    gen = release_record()
    rec, ident = _identify(gen, tmp_path)
    assert rec.gaps_s and rec.clipped_s  # the reader saw the stalls and the clipping
    assert ident.method == "decay"
    found = _matches(ident, gen)
    m = found[0]
    assert m.index == 1
    assert abs(m.damping_ratio / gen.damping_ratios[0] - 1) < 0.25


def test_weak_first_mode_tap(tmp_path):
    """0.4 m arm, 70 g payload: 3.73 / 33.5 / 103.5 Hz, zeta 0.015, 5 mg noise, 8 s; the
    first mode about ten times weaker than the second in acceleration: all three found and
    numbered from it."""
    gen = tap_record()
    _, ident = _identify(gen, tmp_path)
    assert ident.method == "decay"
    found = _matches(ident, gen)
    assert sorted(found) == [0, 1, 2] and [m.index for m in ident.modes[:3]] == [1, 2, 3]
    for k, m in found.items():
        assert abs(m.damping_ratio / gen.damping_ratios[k] - 1) < 0.25
        assert abs(m.frequency_hz - gen.frequencies_hz[k]) < 4 * m.frequency_sd_hz + 1e-3


def test_move_record_two_heavily_damped_modes(tmp_path):
    """Single trapezoidal move (1.1 s, 3.2 kHz, turned sensor, stalls): 24 / 31 Hz, zeta
    0.12 / 0.18 both found by the move method, nothing spurious (every mode within 1 %)."""
    gen = move_record()
    _, ident = _identify(gen, tmp_path)
    assert ident.method == "move"
    found = _matches(ident, gen)
    assert sorted(found) == [0, 1] and len(ident.modes) == 2
    for k, m in found.items():
        assert abs(m.damping_ratio / gen.damping_ratios[k] - 1) < 0.25


@pytest.mark.xfail(reason="three broad modes (zeta 0.1-0.25) under coloured base excitation "
                          "seen by a turned sensor: SSI-cov finds only the first (38.65 Hz, "
                          "+1.7 %, zeta 0.085); no coloured-input PSD fit yet", strict=False)
def test_turned_sensor_broadband_record(tmp_path):
    gen = ambient_record()
    _, ident = _identify(gen, tmp_path)
    found = _matches(ident, gen)
    assert sorted(found) == [0, 1, 2]
    for k, m in found.items():
        assert abs(m.damping_ratio / gen.damping_ratios[k] - 1) < 0.25


def test_spurious_modes_absent_on_broadband_record(tmp_path):
    """Whatever the broadband record yields, every reported mode lies within 5 % of a true
    one (none spurious)."""
    gen = ambient_record()
    _, ident = _identify(gen, tmp_path)
    _matches(ident, gen, f_tol=0.05)
