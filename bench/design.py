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
    ap.add_argument("--pop", type=int, default=8)
    ap.add_argument("--gens", type=int, default=2)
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
    count, costly = 0, 0
    obj = np.full((len(MATERIALS), n, n, n, 2), np.inf)  # feasible designs' objectives
    idx = list(itertools.product(range(len(MATERIALS)), range(n), range(n), range(n)))
    # lazy as the optimiser: a design that misses a requirement skips the costlier ones
    tasks = [(t, (spec, {"beam.material": MATERIALS[m], "beam.thickness": float(axes[0][i]),
                         "beam.width": float(axes[1][j]), "beam.length": float(axes[2][k])},
                  (), True)) for t, (m, i, j, k) in enumerate(idx)]
    with _executor(a.workers) as ex:
        for t, ev in ex.imap_unordered(_indexed, tasks):
            if ev.get("invalid"):
                continue
            count += 1
            costly += not ev.get("skipped")
            m = margins(spec, ev["values"])
            if all(v is not None and v >= 0 for v in m.values()):
                obj[idx[t]] = ev["mass_kg"], ev["cycle_time_s"]
    w1, c1 = _clock()
    feas = np.isfinite(obj[..., 0])
    g, r = obj[feas], _resolution(obj)[feas]
    gfront = _front2(g)
    print(f"brute-force grid {n}^3 x {len(MATERIALS)}: {count} evaluations ({costly} to the "
          f"ripple margin, the rest stopped at a missed requirement) in {w1 - w0:.1f} s wall "
          f"/ {c1 - c0:.1f} s CPU ({count / (w1 - w0):.2f} evaluations/s wall); "
          f"{len(g)} feasible, front of {len(gfront)}")
    strict = beyond = 0
    for d in res.designs:
        m, t = d["objectives"]["mass_kg"], d["objectives"]["cycle_time_s"]
        strict += bool(np.any((g[:, 0] < m) & (g[:, 1] < t)))
        beyond += bool(np.any((g[:, 0] + r[:, 0] < m) & (g[:, 1] + r[:, 1] < t)))
    print(f"returned designs dominated by a grid design beyond the grid's resolution: "
          f"{beyond} of {len(res.designs)} (dominated at all: {strict})")
    of = np.array([[d["objectives"]["mass_kg"], d["objectives"]["cycle_time_s"]]
                   for d in res.designs])
    ref = np.max(np.vstack([of, gfront]), axis=0) * 1.05
    print(f"grid / optimiser: {count / res.evaluations:.2f} x the evaluations, "
          f"{(w1 - w0) / t_opt:.2f} x the time to the front (wall), {(c1 - c0) / c_opt:.2f} x "
          f"the CPU time (the optimiser's time includes the verification of the front); "
          f"evaluations/s {count / (w1 - w0):.2f} against {res.evaluations / t_opt:.2f}; "
          f"front quality: hypervolume (reference {ref[0]:.3g} kg, {ref[1]:.3g} s) "
          f"{_hypervolume(of, ref):.4g} against the grid's {_hypervolume(gfront, ref):.4g}")


def _indexed(task: tuple) -> tuple[int, dict]:
    i, t = task
    return i, evaluate_point(t)


def _front2(p: np.ndarray) -> np.ndarray:
    """Non-dominated rows (both objectives minimised), sorted by the first."""
    keep = [q for q in p if not np.any(np.all(p <= q, axis=1) & np.any(p < q, axis=1))]
    return np.array(sorted(map(tuple, keep))) if keep else np.zeros((0, 2))


def _hypervolume(p: np.ndarray, ref: np.ndarray) -> float:
    """Area dominated by the points p (2 objectives) up to the reference point."""
    f = _front2(p[np.all(p < ref, axis=1)])
    area, top = 0.0, ref[1]
    for m, t in f:
        area += (ref[0] - m) * (top - t)
        top = t
    return float(area)


def _resolution(obj: np.ndarray) -> np.ndarray:
    """Per grid point and objective: the largest change to a feasible neighbour along each
    continuous axis (the grid's resolution there; obj (materials, n, n, n, 2))."""
    out = np.zeros_like(obj)
    fin = np.isfinite(obj)
    for ax in (1, 2, 3):
        for sh in (1, -1):
            nb = np.roll(obj, sh, axis=ax)
            ok = np.roll(fin, sh, axis=ax) & fin
            edge = [slice(None)] * obj.ndim
            edge[ax] = 0 if sh == 1 else -1
            ok[tuple(edge)] = False
            with np.errstate(invalid="ignore"):
                d = np.where(ok, np.abs(nb - obj), 0.0)
            out = np.maximum(out, d)
    return out

if __name__ == "__main__":
    main()
