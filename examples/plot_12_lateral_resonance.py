"""
Forced (primary) resonance under lateral base vibration
=======================================================

A lateral base vibration Ry'' = a cos(2 pi f t) near the first natural frequency (a screw's
run-out at f_rot = f1, say) forces the arm directly. First-order multiple scales of mode 1
(`fcrm.perturbation.primary_resonance`) gives the Duffing-type response curve; direct
simulation of the nonlinear three-mode model to its periodic steady state
(`fcrm.simulate.steady_state`) checks it at a few frequencies. At this amplitude the
hardening is weak: the peak is close to the linear single-mode value
phi_1(L) f_1 a / (2 zeta omega_1^2) (checked in the test of this gallery).
"""

import matplotlib.pyplot as plt
import numpy as np

import fcrm
from fcrm import perturbation
from fcrm.simulate import steady_state

cfg = fcrm.load_config(overrides={"payload.mass": 0.05})
rom = fcrm.build_rom(cfg, modes=3)
a_m_s2 = 0.2
ms = perturbation.primary_resonance(rom, 1, a_m_s2)
peak_hz, peak_mm = ms.peak
print(f"multiple scales: peak {peak_mm:.3f} mm at {peak_hz:.4f} Hz "
      f"(f1 = {rom.natural_frequencies_hz[0]:.4f} Hz)")

check_hz = peak_hz + np.array([-0.04, -0.02, 0.0, 0.02, 0.04])
simulated_mm = []
for f in check_hz:
    ss = steady_state(rom, f, 0.0, lateral_amplitude_m_s2=a_m_s2, lateral_frequency_hz=f)
    assert ss.converged and ss.bounded, ss.status
    simulated_mm.append(ss.tip_amplitude_mm)
simulated_mm = np.array(simulated_mm)
curve = ms.branches[0]
ms_mm = np.interp(check_hz, curve.x, curve.tip_amplitude_mm)
for f, s, m in zip(check_hz, simulated_mm, ms_mm, strict=True):
    print(f"f = {f:.4f} Hz: {s:7.3f} mm (simulation), {m:7.3f} mm (multiple scales), "
          f"{100 * (m / s - 1):+.2f} %")

fig, ax = plt.subplots(figsize=(6, 3.5))
for b in ms.branches:
    ax.plot(b.x, b.tip_amplitude_mm, "C0-")
ax.plot(check_hz, simulated_mm, "C1o", label="steady state, simulation (3 modes)")
ax.plot([], [], "C0-", label="multiple scales, mode 1")
ax.set_xlabel("lateral excitation frequency f [Hz]")
ax.set_ylabel("tip amplitude [mm]")
ax.legend(fontsize=8)
plt.show()
