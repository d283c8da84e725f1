"""`fcrm stress` and `fcrm design`."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from fcrm.cli.app import app
from fcrm.cli.common import ConfigOpt, JsonOpt, PlotOpt, SetOpt, emit_json, get_config, require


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
    json_: JsonOpt = False,
    plot: PlotOpt = None,
) -> None:
    """Root bending stress under the move's acceleration and gravity, against the allowable."""
    from fcrm.statics.stress import arm_stress

    cfg = get_config(config, set_)
    require(safety is None or safety > 0, f"--safety-factor: must be > 0 (got {safety})")
    res = arm_stress(cfg, accel, safety, dynamic)
    if plot is not None:
        import matplotlib.pyplot as plt

        from fcrm.plots.style import save_figure

        fig = plt.figure()
        res.plot(fig.add_subplot())
        save_figure(fig, plot)
    if json_:
        emit_json(res.to_dict())
        return
    sf = res.safety_factor
    typer.echo(f"root stress {res.max_stress_pa / 1e6:.4g} MPa (bending "
               f"{res.bending_stress_pa / 1e6:.4g}, axial {res.axial_stress_pa / 1e6:.4g}), "
               f"allowable {res.allowable_pa / 1e6:.4g} MPa, safety factor "
               + (f"{sf:.3g}" if sf != float("inf") else "unbounded (no load)")
               + ("" if res.meets is None else (" >= " if res.meets else " < ")
                  + f"{res.required_safety_factor:g} required"))


_ = Path  # design command below uses it
