"""fcrm.measure: records synthesised from fcrm's modal model (known frequencies, damping and
payload), identified back. The truth is the synthesis input, never the identifier's output."""

import numpy as np
import pytest

import fcrm
from fcrm.measure import identify_modes, read_record
from fcrm.measure.synthetic import tap_record

PAPER = {"payload.mass": 0.05}
ZETA = [0.01, 0.015, 0.02]


def _check(ident, truth_f, truth_z, n, f_tol, z_tol):
    assert len(ident.modes) >= n
    for m in ident.modes[:n]:
        k = m.index - 1
        f, z = truth_f[k], truth_z[k]
        assert abs(m.frequency_hz / f - 1) < f_tol, (m, f)
        assert abs(m.damping_ratio / z - 1) < z_tol, (m, z)
        assert abs(m.frequency_hz - f) < 3 * m.frequency_sd_hz, (m, f)
        assert abs(m.damping_ratio - z) < 3 * m.damping_sd, (m, z)


def test_tap_record_paper_arm(tmp_path):
    cfg = fcrm.load_config(overrides=PAPER)
    syn = tap_record(cfg, damping=ZETA)
    rec = read_record(syn.write_klipper(tmp_path / "tap.csv"))
    assert rec.format == "klipper-raw" and rec.axis == "x"
    assert rec.rate_hz == pytest.approx(3200, rel=1e-6)
    ident = identify_modes(rec, n_modes=3)
    assert ident.method == "decay"
    _check(ident, syn.frequencies_hz, syn.damping_ratios, 3, 0.005, 0.10)
    assert np.all(ident.frequencies_hz < 150)
