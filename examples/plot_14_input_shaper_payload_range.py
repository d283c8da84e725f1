"""
An input shaper for a payload range
===================================

An input shaper convolves the commanded acceleration with a short train of pulses so that the
vibration each pulse starts in a mode cancels; Klipper, RepRapFirmware and Marlin use them.
The arm's first mode falls from 7.09 Hz to 3.26 Hz as the payload grows from 0 to 0.1 kg, so a
shaper tuned at one payload leaves vibration at the others. `fcrm.shaping.design_shapers`
builds every standard type (ZV, MZV, ZVD, EI, 2- and 3-hump EI) and a specified-insensitivity
(SI) shaper for the modes that matter over the whole range, and recommends the shortest one
that keeps the residual vibration V (Singer & Seering's percentage vibration) at or below
5 % on every mode that matters, at every payload of the range.

Finally a lateral move of the nonlinear arm at 0.05 kg is simulated unshaped and with the
recommended shaper (`fcrm.simulate.base_motion.shaped_move`).
"""

import matplotlib.pyplot as plt
import numpy as np

import fcrm
from fcrm.shaping import design_shapers, model_modes, standard_shaper
from fcrm.simulate import point_to_point, simulate
from fcrm.simulate.base_motion import shaped_move

cfg = fcrm.load_config()  # 1 % damping
payloads_kg = np.linspace(0.0, 0.1, 6)
design = design_shapers([model_modes(cfg, payload_kg=m) for m in payloads_kg])
print(f"{'candidate':>42} {'duration [ms]':>14} {'worst V mode 1':>15} {'mode 2':>7}  meets 5 %")
for c in design.candidates:
    v = [r["vibration"] for r in c.residual[:2]]
    print(f"{c.shaper.label():>42} {1e3 * c.shaper.duration_s:14.1f} {100 * v[0]:14.2f}% "
          f"{100 * v[1]:6.2f}%  {c.meets}")
robust = design.recommended.shaper
print(f"recommended: {robust.label()}, {1e3 * robust.duration_s:.1f} ms")

# %%
# A ZV shaper tuned at 0.05 kg, used over the range
# -------------------------------------------------
f1_nominal = model_modes(cfg, payload_kg=0.05).frequencies_hz[0]
zv = standard_shaper("zv", f1_nominal, 0.01)
dense_kg = np.linspace(0.0, 0.1, 21)
f1_dense = np.array([model_modes(cfg, payload_kg=m).frequencies_hz[0] for m in dense_kg])
zv_worst = float(np.max(zv.vibration(f1_dense, 0.01)))
robust_v1 = robust.vibration(f1_dense, 0.01)
print(f"ZV at {f1_nominal:.3f} Hz ({1e3 * zv.duration_s:.1f} ms): worst V over 0-0.1 kg "
      f"{100 * zv_worst:.1f} %; recommended shaper: {100 * np.max(robust_v1):.2f} %")

fig, ax = plt.subplots(figsize=(6, 3.5))
ax.plot(dense_kg, 100 * zv.vibration(f1_dense, 0.01), label="ZV tuned at 0.05 kg")
ax.plot(dense_kg, 100 * robust_v1, label=f"recommended: {robust.type}")
ax.axhline(5.0, color="k", lw=0.8, ls="--")
ax.set_xlabel("payload m_t [kg]")
ax.set_ylabel("residual vibration of mode 1 [%]")
ax.legend(fontsize=8)
plt.show()

# %%
# The shaped move on the nonlinear arm
# ------------------------------------
arm = cfg.with_overrides({"payload.mass": 0.05})
rom = fcrm.build_rom(arm, modes=3)
move = point_to_point(0.1, 0.5, 5.0, direction="lateral")
residual_mm = {}
for name, motion in (("unshaped", move), ("shaped", shaped_move(move, robust.t_s, robust.a))):
    run = simulate(rom, 2.0, motion=motion, initial_tip_m=0.0, dt_s=1e-3)
    after = run.t > motion.move.duration_s  # the base is at rest again
    residual_mm[name] = 0.5 * float(np.ptp(run.tip_deflection_mm[after]))
print(f"residual tip vibration after the move at 0.05 kg: {residual_mm['unshaped']:.3f} mm "
      f"unshaped, {residual_mm['shaped']:.4f} mm shaped")
