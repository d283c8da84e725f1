"""A real record: a steel cantilever (759 x 50.66 x 5.14 mm) struck by hand, IEPE
accelerometer, NI-9234, LabVIEW .lvm (../shared/real/SOURCES.md). Its published first three
modes: 6.62, 41.4 and 117.5 Hz."""

import warnings
from pathlib import Path

import pytest

from fcrm.measure import identify_modes, read_record

LVM = (Path(__file__).resolve().parents[2] / "shared" / "real" / "cantilever"
       / "PujaChowdhury-steel-cantilever" / "timeseries_data.lvm")
PUBLISHED_HZ = (6.62, 41.4, 117.5)


@pytest.fixture(scope="module")
def ident():
    if not LVM.is_file():
        pytest.skip(f"../shared/real absent: {LVM} not found (real records are read in place)")
    rec = read_record(LVM)  # the LabVIEW reader must read it: a failure here is a failure
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        return identify_modes(rec)


def test_published_modes_found(ident):
    """Each published mode within 1.5 %, numbered 1-3, as a free decay."""
    assert ident.method == "decay"
    for k, f in enumerate(PUBLISHED_HZ):
        m = ident.modes[k]
        assert m.index == k + 1
        assert abs(m.frequency_hz / f - 1) < 0.015, (m, f)
        assert 0 < m.damping_ratio < 0.05 and m.damping_sd < m.damping_ratio


def test_no_spurious_mode_between_published_ones(ident):
    below = [m.frequency_hz for m in ident.modes if m.frequency_hz < 1.015 * PUBLISHED_HZ[-1]]
    assert len(below) == 3, below
