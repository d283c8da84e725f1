"""Measured vibration in: accelerometer records -> spectra -> modes and damping (docs/measure.md).

    rec = read_record("raw_data_x.csv")   # Klipper raw / PSD CSV, generic CSV, LVM, TDMS, UFF 58
    ident = identify_modes(rec)           # .modes: frequency_hz, damping_ratio, SDs
"""

from fcrm.measure.modes import Mode, ModeIdentification, identify_modes
from fcrm.measure.record import (
    Record,
    RecordError,
    axis_name_from_path,
    read_record,
    record_from_arrays,
)
from fcrm.measure.spectra import Spectrum, detect_decay, periodogram, welch_psd

__all__ = ["Mode", "ModeIdentification", "Record", "RecordError", "Spectrum",
           "axis_name_from_path", "detect_decay", "identify_modes", "periodogram", "read_record",
           "record_from_arrays", "welch_psd"]
