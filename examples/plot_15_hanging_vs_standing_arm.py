"""
A hanging arm against a standing arm
====================================

The paper's arm neglects gravity. Mounted vertically, the arm's own weight and the payload
load it axially: hanging below its carriage it is in tension and stiffer, standing on it it
is compressed and softer, and a heavy enough payload buckles it. `fcrm.gravity` computes the
static equilibrium, the modes about it (the Galerkin model with five modes, and the FE model
with the geometric stiffness of the axial load as a second method) and the buckling load
(config key ``gravity.orientation``).

The frequency shift is, to first order, linear in the axial load: the hanging and the
standing arm move f^2 by the same amount in opposite directions. For the standing arm
f1^2 falls roughly as 1 - P / P_cr (the buckling and the first vibration mode are alike).
"""

import matplotlib.pyplot as plt
import numpy as np

import fcrm
from fcrm.gravity import buckling, modes_about_equilibrium

PAYLOAD_KG = 0.05
galerkin_hz, fem_hz = {}, {}
for orientation in ("none", "hanging", "standing"):
    cfg = fcrm.load_config(overrides={"payload.mass": PAYLOAD_KG,
                                      "gravity.orientation": orientation})
    galerkin_hz[orientation] = modes_about_equilibrium(cfg, "galerkin", modes=5,
                                                       count=3).frequencies_hz
    fem_hz[orientation] = modes_about_equilibrium(cfg, "fem", count=3).frequencies_hz
    print(f"{orientation:>8}: f = {np.round(galerkin_hz[orientation], 4)} Hz (Galerkin), "
          f"{np.round(fem_hz[orientation], 4)} Hz (FE)")

standing = fcrm.load_config(overrides={"payload.mass": PAYLOAD_KG,
                                       "gravity.orientation": "standing"})
bk = buckling(standing)
load_factor, critical_payload_kg = bk.load_factor, bk.critical_payload_kg
print(f"standing arm: buckling load factor {load_factor:.3f}, critical payload "
      f"{critical_payload_kg:.4f} kg")

# %%
# The standing arm's first frequency as the payload approaches the critical one
# -----------------------------------------------------------------------------
payloads_kg = np.array([0.05, 0.8, 1.5])
f1_standing = [modes_about_equilibrium(standing.with_overrides({"payload.mass": m}),
                                       "galerkin", modes=5, count=1).frequencies_hz[0]
               for m in payloads_kg]
fig, ax = plt.subplots(figsize=(6, 3.5))
ax.plot(payloads_kg, f1_standing, "o-", label="standing arm, Galerkin (5 modes)")
ax.axvline(critical_payload_kg, color="k", ls="--", label="critical payload (buckling)")
ax.set_xlabel("payload m_t [kg]")
ax.set_ylabel("f1 [Hz]")
ax.legend(fontsize=8)
plt.show()
