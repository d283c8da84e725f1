"""CLI commands (sweep): `fcrm sweep spec.toml --out results.zarr` and `fcrm plot`."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated

import typer

from fcrm.cli import common
from fcrm.cli.app import app
from fcrm.cli.common import emit_json, require
from fcrm.errors import FcrmInputError

# fcrm.sweep's error messages name its API parameters; the flags they come from
_FLAGS = {"out": "--out", "resume": "--resume", "address": "--scheduler",
          "n_workers": "--dask-workers", "workers": "--workers", "executor": "--executor"}


def _flag_message(exc: FcrmInputError) -> FcrmInputError:
    """The error with its leading API parameter name replaced by the CLI flag."""
    text = str(exc)
    head = text.split(":", 1)[0].split(" ", 1)[0]
    if head in _FLAGS:
        text = _FLAGS[head] + text[len(head):]
    return FcrmInputError(text)


# (duplicates: typer option declarations, alike in shape only to fcrm shaper's --type/--damping)
@app.command("sweep")
def sweep_cmd(
    spec: Annotated[Path, typer.Argument(
        help="TOML sweep spec: tables base, axes, quantity (docs/sweep.md).")],
    out: Annotated[Path, typer.Option("--out", help="zarr store to write (or continue).")],
    resume: Annotated[bool, typer.Option(
        "--resume", help="Continue an existing store (error if it does not exist).")] = False,
    executor: Annotated[str | None, typer.Option(
        "--executor", help="serial | processes (default, all cores) | dask.")] = None,
    workers: Annotated[int | None, typer.Option(
        "--workers", help="Worker processes for --executor processes (default: all cores).")
    ] = None,
    quiet: Annotated[bool, typer.Option("--quiet", help="No progress bar or summary.")] = False,
    scheduler: Annotated[str | None, typer.Option(
        "--scheduler", help="Join a running Dask cluster, e.g. tcp://HOST:8786.")] = None,
    dask_workers: Annotated[int | None, typer.Option(
        "--dask-workers", help="Start a local Dask cluster with N worker processes.")] = None,
    json_: Annotated[bool, typer.Option("--json", help="Print the run summary as JSON.")] = False,
) -> None:
    """Evaluate a quantity on a grid of arm configs into a resumable zarr store.

    Rerunning into the same store computes only the chunks that are missing.
    """
    from fcrm.sweep import load_spec, run_sweep
    from fcrm.sweep.executors import DaskExecutor, make_executor

    require(not (scheduler and dask_workers), "--scheduler: exclusive with --dask-workers")
    try:
        if scheduler is not None or dask_workers is not None:
            require(executor in (None, "dask"),
                    f"--executor: {executor} conflicts with --scheduler/--dask-workers")
            ex = DaskExecutor(address=scheduler, n_workers=dask_workers)
        else:
            require(workers is None or executor in (None, "processes"),
                    "--workers: only for --executor processes")
            ex = make_executor(executor or "processes", workers=workers)
        sweep = load_spec(spec)
        common.check_planes(sweep.base, "sweep")
        for ax in sweep.axes:
            require(ax.key not in ("model.planes", "model.twist"),
                    f"{ax.key}: not a sweep axis yet (fcrm sweep evaluates the planar model)")
        res = run_sweep(sweep, out, executor=ex, resume=resume, progress=not quiet)
    except FcrmInputError as exc:
        raise _flag_message(exc) from None
    if json_:
        emit_json(res.to_dict())
    elif not quiet:
        sys.stderr.write(
            f"{res.path}: {res.quantity} on {res.n_points} points; computed "
            f"{res.chunks_computed} chunks ({res.points_computed} points, "
            f"{res.points_per_second:.3g} pts/s), skipped {res.chunks_skipped} done, "
            f"{res.n_errors} points with errors\n")


def _parse_sel(items: list[str] | None) -> dict[str, float]:
    from fcrm.config import parse_value

    out = {}
    for item in items or []:
        require("=" in item, f"--sel {item!r}: expected key=value")
        k, v = item.split("=", 1)
        val = parse_value(v.strip())
        require(isinstance(val, int | float) and not isinstance(val, bool),
                f"--sel {k.strip()}: value must be a number (got {v.strip()!r})")
        out[k.strip()] = val
    return out


@app.command("plot")
def plot_cmd(
    store: Annotated[Path, typer.Argument(help="zarr store written by `fcrm sweep`.")],
    x: Annotated[str, typer.Option("--x", help="Dimension on the horizontal axis.")],
    y: Annotated[str, typer.Option("--y", help="Dimension on the vertical axis.")],
    out: Annotated[Path, typer.Option("--out", help="Figure file (PNG or SVG).")],
    var: Annotated[str | None, typer.Option(
        "--var", help="Stored variable (default: the sweep's quantity).")] = None,
    sel: Annotated[list[str] | None, typer.Option(
        "--sel", help="Fix another dimension, e.g. --sel mode=1 (repeatable; nearest value).")
    ] = None,
) -> None:
    """Heat map of a stored quantity over two dimensions; failed points are grey."""
    import numpy as np

    from fcrm.sweep import open_results

    ds = open_results(store)
    var = var or ds.attrs.get("quantity")
    require(var in ds.data_vars, f"--var: {var!r} not in store "
            f"(choose from {', '.join(v for v in ds.data_vars if v != 'done')})")
    da = ds[var]
    require(da.dtype.kind in "fiub", f"--var: {var} is not numeric")
    require(x in da.dims, f"--x: {x!r} is not a dimension of {var} ({', '.join(da.dims)})")
    require(y in da.dims, f"--y: {y!r} is not a dimension of {var} ({', '.join(da.dims)})")
    require(x != y, "--y: must differ from --x")
    for k, v in _parse_sel(sel).items():
        require(k in da.dims and k not in (x, y),
                f"--sel {k}: not a free dimension of {var}")
        da = da.sel({k: v}, method="nearest")
    rest = [d for d in da.dims if d not in (x, y)]
    for d in rest:
        require(da.sizes[d] == 1, f"--sel: dimension {d!r} has {da.sizes[d]} values; "
                f"fix it with --sel {d}=VALUE")
    da = da.isel({d: 0 for d in rest}).transpose(y, x).load()
    suffix = out.suffix.lower()
    require(suffix in (".png", ".svg", ".pdf"), f"--out: expected .png, .svg or .pdf "
            f"(got {out.name})")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    def label(name: str) -> str:
        u = ds[name].attrs.get("units", "-") if name in ds.variables else "-"
        return f"{name} [{u}]"

    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    cmap = plt.get_cmap("viridis").with_extremes(bad="0.6")
    vals = np.ma.masked_invalid(da.values.astype(float))
    if vals.count() == 0:
        raise FcrmInputError(f"--var: {var} has no finite values in this selection")
    mesh = ax.pcolormesh(da[x].values, da[y].values, vals, cmap=cmap, shading="nearest")
    fig.colorbar(mesh, ax=ax, label=f"{var} [{da.attrs.get('units', '-')}]")
    ax.set_xlabel(label(x))
    ax.set_ylabel(label(y))
    fixed = ", ".join(f"{d}={da[d].item():.4g}" for d in da.coords if da[d].ndim == 0)
    ax.set_title(f"{var}" + (f" ({fixed})" if fixed else ""))
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=120)
    plt.close(fig)
    sys.stderr.write(f"wrote {out}\n")
