"""
A user-defined arm from a TOML file
===================================

Every command and function reads the same configuration: a TOML file in SI units, validated
on load (a bad key or value is one error line naming the key). Here a steel arm, 0.6 m long
with a 30 mm x 4 mm section, carrying a 0.2 kg gripper with rotary inertia
2e-4 kg m^2 about the tip, and 2 % modal damping.

We compute its modes analytically (the tip-mass and tip-inertia boundary conditions,
`fcrm.modal`) and by finite elements (`fcrm.fem`), and its first-order parametric stability
threshold (`fcrm.perturbation.critical_a0`).
"""

import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import fcrm
from fcrm import perturbation
from fcrm.fem import fem_modes

ARM_TOML = """
[beam]
length = 0.6            # m
density = 7850          # kg/m^3
youngs_modulus = 200e9  # Pa
width = 0.030           # m
thickness = 0.004       # m
[payload]
mass = 0.2              # kg
rotary_inertia = 2e-4   # kg m^2 about the tip
[damping]
ratio = 0.02
[model]
modes = 3
"""

with tempfile.TemporaryDirectory() as tmp:
    path = Path(tmp) / "steel_arm.toml"
    path.write_text(ARM_TOML)
    cfg = fcrm.load_config(path)

print(f"EI = {cfg.beam.bending_stiffness:.3f} N m^2, rho A = {cfg.beam.mass_per_length:.4f} kg/m,"
      f" m_bar = {cfg.mass_ratio:.4f}, j_bar = {cfg.inertia_ratio:.5f}")
modes = fcrm.modal_analysis(cfg)
fe = fem_modes(cfg, elements=40, modes=3)
analytic_hz = modes.frequencies_hz
fem_hz = fe.frequencies_hz
beta_l = modes.beta_l
rom = fcrm.build_rom(cfg)
critical_a0_m_s2 = perturbation.critical_a0(rom, mode=1)
for k in range(3):
    print(f"mode {k + 1}: beta L = {beta_l[k]:.5f}, f = {analytic_hz[k]:9.4f} Hz (analytic), "
          f"{fem_hz[k]:9.4f} Hz (FE, 40 elements)")
print(f"principal parametric threshold of mode 1 at 2 f1 = {2 * analytic_hz[0]:.3f} Hz: "
      f"a0_c = {critical_a0_m_s2:.2f} m/s^2")

fig, ax = plt.subplots(figsize=(6, 3.5))
x = np.linspace(0.0, cfg.beam.length, 201)
for k in range(1, 4):
    ax.plot(1e3 * x, modes.mode_shape(k, x), label=f"mode {k}, {analytic_hz[k - 1]:.2f} Hz")
ax.set_xlabel("x [mm]")
ax.set_ylabel("mass-normalised shape [kg^-1/2]")
ax.legend(fontsize=8)
plt.show()
