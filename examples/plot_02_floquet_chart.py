"""
A Floquet stability chart with combination tongues
==================================================

An axial base acceleration Rx'' = a0 cos(2 pi f t) modulates the arm's stiffness. The trivial
(straight) state loses stability inside tongues that open at f = 2 f_i / k (parametric
resonances of mode i, order k) and at the combination frequencies f_i + f_j. We compute the
exact Floquet multipliers of the linearised three-mode model on a grid (`fcrm.floquet`) and
label the unstable regions.

The lowest point of the principal tongue of mode 1 is compared with the first-order
multiple-scales threshold ``a0_c = 4 zeta omega_1^2 M_11 / |G_11|`` (`fcrm.perturbation`).
"""

import matplotlib.pyplot as plt
import numpy as np

import fcrm
from fcrm import floquet, perturbation

cfg = fcrm.load_config(overrides={"payload.mass": 0.05, "damping.ratio": 0.005})
rom = fcrm.build_rom(cfg, modes=3)
fn = rom.natural_frequencies_hz
print("natural frequencies [Hz]:", np.round(fn, 3))

# %%
# The chart
# ---------
# A geometric frequency grid resolves the narrow tongues of every mode.
freqs = np.geomspace(4.0, 250.0, 200)
a0 = np.linspace(0.0, 120.0, 61)
chart = floquet.stability_chart(rom, freqs, a0)
for region in chart.regions:
    print(f"unstable region {region.label:>8}: lowest at {region.frequency_hz:8.3f} Hz "
          f"(resonance {region.resonance_hz:8.3f} Hz)")
labels = sorted({r.label for r in chart.regions})

fig, ax = plt.subplots(figsize=(7, 4))
mesh = ax.pcolormesh(freqs, a0, np.log10(chart.max_multiplier.T), shading="nearest",
                     cmap="RdBu_r", vmin=-0.5, vmax=0.5)
ax.contour(freqs, a0, chart.max_multiplier.T, levels=[1.0], colors="k", linewidths=0.8)
for region in chart.regions:
    ax.annotate(region.label, (region.frequency_hz, a0[-1] * 0.9), ha="center", fontsize=8)
ax.set_xscale("log")
ax.set_xlabel("excitation frequency f [Hz]")
ax.set_ylabel("a0 [m/s^2]")
fig.colorbar(mesh, ax=ax, label="log10 max |mu|")
ax.set_title("Floquet chart, 3-mode arm, m_t = 0.05 kg (black: |mu| = 1)")
plt.show()

# %%
# The principal tongue of mode 1, refined
# ---------------------------------------
# On a fine grid around 2 f1 the chart's refined critical amplitude at its lowest point is
# the stability threshold; multiple scales predicts it to first order in the damping.
ms_a0c = perturbation.critical_a0(rom, mode=1)
fine = np.linspace(2 * fn[0] * 0.98, 2 * fn[0] * 1.02, 41)
tongue = floquet.stability_chart(rom, fine, np.linspace(0.0, 3 * ms_a0c, 31))
i_min = int(np.nanargmin(tongue.critical_a0))
floquet_a0c = float(tongue.critical_a0[i_min])
floquet_f_at_min = float(fine[i_min])
print(f"principal tongue of mode 1: a0_c = {floquet_a0c:.4f} m/s^2 at {floquet_f_at_min:.3f} Hz"
      f" (Floquet), {ms_a0c:.4f} m/s^2 at 2 f1 = {2 * fn[0]:.3f} Hz (multiple scales)")

fig, ax = plt.subplots(figsize=(6, 3.5))
ax.plot(fine, tongue.critical_a0, "o-", ms=3, label="Floquet (refined boundary)")
ax.axhline(ms_a0c, color="k", ls="--", label="multiple scales a0_c")
ax.set_xlabel("excitation frequency f [Hz]")
ax.set_ylabel("critical a0 [m/s^2]")
ax.legend()
plt.show()
