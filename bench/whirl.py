"""Benchmark of the model in both planes (a script, not a test), printed in one run:

1. the Floquet chart of the 2-plane linearisation (`fcrm.floquet.max_multiplier_grid` on the
   2N-coordinate model) against a DOP853 solve_ivp loop of the same variational equations
   (rtol 1e-8, timed on a sample and extrapolated), beside the planar model with the same
   number of coordinates (the per-coordinate speed of the planar kernels);
2. a simulation of the 2-plane model (`fcrm.simulate.simulate`, compiled DOP853) against
   solve_ivp on the model's own numpy right-hand side, beside the planar model;
3. the whirling chart by Floquet multipliers of the integrated orbit (`whirl_boundary`) and by
   the modulation equations (`whirl_boundary_multiple_scales`), per point.

The arm: a 19.5 x 20 x 1.5 mm aluminium tube, L = 0.8 m, 0.1 kg, zeta = 0.003 (a nearly
square arm, docs/spatial.md). Wall times, best of --reps; the machine may be shared.

    .venv/bin/python bench/whirl.py [--grid 60] [--sample 8] [--modes 1 2] [--reps 2]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from floquet import ivp_max_multiplier  # bench/floquet.py: the same solve_ivp loop
from scipy.integrate import solve_ivp

from fcrm import build_rom, load_config
from fcrm.floquet import max_multiplier_grid
from fcrm.simulate import simulate
from fcrm.simulate.rhs import make_python_rhs
from fcrm.whirl import build_spatial_rom, whirl_boundary, whirl_boundary_multiple_scales

ARM = {"beam.section": "rect_tube", "beam.width": 0.0195, "beam.height": 0.02,
       "beam.wall": 0.0015, "beam.material": "aluminium_6061", "beam.length": 0.8,
       "payload.mass": 0.1, "damping.ratio": 0.003}


def best(fn, reps: int) -> tuple[float, object]:
    out, t = None, np.inf
    for _ in range(reps):
        t0 = time.perf_counter()
        out = fn()
        t = min(t, time.perf_counter() - t0)
    return t, out


def chart(rom, label: str, grid: int, sample: int, reps: int) -> float:
    f1 = rom.natural_frequencies_hz.min()
    f = np.linspace(0.5 * f1, 2.2 * rom.natural_frequencies_hz.max(), grid)
    a = np.linspace(0.0, 400.0, grid)
    max_multiplier_grid(rom, f[:2], a[:2])  # compile
    t_fast, mu = best(lambda: max_multiplier_grid(rom, f, a), reps)
    rng = np.random.default_rng(0)
    idx = rng.choice(grid * grid, sample, replace=False)
    t0 = time.perf_counter()
    ref = [ivp_max_multiplier(rom, f[i // grid], a[i % grid]) for i in idx]
    t_ivp = (time.perf_counter() - t0) / sample * grid * grid
    err = max(abs(mu.ravel()[i] - r) for i, r in zip(idx, ref, strict=True))
    print(f"  {label:34s} {grid * grid / t_fast:10.0f} pts/s   solve_ivp {grid * grid / t_ivp:8.1f}"
          f" pts/s   ratio {t_ivp / t_fast:7.0f}x   max |dmu| {err:.1e}")
    return grid * grid / t_fast


def run(rom, label: str, reps: int, periods: int = 200) -> float:
    f = 2 * rom.natural_frequencies_hz[0]
    dur = periods / f
    simulate(rom, 0.05, axial=(250.0, f))  # compile
    t_fast, res = best(lambda: simulate(rom, dur, axial=(250.0, f), rtol=1e-9), reps)
    y0 = np.concatenate([res.q[0], res.qd[0]])
    fun = make_python_rhs(rom, lambda t: (250.0 * np.cos(2 * np.pi * f * t), 0.0))
    t0 = time.perf_counter()
    s = solve_ivp(fun, (0, dur), y0, method="DOP853", rtol=1e-9,
                  atol=1e-9 * 1e-3 / np.max(np.abs(rom.tip_shape)), t_eval=res.t)
    t_ivp = time.perf_counter() - t0
    diff = np.max(np.abs(s.y[: rom.modes].T @ rom.tip_shape - res.q @ rom.tip_shape))
    print(f"  {label:34s} {t_fast * 1e3:8.1f} ms    solve_ivp {t_ivp * 1e3:8.0f} ms    "
          f"ratio {t_ivp / t_fast:6.0f}x   tip difference {diff * 1e3:.1e} mm")
    return t_fast


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--grid", type=int, default=60)
    ap.add_argument("--sample", type=int, default=8)
    ap.add_argument("--modes", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--reps", type=int, default=2)
    a = ap.parse_args()
    cfg = load_config(overrides=ARM)
    print(f"Floquet chart, {a.grid} x {a.grid} (Omega, a0), linearisation about rest")
    for n in a.modes:
        r3 = chart(build_spatial_rom(cfg, n), f"both planes, {n} mode(s)/plane", a.grid,
                   a.sample, a.reps)
        r1 = chart(build_rom(cfg, 2 * n), f"planar, {2 * n} modes (same size)", a.grid,
                   a.sample, a.reps)
        print(f"    both planes / planar at the same size: {r3 / r1:.2f} of the speed")
    print("Simulation, 200 periods of 2 f1 at a0 = 250 m/s^2 (DOP853, rtol 1e-9)")
    for n in a.modes:
        t3 = run(build_spatial_rom(cfg, n), f"both planes, {n} mode(s)/plane", a.reps)
        t1 = run(build_rom(cfg, 2 * n), f"planar, {2 * n} modes (same size)", a.reps)
        print(f"    both planes / planar at the same size: {t1 / t3:.2f} of the speed")
    print("Whirling chart, 1 mode per plane, 5 x 5 points near 2 f1")
    f = np.linspace(39.9, 40.5, 5)
    a0 = np.linspace(200.0, 400.0, 5)
    t_fl, fl = best(lambda: whirl_boundary(cfg, f, a0, modes=1), 1)
    t_ms, ms = best(lambda: whirl_boundary_multiple_scales(cfg, f, a0), a.reps)
    same = int(np.sum(fl.whirls == ms.whirls))
    print(f"  Floquet of the integrated orbit {t_fl / 25 * 1e3:8.1f} ms/pt   multiple scales "
          f"{t_ms / 25 * 1e3:6.2f} ms/pt   ratio {t_fl / t_ms:6.0f}x   same verdict at "
          f"{same} / 25 points")


if __name__ == "__main__":
    main()
