"""
A resumable sweep into zarr, and a map with xarray
==================================================

`fcrm.sweep` evaluates one quantity on a grid of configurations and writes each finished
chunk of the grid into a zarr store. Here: the first two natural frequencies over the arm
length and the payload. We interrupt the first run after two chunks (as a killed job would
be), rerun the same spec into the same store, which computes only the missing chunks, and
open the result as a labelled xarray Dataset (coordinates named by the config keys, units as
attributes).

For the bare arm the first frequency follows the Euler-Bernoulli closed form
f1 = (1.8751^2 / (2 pi L^2)) sqrt(EI / (rho A)), i.e. it scales as 1/L^2.
"""

import tempfile
from pathlib import Path

import matplotlib.pyplot as plt

from fcrm.sweep import parse_spec, run_sweep

spec = parse_spec({
    "chunk_points": 4,
    "axes": {
        "beam.length": {"start": 0.3, "stop": 0.5, "num": 5},  # m
        "payload.mass": {"start": 0.0, "stop": 0.1, "num": 4},  # kg
    },
    "quantity": {"name": "natural_frequencies", "modes": 2},
})


class Interrupted(Exception):
    """Stands for a killed job."""


def stop_after_two(result, done, total):
    if done == 2:
        raise Interrupted


with tempfile.TemporaryDirectory() as tmp:
    store = Path(tmp) / "frequencies.zarr"
    try:
        run_sweep(spec, store, executor="serial", progress=False, on_chunk=stop_after_two)
    except Interrupted:
        print("first run interrupted after 2 chunks")
    again = run_sweep(spec, store, executor="serial", progress=False)
    print(f"second run: {again.chunks_computed} chunks computed, {again.chunks_skipped} "
          f"skipped (of {again.n_chunks}), {again.n_errors} errors")
    chunks_computed, chunks_skipped = again.chunks_computed, again.chunks_skipped
    ds = again.open().load()

f = ds["natural_frequencies"]
print(f"dims {dict(f.sizes)}, units {f.attrs['units']!r}")
bare_f1_hz = f.sel(mode=1, **{"payload.mass": 0.0}).values
lengths_m = ds["beam.length"].values
print("bare arm f1 [Hz] over L [m]:",
      ", ".join(f"{L:.3f}: {v:.3f}" for L, v in zip(lengths_m, bare_f1_hz, strict=True)))

# %%
# The map of f1 over length and payload
# -------------------------------------
fig, ax = plt.subplots(figsize=(6, 4))
f.sel(mode=1).plot(ax=ax, x="beam.length", y="payload.mass", cmap="viridis")
ax.set_title("first natural frequency [Hz]")
plt.show()
