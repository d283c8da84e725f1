"""`fcrm continue`: periodic branches by numerical continuation, with stability and
bifurcations (fcrm.continuation). With model.kinematics = exact only --method shooting."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import numpy as np
import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from fcrm.cli.app import app
from fcrm.cli.common import ConfigOpt, JsonOpt, PlotOpt, SetOpt, emit_json, get_config, require

_UNITS = {"excitation.axial_frequency": "Hz", "excitation.lateral_frequency": "Hz",
          "excitation.axial_amplitude": "m/s^2", "excitation.lateral_amplitude": "m/s^2",
          "payload.mass": "kg"}


def _default_range(rom, parameter: str, mode: int) -> tuple[float, float]:
    from fcrm.continuation.model import linear_frequencies_hz

    f = float(linear_frequencies_hz(rom)[mode - 1])  # about the equilibrium under gravity
    if parameter == "excitation.axial_frequency":
        return 0.95 * 2 * f, 1.05 * 2 * f
    if parameter == "excitation.lateral_frequency":
        return 0.9 * f, 1.1 * f
    from fcrm.errors import FcrmInputError
    raise FcrmInputError(f"--range: required for --parameter {parameter}")


def _plot(res, path: Path) -> None:
    from fcrm.plots import save_figure

    save_figure(res.plot().figure, path)


@app.command("continue")
def continue_cmd(
    config: ConfigOpt = None,
    set_: SetOpt = None,
    mode: Annotated[int, typer.Option("--mode", help="Mode P (1-based) whose resonance the "
                                      "default range brackets.")] = 1,
    parameter: Annotated[str, typer.Option(
        "--parameter", help="excitation.axial_frequency | excitation.axial_amplitude | "
        "excitation.lateral_frequency | excitation.lateral_amplitude | payload.mass")
    ] = "excitation.axial_frequency",
    range_: Annotated[tuple[float, float] | None, typer.Option(
        "--range", help="Parameter range LO HI (Hz, m/s^2 or kg); default 2 f_P +- 5 % "
        "(axial) or f_P +- 10 % (lateral).")] = None,
    harmonics: Annotated[int, typer.Option("--harmonics", help="Harmonics H of the base "
                                           "frequency (Omega/2 axial, Omega lateral).")] = 5,
    method: Annotated[str, typer.Option("--method", help="hb | shooting")] = "hb",
    points: Annotated[int, typer.Option("--points", help="Grid points of the trivial-branch "
                                        "scan for branch points.")] = 201,
    max_tip_mm: Annotated[float | None, typer.Option(
        "--max-tip-mm", help="Stop a branch above this tip amplitude [mm] (default L/2).")
    ] = None,
    json_: JsonOpt = False,
    plot: PlotOpt = None,
    out: Annotated[Path | None, typer.Option("--out", help="Write the branches as netCDF "
                                             "(.nc).")] = None,
) -> None:
    """Periodic branches (stable and unstable), the trivial branch and the special points
    (fold, branch_point, period_doubling, neimark_sacker) over a parameter range. With
    model.planes = 2 the branches of the model in both planes: both tip amplitudes, w and
    v, and the stability against out-of-plane perturbations too (whirling)."""
    from fcrm.continuation import HarmonicBalance, Shooting, continuation_diagram
    from fcrm.continuation.analysis import EXACT_NEEDS_SHOOTING
    from fcrm.continuation.model import PARAMETERS
    from fcrm.models import build_model

    cfg = get_config(config, set_)
    require(parameter in PARAMETERS, f"--parameter: must be one of {', '.join(PARAMETERS)} "
            f"(got {parameter!r})")
    require(method in ("hb", "shooting"), f"--method: must be hb or shooting (got {method!r})")
    require(1 <= harmonics <= 200, f"--harmonics: must be in 1..200 (got {harmonics})")
    require(points >= 11, f"--points: must be >= 11 (got {points})")
    n = cfg.model.modes
    require(1 <= mode <= n, f"--mode: must be in 1..model.modes = {n} (got {mode})")
    if out is not None:
        require(out.suffix == ".nc", f"--out: must end in .nc (got {out})")
    require(method == "shooting" or cfg.model.kinematics == "cubic", EXACT_NEEDS_SHOOTING)
    planes = None
    if cfg.model.planes == 2:
        from fcrm.cli import continuation_planes as planes

        rom, rom3, note = planes.spatial_model(cfg, parameter)
    else:
        rom = build_model(cfg)
    rng = tuple(range_) if range_ is not None else _default_range(rom, parameter, mode)
    meth = HarmonicBalance(harmonics=harmonics) if method == "hb" else Shooting()
    res = continuation_diagram(rom, meth, parameter, rng, config=cfg, max_tip_mm=max_tip_mm,
                               n_scan=points)
    v_amp = None if planes is None else planes.out_of_plane_amplitudes(rom, res, meth, cfg)
    if planes is not None:
        rom = rom3
    if plot is not None:
        if planes is None:
            _plot(res, plot)
        else:
            from fcrm.plots import save_figure

            ax = res.plot()
            planes.draw_out_of_plane(ax, res, v_amp)
            save_figure(ax.figure, plot)
    if out is not None:
        out.parent.mkdir(parents=True, exist_ok=True)
        ds = res.to_xarray()
        if planes is not None:
            ds = planes.with_planes_xarray(ds, res, v_amp)
        ds.to_netcdf(out)
    if json_:
        d = res.to_dict()
        if planes is not None:
            d = planes.planes_json(d, rom, res, v_amp, note)
        d["meta"].update({"mode": mode, "payload_kg": cfg.payload.mass,
                          "kinematics": cfg.model.kinematics})
        if cfg.gravity.active:  # branches are about the static equilibrium
            d["meta"]["gravity_m_s2"] = {"axial": cfg.gravity.axial_m_s2,
                                         "lateral": cfg.gravity.lateral_m_s2}
            d["meta"]["static_tip_mm"] = 1e3 * float(rom.meta.get("static_tip_m", 0.0))
        emit_json(d)
        return
    unit = _UNITS[parameter]
    about = (f", about the static equilibrium (static tip "
             f"{1e3 * float(rom.meta.get('static_tip_m', 0.0)):.3f} mm)"
             if cfg.gravity.active else "")
    where = "" if planes is None else " per plane, in both planes"
    table = Table(title=f"continuation in {parameter}, {n} modes{where} "
                  f"({cfg.model.kinematics}), m_t = {cfg.payload.mass:g} kg{about}")
    cols = ["branch", "kind", "points", f"range [{unit}]", "max tip [mm]", "stable", "stop"]
    if planes is not None:
        cols[4:5] = ["plane", "max w tip [mm]", "max v tip [mm]"]
    for col in cols:
        table.add_column(escape(col), justify="right")  # "[mm]" is not rich markup
    for i, b in enumerate(res.branches):
        amps = [f"{np.max(b.tip_amplitude_mm):.3g}"]
        if planes is not None:
            pl = planes.branch_plane(b.tip_amplitude_mm, v_amp[i])
            amps = ["-" if pl is None else pl.replace("_", "-"), *amps,
                    f"{np.max(v_amp[i], initial=0.0):.3g}"]
        table.add_row(str(i), b.kind, str(len(b)), f"{b.parameter.min():.5g} .. "
                      f"{b.parameter.max():.5g}", *amps, f"{int(b.stable.sum())}/{len(b)}",
                      b.stop)
    Console().print(table)
    if planes is not None:
        typer.echo(f"note: {planes.STABILITY_NOTE if note is None else note}")
    for sp in res.special_points:
        Console().print(f"{sp.type:16s} branch {sp.branch}: {parameter} = {sp.parameter:.6g} "
                        f"{unit}, tip {sp.tip_amplitude_mm:.4g} mm")
