"""`fcrm whirl`: stability of the planar orbits of a square or round arm against whirling."""

from __future__ import annotations

from typing import Annotated

import numpy as np
import typer

from fcrm.cli import common
from fcrm.cli.app import app
from fcrm.cli.common import ConfigOpt, JsonOpt, PlotOpt, SetOpt, emit_json, get_config
from fcrm.cli.floquet_cmds import _grid


@app.command("whirl")
def whirl_cmd(
    config: ConfigOpt = None,
    set_: SetOpt = None,
    omega: Annotated[tuple[float, float, float] | None, typer.Option(
        "--omega", help="Excitation frequencies F1 F2 NF [Hz].")] = None,
    a0: Annotated[tuple[float, float, float] | None, typer.Option(
        "--a0", help="Base acceleration amplitudes A1 A2 NA [m/s^2].")] = None,
    lateral: Annotated[bool, typer.Option(
        "--lateral", help="Drive the planar orbit by the in-plane lateral base acceleration "
        "instead of the axial one.")] = False,
    method: Annotated[str, typer.Option(
        "--method", help="floquet (the integrated planar orbit, model.modes modes per plane) "
        "or multiple-scales (the modulation equations of one mode's principal parametric "
        "resonance in both planes: axial excitation near 2 f_k; fast).")] = "floquet",
    mode: Annotated[int, typer.Option(
        "--mode", help="With --method multiple-scales: the mode k resonant in both planes.",
        min=1)] = 1,
    plot: PlotOpt = None,
    json_: JsonOpt = False,
) -> None:
    """Whirling boundary over (Omega, a0) of an arm with a square or round section, or nearly
    so: the stability of each steady planar orbit against out-of-plane perturbations;
    max |multiplier| > 1: the planar motion is unstable and the arm whirls."""
    from fcrm.whirl import whirl_boundary, whirl_boundary_multiple_scales

    common.require(method in ("floquet", "multiple-scales"),
                   f"--method: must be floquet or multiple-scales (got {method!r})")
    common.require(not (lateral and method == "multiple-scales"),
                   "--lateral: --method multiple-scales is for axial (parametric) excitation")
    f = _grid("--omega", omega, 0.0, strict=True)
    a = _grid("--a0", a0, 0.0, strict=True)
    cfg = get_config(config, set_)
    if method == "floquet":
        res = whirl_boundary(cfg, f, a, excitation="lateral" if lateral else "axial")
    else:
        res = whirl_boundary_multiple_scales(cfg, f, a, mode=mode, modes=mode)
    if plot is not None:
        from fcrm.plots import save_figure

        save_figure(res.plot().figure, plot)
    if json_:
        emit_json(res.to_dict())
        return
    n = res.modes_per_plane
    typer.echo(f"{res.excitation} excitation, {n} mode{'s' if n != 1 else ''} per plane, "
               f"{res.method}")
    common.echo_lines((f"  {fj:.4g} Hz: whirls from a0 = {o:.4g} m/s^2"
                       for fj, o in zip(f, res.onset(), strict=True) if o is not None),
                      "  no whirling in the range")


@app.command("nonplanar")
def nonplanar_cmd(
    config: ConfigOpt = None,
    set_: SetOpt = None,
    a0: Annotated[float, typer.Option(
        "--a0", help="Axial base acceleration amplitude [m/s^2].")] = 300.0,
    omega: Annotated[tuple[float, float] | None, typer.Option(
        "--omega", help="Frequency range F1 F2 of the continuation [Hz] (default: 0.98 to "
        "1.01 x twice the mode's in-plane frequency).")] = None,
    start: Annotated[float | None, typer.Option(
        "--start", help="Frequency [Hz] where the start is taken from the multiple-scales "
        "nonplanar orbit (default: the upper end of --omega).")] = None,
    mode: Annotated[int, typer.Option("--mode", help="The mode k resonant in both planes.",
                                      min=1)] = 1,
    method: Annotated[str, typer.Option(
        "--method", help="shooting (monodromy stability) or harmonic-balance (5 harmonics, "
        "Hill's stability).")] = "shooting",
    plot: PlotOpt = None,
    json_: JsonOpt = False,
) -> None:
    """Nonplanar (whirling) periodic orbits of a square or nearly square arm under axial
    excitation near 2 f_k, continued by shooting on the model in both planes from the
    multiple-scales start, with their stability and the pitchfork where they meet the planar
    orbits (the whirl onset)."""
    from fcrm.continuation import HarmonicBalance, Shooting
    from fcrm.whirl import nonplanar_branch, one_to_one

    common.require(method in ("shooting", "harmonic-balance"),
                   f"--method: must be shooting or harmonic-balance (got {method!r})")
    cfg = get_config(config, set_, planes_ok=True)  # a model in both planes by definition
    if omega is None:
        f2 = float(one_to_one(cfg, mode, mode).omega_rad_s[0]) / np.pi
        omega = (0.98 * f2, 1.01 * f2)
    lo, hi = sorted(float(x) for x in omega)
    common.require(0 < lo < hi, f"--omega: needs 0 < F1 < F2 Hz (got {omega[0]} {omega[1]})")
    s = hi if start is None else float(start)
    common.require(lo <= s <= hi, f"--start: must lie in --omega ({lo:g} to {hi:g} Hz)")
    res = nonplanar_branch(cfg, a0, (lo, hi), s, mode=mode, modes=mode,
                           method=Shooting() if method == "shooting" else HarmonicBalance(5))
    if plot is not None:
        from fcrm.plots import save_figure

        save_figure(res.plot().figure, plot)
    if json_:
        emit_json(res.to_dict())
        return
    b = res.branch
    pf = res.pitchfork_frequency_hz()
    typer.echo(f"nonplanar branch at a0 = {a0:g} m/s^2: {len(b.parameter)} points, "
               f"{b.parameter.min():.4g} to {b.parameter.max():.4g} Hz, "
               f"stable at {int(b.stable.sum())} of them")
    typer.echo(f"  meets the planar orbit (whirl onset) at {pf:.5g} Hz" if pf is not None
               else "  does not meet the planar orbit in the range")


@app.command("diagonal")
def diagonal_cmd(
    config: ConfigOpt = None,
    set_: SetOpt = None,
    distance: Annotated[float, typer.Option(
        "--distance", help="Move length along the diagonal [m].")] = 0.2,
    accel: Annotated[float, typer.Option(
        "--accel", help="Acceleration limit along the diagonal [m/s^2].")] = 5.0,
    angle: Annotated[float, typer.Option(
        "--angle-deg", help="Direction of the move from the in-plane z axis towards y "
        "[deg], 0 to 90.")] = 45.0,
    speed: Annotated[float | None, typer.Option(
        "--speed", help="Speed limit [m/s] (default: a triangular move).")] = None,
    plot: PlotOpt = None,
    json_: JsonOpt = False,
) -> None:
    """Input shapers for a diagonal move in the y-z plane: one shaper for both bending planes
    (the tool path stays straight) against one per axis (shorter, but the path leaves the
    straight line), with each plane's residual vibration and the cycle time."""
    from fcrm.whirl.diagonal import PLANES, STRATEGIES, diagonal_shapers

    cfg = get_config(config, set_, planes_ok=True)  # a model in both planes by definition
    res = diagonal_shapers(cfg, distance, accel, angle, max_speed_m_s=speed)
    if plot is not None:
        from fcrm.plots import save_figure

        save_figure(res.plot().figure, plot)
    if json_:
        emit_json(res.to_dict())
        return
    typer.echo(f"diagonal move of {distance:g} m at {angle:g} deg, {accel:g} m/s^2; first "
               f"modes {res.frequencies_hz['in_plane'][0]:.4g} Hz (in-plane), "
               f"{res.frequencies_hz['out_of_plane'][0]:.4g} Hz (out-of-plane)")
    for s in STRATEGIES:
        r = res.residual_tip_mm[s]
        shaper = "" if s == "unshaped" else " (" + ", ".join(
            f"{res.shapers[k].type} {res.shapers[k].t_s[-1] * 1e3:.1f} ms"
            for k in (("common",) if s == "common" else PLANES)) + ")"
        typer.echo(f"  {s:9s}{shaper}: residual {r[0] * 1e3:.3g} / {r[1] * 1e3:.3g} um, "
                   f"cycle {res.cycle_time_s[s]:.4f} s, path off the line by "
                   f"{res.path_deviation_mm[s]:.3g} mm")


@app.command("coupled-move")
def coupled_move_cmd(
    config: ConfigOpt = None,
    set_: SetOpt = None,
    distance: Annotated[float, typer.Option("--distance", help="Move length [m].")] = 0.1,
    speed: Annotated[float | None, typer.Option(
        "--speed", help="Speed limit [m/s] (default: a triangular move).")] = None,
    accel: Annotated[float, typer.Option(
        "--accel", help="Acceleration limit [m/s^2].")] = 5.0,
    angle: Annotated[float, typer.Option(
        "--angle-deg", help="Direction of a lateral move from the in-plane z axis towards y "
        "[deg].")] = 0.0,
    axial_move: Annotated[bool, typer.Option(
        "--axial", help="Move along the arm (x) instead of across it.")] = False,
    modes: Annotated[int | None, typer.Option(
        "--modes", help="Coupled modes (default 2 model.modes, 3 with model.twist).",
        min=1)] = None,
    plot: PlotOpt = None,
    json_: JsonOpt = False,
) -> None:
    """Linear response of the arm in three dimensions to a move of its base: bending in both
    planes and twist with an offset payload (its centre of mass off the arm's axis), the
    payload's residual motion after the move."""
    import math

    from fcrm.excitation import point_to_point
    from fcrm.whirl.coupled_move import coupled_move_response

    cfg = get_config(config, set_, planes_ok=True)
    common.require(distance > 0 and accel > 0,
                   "--distance, --accel: must be > 0 m and > 0 m/s^2")
    v = speed if speed is not None else 1.01 * math.sqrt(distance * accel)
    move = point_to_point(distance, v, accel, direction="axial" if axial_move else "lateral")
    res = coupled_move_response(cfg, move, angle, modes=modes)
    if plot is not None:
        from fcrm.plots import save_figure

        save_figure(res.plot().figure, plot)
    if json_:
        emit_json(res.to_dict())
        return
    r = res.residual
    typer.echo(f"{'axial' if axial_move else f'lateral ({angle:g} deg)'} move of "
               f"{distance:g} m at {accel:g} m/s^2; modes " + ", ".join(
                   f"{f:.4g} Hz ({k})" for f, k in zip(res.frequencies_hz, res.kinds,
                                                      strict=True)))
    typer.echo(f"  after the move: tip v {r['v_mm'] * 1e3:.3g} um, w {r['w_mm'] * 1e3:.3g} um, "
               f"twist {r['theta_mrad'] * 1e3:.3g} urad; payload y {r['payload_y_mm'] * 1e3:.3g}"
               f" um, z {r['payload_z_mm'] * 1e3:.3g} um (half peak-to-peak)")
