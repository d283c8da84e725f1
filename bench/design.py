"""Benchmark of `fcrm design` (a script, not a test): evaluations per second and time to the
optimum against a dense brute-force grid of the same problem, printed in one run.

    .venv/bin/python bench/design.py
"""

from __future__ import annotations

import time

import numpy as np

from fcrm.design import optimise_design, parse_design_spec
from fcrm.design.evaluate import margins, requirement_values

SPEC = {
    "arm": {"payload.mass": 0.05, "gravity.orientation": "horizontal"},
    "variables": {"beam.thickness": [0.001, 0.01], "beam.width": [0.02, 0.08],
                  "beam.material": ["aluminium_6061", "steel", "cfrp_ud"]},
    "requirements": {"min_frequency_hz": 8.0, "max_sag_mm": 1.0,
                     "min_stress_safety_factor": 2.0, "min_buckling_factor": 3.0,
                     "payloads": [0.0, 0.1, 11],
                     "move": {"distance_m": 0.2, "max_accel_m_s2": 5.0}},
}


def main(n: int = 30) -> None:
    spec = parse_design_spec(SPEC)
    t0 = time.perf_counter()
    res = optimise_design(spec)
    t_opt = time.perf_counter() - t0
    best = res.best
    print(f"optimiser: {res.evaluations} evaluations in {t_opt:.2f} s "
          f"({res.evaluations / t_opt:.0f} /s); best {best['variables']} "
          f"mass {best['objectives']['mass_kg']:.6g} kg, verified {best['verified']}")
    t0 = time.perf_counter()
    lightest, count = None, 0
    for mat in SPEC["variables"]["beam.material"]:
        for h in np.linspace(0.001, 0.01, n):
            for b in np.linspace(0.02, 0.08, n):
                vals = {"beam.material": mat, "beam.thickness": float(h), "beam.width": float(b)}
                ev = requirement_values(spec, spec.config(vals))
                count += 1
                if min(margins(spec, ev["values"]).values()) >= 0 and (
                        lightest is None or ev["mass_kg"] < lightest[0]):
                    lightest = (ev["mass_kg"], vals)
    t_grid = time.perf_counter() - t0
    print(f"brute-force grid {n} x {n} x 3: {count} evaluations in {t_grid:.2f} s "
          f"({count / t_grid:.0f} /s); lightest {lightest[1]} mass {lightest[0]:.6g} kg")
    print(f"optimiser / grid mass: {best['objectives']['mass_kg'] / lightest[0]:.6f} "
          "(<= 1: the optimiser is at least as light as the grid)")


if __name__ == "__main__":
    main()
