"""Benchmark of `fcrm design` (a script, not a test): the 4-variable, 6-requirement problem on
the paper's machine (its drive's ripple, 3 modes, hanging arm). Evaluations per second and
time to the mass / cycle-time front, beside a brute-force grid of the same problem, printed in
one run, with wall and CPU times (the machine may be shared).

    .venv/bin/python bench/design.py [--grid N] [--pop P] [--gens G] [--quick] [--workers W]

--quick: payloads 3 and speeds 6 instead of 11 x 20 (a smoke run). --workers W: the
optimiser's batches and the grid in W local worker processes (fcrm design --workers); the CPU
time printed is then this process's and its workers' together.
"""

from __future__ import annotations

import argparse
import itertools
import time

import numpy as np

from fcrm.design import optimise_design, parse_design_spec
from fcrm.design.evaluate import margins
from fcrm.design.optimise import evaluate_point
from fcrm.sweep.executors import ProcessExecutor, SerialExecutor

MATERIALS = ["aluminium_6061", "steel", "cfrp_ud"]
SPEC = {
    "arm": {"payload.mass": 0.05, "gravity.orientation": "hanging"},
    "variables": {"beam.thickness": [0.001, 0.01], "beam.width": [0.02, 0.08],
                  "beam.length": [0.3, 0.5], "beam.material": MATERIALS},
    "requirements": {"min_frequency_hz": 8.0, "min_ripple_margin": 2.0,
                     "max_residual_mm": 0.05, "max_sag_mm": 1.0, "min_buckling_factor": 3.0,
                     "min_stress_safety_factor": 2.0,
                     "payloads": [0.0, 0.1, 11], "speeds": [0.05, 1.0, 20],
                     "move": {"distance_m": 0.2, "max_accel_m_s2": 5.0}},
    "objectives": {"minimise": ["mass", "cycle_time"]},
}


def _clock() -> tuple[float, float]:
    import resource

    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return time.perf_counter(), time.process_time() + kids.ru_utime + kids.ru_stime


def _executor(workers: int | None):
    return SerialExecutor() if not workers else ProcessExecutor(workers)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--grid", type=int, default=6, help="brute-force points per variable")
    ap.add_argument("--pop", type=int, default=24)
    ap.add_argument("--gens", type=int, default=25)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--workers", type=int, default=None)
    a = ap.parse_args()
    raw = dict(SPEC, requirements=dict(SPEC["requirements"]))
    if a.quick:
        raw["requirements"].update(payloads=[0.0, 0.1, 3], speeds=[0.05, 1.0, 6])
    spec = parse_design_spec(raw)
    w0, c0 = _clock()
    res = optimise_design(spec, pop=a.pop, gens=a.gens,
                          executor=ProcessExecutor(a.workers) if a.workers else None)
    w1, c1 = _clock()
    t_opt, c_opt = w1 - w0, c1 - c0
    print(f"optimiser ({res.method}), {a.workers or 1} process(es): {res.evaluations} "
          f"evaluations, front of {len(res.designs)} (verified) in {t_opt:.1f} s wall / "
          f"{c_opt:.1f} s CPU ({res.evaluations / t_opt:.2f} evaluations/s wall, "
          f"{res.evaluations / c_opt:.2f} per CPU s)")
    for d in res.designs:
        act = [k for k, r in d["requirements"].items() if r["active"]]
        print(f"  {d['variables']}: {d['objectives']['mass_kg']:.4g} kg, "
              f"{d['objectives']['cycle_time_s']:.4g} s, binding {act}, "
              f"verified {d['verified']}")
    n = a.grid
    axes = [np.linspace(*SPEC["variables"][k], n) for k in
            ("beam.thickness", "beam.width", "beam.length")]
    w0, c0 = _clock()
    pts, count = [], 0
    tasks = [(spec, {"beam.material": mat, "beam.thickness": float(h), "beam.width": float(b),
                     "beam.length": float(L)}, ()) for mat, h, b, L in
             itertools.product(MATERIALS, *axes)]
    with _executor(a.workers) as ex:
        for ev in ex.imap_unordered(evaluate_point, tasks):
            if ev.get("invalid"):
                continue
            count += 1
            if min(margins(spec, ev["values"]).values()) >= 0:
                pts.append((ev["mass_kg"], ev["cycle_time_s"]))
    w1, c1 = _clock()
    g = np.array(pts) if pts else np.zeros((0, 2))
    front = [p for p in g if not any((q[0] <= p[0]) & (q[1] <= p[1]) & (q != p).any()
                                     for q in g)]
    print(f"brute-force grid {n}^3 x {len(MATERIALS)}: {count} evaluations in "
          f"{w1 - w0:.1f} s wall / {c1 - c0:.1f} s CPU ({count / (w1 - w0):.1f} /s); "
          f"{len(g)} feasible, front of {len(front)}")
    dominated = 0
    for d in res.designs:
        m, t = d["objectives"]["mass_kg"], d["objectives"]["cycle_time_s"]
        dominated += any(q[0] < m and q[1] < t for q in g)
    print(f"returned designs dominated by a grid design: {dominated} of {len(res.designs)}")
    print(f"grid / optimiser: {count / res.evaluations:.2f} x the evaluations, "
          f"{(w1 - w0) / t_opt:.2f} x the wall time, {(c1 - c0) / c_opt:.2f} x the CPU time "
          f"(the optimiser's time includes the verification of the front)")


if __name__ == "__main__":
    main()
