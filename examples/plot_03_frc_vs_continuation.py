"""
Multiple-scales frequency response against continuation
=======================================================

The principal parametric resonance of mode 1 (excitation near twice its natural frequency)
at 1.5 times the stability threshold, for the paper's arm with a 0.05 kg payload and two
modes. Two independent methods:

* first-order multiple scales of mode 1 alone (`fcrm.perturbation.frequency_response`):
  closed-form branches of the averaged equations;
* pseudo-arclength continuation of harmonic-balance solutions of the full two-mode model
  with Hill stability (`fcrm.continuation.trace_parametric_resonance`).

Both find the tongue boundaries (pitchfork / branch points of the trivial state) and the
hardening branch born at the lower one; the continuation stops at a tip amplitude of L/2.
"""

import matplotlib.pyplot as plt
import numpy as np

import fcrm
from fcrm import perturbation
from fcrm.continuation import HarmonicBalance, trace_parametric_resonance

cfg = fcrm.load_config(overrides={"payload.mass": 0.05})
rom = fcrm.build_rom(cfg, modes=2)
a0 = 1.5 * perturbation.critical_a0(rom, mode=1)  # m/s^2
freqs = np.linspace(8.2, 8.6, 401)

ms = perturbation.frequency_response(rom, 1, a0, freqs)
hb = trace_parametric_resonance(rom, 1, a0, (8.2, 8.6), method=HarmonicBalance(harmonics=5))

ms_boundaries_hz = sorted(f for f, _ in ms.bifurcations)
hb_boundaries_hz = sorted(p.parameter for p in hb.special_points if p.type == "branch_point")
print(f"a0 = {a0:.3f} m/s^2")
print("tongue boundaries [Hz]: multiple scales", np.round(ms_boundaries_hz, 4),
      " continuation", np.round(hb_boundaries_hz, 4))

# %%
# Tip amplitude on the stable (upper) branch
# ------------------------------------------
upper_ms = next(b for b in ms.branches if b.name == "upper")
upper_hb = next(b for b in hb.branches[1:] if b.parameter[0] < np.mean(hb_boundaries_hz))
check_hz = np.array([8.30, 8.31, 8.32])
order = np.argsort(upper_hb.parameter)
ms_tip_mm = np.interp(check_hz, upper_ms.x, upper_ms.tip_amplitude_mm)
hb_tip_mm = np.interp(check_hz, upper_hb.parameter[order], upper_hb.tip_amplitude_mm[order])
for f, a, b in zip(check_hz, ms_tip_mm, hb_tip_mm, strict=True):
    print(f"f = {f:.2f} Hz: tip amplitude {a:7.2f} mm (multiple scales), {b:7.2f} mm "
          f"(harmonic balance), difference {100 * (a / b - 1):+.1f} %")

fig, ax = plt.subplots(figsize=(6.5, 4))
for b in ms.branches:
    y = np.where(b.tip_amplitude_mm > 0.5e3 * cfg.beam.length, np.nan, b.tip_amplitude_mm)
    ax.plot(b.x, np.where(b.stable, y, np.nan), "C0-")
    ax.plot(b.x, np.where(b.stable, np.nan, y), "C0--")
for b in hb.branches:
    ax.plot(b.parameter, np.where(b.stable, b.tip_amplitude_mm, np.nan), "C1.", ms=3)
    ax.plot(b.parameter, np.where(b.stable, np.nan, b.tip_amplitude_mm), "C1x", ms=3)
ax.plot([], [], "C0-", label="multiple scales (solid stable, dashed unstable)")
ax.plot([], [], "C1.", label="harmonic balance, 2 modes (dots stable, x unstable)")
ax.set_xlabel("excitation frequency f [Hz]")
ax.set_ylabel("tip amplitude [mm]")
ax.legend(fontsize=8)
plt.show()
