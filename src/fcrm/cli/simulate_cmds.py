"""CLI commands of the direct time simulation: `fcrm simulate`, `fcrm sweep-frequency`.

Both integrate the model of `model.kinematics` (fcrm.models.build_model): "cubic" (default)
or the geometrically exact "exact" (tip deflection = exact y(L)); the JSON says which."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated

import numpy as np
import typer

from fcrm.cli.app import app
from fcrm.cli.common import (
    ConfigOpt,
    JsonOpt,
    PlotOpt,
    SetOpt,
    check_range,
    emit_json,
    get_config,
    require,
)
from fcrm.cli.simulate_planes import (
    draw_out_of_plane,
    label_directed_base,
    output_step,
    planes_summary,
    planes_text,
    spatial_model,
    with_plane_history,
)

MethodOpt = Annotated[str, typer.Option(
    "--method", help="dopri5 or dop853 (adaptive; exact kinematics: dopri5) or rk4 (fixed).")]


def _rom(cfg, modes: int | None = None):
    """The model of cfg.model.kinematics (cubic ReducedOrderModel or ExactModel)."""
    from fcrm.models import build_model

    return build_model(cfg, modes=modes or cfg.model.modes)


def _cubic(cfg, modes: int):
    from fcrm.rom import build_rom

    return build_rom(cfg, modes=modes)


@app.command("simulate")
def simulate_cmd(
    duration: Annotated[float, typer.Option("--duration", help="Simulated time [s].")] = 5.0,
    initial_tip: Annotated[float, typer.Option(
        "--initial-tip", help="Initial tip deflection in mode 1's shape [mm].")] = 1.0,
    move: Annotated[tuple[float, float, float] | None, typer.Option(
        "--move", help="Point-to-point base move DIST VMAX ACC [m, m/s, m/s^2], ripple from "
        "drive.harmonics, replacing the harmonic excitation.")] = None,
    profile: Annotated[str, typer.Option(
        "--profile", help="Move velocity profile: trapezoidal or s-curve.")] = "trapezoidal",
    move_direction: Annotated[str, typer.Option(
        "--move-direction", help="Move along the arm (axial) or across it (lateral).")
    ] = "axial",
    shaper: Annotated[str | None, typer.Option(
        "--shaper", help="Input shaper for the --move: TYPE@F (zv, mzv, zvd, ei, 2hump_ei, "
        "3hump_ei at F Hz, mode 1's damping) or 'recommended' (fcrm shaper's choice).")
    ] = None,
    method: MethodOpt = "dopri5",
    out: Annotated[Path | None, typer.Option("--out", help="Write the history (netCDF).")] = None,
    plot: PlotOpt = None,
    config: ConfigOpt = None,
    set_: SetOpt = None,
    json_: JsonOpt = False,
    direction_deg: Annotated[float, typer.Option(
        "--direction-deg", help="With model.planes = 2: angle [deg] of the lateral base "
        "acceleration (lateral move or excitation.lateral_*) from the in-plane z axis towards "
        "y (0: the planar model's lateral direction, 90: out of the plane).")] = 0.0,
) -> None:
    """Integrate the nonlinear model (model.kinematics: cubic or exact) under the
    excitation.* base accelerations (or a move). With model.planes = 2 the model in both
    planes: both tip deflections, w (in-plane) and v (out-of-plane)."""
    from fcrm.simulate import point_to_point, simulate, steady_state
    from fcrm.simulate.base_motion import drive_ripple, with_ripple

    require(math.isfinite(duration) and duration > 0, f"--duration: must be > 0 s (got {duration})")
    require(math.isfinite(initial_tip) and abs(initial_tip) < 1e3,
            f"--initial-tip: must be a finite deflection in mm (got {initial_tip})")
    require(method in ("dop853", "dopri5", "rk4"),
            f"--method: must be dop853, dopri5 or rk4 (got {method!r})")
    cfg = get_config(config, set_)
    ex = cfg.excitation
    lateral_given = (move is not None and move_direction == "lateral") or (
        move is None and ex.lateral_amplitude > 0)
    rom = _rom(cfg) if cfg.model.planes == 1 else spatial_model(
        cfg, direction_deg, lateral_given, shaper)
    require(direction_deg == 0.0 or cfg.model.planes == 2,
            "--direction-deg: needs model.planes = 2 (the planar model has one lateral "
            "direction)")
    kw = {}
    if move is not None:
        mot = point_to_point(*move, profile=profile, direction=move_direction,
                             screw_lead_m=cfg.drive.screw_lead)
        rows, _ = drive_ripple(cfg)
        kw["motion"] = with_ripple(mot, rows)
        if shaper is not None:
            from fcrm.cli.shaper_cmds import shaper_from_flag
            from fcrm.shaping.verify import apply_shaper

            shaper_obj = shaper_from_flag(shaper, cfg)
            kw["motion"] = apply_shaper(kw["motion"], shaper_obj)
    else:
        require(shaper is None, "--shaper: needs a --move to shape")
        kw["axial"] = (ex.axial_amplitude, ex.axial_frequency)
        kw["lateral"] = (ex.lateral_amplitude, ex.lateral_frequency)
    if cfg.model.planes == 2:
        kw["dt_s"] = output_step(rom, kw, direction_deg)
    res = simulate(rom, duration, initial_tip_m=1e-3 * initial_tip, method=method, **kw)
    st = None
    if move is None and (ex.axial_amplitude > 0 or ex.lateral_amplitude > 0):
        st = steady_state(rom, ex.axial_frequency if ex.axial_amplitude > 0 else
                          ex.lateral_frequency, ex.axial_amplitude,
                          lateral_amplitude_m_s2=ex.lateral_amplitude,
                          lateral_frequency_hz=ex.lateral_frequency,
                          initial_tip_m=1e-3 * initial_tip, method="dopri5")
        steady = st.to_dict()
    else:
        # after a move (or with no excitation): the residual vibration over the last 10 %
        tail = res.tip_deflection_mm[int(0.9 * len(res.t)):]
        amp = 0.5 * float(np.ptp(tail)) if res.bounded and tail.size else None
        steady = {"bounded": res.bounded, "tip_amplitude_mm": amp, "period_s": None,
                  "converged": False, "warning": res.warning}
    extra = {"residual_tip_mm": None, "shaper": None}
    if move is not None:
        from fcrm.shaping.verify import residual_from_history, residual_window

        win = residual_window(kw["motion"], float(rom.natural_frequencies_hz[0]))
        r = residual_from_history(res.t, res.tip_deflection_m, win) if res.bounded else None
        extra = {"residual_tip_mm": r, "residual_window_s": list(win),
                 "shaper": None if shaper is None else shaper_obj.to_dict()}
        if r is None and res.bounded:
            extra["residual_note"] = (f"--duration: {win[1]:.4g} s needed to cover 5 mode-1 "
                                      "periods after the move")
    both = None if cfg.model.planes == 1 else planes_summary(
        rom, res, kw, st, direction_deg)
    if out is not None:
        ds = res.to_xarray()
        if both is not None:
            ds = with_plane_history(ds, rom, res)
        ds.to_netcdf(out, engine="scipy")
    if plot is not None:
        from fcrm.plots import new_figure, save_figure

        fig, axs = new_figure(2, 1, width=8.0, height=5.0, sharex=True)
        res.plot(axs[0, 0], "tip")
        if both is not None:
            draw_out_of_plane(axs[0, 0], rom, res)
        axs[0, 0].set_xlabel("")
        res.plot(axs[1, 0], "base")
        if both is not None:
            label_directed_base(axs[1, 0], direction_deg)
        save_figure(fig, plot)
    summary = {
        "duration_s": float(res.t[-1]) if len(res.t) else 0.0, "samples": len(res.t),
        "bounded": res.bounded, "status": res.status, "method": res.method,
        "max_tip_mm": float(np.max(np.abs(res.tip_deflection_mm))) if len(res.t) else None,
        "final_tip_mm": float(res.tip_deflection_mm[-1]) if len(res.t) else None,
        "warning": res.warning, "steady": steady, "kinematics": cfg.model.kinematics,
        "out": None if out is None else str(out), "plot": None if plot is None else str(plot)}
    summary.update(extra)
    if both is not None:
        summary.update(both)
    if json_:
        emit_json(summary)
    else:
        a = steady.get("tip_amplitude_mm")
        r = summary["residual_tip_mm"]
        typer.echo(f"{'bounded' if res.bounded else 'UNBOUNDED'}; max |w_tip| = "
                   f"{summary['max_tip_mm']:.4g} mm; steady amplitude = "
                   f"{'-' if a is None else f'{a:.4g}'} mm"
                   + ("" if move is None else "; residual after the move = "
                      + ("-" if r is None else f"{r:.4g}") + " mm"))
        if both is not None:
            typer.echo(planes_text(both, move is not None))


@app.command("sweep-frequency")
def sweep_frequency_cmd(
    mode: Annotated[int, typer.Option("--mode", help="Mode p whose 2 f_p tongue is swept.")] = 1,
    a0: Annotated[float | None, typer.Option(
        "--a0", help="Axial amplitude [m/s^2] (default excitation.axial_amplitude).")] = None,
    range_: Annotated[tuple[float, float] | None, typer.Option(
        "--range", help="Frequency window F1 F2 [Hz] (default 2 f_p +- 3 %).")] = None,
    points: Annotated[int, typer.Option("--points", help="Number of frequencies.")] = 41,
    direction: Annotated[str, typer.Option("--direction", help="up, down or both.")] = "both",
    max_periods: Annotated[int, typer.Option(
        "--max-periods", help="Excitation periods allowed per frequency.")] = 1500,
    plot: PlotOpt = None,
    config: ConfigOpt = None,
    set_: SetOpt = None,
    json_: JsonOpt = False,
    out_of_plane_tip: Annotated[float, typer.Option(
        "--out-of-plane-tip", help="With model.planes = 2: tip deflection [mm] out of the "
        "plane (along y) seeding mode p there too, so that out-of-plane motion can grow (0: "
        "the sweep stays in the plane).")] = 0.0,
) -> None:
    """Brute-force up/down sweep of the axial excitation frequency, continuing the state
    (model.kinematics: cubic or exact; the multiple-scales overlay is the cubic model's).
    With model.planes = 2 the model in both planes: both tip amplitudes, w and v."""
    from fcrm.simulate import frequency_sweep

    cfg = get_config(config, set_)
    require(1 <= mode <= 40, f"--mode: must be between 1 and 40 (got {mode})")
    require(direction in ("up", "down", "both"),
            f"--direction: must be up, down or both (got {direction!r})")
    require(max_periods >= 20, f"--max-periods: must be >= 20 (got {max_periods})")
    amp = cfg.excitation.axial_amplitude if a0 is None else a0
    require(math.isfinite(amp) and amp >= 0, f"--a0: must be >= 0 m/s^2 (got {amp})")
    require(out_of_plane_tip == 0.0 or cfg.model.planes == 2,
            "--out-of-plane-tip: needs model.planes = 2 (the planar model has one plane)")
    both = None
    if cfg.model.planes == 2:
        from fcrm.cli import sweep_frequency_planes as sfp
        from fcrm.whirl.planes import plane_rom

        rom3 = sfp.build_spatial(cfg, mode)
        rom = plane_rom(rom3, "in_plane")
    else:
        rom = _rom(cfg, max(mode, cfg.model.modes))
    fp = rom.natural_frequencies_hz[mode - 1]
    lo, hi = (1.94 * fp, 2.06 * fp) if range_ is None else range_
    check_range("--range", lo, hi, points, strict_lo=True)
    freqs = np.linspace(lo, hi, points)
    if cfg.model.planes == 2:
        sw, v_amp = sfp.sweep_planes(rom3, cfg, mode, amp, freqs, direction, max_periods,
                                     out_of_plane_tip)
        both = sfp.planes_result(rom3, sw, v_amp, mode, out_of_plane_tip)
    else:
        sw = frequency_sweep(rom, freqs, amp, direction=direction, mode=mode,
                             max_periods=max_periods)
    ms = ms_out = None
    try:
        from fcrm.perturbation import frequency_response

        # a cubic-model result: with exact kinematics it is drawn beside the exact sweep
        ms_rom = rom if cfg.model.kinematics == "cubic" else _cubic(cfg, rom.modes)
        ms = frequency_response(ms_rom, mode, amp, freqs)
        if both is not None:
            ms_out = frequency_response(plane_rom(rom3, "out_of_plane"), mode, amp, freqs)
    except (ImportError, ValueError):  # no multiple-scales curve for this case
        pass
    if plot is not None:
        ms_tag = "" if cfg.model.kinematics == "cubic" else ", cubic model"
        from fcrm.plots import new_figure, save_figure, style_legend

        fig, ax = new_figure(width=7.0, height=4.5)
        if ms is not None:
            ms.plot(ax, color="k", label=f"multiple scales{ms_tag}")
        sw.plot(ax)
        if both is not None:
            sfp.draw_planes(ax, sw, v_amp, ms_out)
        ax.set_xlabel("axial excitation frequency [Hz]")
        ax.set_ylim(bottom=0)
        ax.set_title(f"mode {mode}, a0 = {amp:g} m/s$^2$, {cfg.model.kinematics} kinematics")
        style_legend(ax, fontsize=8)
        save_figure(fig, plot)
    result = {"mode": mode, "a0_m_s2": amp, "frequencies_hz": freqs,
              "directions": list(sw.directions), "elapsed_s": sw.elapsed_s,
              "warning": sw.warning, "kinematics": cfg.model.kinematics}
    for i, d in enumerate(sw.directions):
        result[d] = {"tip_amplitude_mm": [float(v) if np.isfinite(v) else None
                                          for v in sw.tip_amplitude_mm[i, 0]],
                     "bounded": sw.bounded[i, 0], "converged": sw.converged[i, 0],
                     "period_multiple": sw.period_multiple[i, 0]}
    if both is not None:
        for d in sw.directions:
            result[d].update(both.pop(d))
        result.update(both)
    if json_:
        emit_json(result)
    elif both is not None:
        for line in sfp.planes_text(sw, v_amp):
            typer.echo(line)
    else:
        for i, d in enumerate(sw.directions):
            typer.echo(f"sweep {d}: max amplitude "
                       f"{np.max(np.where(sw.bounded[i, 0], sw.tip_amplitude_mm[i, 0], 0)):.4g}"
                       f" mm, unbounded at {int(np.sum(~sw.bounded[i, 0]))} frequencies")
