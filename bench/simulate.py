"""Benchmark of fcrm.simulate (issue 5): compiled path vs a solve_ivp loop, and a sweep.

3-mode model of the paper's arm (build_rom on defaults), axial excitation above the mode-1
threshold (a0 = 25 m/s^2 at 14.1 Hz), 2000 excitation periods sampled 50 times a period.
Accuracy: steady amplitude (half peak-to-peak tip deflection over the last 2 periods) against
a tight reference (solve_ivp DOP853, rtol 1e-12, on the compiled RHS). Then a 200-frequency
up + down sweep on 1 and on 2 threads: parallel efficiency = T1 / (2 T2).
"""

from __future__ import annotations

import time

import numba
import numpy as np
from scipy.integrate import solve_ivp

from fcrm.config import load_config
from fcrm.rom import build_rom
from fcrm.simulate import frequency_sweep, harmonic_axial, simulate
from fcrm.simulate.rhs import model_tuple, state_derivative

A0, F, PERIODS, SPP = 25.0, 14.1, 2000, 50


def amplitude(w: np.ndarray) -> float:
    tail = w[-2 * SPP - 1:]
    return 0.5 * float(np.ptp(tail))


def main() -> None:
    rom = build_rom(load_config(), modes=3)
    n = rom.modes
    T = PERIODS / F
    t = np.linspace(0.0, T, PERIODS * SPP + 1)
    mot = harmonic_axial(A0, F)
    y0 = np.zeros(2 * n)
    y0[0] = 1e-3 / rom.tip_shape[0]

    # tight reference (independent integrator) on the compiled right-hand side
    mdl, exc = model_tuple(rom), mot.pack()
    mw = np.empty((n, n + 1))

    def fast(tt, y):
        dy = np.empty(2 * n)
        state_derivative(tt, y, mdl, exc, dy, mw)
        return dy

    t0 = time.perf_counter()
    ref = solve_ivp(fast, (0, T), y0, method="DOP853", t_eval=t, rtol=1e-12, atol=1e-15)
    a_ref = amplitude(ref.y[:n].T @ rom.tip_shape)
    print(f"reference (DOP853 rtol 1e-12, compiled RHS): {time.perf_counter() - t0:.1f} s, "
          f"amplitude {1e3 * a_ref:.9f} mm")

    # compiled path (warm up the JIT first)
    simulate(rom, 0.1, axial=(A0, F), q0=y0[:n], rtol=1e-10, dt_s=1 / (F * SPP))
    t0 = time.perf_counter()
    r = simulate(rom, T, axial=(A0, F), q0=y0[:n], rtol=1e-8, atol=1e-11, dt_s=1 / (F * SPP))
    t_fast = time.perf_counter() - t0
    a_fast = amplitude(r.tip_deflection_m)
    t0 = time.perf_counter()
    r4 = simulate(rom, T, axial=(A0, F), q0=y0[:n], method="rk4", dt_s=1 / (F * SPP * 8))
    t_rk4 = time.perf_counter() - t0
    a_rk4 = amplitude(r4.tip_deflection_m[::8])

    # solve_ivp loop with a Python right-hand side
    def slow(tt, y):
        return np.concatenate([y[n:], rom.acceleration(y[:n], y[n:],
                                                       A0 * np.cos(2 * np.pi * F * tt), 0.0)])

    t0 = time.perf_counter()
    sl = solve_ivp(slow, (0, T), y0, method="DOP853", t_eval=t, rtol=1e-8, atol=1e-11)
    t_slow = time.perf_counter() - t0
    a_slow = amplitude(sl.y[:n].T @ rom.tip_shape)
    rel = lambda a: abs(a / a_ref - 1)  # noqa: E731
    print(f"compiled dopri5 (rtol 1e-8):       {t_fast:7.3f} s, rel. amplitude error "
          f"{rel(a_fast):.2e}")
    print(f"compiled rk4 (400 steps/period):   {t_rk4:7.3f} s, rel. amplitude error "
          f"{rel(a_rk4):.2e}")
    print(f"solve_ivp DOP853 rtol 1e-8, Python RHS: {t_slow:7.3f} s ({sl.nfev} RHS calls), "
          f"rel. amplitude error {rel(a_slow):.2e}")
    print(f"speed-up compiled dopri5 / solve_ivp: {t_slow / t_fast:.0f}x")

    # 200-frequency sweep, up and down (two chains), 1 vs 2 threads
    fr = np.linspace(13.9, 14.5, 200)
    kw = dict(direction="both", max_periods=300, samples_per_period=SPP)
    frequency_sweep(rom, fr[:3], A0, **kw)  # compile
    s1 = frequency_sweep(rom, fr, A0, threads=1, **kw)
    s2 = frequency_sweep(rom, fr, A0, threads=min(2, numba.config.NUMBA_NUM_THREADS), **kw)
    same = np.allclose(s1.tip_amplitude_mm, s2.tip_amplitude_mm, equal_nan=True)
    print(f"sweep 200 frequencies x (up, down), rk4 {SPP} steps/period, <= 300 periods each: "
          f"1 thread {s1.elapsed_s:.2f} s, 2 threads {s2.elapsed_s:.2f} s, parallel "
          f"efficiency {s1.elapsed_s / (2 * s2.elapsed_s):.2f}, identical results: {same}")
    print(f"  unbounded points: up {int(np.sum(~s2.bounded[0]))}, down "
          f"{int(np.sum(~s2.bounded[1]))}; max amplitude "
          f"{np.max(np.where(s2.bounded, s2.tip_amplitude_mm, 0)):.1f} mm")


if __name__ == "__main__":
    main()
