"""
A nearly square arm: where its planar motion whirls
===================================================

A 19.5 x 20 x 1.5 mm aluminium tube, 0.8 m long, with a 0.1 kg payload: its out-of-plane
bending is 2 % softer than the in-plane one. Shaken along its axis near twice its first
frequency, it answers in the plane of the excitation's tongue, and above an amplitude that
planar motion is unstable against out-of-plane perturbations: the arm whirls and hands its
motion to the softer plane. (A perfectly square arm cannot whirl under axial excitation: the
angular momentum about its axis decays.)

The chart comes from the multiple-scales modulation equations of the one-to-one resonance
(`fcrm.whirl.whirl_boundary_multiple_scales`, milliseconds per point); two points on either
side of the onset at 40.2 Hz are checked against the Floquet multipliers of the integrated
planar orbit (`fcrm.whirl.whirl_multipliers`).
"""

import matplotlib.pyplot as plt
import numpy as np

from fcrm import load_config
from fcrm.whirl import one_to_one, whirl_boundary_multiple_scales, whirl_multipliers

cfg = load_config(overrides={
    "beam.section": "rect_tube", "beam.width": 0.0195, "beam.height": 0.02,
    "beam.wall": 0.0015, "beam.material": "aluminium_6061", "beam.length": 0.8,
    "payload.mass": 0.1, "damping.ratio": 0.003})
eq = one_to_one(cfg)
f_in, f_out = eq.omega_rad_s / (2 * np.pi)
print(f"first bending frequencies: {f_in:.3f} Hz in-plane, {f_out:.3f} Hz out-of-plane")

chart = whirl_boundary_multiple_scales(cfg, np.linspace(39.9, 40.8, 46),
                                       np.linspace(150.0, 450.0, 61))
onset = eq.onset_a0(40.2, 450.0)
print(f"at 40.2 Hz the planar motion whirls from a0 = {onset:.1f} m/s^2 (multiple scales)")
below = whirl_multipliers(cfg, 40.2, 0.985 * onset, modes=1, initial_tip_m=0.05)
above = whirl_multipliers(cfg, 40.2, 1.03 * onset, modes=1, initial_tip_m=0.05)
print(f"Floquet of the integrated orbit: |mu| = {below['max_multiplier']:.4f} at "
      f"{0.985 * onset:.1f} m/s^2, {above['max_multiplier']:.4f} at {1.03 * onset:.1f} m/s^2")

ax = chart.plot()
ax.plot([40.2], [onset], "r*", ms=10, label="onset at 40.2 Hz")
ax.legend(fontsize=8)
plt.show()
