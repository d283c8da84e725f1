"""
Finite elements against the analytic modes: a convergence study
================================================================

`fcrm.fem` is an independent model of the arm: cubic Hermite beam elements with the tip mass
and rotary inertia lumped at the last node. Its natural frequencies converge to the analytic
tip-mass modes of `fcrm.modal` as the mesh is refined; for cubic Hermite elements the error of
a frequency falls as h^4 (the error of omega^2 is of order h^(2(p + 1 - m)) = h^4 for p = 3,
m = 2). We measure the observed order between successive meshes.
"""

import matplotlib.pyplot as plt
import numpy as np

import fcrm
from fcrm.fem import fem_modes

cfg = fcrm.load_config(overrides={"payload.mass": 0.05, "payload.rotary_inertia": 1e-5})
exact_hz = fcrm.modal_analysis(cfg, 3).frequencies_hz
elements = np.array([2, 4, 8, 16, 32])
errors = np.array([fem_modes(cfg, elements=int(n), modes=3).frequencies_hz / exact_hz - 1
                   for n in elements])  # (meshes, modes), relative
observed_order = np.log2(errors[:-1] / errors[1:])  # (meshes - 1, modes)
print("analytic frequencies [Hz]:", np.round(exact_hz, 5))
for n, e in zip(elements, errors, strict=True):
    print(f"{n:3d} elements: relative error", "  ".join(f"{v:9.2e}" for v in e))
print("observed order per refinement (modes 1-3):")
for n, p in zip(elements[1:], observed_order, strict=True):
    print(f"  {n // 2:3d} -> {n:3d} elements:", "  ".join(f"{v:5.2f}" for v in p))

fig, ax = plt.subplots(figsize=(5.5, 4))
for k in range(3):
    ax.loglog(elements, errors[:, k], "o-", label=f"mode {k + 1}")
ax.loglog(elements, errors[0, 2] * (elements / elements[0]) ** -4.0, "k:", label="h^4")
ax.set_xlabel("elements")
ax.set_ylabel("relative frequency error")
ax.legend(fontsize=8)
plt.show()
