"""
Identification from a Klipper accelerometer record
==================================================

Klipper records an accelerometer on the tool with ``ACCELEROMETER_MEASURE`` into a raw CSV
(``#time,accel_x,accel_y,accel_z`` in mm/s^2). We make such a record of a tap test on the
paper's arm carrying a payload of 0.073 kg that we pretend not to know
(`fcrm.measure.synthetic.tap_record`: the exact linear response of the arm's first eight
modes to a 1 ms half-sine tap at the tip, sensor noise 0.005 g rms, 1 % damping), write it in
Klipper's format, and then:

* read it (`fcrm.measure.read_record`: format detection, units to SI, the excited axis),
* identify the first three modes with their standard deviations
  (`fcrm.measure.identify_modes`: the free decay after the tap),
* fit the payload to the identified frequencies (`fcrm.identify.identify_payload`, weighted by
  their standard deviations).
"""

import tempfile
from pathlib import Path

import matplotlib.pyplot as plt

import fcrm
from fcrm.identify import identify_payload
from fcrm.measure import identify_modes, read_record
from fcrm.measure.synthetic import tap_record

TRUE_PAYLOAD_KG = 0.073
arm = fcrm.load_config(overrides={"payload.mass": TRUE_PAYLOAD_KG})
synthetic = tap_record(arm, damping=0.01)

with tempfile.TemporaryDirectory() as tmp:
    path = synthetic.write_klipper(Path(tmp) / "raw_data_x.csv")
    record = read_record(path)
print(f"record: {record.summary()['format']}, {record.duration_s:.1f} s at "
      f"{record.rate_hz:.0f} Hz, axis {record.axis} ({record.axis_reason})")

ident = identify_modes(record, n_modes=3)
frequencies_hz = [m.frequency_hz for m in ident.modes]
frequency_sd_hz = [m.frequency_sd_hz for m in ident.modes]
damping_ratios = [m.damping_ratio for m in ident.modes]
for m in ident.modes:
    print(f"mode {m.index}: f = {m.frequency_hz:9.4f} +- {m.frequency_sd_hz:.1e} Hz, "
          f"zeta = {m.damping_ratio:.4f} +- {m.damping_sd:.1e} ({ident.method} fit)")

fit = identify_payload(fcrm.load_config(), frequencies_hz, frequency_sd_hz=frequency_sd_hz)
fitted_payload_kg = fit.mass
print(f"fitted payload: {fit.mass:.5f} +- {fit.sd['mass']:.1e} kg")

# %%
# The identification, drawn by the result object
# ----------------------------------------------
ax = ident.plot()
ax.set_title("tap test: the identified modes")
plt.show()
