"""`fcrm envelope`: safe operating envelope over traverse speed and payload."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated

import numpy as np
import typer

from fcrm.cli import common
from fcrm.cli.app import app
from fcrm.cli.common import ConfigOpt, JsonOpt, PlotOpt, SetOpt, emit_json, get_config, require


def _triple(flag: str, vals, lo_min: float, strict: bool, n_min: int) -> np.ndarray:
    require(vals is not None and len(vals) == 3, f"{flag}: expected START STOP N")
    lo, hi, n = (float(x) for x in vals)
    require(all(math.isfinite(x) for x in (lo, hi, n)), f"{flag}: values must be finite")
    require(n.is_integer() and n >= n_min,
            f"{flag}: N must be an integer >= {n_min} (got {n:g})")
    require(n <= 20000, f"{flag}: N must be <= 20000 (got {int(n)})")
    require(lo > lo_min if strict else lo >= lo_min,
            f"{flag}: start must be {'>' if strict else '>='} {lo_min:g} (got {lo:g})")
    if int(n) == 1:
        require(hi >= lo, f"{flag}: stop must not be below start (got {lo:g} .. {hi:g})")
        return np.array([lo])
    require(hi > lo, f"{flag}: stop must exceed start (got {lo:g} .. {hi:g})")
    return np.linspace(lo, hi, int(n))


@app.command("envelope")
def envelope_cmd(
    config: ConfigOpt = None,
    set_: SetOpt = None,
    speeds: Annotated[tuple[float, float, float], typer.Option(
        "--speeds", help="Traverse speeds V1 V2 NV [m/s] (V1 > 0, NV >= 2).")] = (0.02, 0.5, 49),
    payloads: Annotated[tuple[float, float, float] | None, typer.Option(
        "--payloads", help="Payload masses M1 M2 NM [kg] (default: payload.mass).")] = None,
    margin_cap: Annotated[float, typer.Option(
        "--margin-cap", help="Margins above this factor are reported as null (inf).")] = 1e3,
    linear: Annotated[bool, typer.Option(
        "--linear", help="Linear lateral response only (no near-resonance correction).")] = False,
    out: Annotated[Path | None, typer.Option("--out", help="Write the grid (NetCDF).")] = None,
    plot: PlotOpt = None,
    json_: JsonOpt = False,
) -> None:
    """Which traverse speeds and payloads make the arm unstable under the drive's ripple
    (drive.* in the config), the forced tip amplitude, and the ripple margin. With
    --set model.planes=2: both bending planes, the arm's margin (the smaller) and whether
    a planar parametric response whirls anywhere in the range."""
    from fcrm.envelope import operating_envelope

    v = _triple("--speeds", speeds, 0.0, True, 2)
    cfg = get_config(config, set_)
    m = (np.array([cfg.payload.mass]) if payloads is None
         else _triple("--payloads", payloads, 0.0, False, 1))
    require(math.isfinite(margin_cap) and margin_cap > 1,
            f"--margin-cap: must be finite and > 1 (got {margin_cap:g})")
    if cfg.model.planes == 2:
        _planes(cfg, v, m, margin_cap, linear, out, plot, json_)
        return
    env = operating_envelope(cfg, v, m, modes=cfg.model.modes, margin_cap=margin_cap,
                             nonlinear=not linear)
    if out is not None:
        Path(out).parent.mkdir(parents=True, exist_ok=True)
        env.to_xarray().to_netcdf(out, engine="scipy")
    if plot is not None:
        from fcrm.plots import save_figure

        save_figure(env.plot(panel="all").figure, plot)
    if json_:
        emit_json(env.to_dict())
        return
    _header(cfg, v, m)
    _rows(env, v, m, "")
    if plot is not None:
        typer.echo(f"wrote {plot}", err=True)


def _header(cfg, v: np.ndarray, m: np.ndarray) -> None:
    typer.echo(f"speeds {v[0]:g}..{v[-1]:g} m/s ({v.size}), payloads {m[0]:g}..{m[-1]:g} kg "
               f"({m.size}); lead {cfg.drive.screw_lead:g} m/rev, {cfg.drive.pole_pairs} pole "
               "pairs")


def _rows(env, v: np.ndarray, m: np.ndarray, plane: str) -> None:
    """Per payload: the largest multiplier, the smallest margin, the largest stable tip
    amplitude; then the forbidden bands (of one plane, named by `plane`, or of the arm)."""
    for j, mass in enumerate(m):
        marg = env.margin[:, j]
        k = int(np.argmin(marg))
        mm = "> cap" if not np.isfinite(marg[k]) else f"{marg[k]:.3g} at v = {v[k]:.4g} m/s"
        tip = env.tip_amplitude_mm[:, j]
        tipf = tip[np.isfinite(tip)]
        tmax = f"{tipf.max():.3g} mm" if tipf.size else "-"
        typer.echo(f"  {plane}m_t = {mass:g} kg: max multiplier "
                   f"{env.max_multiplier[:, j].max():.4g}, smallest margin {mm}, largest "
                   f"stable tip amplitude {tmax}")
    common.echo_lines((f"  FORBIDDEN {plane}m_t = {b['payload_kg']:g} kg: v = "
                       f"{b['speed_min_m_s']:.4g} .. {b['speed_max_m_s']:.4g} m/s, {b['label']}"
                       for b in env.forbidden_bands), f"  {plane}no forbidden band in the range")


def _planes(cfg, v: np.ndarray, m: np.ndarray, margin_cap: float, linear: bool,
            out: Path | None, plot: Path | None, json_: bool) -> None:
    """model.planes = 2: both bending planes, the arm's margin and the whirl verdict."""
    from fcrm.envelope import operating_envelope_planes

    env = operating_envelope_planes(cfg, v, m, modes=cfg.model.modes, margin_cap=margin_cap,
                                    nonlinear=not linear)
    if out is not None:
        Path(out).parent.mkdir(parents=True, exist_ok=True)
        env.to_xarray().to_netcdf(out, engine="scipy")
    if plot is not None:
        from fcrm.plots import save_figure

        save_figure(env.plot()[0, 0].figure, plot)
    if json_:
        emit_json(env.to_dict())
        return
    _header(cfg, v, m)
    for name, pl in zip(("in-plane", "out-of-plane"), env.planes, strict=True):
        f1 = pl.natural_frequencies_hz[:, 0]
        typer.echo(f"{name} bending (f1 {f1.min():.4g}..{f1.max():.4g} Hz):")
        _rows(pl, v, m, f"{name} ")
    typer.echo("the arm (both planes):")
    for j, mass in enumerate(m):
        marg = env.margin[:, j]
        k = int(np.argmin(marg))
        mm = "> cap" if not np.isfinite(marg[k]) else f"{marg[k]:.3g} at v = {v[k]:.4g} m/s"
        typer.echo(f"  m_t = {mass:g} kg: smallest margin {mm}")
    typer.echo(env.whirl.summary())
    if plot is not None:
        typer.echo(f"wrote {plot}", err=True)
