"""Sweep engine vs the batched kernels: wall times and ratios measured in one run.

    .venv/bin/python bench/sweep.py [--cases chart,steady,atlas] [--repeat 2]
    .venv/bin/python bench/sweep.py --only targets    # just the 20 x 400 x 50 targets, once
    .venv/bin/python bench/sweep.py --only dask       # (or pool): one of them, once

--only runs the chart case alone, one pair per target (pool and Dask, or the one named): about
4 x the in-process chart time plus the two sweeps, a few minutes on an idle 2-core machine.

chart:  the issue-18 grid, 20 payloads (0-0.2 kg) x 400 axial frequencies (1-80 Hz) x 50
        amplitudes (1-300 m/s^2, log), 4 modes, zeta = 0.01, `max_multiplier`:
        `fcrm sweep` (a subprocess: interpreter start, worker start, store) with the default
        process pool and with --dask-workers 2, against the in-process batched chart
        (build_rom + stability_chart(rom, F, A, refine=False), one call per payload).
        Targets: pool <= 2 x chart + 10 s, Dask <= 2.5 x chart + 15 s.
steady: 200 `steady_amplitude` points (lateral forcing 0.1 and 0.3 m/s^2 x 100 frequencies
        2-12 Hz) through run_sweep (process pool) against fcrm.simulate.frequency_sweep on
        the same points with the quantity's integrator settings (dopri5, rtol 1e-9, tol 1e-6,
        atol 1e-9 m, <= 5000 periods, period multiple <= 8). Target: >= 0.8 x its points/s.
atlas:  10^7 points, payload (20) x frequency (400) x amplitude (50) x damping (25),
        `max_multiplier`, N = 3, through `fcrm sweep` on all cores: time and points/s.

The machine may be shared: the load average (os.getloadavg) is printed with every timing, and
each case is run `--repeat` times (all values printed, the best is used for the ratio).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

CLI = [sys.executable, "-c", "from fcrm.cli import main; main()"]

CHART_SPEC = """
[base]
"model.modes" = 4
"damping.ratio" = 0.01
[axes]
"payload.mass" = { start = 0.0, stop = 0.2, num = 20 }
"excitation.axial_frequency" = { start = 1.0, stop = 80.0, num = 400 }
"excitation.axial_amplitude" = { start = 1.0, stop = 300.0, num = 50, log = true }
[quantity]
name = "max_multiplier"
"""

ATLAS_SPEC = """
[base]
"model.modes" = 3
[axes]
"payload.mass" = { start = 0.0, stop = 0.2, num = 20 }
"excitation.axial_frequency" = { start = 1.0, stop = 80.0, num = 400 }
"excitation.axial_amplitude" = { start = 1.0, stop = 300.0, num = 50, log = true }
"damping.ratio" = { start = 0.005, stop = 0.05, num = 25, log = true }
[quantity]
name = "max_multiplier"
"""

STEADY_FREQS = (2.0, 12.0, 100)
STEADY_LAT = (0.1, 0.3)


def load() -> str:
    return "load {:.2f} {:.2f} {:.2f}".format(*os.getloadavg())


def _children_cpu() -> float:
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


def cli_sweep(spec: Path, out: Path, *extra: str) -> tuple[float, dict]:
    """Wall time of `fcrm sweep` as a subprocess; the summary gets its CPU time (the CLI and
    every worker it started and reaped) as cpu_s."""
    c0, t0 = _children_cpu(), time.perf_counter()
    r = subprocess.run([*CLI, "sweep", str(spec), "--out", str(out), "--quiet", "--json",
                        *extra], capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if r.returncode != 0:
        raise SystemExit(f"fcrm sweep failed: {r.stderr.strip()}")
    return wall, {**json.loads(r.stdout), "cpu_s": _children_cpu() - c0}


def chart_in_process() -> tuple[float, float]:
    import numpy as np

    import fcrm
    from fcrm.floquet import stability_chart

    cfg = fcrm.load_config(overrides={"model.modes": 4, "damping.ratio": 0.01})
    f, a = np.linspace(1.0, 80.0, 400), np.geomspace(1.0, 300.0, 50)
    stability_chart(fcrm.build_rom(cfg), f[:4], a, refine=False)  # kernels loaded
    c0, t0 = time.process_time(), time.perf_counter()
    for m in np.linspace(0.0, 0.2, 20):
        rom = fcrm.build_rom(cfg.with_overrides({"payload.mass": float(m)}))
        stability_chart(rom, f, a, refine=False)
    return time.perf_counter() - t0, time.process_time() - c0


KINDS = {"pool": (), "dask": ("--dask-workers", "2")}
TARGETS = {"pool": (2.0, 10.0), "dask": (2.5, 15.0)}  # sweep <= factor x chart + seconds


def case_chart(tmp: Path, repeat: int, kinds: tuple[str, ...] = ("pool", "dask")) -> dict:
    """Pairs run back to back (chart, pool sweep, chart, Dask sweep), so each ratio compares
    runs under about the same load; the median ratio over the repeats is reported."""
    import statistics

    spec = tmp / "chart.toml"
    spec.write_text(CHART_SPEC)
    rows: dict[str, list] = {k: [] for k in kinds}
    for k in range(repeat):
        for kind in kinds:
            extra = KINDS[kind]
            c, ccpu = chart_in_process()
            lc = load()
            w, s = cli_sweep(spec, tmp / f"{kind}{k}.zarr", *extra)
            rows[kind].append({"chart_s": c, "chart_cpu_s": ccpu, "sweep_s": w,
                               "sweep_cpu_s": s["cpu_s"], "ratio": w / c,
                               "cpu_ratio": s["cpu_s"] / ccpu})
            print(f"  [{lc} / {load()}] chart {c:.2f} s (cpu {ccpu:.1f} s), fcrm sweep "
                  f"{kind} {w:.2f} s (cpu {s['cpu_s']:.1f} s, {s['n_chunks']} chunks): "
                  f"{w / c:.2f} x", flush=True)
    out: dict = {"store_files": sum(1 for q in (tmp / f"{kinds[0]}0.zarr").rglob("*")
                                    if q.is_file())}
    for kind in kinds:
        fac, add = TARGETS[kind]
        r = rows[kind]
        ratio = statistics.median(x["ratio"] for x in r)
        met = [x["sweep_s"] <= fac * x["chart_s"] + add for x in r]
        out[kind] = {"runs": r, "median_ratio": ratio, "met": met}
        print(f"chart vs fcrm sweep ({kind}): median {ratio:.2f} x the in-process chart "
              f"(cpu {statistics.median(x['cpu_ratio'] for x in r):.2f} x); target <= "
              f"{fac:g} x + {add:g} s met in {sum(met)} of {len(met)} pairs")
    print(f"store files: {out['store_files']}")
    return out


def case_steady(tmp: Path, repeat: int) -> dict:
    import numpy as np

    import fcrm
    from fcrm.simulate import frequency_sweep
    from fcrm.sweep import ProcessExecutor, parse_spec, run_sweep

    lo, hi, n = STEADY_FREQS
    spec = parse_spec({"base": {"excitation.axial_amplitude": 0.0},
                       "axes": {"excitation.lateral_amplitude": list(STEADY_LAT),
                                "excitation.lateral_frequency": {"start": lo, "stop": hi,
                                                                 "num": n}},
                       "quantity": {"name": "steady_amplitude"}})
    rom = fcrm.build_rom(fcrm.load_config())
    freqs = np.linspace(lo, hi, n)
    kw = {"direction": "up", "method": "dopri5", "rtol": 1e-9, "tol": 1e-6,
          "atol_tip_m": 1e-9, "max_periods": 5000, "max_multiple": 8,
          "samples_per_period": 50}
    frequency_sweep(rom, freqs[:4], [0.0], lateral_amplitude_m_s2=0.1, **kw)  # compiled
    ts, tf = [], []
    for k in range(repeat):
        t0 = time.perf_counter()
        for lat in STEADY_LAT:
            frequency_sweep(rom, freqs, [0.0], lateral_amplitude_m_s2=lat, **kw)
        tf.append(time.perf_counter() - t0)
        print(f"  [{load()}] frequency_sweep: {tf[-1]:.2f} s", flush=True)
        res = run_sweep(spec, tmp / f"steady{k}.zarr", executor=ProcessExecutor(),
                        progress=False)
        ts.append(res.elapsed_s)
        print(f"  [{load()}] run_sweep (processes, incl. worker start): {ts[-1]:.2f} s, "
              f"{spec.n_chunks} chunks of {spec.chunk_shape}, {res.n_errors} flagged",
              flush=True)
    ratio = min(tf) / min(ts)
    print(f"steady: sweep {spec.n_points / min(ts):.1f} points/s, frequency_sweep "
          f"{spec.n_points / min(tf):.1f} points/s: ratio {ratio:.2f} (target >= 0.8: "
          f"{'met' if ratio >= 0.8 else 'NOT met'})")
    return {"sweep_s": ts, "frequency_sweep_s": tf, "ratio": ratio}


def case_atlas(tmp: Path) -> dict:
    spec = tmp / "atlas.toml"
    spec.write_text(ATLAS_SPEC)
    print(f"  [{load()}] atlas ...", flush=True)
    w, s = cli_sweep(spec, tmp / "atlas.zarr")
    files = sum(1 for q in (tmp / "atlas.zarr").rglob("*") if q.is_file())
    print(f"  [{load()}] done")
    print(f"atlas: {s['n_points']} points in {w:.1f} s = {s['n_points'] / w:.0f} points/s "
          f"({s['n_chunks']} chunks, {files} files, {s['n_errors']} errors)")
    return {"wall_s": w, "points_per_s": s["n_points"] / w, "n_chunks": s["n_chunks"],
            "files": files, "errors": s["n_errors"]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", default="chart,steady,atlas")
    ap.add_argument("--repeat", type=int, default=2, help="runs per case (best counts)")
    ap.add_argument("--only", choices=("targets", "pool", "dask"), default=None,
                    help="only the 20 x 400 x 50 chart targets (both, or one), one pair each")
    a = ap.parse_args()
    if a.only is not None:
        a.cases, a.repeat = "chart", 1
    kinds = ("pool", "dask") if a.only in (None, "targets") else (a.only,)
    out = {"cpu_count": os.cpu_count()}
    print(f"sweep bench on {os.cpu_count()} CPU cores [{load()}]")
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        for case in a.cases.split(","):
            if case == "chart":
                out["chart"] = case_chart(tmp, a.repeat, kinds)
            elif case == "steady":
                out["steady"] = case_steady(tmp, a.repeat)
            elif case == "atlas":
                out["atlas"] = case_atlas(tmp)
            else:
                raise SystemExit(f"--cases: unknown case {case!r} (chart, steady, atlas)")
    json.dump(out, sys.stdout)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
