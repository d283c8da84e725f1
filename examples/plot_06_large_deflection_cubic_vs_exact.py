"""
Large deflection: the cubic model against the geometrically exact one
=====================================================================

fcrm's reduced-order model keeps the nonlinear terms of the arm up to third order in the
deflection (`model.kinematics = "cubic"`, the paper's model). `model.kinematics = "exact"`
describes the arm by its rotation angle and integrates the exact centreline, so it holds for
any deflection (`fcrm.exact`).

A steady lateral base acceleration a (as if the arm lay horizontal in a field of a m/s^2)
bends the arm and its 0.05 kg payload statically. We let heavily damped simulations of both
models settle under a growing load and compare their tip deflections: the cubic model agrees
at small deflection and overestimates the deflection once it reaches a fair fraction of L,
while the exact model follows the elastica (the exact static solution of the inextensible
arm under these dead loads, checked independently in the test of this gallery).
"""

import matplotlib.pyplot as plt
import numpy as np

import fcrm
from fcrm.models import build_model
from fcrm.simulate import simulate

loads_m_s2 = np.array([10.0, 50.0, 100.0, 150.0, 200.0, 250.0])
tip_m = {}
for kinematics in ("cubic", "exact"):
    cfg = fcrm.load_config(overrides={"payload.mass": 0.05, "damping.ratio": 0.5,
                                      "model.kinematics": kinematics})
    model = build_model(cfg, modes=3)
    tips = []
    for a in loads_m_s2:
        # a lateral harmonic of frequency 0 is a constant base acceleration
        run = simulate(model, 3.0, lateral=(a, 0.0), initial_tip_m=0.0)
        assert run.bounded, run.status
        settled = run.tip_deflection_m[-20:]
        assert np.ptp(settled) < 1e-9 * abs(settled[-1])  # at rest: a static solution
        tips.append(-settled[-1])
    tip_m[kinematics] = np.array(tips)

beam = cfg.beam
linear_m = loads_m_s2 * (beam.mass_per_length * beam.length**4 / (8 * beam.bending_stiffness)
                         + 0.05 * beam.length**3 / (3 * beam.bending_stiffness))
print(f"{'a [m/s^2]':>10} {'linear [mm]':>12} {'cubic [mm]':>11} {'exact [mm]':>11} "
      f"{'cubic/exact - 1':>16}")
for a, lin, c, e in zip(loads_m_s2, linear_m, tip_m["cubic"], tip_m["exact"], strict=True):
    print(f"{a:10.0f} {1e3 * lin:12.2f} {1e3 * c:11.2f} {1e3 * e:11.2f} {100 * (c / e - 1):15.2f}%")

fig, ax = plt.subplots(figsize=(6, 4))
ax.plot(loads_m_s2, 1e3 * linear_m, "k:", label="linear (Euler-Bernoulli closed form)")
ax.plot(loads_m_s2, 1e3 * tip_m["cubic"], "o-", label="cubic model, 3 modes")
ax.plot(loads_m_s2, 1e3 * tip_m["exact"], "s-", label="exact model, 3 modes")
ax.set_xlabel("lateral base acceleration a [m/s^2]")
ax.set_ylabel("static tip deflection [mm]")
ax.set_ylim(0, 1e3 * beam.length)
ax.legend(fontsize=8)
plt.show()
