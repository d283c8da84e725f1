"""
A user-registered sweep quantity
================================

`fcrm.sweep` evaluates registered point functions `func(config, **params)`. We register our
own: the static tip sag of the arm held horizontally in gravity, from the linear part of the
reduced-order model (K q = -f g, tip = phi(L) . q), and sweep it over the arm length and the
payload with the in-process executor.

The Euler-Bernoulli closed form for a cantilever under its own weight and a tip load is
w = rho A g L^4 / (8 EI) + m_t g L^3 / (3 EI); three modes reproduce it to a fraction of a
percent.
"""

import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from fcrm.rom import build_rom
from fcrm.sweep import parse_spec, register_quantity, run_sweep

G = 9.80665  # m/s^2


def static_sag_mm(config, g_m_s2: float = G) -> float:
    """Static tip sag [mm] of the horizontal arm under gravity g_m_s2 [m/s^2] (linear ROM)."""
    rom = build_rom(config)
    q = np.linalg.solve(rom.stiffness, rom.forcing * g_m_s2)
    return float(1e3 * abs(rom.tip_shape @ q))


register_quantity("static_sag", static_sag_mm, units="mm",
                  description="static tip sag of the horizontal arm (linear)",
                  params={"g_m_s2": G})

spec = parse_spec({
    "axes": {"beam.length": [0.3, 0.4, 0.5], "payload.mass": [0.0, 0.05, 0.1]},
    "quantity": {"name": "static_sag"},
})
with tempfile.TemporaryDirectory() as tmp:
    res = run_sweep(spec, Path(tmp) / "sag.zarr", executor="serial", progress=False)
    sag = res.open().load()["static_sag"]

lengths_m, payloads_kg = sag["beam.length"].values, sag["payload.mass"].values
print(f"stored variable 'static_sag' [{sag.attrs['units']}], {res.n_points} points, "
      f"{res.n_errors} errors")
for i, L in enumerate(lengths_m):
    row = ", ".join(f"{m:.2f} kg: {v:7.3f} mm" for m, v in zip(payloads_kg, sag.values[i],
                                                                 strict=True))
    print(f"L = {L:.1f} m: {row}")

fig, ax = plt.subplots(figsize=(6, 3.5))
for j, m in enumerate(payloads_kg):
    ax.plot(lengths_m, sag.values[:, j], "o-", label=f"m_t = {m:g} kg")
ax.set_xlabel("arm length L [m]")
ax.set_ylabel("static tip sag [mm]")
ax.legend(fontsize=8)
plt.show()
