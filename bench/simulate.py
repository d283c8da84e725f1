"""Benchmark of fcrm.simulate (issue 5): compiled path vs a solve_ivp loop, and a sweep.

3-mode model of the paper's arm (build_rom on defaults), axial excitation above the mode-1
threshold (a0 = 25 m/s^2 at 14.1 Hz), 2000 excitation periods sampled 50 times a period.
Accuracy: steady amplitude (half peak-to-peak tip deflection over the last 2 periods) against
a tight reference (solve_ivp DOP853, rtol 1e-12, on the compiled RHS). The headline ratio is
the same method at the same tolerance on both sides: compiled DOP853 vs solve_ivp DOP853
with a Python right-hand side, both rtol 1e-8. Then the cost of one right-hand-side call,
and a 200-frequency up + down sweep on 1 and on 2 threads: parallel efficiency = T1 / (2 T2)
(with the load average and the CPU seconds the process got, since the cores are shared, and
the ceiling the hardware allows: the same per-thread work on 1 and on 2 threads).

`--quick`: the compiled right-hand side and integrators only (before / after comparisons).
"""

from __future__ import annotations

import os
import sys
import threading
import time

import numba
import numpy as np
from scipy.integrate import solve_ivp

from fcrm.config import load_config
from fcrm.rom import build_rom
from fcrm.simulate import frequency_sweep, harmonic_axial, simulate
from fcrm.simulate.integrators import rk4
from fcrm.simulate.rhs import model_tuple, state_derivative
from fcrm.simulate.steady import NRES
from fcrm.simulate.sweep import last_sweep_stats, sweep_point

A0, F, PERIODS, SPP = 25.0, 14.1, 2000, 50
TOL = 1e-6  # "equal accuracy": steady amplitude within 1e-6 (relative) of the reference


def amplitude(w: np.ndarray) -> float:
    tail = w[-2 * SPP - 1:]
    return 0.5 * float(np.ptp(tail))


@numba.njit(_nrt=False)
def _rhs_loop(y, dy, mw, k, mdl, exc):
    s = 0.0
    for i in range(k):
        y[0] += 1e-15  # keep the calls from being hoisted
        state_derivative(1e-5 * i, y, mdl, exc, dy, mw)
        s += dy[y.shape[0] // 2]
    return s


def rhs_cost(rom, exc) -> tuple[float, float]:
    """Best-of-20 time [ns] of one compiled state_derivative call (N = rom.modes): in a bare
    loop, and per evaluation inside the compiled RK4 integrator (its update included)."""
    n = rom.modes
    mdl = model_tuple(rom)
    y, dy, mw = np.full(2 * n, 1e-3), np.empty(2 * n), np.empty((n, n + 1))
    _rhs_loop(y, dy, mw, 10, mdl, exc)
    y0 = np.zeros(2 * n)
    y0[0] = 1e-3 / rom.tip_shape[0]
    Y = np.zeros((2, 2 * n))
    k = 50_000
    rk4(mdl, exc, y0, 0.0, 1e-5, 10, 10, 1.0, Y)
    bare = inner = np.inf
    for _ in range(20):
        t0 = time.perf_counter()
        _rhs_loop(y, dy, mw, 4 * k, mdl, exc)
        bare = min(bare, (time.perf_counter() - t0) / (4 * k))
        t0 = time.perf_counter()
        rk4(mdl, exc, y0, 0.0, 1 / (F * 400), k, k, 1.0, Y)
        inner = min(inner, (time.perf_counter() - t0) / (4 * k))
    return 1e9 * bare, 1e9 * inner


def parallel_ceiling(rom) -> float:
    """T1 / T2 for the same per-thread work (a fixed list of sweep points) on 1 and on 2
    threads: what the hardware allows this kernel, independent of any scheduling."""
    mdl = model_tuple(rom)
    n2 = 2 * rom.modes
    args = (np.zeros((0, 5)), np.zeros((0, 5)), np.array([0.0, 0.0, 1.0]))

    def work() -> None:
        for f in np.linspace(13.9, 14.5, 24):
            y = np.zeros(n2)
            y[0] = 1e-6 / rom.tip_shape[0]
            sweep_point(mdl, 1, *args, f, A0, 0.0, y, -1.0, True, SPP, 1e-8, 1e-11, 0.4, 20,
                        300, 1e-5, 1e-8 / np.max(np.abs(rom.tip_shape)), 4, np.zeros(NRES))

    work()
    t1 = t2 = np.inf
    for _ in range(3):
        t0 = time.perf_counter()
        work()
        t1 = min(t1, time.perf_counter() - t0)
        pool = [threading.Thread(target=work) for _ in range(2)]
        t0 = time.perf_counter()
        for th in pool:
            th.start()
        for th in pool:
            th.join()
        t2 = min(t2, time.perf_counter() - t0)
    return t1 / t2


def integrator_times(rom, y0: np.ndarray, rel, repeat: int = 3) -> dict:
    """Best-of-repeat wall time [s] and relative amplitude error of the compiled dop853,
    dopri5 (rtol 1e-8) and rk4 (400 steps/period) over PERIODS periods (JIT warmed up)."""
    n = rom.modes
    T = PERIODS / F
    kw = dict(axial=(A0, F), q0=y0[:n], dt_s=1 / (F * SPP))
    for m in ("dop853", "dopri5"):
        simulate(rom, 0.1, method=m, rtol=1e-8, atol=1e-11, **kw)
    simulate(rom, 0.1, method="rk4", axial=(A0, F), q0=y0[:n], dt_s=1 / (F * SPP * 8))
    res = {}
    for m in ("dop853", "dopri5", "rk4"):
        best = np.inf
        for _ in range(repeat):
            t0 = time.perf_counter()
            if m == "rk4":
                r = simulate(rom, T, axial=(A0, F), q0=y0[:n], method="rk4",
                             dt_s=1 / (F * SPP * 8))
                a = amplitude(r.tip_deflection_m[::8])
            else:
                r = simulate(rom, T, method=m, rtol=1e-8, atol=1e-11, **kw)
                a = amplitude(r.tip_deflection_m)
            best = min(best, time.perf_counter() - t0)
        res[m] = (best, rel(a))
    return res


def quick() -> None:
    """`--quick`: only the compiled right-hand side and integrators (no solve_ivp reference,
    no sweep), for before / after comparisons on a loaded machine (compare minima)."""
    rom = build_rom(load_config(), modes=3)
    n = rom.modes
    y0 = np.zeros(2 * n)
    y0[0] = 1e-3 / rom.tip_shape[0]
    exc = harmonic_axial(A0, F).pack()
    res = integrator_times(rom, y0, lambda a: a, repeat=5)
    for m in ("dop853", "dopri5", "rk4"):
        print(f"compiled {m}: {res[m][0]:7.3f} s, amplitude {1e3 * res[m][1]:.12f} mm")
    for nm in (3, 5):
        bare, inner = rhs_cost(rom if nm == 3 else build_rom(load_config(), modes=nm), exc)
        print(f"RHS call, N = {nm}: {bare:.1f} ns bare, {inner:.1f} ns inside rk4")


def main() -> None:
    print(f"load average {os.getloadavg()}, cores {sorted(os.sched_getaffinity(0))}, "
          f"numba threads {numba.config.NUMBA_NUM_THREADS}")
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
    rel = lambda a: abs(a / a_ref - 1)  # noqa: E731

    # compiled paths (JIT warmed up first), best of 3
    res = integrator_times(rom, y0, rel)

    # solve_ivp loop with a Python right-hand side (same method and tolerances)
    def slow(tt, y):
        return np.concatenate([y[n:], rom.acceleration(y[:n], y[n:],
                                                       A0 * np.cos(2 * np.pi * F * tt), 0.0)])

    t0 = time.perf_counter()
    sl = solve_ivp(slow, (0, T), y0, method="DOP853", t_eval=t, rtol=1e-8, atol=1e-11)
    t_slow = time.perf_counter() - t0
    e_slow = rel(amplitude(sl.y[:n].T @ rom.tip_shape))
    for m, label in (("dop853", "compiled dop853 (rtol 1e-8):      "),
                     ("dopri5", "compiled dopri5 (rtol 1e-8):      "),
                     ("rk4", "compiled rk4 (400 steps/period):  ")):
        print(f"{label}{res[m][0]:7.3f} s, rel. amplitude error {res[m][1]:.2e}")
    print(f"solve_ivp DOP853 rtol 1e-8, Python RHS: {t_slow:7.3f} s ({sl.nfev} RHS calls), "
          f"rel. amplitude error {e_slow:.2e}")
    ok = res["dop853"][1] < TOL and e_slow < TOL
    print(f"speed-up compiled dop853 / solve_ivp DOP853: {t_slow / res['dop853'][0]:.0f}x "
          f"(both within {TOL:g} of the reference: {ok}); compiled dopri5: "
          f"{t_slow / res['dopri5'][0]:.0f}x")
    for nm in (3, 5):
        bare, inner = rhs_cost(rom if nm == 3 else build_rom(load_config(), modes=nm), exc)
        print(f"RHS call, N = {nm}: {bare:.0f} ns in a bare compiled loop, {inner:.0f} ns per "
              f"evaluation inside compiled RK4 (update included), best of 20")

    # 200-frequency sweep, up and down (two chains), 1 vs 2 threads
    fr = np.linspace(13.9, 14.5, 200)
    kw = dict(direction="both", max_periods=300, samples_per_period=SPP)
    frequency_sweep(rom, fr[:3], A0, **kw)  # compile
    runs = {}
    for th in (1, 2, 1, 2):  # interleaved, best of two each
        c0 = time.process_time()
        s = frequency_sweep(rom, fr, A0, threads=min(th, numba.config.NUMBA_NUM_THREADS), **kw)
        cpu = time.process_time() - c0
        if th not in runs or s.elapsed_s < runs[th][0].elapsed_s:
            runs[th] = (s, cpu, dict(last_sweep_stats))
    (s1, c1, _), (s2, c2, st2) = runs[1], runs[2]
    same = np.array_equal(s1.tip_amplitude_mm, s2.tip_amplitude_mm)
    print(f"sweep 200 frequencies x (up, down), rk4 {SPP} steps/period, <= 300 periods each: "
          f"1 thread {s1.elapsed_s:.2f} s, 2 threads {s2.elapsed_s:.2f} s, parallel "
          f"efficiency {s1.elapsed_s / (2 * s2.elapsed_s):.2f}, identical results: {same}")
    print(f"  CPU seconds the process got: {c1:.2f} (1 thread), {c2:.2f} (2 threads: "
          f"{c2 / s2.elapsed_s:.2f} cores busy on average); 2 threads: "
          f"{st2['computed']} points computed, {st2['discarded']} speculative ones discarded, "
          f"{st2['lanes']} lanes; load average now {os.getloadavg()[0]:.2f}")
    print(f"  hardware ceiling on this machine (same work per thread, 1 vs 2 threads): "
          f"{parallel_ceiling(rom):.2f}")
    print(f"  unbounded points: up {int(np.sum(~s2.bounded[0]))}, down "
          f"{int(np.sum(~s2.bounded[1]))}; max amplitude "
          f"{np.max(np.where(s2.bounded, s2.tip_amplitude_mm, 0)):.1f} mm")


if __name__ == "__main__":
    quick() if "--quick" in sys.argv[1:] else main()
