"""The benches of this tree against a baseline commit, printed in one run (issue 17's target:
simulate RHS and integrators, Floquet chart and sweep within 5 % of the baseline).

A detached git worktree of --base is made in a temporary folder; then, --rounds times and
alternating (base, head, base, head, ...), the same bench scripts of THIS tree run once with
the baseline's sources first on sys.path (PYTHONPATH) and once with this tree's, each in its
own process and with its own numba cache (a warm-up run per tree first, untimed, so that
compilation is not timed). The bench scripts are this tree's: one measuring code for both.
Each figure is the best of its rounds (the machine is shared; the minimum time is the one
least disturbed). Printed: baseline, head, head / baseline for rates (points/s: > 1 is faster)
and times (s, ns: < 1 is faster), and whether it is within the 5 %.

Usage: .venv/bin/python bench/compare.py [--base eae5089] [--rounds 3]
       [--only simulate floquet sweep]
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent

# bench: (script arguments, [(metric name, regex with one number group, "time" | "rate")])
BENCHES = {
    "simulate": (["simulate.py", "--quick"], [
        ("dop853 integrator [s]", r"compiled dop853:\s+([\d.]+) s", "time"),
        ("dopri5 integrator [s]", r"compiled dopri5:\s+([\d.]+) s", "time"),
        ("rk4 integrator [s]", r"compiled rk4:\s+([\d.]+) s", "time"),
        ("RHS N = 3 bare [ns]", r"N = 3: ([\d.]+) ns bare", "time"),
        ("RHS N = 3 inside rk4 [ns]", r"N = 3: [\d.]+ ns bare, ([\d.]+) ns inside", "time"),
        ("RHS N = 5 bare [ns]", r"N = 5: ([\d.]+) ns bare", "time"),
    ]),
    "floquet": (["floquet.py", "--grid", "120", "--sample", "1", "--reps", "2", "--modes",
                 "1", "3", "--spacing", "linear"], [
        ("chart N = 1 fast path [points/s]", r"N = 1:.*?fast path \(poly\)\s+:\s+([\d.]+)",
         "rate"),
        ("chart N = 1 per-lane Taylor [points/s]", r"N = 1:.*?per-lane Taylor\s+:\s+([\d.]+)",
         "rate"),
        ("chart N = 3 fast path [points/s]", r"N = 3:.*?fast path \(poly\)\s+:\s+([\d.]+)",
         "rate"),
        ("chart N = 3 per-lane Taylor [points/s]", r"N = 3:.*?per-lane Taylor\s+:\s+([\d.]+)",
         "rate"),
    ]),
    "sweep": (["sweep.py", "--cases", "steady", "--repeat", "1"], [
        ("steady sweep, run_sweep [points/s]", r"steady: sweep ([\d.]+) points/s", "rate"),
        ("steady sweep, frequency_sweep [points/s]",
         r"frequency_sweep ([\d.]+) points/s: ratio", "rate"),
    ]),
}


def run_bench(tree: Path, args: list[str]) -> str:
    """One bench script of this tree, with `tree`'s sources imported; its stdout."""
    env = {**os.environ, "PYTHONPATH": str(tree / "src")}
    res = subprocess.run([sys.executable, str(HERE / args[0]), *args[1:]], cwd=tree, env=env,
                         capture_output=True, text=True)
    if res.returncode:
        tail = (res.stderr or res.stdout).strip().splitlines()[-1:]
        raise RuntimeError(f"{args[0]} on {tree}: exit {res.returncode}: {' '.join(tail)}")
    return res.stdout


def parse(text: str, metrics: list) -> dict:
    out = {}
    for name, rx, _ in metrics:
        m = re.search(rx, text, flags=re.S)
        out[name] = float(m.group(1)) if m else None
    return out


def best(values: list, kind: str) -> float | None:
    vals = [v for v in values if v is not None]
    if not vals:
        return None
    return min(vals) if kind == "time" else max(vals)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--base", default="eae5089", help="baseline commit (default: issue 17's)")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--only", nargs="+", choices=sorted(BENCHES), default=sorted(BENCHES))
    a = ap.parse_args()
    head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, text=True,
                          capture_output=True, check=True).stdout.strip()
    dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=ROOT,
                           text=True, capture_output=True, check=True).stdout.strip()
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores; base {a.base}, "
          f"head {head}{' + uncommitted changes' if dirty else ''}; best of {a.rounds}")
    with tempfile.TemporaryDirectory(prefix="fcrm-base-") as tmp:
        base = Path(tmp) / "base"
        subprocess.run(["git", "worktree", "add", "--detach", str(base), a.base], cwd=ROOT,
                       check=True, capture_output=True)
        try:
            trees = {"base": base, "head": ROOT}
            for name in a.only:
                args, metrics = BENCHES[name]
                for tree in trees.values():  # untimed: compile into each tree's cache
                    run_bench(tree, args)
                got = {k: [] for k in trees}
                for r in range(a.rounds):
                    for k, tree in trees.items():
                        got[k].append(parse(run_bench(tree, args), metrics))
                    print(f"  {name}: round {r + 1} of {a.rounds} done "
                          f"(load {os.getloadavg()[0]:.2f})", flush=True)
                print(f"\n{name}:\n  {'metric':42s} {'base':>12s} {'head':>12s} "
                      f"{'head/base':>9s}  within 5 %")
                for mname, _, kind in metrics:
                    b = best([g[mname] for g in got["base"]], kind)
                    h = best([g[mname] for g in got["head"]], kind)
                    if b is None or h is None:
                        print(f"  {mname:42s} {'n/a':>12s} {'n/a':>12s}  (not printed by "
                              f"one of the trees)")
                        continue
                    ratio = h / b
                    ok = ratio <= 1.05 if kind == "time" else ratio >= 1 / 1.05
                    print(f"  {mname:42s} {b:12.4g} {h:12.4g} {ratio:9.3f}  "
                          f"{'yes' if ok else 'NO'}")
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(base)], cwd=ROOT,
                           capture_output=True)


if __name__ == "__main__":
    main()
