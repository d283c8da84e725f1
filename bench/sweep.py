"""Sweep throughput: points per second on a Dask LocalCluster with 1 and 2 worker processes.

    .venv/bin/python bench/sweep.py [--quantity steady_amplitude|max_multiplier] [--points N]

Default: steady_amplitude on lateral frequency (12) x amplitude (2) of the paper's arm, 24
points of ~0.35 s (compute-bound); max_multiplier (240 points of ~4 ms) shows the per-chunk
overhead regime. Each cluster is started and warmed (imports, compiled kernels loaded) before
timing; the timed part is run_sweep itself: scheduling, evaluation, transfers and the
chunk-by-chunk zarr writes in the client.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import tempfile
import time
from pathlib import Path

GRIDS = {
    # lateral forcing sweep through mode 1 (~45 ms per point since the compiled DOP853)
    "steady_amplitude": lambda n: {
        "base": {"excitation.axial_amplitude": 0.0},
        "axes": {"excitation.lateral_frequency": {"start": 2.0, "stop": 12.0, "num": n},
                 "excitation.lateral_amplitude": [0.1, 0.3]}},
    # stability chart around the principal tongue (~4 ms per point: overhead-bound)
    "max_multiplier": lambda n: {
        "axes": {"excitation.axial_frequency": {"start": 4.0, "stop": 18.0, "num": n},
                 "excitation.axial_amplitude": {"start": 2.0, "stop": 40.0, "num": 10}}},
}


def spec(quantity: str, n: int, chunk_points: int | None):
    from fcrm.sweep import parse_spec

    d = {**GRIDS[quantity](n), "quantity": {"name": quantity}}
    if chunk_points is not None:
        d["chunk_points"] = chunk_points
    return parse_spec(d)


def timed(n_workers: int, s, tmp: Path, repeat: int) -> dict:
    import distributed

    from fcrm.sweep import DaskExecutor, run_sweep

    cluster = distributed.LocalCluster(n_workers=n_workers, processes=True,
                                       threads_per_worker=1, dashboard_address=":0")
    client = distributed.Client(cluster)
    try:
        ex = DaskExecutor(client=client)
        run_sweep(spec(s.quantity, 2 * n_workers, 1), tmp / f"warm{n_workers}.zarr",
                  executor=ex, progress=False)  # every worker imports and loads kernels
        wall = math.inf
        for k in range(repeat):  # best of `repeat`: the machine may be shared
            t0 = time.perf_counter()
            res = run_sweep(s, tmp / f"w{n_workers}-{k}.zarr", executor=ex, progress=False)
            wall = min(wall, time.perf_counter() - t0)
    finally:
        client.close()
        cluster.close()
    assert res.chunks_computed == s.n_chunks
    return {"workers": n_workers, "points": res.points_computed, "wall_s": wall,
            "points_per_s": res.points_computed / wall, "errors": res.n_errors}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quantity", default="steady_amplitude", choices=sorted(GRIDS))
    ap.add_argument("--points", type=int, default=60, help="values on the first axis")
    ap.add_argument("--chunk-points", type=int, default=4, help="points per chunk")
    ap.add_argument("--repeat", type=int, default=1, help="timed runs per case (best counts)")
    a = ap.parse_args()
    s = spec(a.quantity, a.points, a.chunk_points)
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        from fcrm.sweep import run_sweep

        run_sweep(spec(a.quantity, 2, 1), tmp / "warm0.zarr", executor="serial",
                  progress=False)
        t0 = time.perf_counter()
        ser = run_sweep(s, tmp / "serial.zarr", executor="serial", progress=False)
        serial = {"workers": 0, "points": ser.points_computed,
                  "wall_s": time.perf_counter() - t0}
        serial["points_per_s"] = serial["points"] / serial["wall_s"]
        r1, r2 = timed(1, s, tmp, a.repeat), timed(2, s, tmp, a.repeat)
    ratio = r2["points_per_s"] / r1["points_per_s"]
    print(f"sweep bench: {a.quantity} on {s.n_points} points, {s.n_chunks} chunks of "
          f"{s.chunk_shape}, {os.cpu_count()} CPU cores")
    print(f"  serial (in-process)  {serial['points_per_s']:8.1f} points/s")
    print(f"  dask, 1 worker       {r1['points_per_s']:8.1f} points/s  ({r1['wall_s']:.2f} s)")
    print(f"  dask, 2 workers      {r2['points_per_s']:8.1f} points/s  ({r2['wall_s']:.2f} s)")
    print(f"  scaling 2 / 1 workers: {ratio:.2f}x (ideal 2.00x)")
    json.dump({"quantity": a.quantity, "n_points": s.n_points, "n_chunks": s.n_chunks,
               "serial": serial, "dask_1": r1, "dask_2": r2, "scaling_ratio": ratio},
              sys.stdout)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
