"""`fcrm stress` and `fcrm design`."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated

import typer

from fcrm.cli.app import app
from fcrm.cli.common import (
    ConfigOpt,
    JsonOpt,
    PlotOpt,
    SetOpt,
    emit_json,
    get_config,
    require,
)
from fcrm.cli.sweep_cmds import _flag_message
from fcrm.errors import FcrmInputError


@app.command("stress")
def stress_cmd(
    config: ConfigOpt = None,
    set_: SetOpt = None,
    accel: Annotated[float, typer.Option(
        "--accel", help="Peak lateral acceleration of the move [m/s^2].")] = 0.0,
    safety: Annotated[float | None, typer.Option(
        "--safety-factor", help="Required safety factor on the allowable stress [-].")] = None,
    dynamic: Annotated[float, typer.Option(
        "--dynamic-factor",
        help="Factor on the move's acceleration [-], >= 1 (2: a step's overshoot).")] = 1.0,
    direction: Annotated[float, typer.Option(
        "--direction-deg", help="Direction of the move from the in-plane z axis towards y "
        "[deg]: both planes bend (needs a section shape).")] = 0.0,
    json_: JsonOpt = False,
    plot: PlotOpt = None,
) -> None:
    """Root bending stress under the move's acceleration and gravity, against the allowable."""
    from fcrm.statics.stress import arm_stress

    cfg = get_config(config, set_)
    require(safety is None or safety > 0, f"--safety-factor: must be > 0 (got {safety})")
    require(math.isfinite(direction), f"--direction-deg: must be finite (got {direction})")
    res = arm_stress(cfg, accel, safety, dynamic, direction_deg=direction)
    if _plot_or_json(res, plot, json_):
        return
    sf = res.safety_factor
    typer.echo(f"root stress {res.max_stress_pa / 1e6:.4g} MPa (bending "
               f"{res.bending_stress_pa / 1e6:.4g}, axial {res.axial_stress_pa / 1e6:.4g}), "
               f"allowable {res.allowable_pa / 1e6:.4g} MPa, safety factor "
               + (f"{sf:.3g}" if sf != float("inf") else "unbounded (no load)")
               + ("" if res.meets is None else (" >= " if res.meets else " < ")
                  + f"{res.required_safety_factor:g} required"))


@app.command("design")
def design_cmd(
    spec: Annotated[Path, typer.Argument(help="Design spec TOML ([arm], [variables], "
                                              "[requirements], [objectives]).")],
    json_: JsonOpt = False,
    plot: PlotOpt = None,
    write_config: Annotated[Path | None, typer.Option(
        "--write-config", help="Write the best design (or --pick N) as an arm config.")] = None,
    pick: Annotated[int | None, typer.Option(
        "--pick", help="Index N (from 0, in the order of 'designs') for --write-config.")] = None,
    workers: Annotated[int | None, typer.Option(
        "--workers", help="Evaluate in N local worker processes.")] = None,
    scheduler: Annotated[str | None, typer.Option(
        "--scheduler", help="Join a running Dask cluster, e.g. tcp://HOST:8786.")] = None,
    dask_workers: Annotated[int | None, typer.Option(
        "--dask-workers", help="Start a local Dask cluster with N worker processes.")] = None,
) -> None:
    """The lightest arm (or the mass / cycle-time front) that meets the spec's requirements.

    The evaluations of a generation, of the first look's grid and the verifications run in
    this process, in --workers N local processes or on a Dask cluster (--dask-workers N,
    --scheduler ADDRESS); the result is the same.
    """
    from fcrm.design import optimise_design, parse_design_spec
    from fcrm.sweep.executors import DaskExecutor, ProcessExecutor

    flags = [f for f, v in (("--workers", workers), ("--scheduler", scheduler),
                            ("--dask-workers", dask_workers)) if v is not None]
    require(len(flags) <= 1, f"{flags[0] if flags else ''}: exclusive with "
                             f"{', '.join(flags[1:])}")
    require(workers is None or workers >= 1, f"--workers: must be >= 1 (got {workers})")
    require(dask_workers is None or dask_workers >= 1,
            f"--dask-workers: must be >= 1 (got {dask_workers})")
    sp = parse_design_spec(spec)
    try:  # the executors' messages name their parameters: say the flags
        ex = None
        if workers is not None:
            ex = ProcessExecutor(workers)
        elif scheduler is not None or dask_workers is not None:
            ex = DaskExecutor(address=scheduler, n_workers=dask_workers)
        res = optimise_design(sp, executor=ex)
    except FcrmInputError as exc:
        raise _flag_message(exc) from None
    n = len(res.designs)
    require(pick is None or 0 <= pick < n, f"--pick: must be 0..{n - 1} (got {pick})")
    if write_config is not None:
        from fcrm.cli.measure_cmds import config_toml

        chosen = res.best if pick is None else res.designs[pick]
        write_config.write_text(config_toml(sp.config(chosen["variables"]),
                                            f"fcrm design {spec.name}: design "
                                            f"{0 if pick is None else pick}"))
    if _plot_or_json(res, plot, json_):
        return
    typer.echo(f"{n} design(s), {res.evaluations} evaluations, {res.method}")
    for i, d in enumerate(res.designs):
        var = ", ".join(f"{k} = {v:.6g}" if isinstance(v, float) else f"{k} = {v}"
                        for k, v in d["variables"].items())
        act = [k for k, r in d["requirements"].items() if r["active"]]
        ct = d["objectives"]["cycle_time_s"]
        typer.echo(f"[{i}] {var}: mass {d['objectives']['mass_kg']:.5g} kg"
                   + ("" if ct is None else f", cycle {ct:.4g} s")
                   + f"; binding: {', '.join(act) or 'none'}; verified: {d['verified']}")


def _plot_or_json(res, plot: Path | None, json_: bool) -> bool:
    """Draw `res` to --plot if given; print its JSON and say so (True) if --json."""
    if plot is not None:
        import matplotlib.pyplot as plt

        from fcrm.plots.style import save_figure

        fig = plt.figure()
        res.plot(fig.add_subplot())
        save_figure(fig, plot)
    if json_:
        emit_json(res.to_dict())
        return True
    return False
