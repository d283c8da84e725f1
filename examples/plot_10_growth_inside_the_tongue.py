"""
Growth inside the instability tongue: simulation, Floquet, multiple scales
==========================================================================

Excited axially at twice its first natural frequency with three times the threshold
amplitude, the straight arm is unstable: a small deflection grows as exp(lambda t). Three
independent ways to get lambda:

* direct time integration of the nonlinear three-mode model from a 10 nm tip deflection
  (`fcrm.simulate.simulate`, DOP853 at rtol 1e-10), fitting the growth of the peaks while
  the motion is still linear;
* the largest Floquet exponent of the linearised model, ``f ln max |mu|``
  (`fcrm.floquet.max_exponent`);
* first-order multiple scales at exact resonance: lambda = a0 g / (4 omega_1) - zeta omega_1,
  g = G_11 / M_11 (checked in the test of this gallery).
"""

import matplotlib.pyplot as plt
import numpy as np

import fcrm
from fcrm import floquet, perturbation
from fcrm.simulate import simulate

cfg = fcrm.load_config(overrides={"payload.mass": 0.05})
rom = fcrm.build_rom(cfg, modes=3)
f_hz = 2 * rom.natural_frequencies_hz[0]
a0_m_s2 = 3 * perturbation.critical_a0(rom, mode=1)

run = simulate(rom, 6.0, axial=(a0_m_s2, f_hz), initial_tip_m=1e-8, dt_s=1e-3, rtol=1e-10)
assert run.bounded, run.status
t, w = run.t, np.abs(run.tip_deflection_m)
peaks = np.nonzero((w[1:-1] > w[:-2]) & (w[1:-1] >= w[2:]))[0] + 1
peaks = peaks[t[peaks] > 2.0]  # past the start-up transient of the higher modes
simulated_rate = float(np.polyfit(t[peaks], np.log(w[peaks]), 1)[0])
floquet_rate = floquet.max_exponent(rom, f_hz, a0_m_s2)
print(f"f = {f_hz:.4f} Hz, a0 = {a0_m_s2:.3f} m/s^2")
print(f"growth rate: {simulated_rate:.5f} 1/s (simulation), {floquet_rate:.5f} 1/s (Floquet)")
print(f"tip deflection grew from 10 nm to {1e9 * w.max():.1f} nm in {t[-1]:.0f} s")

fig, ax = plt.subplots(figsize=(6.5, 3.5))
ax.semilogy(t, w, lw=0.5, label="|tip deflection|, simulation")
ax.semilogy(t, w[peaks[0]] * np.exp(floquet_rate * (t - t[peaks[0]])), "k--",
            label="exp(lambda t), Floquet exponent")
ax.set_xlabel("time t [s]")
ax.set_ylabel("|w(L, t)| [m]")
ax.legend(fontsize=8)
plt.show()
