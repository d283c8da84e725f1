"""What fraction of the measured peak numba-compiled kernels of the Floquet fast path's shape reach.

bench/floquet.py reports the N = 6 fast path at a small fraction of the measured matmul peak.
This script measures, on one core and in one run, the rate of:

  gemm     the most favourable operation of the pipeline: batched 12 x 12 matrix products
           with the a0 lanes innermost (the shape of the interval products), source generated
           and fully unrolled over the matrix indices so the lane loop vectorises
  horner   an upper bound for any numba kernel: generated straight-line Horner chains held in
           registers (no loads or stores in the loop body besides one input and one output)
  eig      fcrm's lane-batched Hessenberg + Francis QR spectral radius on the monodromies of
           the N = 6 bench grid (nominal 10 (2N)^3 flops, the count bench/floquet.py uses)
  coef     fcrm's amplitude-polynomial coefficient recursion on the same grid (its own count)

each against the per-core share of the measured matmul peak (numpy BLAS, all cores, divided by
the core count), with numba's default code generation and again with 512-bit vectors allowed
(LLVM's prefer-256-bit tuning switched off through NUMBA_CPU_FEATURES, in a child process).

Usage: .venv/bin/python bench/floquet_ceiling.py [--grid 100]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

import numpy as np


def gemm_kernel(m: int, lanes: int, squarings: int):
    """C = A A repeated `squarings` times per block of `lanes` (m, m) matrices, generated."""
    from numba import njit

    src = ["def sq(x):", "  nb = x.shape[0]", f"  a = np.empty(({m * m}, {lanes}))",
           f"  c = np.empty(({m * m}, {lanes}))", "  for u in range(nb):",
           f"    for i in range({m * m}):", f"      for l in range({lanes}):",
           "        a[i, l] = x[u, i, l]", f"    for it in range({squarings}):",
           f"      for r in range({m}):", f"        for l in range({lanes}):"]
    for k in range(m):
        src.append(f"          xa = a[r * {m} + {k}, l]")
        for b in range(m):
            src.append(f"          c{b} {'=' if k == 0 else '+='} xa * a[{k * m + b}, l]")
    src += [f"          c[r * {m} + {b}, l] = c{b}" for b in range(m)]
    src += [f"      for i in range({m * m}):", f"        for l in range({lanes}):",
            "          a[i, l] = c[i, l]", f"    for i in range({m * m}):",
            f"      for l in range({lanes}):", "        x[u, i, l] = a[i, l]"]
    ns = {"np": np}
    exec("\n".join(src), ns)  # noqa: S102 - generated benchmark kernel
    return njit(fastmath={"contract"})(ns["sq"])


def horner_kernel(degree: int, chains: int):
    """Straight-line Horner chains of one scalar input: the register-resident upper bound."""
    from numba import njit

    src = ["def hor(s, coef, out):"]
    src += [f"  c{m}_{j} = coef[{m}, {j}]" for m in range(degree) for j in range(chains)]
    src += ["  for i in range(s.shape[0]):", "    x = s[i]"]
    src += [f"    a{j} = c{degree - 1}_{j}" for j in range(chains)]
    for m in range(degree - 2, -1, -1):
        src += [f"    a{j} = a{j} * x + c{m}_{j}" for j in range(chains)]
    src.append("    out[i] = " + " + ".join(f"a{j}" for j in range(chains)))
    ns: dict = {}
    exec("\n".join(src), ns)  # noqa: S102 - generated benchmark kernel
    return njit(fastmath={"contract"})(ns["hor"])


def best(fn, reps: int = 7) -> float:
    fn()
    t = np.inf
    for _ in range(reps):
        t0 = time.perf_counter()
        fn()
        t = min(t, time.perf_counter() - t0)
    return t


def child(grid: int) -> dict:
    """Rates [flop/s] of the four kernels on one core."""
    import numba

    from fcrm.config import load_config
    from fcrm.floquet import _core, _kernels
    from fcrm.rom import build_rom

    numba.set_num_threads(1)
    out = {}
    m, lanes, sq = 12, 16, 10
    x = np.random.default_rng(0).random((4000 // lanes, m * m, lanes)) * 0.1
    k = gemm_kernel(m, lanes, sq)
    y = x[:1].copy()
    k(y)
    ref = x[0].reshape(m, m, lanes).transpose(2, 0, 1)
    for _ in range(sq):
        ref = ref @ ref
    assert np.allclose(y[0].reshape(m, m, lanes).transpose(2, 0, 1), ref, rtol=1e-9, atol=0)
    out["gemm"] = 2 * m**3 * x.shape[0] * lanes * sq / best(lambda: k(x.copy()))
    deg, ch = 16, 4
    h = horner_kernel(deg, ch)
    s = np.random.default_rng(1).random(4096)
    coef = np.random.default_rng(2).random((deg, ch))
    res = np.empty_like(s)
    out["horner"] = 2 * ch * (deg - 1) * s.size * 20 / best(
        lambda: [h(s, coef, res) for _ in range(20)])
    # the fcrm kernels on the N = 6 bench grid (bench/floquet.py's ranges, coarser)
    rom = build_rom(load_config(), modes=6)
    fn = rom.natural_frequencies_hz
    f = np.linspace(0.5 * fn[0], 2.2 * fn[-1], grid)
    a = np.linspace(0.0, 200.0, grid)
    p = _core.prepare(rom)
    harm = [np.array([[2 * np.pi * v, 1.0, 0.0]]) for v in f]
    sc = np.ascontiguousarray(np.broadcast_to(a, (grid, grid)))
    t_coef = np.inf
    orig = _kernels.batch_poly_coefficients

    def timed(*args):
        nonlocal t_coef
        t0 = time.perf_counter()
        r = orig(*args)
        t_coef = min(t_coef, time.perf_counter() - t0)
        return r

    _kernels.batch_poly_coefficients = timed
    try:
        for _ in range(3):
            _, mono, _ = _core.evaluate(p, 1 / f, harm, sc, keep=True, method="poly")
    finally:
        _kernels.batch_poly_coefficients = orig
    fl = _core.poly_flops(_core.LAST_PLAN, 6, np.full(grid, grid), kdiag=p.kdiag,
                          ddiag=p.ddiag)
    out["coef"] = fl["coefficients"] / t_coef
    sv = np.r_[p.omega, np.ones(6)]
    hm = (sv[None, None, :, None] * mono / sv[None, None, None, :]).reshape(-1, m, m)
    lanes = _core.POLY_LANES  # as the fast path batches them
    nb = hm.shape[0] // lanes
    blocks = np.ascontiguousarray(np.moveaxis(hm[:nb * lanes].reshape(nb, lanes, m, m), 1, 3))
    rad = np.empty(lanes)
    failed = np.empty(lanes, np.bool_)

    def eig():
        for b in blocks:
            _kernels.batch_radius(b.copy(), rad, failed, 30)

    out["eig"] = 10.0 * m**3 * nb * lanes / best(eig, 3)
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--grid", type=int, default=100)
    ap.add_argument("--child", action="store_true")
    args = ap.parse_args()
    if args.child:
        print(json.dumps(child(args.grid)))
        return
    import llvmlite.binding as ll
    from floquet import matmul_peak  # bench/floquet.py, beside this script

    peak = matmul_peak()
    ncores = os.cpu_count() or 1
    feats = ll.get_host_cpu_features().flatten()
    runs = {"default code generation": dict(os.environ),
            "512-bit vectors allowed": {**os.environ,
                                        "NUMBA_CPU_FEATURES": feats + ",-prefer-256-bit"}}
    rates = {}
    for name, env in runs.items():
        r = subprocess.run([sys.executable, __file__, "--child", "--grid", str(args.grid)],
                           env=env, capture_output=True, text=True, check=True)
        rates[name] = json.loads(r.stdout.strip().splitlines()[-1])
    peak = max(peak, matmul_peak())
    core = peak / ncores
    print(f"load average {os.getloadavg()[0]:.2f}; measured matmul peak {peak / 1e9:.1f} "
          f"GFLOP/s on {ncores} cores = {core / 1e9:.1f} GFLOP/s per core")
    print(f"{'kernel (one core)':<44}" + "".join(f"{n:>28}" for n in runs))
    labels = {"horner": "register-resident Horner (upper bound)",
              "gemm": "batched 12x12 products, generated/unrolled",
              "coef": "fcrm coefficient recursion (N = 6)",
              "eig": "fcrm lane-batched QR radius (nominal flops)"}
    for key, label in labels.items():
        cells = "".join(f"{rates[n][key] / 1e9:14.1f} GFLOP/s {100 * rates[n][key] / core:5.1f} %"
                        for n in runs)
        print(f"{label:<44}{cells}")


if __name__ == "__main__":
    main()
