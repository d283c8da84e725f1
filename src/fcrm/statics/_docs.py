"""What the docstrings of fcrm.statics share, worded once (`doc` fills the ``%(key)s`` lines)."""

from fcrm._docfill import docfill

doc = docfill(
    # Examples: the two-mode 50 g arm
    rom2=('>>> import numpy as np\n'
          '>>> from fcrm import build_rom, load_config\n'
          '>>> rom = build_rom(load_config(overrides={"payload.mass": 0.05}), modes=2)'),
    # Examples: its first mode's backbone about the sag of the horizontal arm
    sagged=('>>> from fcrm import build_rom, load_config\n'
            '>>> from fcrm.statics import effective_backbone, expand_about_equilibrium\n'
            '>>> rom = build_rom(load_config(overrides={"payload.mass": 0.05}), modes=2)\n'
            '>>> sag = expand_about_equilibrium(rom, 0.0, -9.80665)  # horizontal arm: 1 g '
            'across it\n'
            '>>> bb = effective_backbone(sag, 1)'),
    # Examples: the 50 g arm standing upright (gravity compresses it)
    standing=('>>> from fcrm import load_config\n'
              '>>> cfg = load_config(overrides={"gravity.orientation": "standing", '
              '"payload.mass": 0.05})'),
    # Examples: a buckling record of the standing arm
    buckling=('>>> from fcrm.statics.loads import Buckling\n'
              '>>> b = Buckling(axial_m_s2=9.80665, load_factor=21.22, critical_payload_kg=1.7,\n'
              '...              payload_kg=0.05)'),
    # the Parameters of the buckling functions
    axial_load=("Parameters\n----------\n"
                "config : Config\n    The arm, its payload [kg] and ``gravity`` section.\n"
                "base_axial_m_s2 : float, default 0.0\n"
                "    Constant axial base acceleration [m/s^2]."),
    # the Parameters of the static load: gravity plus a constant base acceleration
    loads=("config : Config\n"
           "    The arm and its ``gravity`` section.\n"
           "base_axial_m_s2 : float, default 0.0\n"
           "    Constant axial base acceleration [m/s^2].\n"
           "base_lateral_m_s2 : float, default 0.0\n"
           "    Constant lateral base acceleration [m/s^2]."),
)
