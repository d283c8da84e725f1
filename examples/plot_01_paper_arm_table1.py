"""
The paper's arm from config to Table 1
======================================

The built-in configuration is the arm of Ju et al. (2017): L = 0.4 m, rho = 2030 kg/m^3,
E = 25 GPa, a 67.5 mm x 2 mm section. We compute its first three natural frequencies with
the analytic tip-mass modes (`fcrm.modal`) and with the finite-element model (`fcrm.fem`)
for the paper's three payloads, and compare them with the paper's Table 1 (ANSYS).

The bare arm agrees with ANSYS to 0.3 % in every mode. With a payload the published
frequencies are far lower than any Euler-Bernoulli arm with the stated payload gives; the
payload that `fcrm.identify` fits to each published row is larger than the stated one
(see the errata page).
"""

import matplotlib.pyplot as plt
import numpy as np

import fcrm
from fcrm.fem import fem_modes
from fcrm.identify import identify_payload
from fcrm.paper import TABLE1_HZ

cfg = fcrm.load_config()  # the paper's arm, all SI
print(f"EI = {cfg.beam.bending_stiffness:.4f} N m^2, rho A = {cfg.beam.mass_per_length:.5f} kg/m")

analytic_hz, fem_hz, fitted_kg = {}, {}, {}
for payload_kg, paper_hz in TABLE1_HZ.items():
    arm = cfg.with_overrides({"payload.mass": payload_kg})
    analytic_hz[payload_kg] = fcrm.modal_analysis(arm, 3).frequencies_hz
    fem_hz[payload_kg] = fem_modes(arm, elements=40, modes=3).frequencies_hz
    fitted_kg[payload_kg] = identify_payload(cfg, list(paper_hz)).mass

# %%
# Table 1 recomputed
# ------------------
print(f"{'m_t [kg]':>8} {'mode':>4} {'analytic [Hz]':>14} {'FE [Hz]':>10} {'paper [Hz]':>11}"
      f" {'dev [%]':>8}")
for payload_kg, paper_hz in TABLE1_HZ.items():
    for k in range(3):
        a, f, p = analytic_hz[payload_kg][k], fem_hz[payload_kg][k], paper_hz[k]
        print(f"{payload_kg:8.2f} {k + 1:4d} {a:14.3f} {f:10.3f} {p:11.3f} "
              f"{100 * (a / p - 1):8.2f}")
for payload_kg in (0.05, 0.1):
    print(f"payload fitted to the paper's row for m_t = {payload_kg} kg: "
          f"{fitted_kg[payload_kg]:.4f} kg")

# %%
# The first mode against the payload
# ----------------------------------
payloads = np.linspace(0.0, 0.12, 13)
f1 = [fcrm.modal_analysis(cfg.with_overrides({"payload.mass": m}), 1).frequencies_hz[0]
      for m in payloads]
fig, ax = plt.subplots(figsize=(6, 3.5))
ax.plot(payloads, f1, label="analytic (fcrm.modal)")
ax.plot(list(TABLE1_HZ), [v[0] for v in TABLE1_HZ.values()], "s", label="paper, Table 1")
ax.set_xlabel("payload m_t [kg]")
ax.set_ylabel("f1 [Hz]")
ax.legend()
plt.show()
