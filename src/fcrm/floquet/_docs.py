"""What the docstrings of fcrm.floquet share, worded once (`doc` fills the ``%(key)s`` lines)."""

from fcrm._docfill import docfill

_ARM = ('>>> import fcrm\n'
        '>>> from fcrm import floquet\n'
        '>>> rom = fcrm.build_rom(fcrm.load_config(overrides={"payload.mass": 0.05}), modes=1)')

doc = docfill(
    rom="rom : ReducedOrderModel\n    The N-mode model (`fcrm.rom.build_rom`).",
    # the excitation of the single-point functions: positional (f, a0) or a BaseMotion
    excitation=(
        "frequency_hz : float or BaseMotion, optional\n"
        "    Excitation frequency f [Hz] of Rx'' = a0 cos(2 pi f t), > 0.\n"
        "a0_m_s2 : float, optional\n"
        "    Axial base acceleration amplitude [m/s^2], >= 0.\n"
        "excitation : BaseMotion, optional\n"
        "    The periodic axial base acceleration instead of (frequency_hz, a0_m_s2), e.g.\n"
        "    ``fcrm.excitation.axial(a0_m_s2=25.0, frequency_hz=8.38)`` or a sum of "
        "commensurate\n"
        "    axial harmonics (period: their common period); may be passed in place of\n"
        "    frequency_hz. Lateral parts are ignored, a move is refused."),
    params="Parameters\n----------",
    # the Taylor integration settings
    steps=(
        "order : int, default DEFAULT_ORDER\n"
        "    Taylor order of the fixed-step integration.\n"
        "step_factor : float, default 1.0\n"
        "    > 1 shortens the steps (for convergence studies)."),
    # Examples: the one-mode 50 g arm, and with all the config's modes
    arm=_ARM,
    arm_all=_ARM.replace(", modes=1)", ")"),
    # Examples: a small chart of that arm about its 2 f1 tongue
    chart=('>>> import numpy as np\n' + _ARM + '\n'
           '>>> chart = floquet.stability_chart(rom, np.linspace(8.0, 9.0, 6), '
           '[0.0, 10.0, 20.0])'),
)
