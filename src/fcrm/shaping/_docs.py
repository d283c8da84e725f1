"""What the docstrings of fcrm.shaping share, worded once (`doc` fills the ``%(key)s`` lines)."""

from fcrm._docfill import docfill

# Examples: one resonance at 50 Hz (damping ratio 0.1) on 1 Hz bins, as a scored PSD
_PEAK50 = (
    '>>> import numpy as np\n'
    '>>> f = np.arange(0.0, 200.0, 1.0)\n'
    '>>> p = 1.0 / ((1 - (f / 50.0) ** 2) ** 2 + (0.2 * f / 50.0) ** 2)')

doc = docfill(
    # Examples: the modes of the 50 g arm
    ms=(
        '>>> import fcrm\n'
        '>>> from fcrm.shaping import model_modes\n'
        '>>> ms = model_modes(fcrm.load_config(overrides={"payload.mass": 0.05}))'),
    # the Parameters of the functions of a pulse train (t_s, a)
    pulses=(
        'Parameters\n'
        '----------\n'
        't_s : array_like\n'
        '    Pulse times [s].\n'
        'a : array_like\n'
        '    Pulse amplitudes [-].'),
    # the Parameters of the functions of an identification
    ident_param=(
        'Parameters\n'
        '----------\n'
        'ident : ModeIdentification\n'
        '    The result of `identify_record`.'),
    # Examples: a short synthetic tap test of the 50 g arm, identified
    tap_ident=(
        '>>> import fcrm\n'
        '>>> cfg = fcrm.load_config(overrides={"payload.mass": 0.05})\n'
        '>>> from fcrm.measure.synthetic import tap_record\n'
        '>>> from fcrm.shaping import identify_record\n'
        '>>> tap = tap_record(cfg, duration_s=4.0, rate_hz=400.0, modes=3)  # a short tap test\n'
        '>>> import tempfile, pathlib\n'
        '>>> with tempfile.TemporaryDirectory() as d:  # the record as Klipper writes it\n'
        '...     ident = identify_record(tap.write_klipper(pathlib.Path(d) / "raw_data_x.csv"),\n'
        '...                             n_modes=1)'),
    # the design rule's inputs (evaluate, candidate)
    design_params=(
        'sets : sequence of ModeSet\n'
        '    One (one payload, or a record) or several (a payload range, increasing payload).\n'
        'matters : numpy.ndarray of bool\n'
        '    (N,): the modes that matter (``ModeSet.mattering``).\n'
        'tolerance : float\n'
        '    Largest residual vibration V [-] allowed on a mode that matters.\n'
        'scv_mm_s : float\n'
        '    Square-corner velocity [mm/s] of the smoothing figures.\n'
        'max_smoothing_mm : float\n'
        '    Smoothing limit [mm] of the maximum acceleration.'),
    # Klipper's smoothing limit (Shaper.max_accel, max_acceleration)
    smoothing_params=(
        'scv_mm_s : float\n'
        '    Square-corner velocity [mm/s].\n'
        'max_smoothing_mm : float\n'
        '    Smoothing limit [mm], > 0.'),
    # Examples: one PSD peak at 50 Hz (`_PEAK50`); with Klipper's pick for it
    peak50=_PEAK50,
    peak50_pick=(
        f'{_PEAK50}\n'
        '>>> from fcrm.shaping import klipper_pick\n'
        '>>> kp = klipper_pick(f, p)'),
    # Examples: one PSD peak at 50 Hz (`_PEAK50`) and the spectrum design (standard types only)
    peak50_design=(
        f'{_PEAK50}\n'
        '>>> from fcrm.shaping import design_for_spectrum\n'
        '>>> d = design_for_spectrum(f, p, convolutions=False, si=False)'),
)
