"""Cost of the exact model per simulated period relative to the cubic model.

Both run the same problem (paper's arm, m_t = 0.05 kg, N modes, parametric excitation at
2 f_1 and 1.3 x threshold from a 0.3 L tip deflection) with DOPRI5 at the same rtol; the cubic
model through fcrm.simulate.simulate (its compiled path), the exact one through
fcrm.exact.simulate_exact. Prints wall time per simulated mode-1 period and the ratio.

    .venv/bin/python bench/exact.py [modes] [periods]
"""

from __future__ import annotations

import sys
import time

import numpy as np

from fcrm.config import load_config
from fcrm.exact import build_exact_model
from fcrm.exact.compare import threshold
from fcrm.exact.simulate import simulate_exact
from fcrm.rom import build_rom
from fcrm.simulate import simulate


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
    for name, run in (
        ("cubic", lambda d: simulate(rom, d, axial=axial, q0=qc, rtol=rtol, dt_s=d / 50,
                                     tip_limit_m=10 * L)),
        ("exact", lambda d: simulate_exact(ex, d, axial=axial, q0=qc, rtol=rtol,
                                           t_eval=np.linspace(0, d, 51)))):
        run(1.0 / f1)  # compile / load the cache
        best = np.inf
        for _ in range(3):
            t0 = time.perf_counter()
            r = run(T)
            best = min(best, time.perf_counter() - t0)
        out[name] = best / periods
        amp = 0.5 * np.ptp(r.tip_deflection_m[len(r.tip_deflection_m) // 2:])
        print(f"{name:5s}: {1e3 * out[name]:8.3f} ms per period "
              f"(bounded {r.bounded}, late tip amplitude {1e3 * amp:.1f} mm)")
    print(f"ratio exact / cubic: {out['exact'] / out['cubic']:.1f} (N = {modes}, "
          f"{periods} periods, rtol {rtol:g})")


if __name__ == "__main__":
    main()
