"""Floquet chart benchmark: 200 x 200 (Omega, a0) grid of the paper's arm for N = 1, 3, 6.

Prints, per N: points/s of the compiled fast path (the public max_multiplier_grid: amplitude-
polynomial propagators per Omega row) and of the per-lane Taylor path; points/s of a DOP853
solve_ivp loop (rtol 1e-8, timed on a random sample of grid points and extrapolated); their
ratio; the accuracy of all three against a converged chart (per-lane Taylor, order 30, half
the step) on the whole grid / the sample (largest |mu| difference, stable/unstable label
changes); the flops per point the fast path executes, by part, and the fraction of this
machine's measured matmul peak it reaches. The machine is shared: every timing is the best
of `--reps` runs and the peak is re-measured before each N (the largest value is used).

Two frequency spacings over the same range 0.5 f1 .. 2.2 fN: linear (the chart a user asks for
first) and geometric (every mode's tongues resolved: the low-Omega rows, with many Taylor steps
per period set by the highest mode, carry most of the work). One-core rates of kernels of the
same shape, for what numba reaches at best: bench/floquet_ceiling.py.

Usage: .venv/bin/python bench/floquet.py [--grid 200] [--sample 12] [--modes 1 3 6]
       [--spacing linear log]
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np
from scipy.integrate import solve_ivp

from fcrm import floquet as fq
from fcrm.config import load_config
from fcrm.floquet import _core, _kernels
from fcrm.rom import build_rom

THR = 1.0 + 1e-9


def matmul_peak(n: int = 3000, reps: int = 3) -> float:
    """Measured double-precision peak [flop/s] of a large BLAS matmul (all cores)."""
    a = np.random.default_rng(0).standard_normal((n, n))
    b = a.T.copy()
    a @ b
    best = np.inf
    for _ in range(reps):
        t = time.perf_counter()
        a @ b
        best = min(best, time.perf_counter() - t)
    return 2.0 * n**3 / best


def ivp_max_multiplier(rom, f, a, rtol=1e-8):
    n = rom.modes
    mi = np.linalg.inv(rom.mass)
    a0 = np.zeros((2 * n, 2 * n))
    a0[:n, n:] = np.eye(n)
    a0[n:, :n] = -mi @ rom.stiffness
    a0[n:, n:] = -mi @ rom.damping
    b = np.zeros_like(a0)
    b[n:, :n] = mi @ rom.parametric
    w = 2 * np.pi * f

    def rhs(t, y):
        return ((a0 + (a * np.cos(w * t)) * b) @ y.reshape(2 * n, 2 * n)).ravel()

    s = solve_ivp(rhs, (0, 1 / f), np.eye(2 * n).ravel(), method="DOP853", rtol=rtol,
                  atol=rtol * 1e-3)
    return float(np.abs(np.linalg.eigvals(s.y[:, -1].reshape(2 * n, 2 * n))).max())


class _Timer:
    """Wall time spent inside the two compiled poly-path kernels."""

    def __init__(self):
        self.t = {"coefficients": 0.0, "lanes": 0.0}
        self._orig = {}
        for key, name in (("coefficients", "batch_poly_coefficients"),
                          ("lanes", "batch_poly_max_multiplier")):
            f = getattr(_kernels, name)
            self._orig[name] = f

            def g(*a, _f=f, _k=key):
                t = time.perf_counter()
                r = _f(*a)
                self.t[_k] += time.perf_counter() - t
                return r
            setattr(_kernels, name, g)

    def close(self):
        for name, f in self._orig.items():
            setattr(_kernels, name, f)


def best_time(fn, reps):
    best, out = np.inf, None
    for _ in range(reps):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def run(n_modes: int, grid: int, sample: int, peak: float, reps: int,
        spacing: str = "linear") -> None:
    rom = build_rom(load_config(), modes=n_modes)
    fn = rom.natural_frequencies_hz
    f = (np.geomspace if spacing == "log" else np.linspace)(0.5 * fn[0], 2.2 * fn[-1], grid)
    a = np.linspace(0.0, 200.0, grid)
    pts = f.size * a.size
    prep = _core.prepare(rom)
    harm = [np.array([[2 * np.pi * x, 1.0, 0.0]]) for x in f]
    sc = np.broadcast_to(a, (f.size, a.size))
    fq.max_multiplier_grid(rom, f[:2], a)  # compile / load cache
    _core.evaluate(prep, 1 / f[:2], harm[:2], sc[:2, :4], method="taylor")
    rng = np.random.default_rng(1)
    idx = [(rng.integers(f.size), rng.integers(a.size)) for _ in range(sample)]
    # the machine is shared: fast path and solve_ivp sample alternate, best of each
    t_fast = t_ivp = np.inf
    for _ in range(reps):
        dt, mu = best_time(lambda: fq.max_multiplier_grid(rom, f, a), 1)
        t_fast = min(t_fast, dt)
        dt, ivp = best_time(lambda: np.array([ivp_max_multiplier(rom, f[i], a[j])
                                              for i, j in idx]), 1)
        t_ivp = min(t_ivp, dt / sample)
    plan = _core.LAST_PLAN
    tm = _Timer()
    parts = {"coefficients": np.inf, "lanes": np.inf}
    for _ in range(reps):
        tm.t = {"coefficients": 0.0, "lanes": 0.0}
        fq.max_multiplier_grid(rom, f, a)
        parts = {k: min(v, tm.t[k]) for k, v in parts.items()}
    tm.close()
    tm.t = parts
    fl = _core.poly_flops(plan, n_modes, np.full(f.size, a.size), kdiag=prep.kdiag,
                          ddiag=prep.ddiag)
    flops = sum(fl.values())
    t_tay, mu_tay = best_time(lambda: _core.evaluate(prep, 1 / f, harm, sc, method="taylor")[0],
                              1)
    t = time.perf_counter()
    mu_conv = _core.evaluate(prep, 1 / f, harm, sc, order=30, step_factor=2.0,
                             method="taylor")[0]
    t_conv = time.perf_counter() - t
    conv_s = np.array([mu_conv[i, j] for i, j in idx])

    def acc(m):
        return f"max |d mu| {np.max(np.abs(m - mu_conv)):.1e}, " \
               f"{int(np.sum((m > THR) != (mu_conv > THR)))} label flips"

    print(f"N = {n_modes}: grid {grid} x {grid}, f = {f[0]:.2f}..{f[-1]:.1f} Hz ({spacing}), "
          f"a0 = 0..{a[-1]:.0f} m/s^2, highest mode {fn[-1]:.1f} Hz, "
          f"{int(np.sum(mu_conv > THR))} unstable points")
    print(f"  fast path (poly)   : {pts / t_fast:12.0f} points/s  ({t_fast:.3f} s; "
          f"kernels, best of {reps}: coefficients {tm.t['coefficients']:.3f} s, lanes "
          f"{tm.t['lanes']:.3f} s)  "
          f"{acc(mu)}")
    print(f"  per-lane Taylor    : {pts / t_tay:12.0f} points/s  ({t_tay:.3f} s)  {acc(mu_tay)}")
    print(f"  solve_ivp loop     : {1 / t_ivp:12.1f} points/s  (DOP853 rtol 1e-8, {sample} "
          f"sampled points, 1 core, extrapolated {t_ivp * pts:.0f} s)  sample max |d mu| "
          f"{np.max(np.abs(ivp - conv_s)):.1e}, "
          f"{int(np.sum((ivp > THR) != (conv_s > THR)))} flips")
    print(f"  ratio fast/ivp     : {t_ivp * pts / t_fast:12.0f} x   (converged chart "
          f"{t_conv:.1f} s)")
    print(f"  flops per point    : {flops / pts:.3e} = coefficients {fl['coefficients'] / pts:.2e}"
          f" + Horner/products {fl['lanes'] / pts:.2e} + eigenvalues (nominal 10 (2N)^3) "
          f"{fl['eigenvalues'] / pts:.2e}")
    print(f"  rate               : {flops / t_fast / 1e9:.2f} GFLOP/s = "
          f"{100 * flops / t_fast / peak:.1f} % of measured peak; coefficient kernel alone "
          f"{fl['coefficients'] / tm.t['coefficients'] / 1e9:.2f} GFLOP/s = "
          f"{100 * fl['coefficients'] / tm.t['coefficients'] / peak:.1f} %")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--grid", type=int, default=200)
    ap.add_argument("--sample", type=int, default=12)
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--modes", type=int, nargs="+", default=[1, 3, 6])
    ap.add_argument("--spacing", nargs="+", choices=("linear", "log"), default=["linear", "log"])
    args = ap.parse_args()
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    peak = matmul_peak()
    for spacing in args.spacing:
        for n in args.modes:
            peak = max(peak, matmul_peak())
            print(f"measured matmul peak: {peak / 1e9:.1f} GFLOP/s (numpy BLAS, 3000^3, all "
                  f"cores, best so far)")
            run(n, args.grid, args.sample, peak, args.reps, spacing)


if __name__ == "__main__":
    main()
