"""What the docstrings of fcrm.gravity share, worded once (`doc` fills the ``%(key)s`` lines)."""

from fcrm._docfill import docfill

doc = docfill(
    # Examples: the two-mode paper arm lying horizontal (sagging under its weight)
    level=('>>> import fcrm\n'
           '>>> cfg = fcrm.load_config(overrides={"gravity.orientation": "horizontal",\n'
           '...                                   "model.modes": 2})'),
    # Examples: the same arm hanging (gravity along it, in tension)
    hanging=('>>> import fcrm\n'
             '>>> from fcrm.gravity import modes_about_equilibrium\n'
             '>>> hung = fcrm.load_config(overrides={"gravity.orientation": "hanging",\n'
             '...                                    "model.modes": 2})'),
    # the Parameters heading and the arm of the functions of a configured arm
    arm="Parameters\n----------\nconfig : Config\n    The arm, with ``[gravity]``.",
    # the constant base acceleration of a static load
    base_acc=("base_axial_m_s2 : float\n"
              "    Constant axial base acceleration [m/s^2] added to gravity (along the arm, "
              "clamp to\n"
              "    tip).\n"
              "base_lateral_m_s2 : float\n"
              "    Constant lateral base acceleration [m/s^2] added to gravity (along +w)."),
    buckles="Raises\n------\nConfigError\n    Naming gravity, if the arm buckles.",
)
