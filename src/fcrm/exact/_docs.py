"""Numpydoc text that the simulations of both models share, worded once.

Used by fcrm.exact.simulate and by fcrm.simulate (core, steady, sweep) through
`fcrm._docfill.docfill`: it lives here because fcrm.simulate may import fcrm.exact, not the
other way round.
"""

from __future__ import annotations

from fcrm._docfill import FRAGMENTS

SIMULATION_FRAGMENTS: dict[str, str] = {
    # the first Parameter of fcrm.simulate's entry points (the exact-model note: its __init__)
    "arm_model": "rom : ReducedOrderModel or ExactModel\n"
                 "    The arm model (see the note on the exact model below).",
    # the initial state of a run
    "start": "q0 : numpy.ndarray, optional\n    Initial modal coordinates [m kg^0.5] (default: "
             "initial_tip_m in mode 1's shape).\nqd0 : numpy.ndarray, optional\n"
             "    Initial modal velocities [m kg^0.5 / s] (default: at rest).\n"
             "initial_tip_m : float\n"
             "    Initial tip deflection [m] in mode 1's shape, unless q0 is given.",
    # the first fields of a time history
    "history": "t : numpy.ndarray\n    Sample times (nt,) [s].\nq : numpy.ndarray\n"
               "    Modal coordinates (nt, N) [m kg^0.5].\nqd : numpy.ndarray\n"
               "    Modal velocities (nt, N) [m kg^0.5 / s].",
    # the tip_deflection_mm property of a time history
    "returns_tip_mm": "Returns\n-------\nnumpy.ndarray\n    1e3 * tip_deflection_m (nt,) [mm].",
    # plot() of a steady state: one point, or a cross when unbounded
    "point_plot": (
        "Unbounded: a red cross on the axis.\n\nParameters\n----------\n" + FRAGMENTS["ax"]
        + "\ncolor : str, optional\n    Marker colour.\nlabel : str, optional\n"
        "    Legend label.\n\n" + FRAGMENTS["returns_axes"]),
}
