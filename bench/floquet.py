"""Floquet chart benchmark: 200 x 200 (Omega, a0) grid of the paper's arm for N = 1, 3, 6.

Prints, per N: points/s of the compiled fast path; points/s of a DOP853 solve_ivp loop
(rtol 1e-8, timed on a random sample of grid points and extrapolated); their ratio; the
accuracy of both against a converged chart (order 30, steps halved) on the sample, and of
the whole fast grid (largest |mu| difference, stable/unstable label changes); the flops per
point the kernel executes and the fraction of this machine's measured matmul peak it reaches.

Usage: .venv/bin/python bench/floquet.py [--grid 200] [--sample 12] [--modes 1 3 6]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from scipy.integrate import solve_ivp

from fcrm import floquet as fq
from fcrm.config import load_config
from fcrm.floquet import _core
from fcrm.rom import build_rom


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


def run(n_modes: int, grid: int, sample: int, peak: float) -> None:
    rom = build_rom(load_config(), modes=n_modes)
    fn = rom.natural_frequencies_hz
    f = np.linspace(0.5 * fn[0], 2.2 * fn[-1], grid)
    a = np.linspace(0.0, 200.0, grid)
    fq.max_multiplier_grid(rom, f[:2], a[:2])  # compile / load cache
    t = time.perf_counter()
    mu = fq.max_multiplier_grid(rom, f, a)
    t_fast = time.perf_counter() - t
    pts = f.size * a.size
    prep = _core.prepare(rom)
    fl = 0.0
    for x in f:
        ns, jm = _core.steps_for(prep, 1 / x, a[-1], 2 * np.pi * x, _core.DEFAULT_ORDER)
        fl += a.size * float(_core.flops_per_point(n_modes, ns, jm, kdiag=prep.kdiag,
                                                   ddiag=prep.ddiag)[0])
    rate = fl / t_fast

    rng = np.random.default_rng(1)
    idx = [(rng.integers(f.size), rng.integers(a.size)) for _ in range(sample)]
    t = time.perf_counter()
    ivp = np.array([ivp_max_multiplier(rom, f[i], a[j]) for i, j in idx])
    t_ivp = (time.perf_counter() - t) / sample
    conv = np.array([fq.max_multiplier_grid(rom, [f[i]], [a[j]], order=30, step_factor=2.0)[0, 0]
                     for i, j in idx])
    fast_s = np.array([mu[i, j] for i, j in idx])
    t = time.perf_counter()
    mu_conv = fq.max_multiplier_grid(rom, f, a, order=30, step_factor=2.0)
    t_conv = time.perf_counter() - t
    thr = 1.0 + 1e-9
    flips = int(np.sum((mu > thr) != (mu_conv > thr)))
    ivp_flips = int(np.sum((ivp > thr) != (conv > thr)))

    print(f"N = {n_modes}: grid {grid} x {grid}, f = {f[0]:.2f}..{f[-1]:.1f} Hz, "
          f"a0 = 0..{a[-1]:.0f} m/s^2, highest mode {fn[-1]:.1f} Hz")
    print(f"  fast path      : {pts / t_fast:12.1f} points/s  ({t_fast:.2f} s for the grid)")
    print(f"  solve_ivp loop : {1 / t_ivp:12.1f} points/s  (DOP853 rtol 1e-8, {sample} sampled "
          f"points, extrapolated {t_ivp * pts:.0f} s for the grid)")
    print(f"  ratio          : {t_ivp * pts / t_fast:12.0f} x")
    print(f"  accuracy vs converged chart: fast grid max |d mu| = "
          f"{np.max(np.abs(mu - mu_conv)):.2e} ({flips} label flips of {pts}); "
          f"sample fast {np.max(np.abs(fast_s - conv)):.2e}, solve_ivp "
          f"{np.max(np.abs(ivp - conv)):.2e} ({ivp_flips} flips); converged grid {t_conv:.1f} s")
    print(f"  flops          : {fl / pts:.3e} per point, {rate / 1e9:.2f} GFLOP/s = "
          f"{100 * rate / peak:.1f} % of measured peak")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--grid", type=int, default=200)
    ap.add_argument("--sample", type=int, default=12)
    ap.add_argument("--modes", type=int, nargs="+", default=[1, 3, 6])
    args = ap.parse_args()
    peak = matmul_peak()
    print(f"measured matmul peak: {peak / 1e9:.1f} GFLOP/s (numpy BLAS, 3000^3, all cores)")
    for n in args.modes:
        run(n, args.grid, args.sample, peak)


if __name__ == "__main__":
    main()
