"""Cost of the exact model per simulated period relative to the cubic model.

Both run the same problem (paper's arm, m_t = 0.05 kg, N modes, parametric excitation at
2 f_1 and 1.3 x threshold from a 0.3 L tip deflection) with the same method: DOPRI5 at the same
rtol, and fixed-step RK4 at the same step; the cubic model through fcrm.simulate.simulate (its
compiled path), the exact one through the same function with model.kinematics = "exact".
Prints wall time per simulated mode-1 period and the ratios (cubic DOP853, the cubic default,
is printed for reference).

    .venv/bin/python bench/exact.py [modes] [periods]
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from fcrm.config import load_config
from fcrm.exact import build_exact_model
from fcrm.rom import build_rom
from fcrm.simulate import simulate

# the validation script lives outside the library (validation/), loaded by file path
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "validation"))
from load import load  # noqa: E402

threshold = load("exact_compare").threshold


def main() -> None:
    modes = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    periods = int(sys.argv[2]) if len(sys.argv) > 2 else 200
    cfg = load_config(overrides={"payload.mass": 0.05})
    rom = build_rom(cfg, modes)
    ex = build_exact_model(cfg, modes)
    f1 = rom.natural_frequencies_hz[0]
    T = periods / f1
    axial = (1.3 * threshold(cfg, 0.01), 2 * f1)
    L = cfg.beam.length
    qc = np.eye(modes)[0] * 0.3 * L / rom.tip_shape[0]
    rtol = 1e-9
    out = {}
    h = 1.0 / (f1 * 400)  # RK4 step: 400 per mode-1 period, fine enough for mode 3
    runs = (
        ("cubic dop853", lambda d: simulate(rom, d, axial=axial, q0=qc, rtol=rtol,
                                            dt_s=d / 50, tip_limit_m=10 * L)),
        ("cubic dopri5", lambda d: simulate(rom, d, axial=axial, q0=qc, rtol=rtol,
                                            method="dopri5", dt_s=d / 50, tip_limit_m=10 * L)),
        ("exact dopri5", lambda d: simulate(ex, d, axial=axial, q0=qc, rtol=rtol,
                                            method="dopri5", dt_s=d / 50, tip_limit_m=10 * L)),
        ("cubic rk4", lambda d: simulate(rom, d, axial=axial, q0=qc, method="rk4", dt_s=h,
                                         tip_limit_m=10 * L)),
        ("exact rk4", lambda d: simulate(ex, d, axial=axial, q0=qc, method="rk4", dt_s=h,
                                         tip_limit_m=10 * L)),
    )
    for name, run in runs:
        run(1.0 / f1)  # compile / load the cache
        best = np.inf
        for _ in range(3):
            t0 = time.perf_counter()
            r = run(T)
            best = min(best, time.perf_counter() - t0)
        out[name] = best / periods
        print(f"{name:13s}: {1e3 * out[name]:8.3f} ms per period (bounded {r.bounded})")
    for m in ("dopri5", "rk4"):
        print(f"ratio exact / cubic, {m}: {out['exact ' + m] / out['cubic ' + m]:.1f} "
              f"(N = {modes}, {periods} periods, rtol {rtol:g})")

if __name__ == "__main__":
    main()
