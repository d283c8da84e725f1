"""The setups the Examples of fcrm.measure share, worded once (`doc` fills ``%(ex_tap)s``,
``%(ex_sine)s``, ``%(ex_ident)s`` lines in)."""

from fcrm._docfill import docfill

doc = docfill(
    # a 3 s record of a 20 Hz tap with noise, as `record_from_arrays` takes it
    tap=(
        '>>> import numpy as np\n'
        '>>> from fcrm.measure.record import record_from_arrays\n'
        '>>> t = np.arange(0.0, 3.0, 1e-3)  # 3 s at 1 kHz; a tap at 0.5 s rings at 20 Hz\n'
        '>>> w, z = 2 * np.pi * 20.0, 0.01\n'
        '>>> tap = np.exp(-z * w * (t - 0.5)) * np.sin(w * np.sqrt(1 - z * z) * (t - 0.5))\n'
        '>>> noise = 1e-2 * np.random.default_rng(0).standard_normal(t.size)\n'
        '>>> rec = record_from_arrays(t, {"x": np.where(t > 0.5, 1e3 * tap, 0.0) + noise})'),
    # the Welch PSD of 4 s of a 20 Hz, 1 m/s^2 sine
    sine=(
        '>>> import numpy as np\n'
        '>>> from fcrm.measure import welch_psd\n'
        '>>> from fcrm.measure.record import record_from_arrays\n'
        '>>> t = np.arange(0.0, 4.0, 1e-3)  # 4 s at 1 kHz of a 20 Hz, 1 m/s^2 vibration\n'
        '>>> rec = record_from_arrays(t, {"x": np.sin(2 * np.pi * 20.0 * t)})\n'
        '>>> spec = welch_psd(rec, segment_s=1.0)'),
    # one identified mode, built directly
    ident=(
        '>>> from fcrm.measure import Mode, ModeIdentification\n'
        '>>> mode = Mode(1, 20.0, 1e-4, 0.01, 5e-6)\n'
        '>>> ident = ModeIdentification((mode,), "decay", {"format": "generic", "axis": "x"})'),
)
