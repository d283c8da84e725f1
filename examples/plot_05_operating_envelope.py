"""
The operating envelope of an axis
=================================

At traverse speed v the screw (lead 10 mm) turns at f_rot = v / lead. A mechanism gap that
knocks the arm axially once per revolution (modelled as a 40 m/s^2 axial harmonic of order 1,
about twice the parametric threshold of mode 1), the motor's commutation ripple and a lateral
run-out make up the drive's spectrum. `fcrm.envelope.operating_envelope` finds, per payload,
the forbidden speed bands where the straight arm is unstable, labels them with the resonance
that opens them, and the ripple margin elsewhere.

The principal band of mode 1 lies around v* = 2 f1 lead (the knock at twice the first natural
frequency); it moves to lower speed and widens as the payload lowers f1.
"""

import matplotlib.pyplot as plt
import numpy as np

import fcrm
from fcrm.envelope import operating_envelope

cfg = fcrm.load_config(overrides={"drive.harmonics": [
    {"order": 1, "acceleration": 40.0},
    {"order": 2, "reference": "electrical", "speed_ripple": 0.005},
    {"order": 1, "direction": "lateral", "acceleration": 0.2},
]})
speeds = np.linspace(0.04, 0.2, 33)  # m/s
payloads = [0.0, 0.05, 0.1]  # kg
env = operating_envelope(cfg, speeds, payloads)

bands = {}
for band in env.forbidden_bands:
    print(f"m_t = {band['payload_kg']:.2f} kg: forbidden {band['speed_min_m_s']:.4f} .. "
          f"{band['speed_max_m_s']:.4f} m/s, {band['label']}, "
          f"peak multiplier {band['max_multiplier']:.3f}")
    bands[band["payload_kg"]] = (band["speed_min_m_s"], band["speed_max_m_s"])

fig, ax = plt.subplots(figsize=(7, 3.5))
for j, m in enumerate(payloads):
    ax.semilogy(speeds, env.margin[:, j], label=f"m_t = {m:g} kg")
ax.axhline(1.0, color="k", lw=0.8)
ax.set_xlabel("traverse speed v [m/s]")
ax.set_ylabel("ripple margin [-] (< 1: unstable)")
ax.legend(fontsize=8)
plt.show()
