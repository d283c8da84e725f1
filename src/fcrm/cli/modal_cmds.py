"""`fcrm modes` and `fcrm identify`."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import numpy as np
import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from fcrm.cli.app import app
from fcrm.cli.common import (
    AxisNameOpt,
    ColumnsOpt,
    ConfigOpt,
    JsonOpt,
    PlotOpt,
    SetOpt,
    UnitsOpt,
    emit_json,
    get_config,
    record_option,
    require,
)

IdentifyRecordOpt = record_option(": modes and damping with SDs, and the payload where the arm "
                                  "explains the modes (docs/measure.md).")


def gravity_rows(cfg, method: str, n: int) -> tuple[list[dict], dict]:
    """Rows (index, beta_l, frequency_hz, omega_rad_s, nodes_m) of the modes about the
    static equilibrium under gravity, and the gravity summary for the JSON."""
    from fcrm.gravity.modes import modes_about_equilibrium

    res = modes_about_equilibrium(cfg, "galerkin" if method == "analytic" else method, count=n)
    b = cfg.beam
    scale = (b.mass_per_length * b.length**4 / b.bending_stiffness) ** 0.25
    rows = [{"index": k + 1, "beta_l": float(np.sqrt(w) * scale),
             "frequency_hz": float(w / (2 * np.pi)), "omega_rad_s": float(w),
             "nodes_m": None if res.nodes_m is None else [float(v) for v in res.nodes_m[k]]}
            for k, w in enumerate(res.omega_rad_s)]
    info = {"method": res.method, "axial_m_s2": res.axial_m_s2,
            "lateral_m_s2": res.lateral_m_s2}
    if res.axial_m_s2 > 0:  # standing: compression
        info["buckling"] = {"load_factor": res.buckling_load_factor,
                            "margin": res.buckling_load_factor - 1.0,
                            "critical_payload_kg": res.critical_payload_kg}
    return rows, info | {"static_tip_mm": 1e3 * res.static_tip_m}


def modes_table_rows(cfg, method: str, n: int) -> list[dict]:
    """One dict per mode: index, beta_l, frequency_hz, omega_rad_s, nodes_m."""
    if method == "fem":
        from fcrm.fem import fem_modes

        res = fem_modes(cfg, modes=n)
        return [{"index": k + 1, "beta_l": float(res.beta_l[k]),
                 "frequency_hz": float(res.frequencies_hz[k]),
                 "omega_rad_s": float(res.omega_rad_s[k]),
                 "nodes_m": [float(v) for v in res.nodes_m(k + 1)]} for k in range(n)]
    from fcrm.modal import modal_analysis

    res = modal_analysis(cfg, n)
    return [{"index": k + 1, "beta_l": float(res.beta_l[k]),
             "frequency_hz": float(res.frequencies_hz[k]),
             "omega_rad_s": float(res.omega_rad_s[k]),
             "nodes_m": [float(v) for v in res.nodes_m(k + 1)]} for k in range(n)]


def mode_shape_figure(cfg, method: str, masses: list[float] | None = None):
    """The --plot figure of `fcrm modes`: the first min(3, model.modes) shapes per payload
    [kg] (default the config's). Under gravity the shapes of the linearisation about the
    static equilibrium (the Galerkin model's, fcrm.gravity.modes: those whose frequencies and
    nodes the table reports for --method galerkin); else the unloaded analytic shapes, with
    the FE's as markers for --method fem."""
    from fcrm.plots.modes import plot_mode_shapes

    n = cfg.model.modes
    ms = list(masses or []) or [cfg.payload.mass]
    cfgs = [cfg.with_overrides({"payload.mass": m}) for m in ms]
    if cfg.gravity.active:
        from fcrm.gravity.modes import modes_about_equilibrium

        shapes = [modes_about_equilibrium(c, "galerkin", count=min(3, n)).shapes()
                  for c in cfgs]
        return plot_mode_shapes(shapes, [f"m_t = {m:g} kg, about the equilibrium" for m in ms],
                                modes=min(3, n))
    from fcrm.modal import modal_analysis

    fem = None
    if method == "fem":
        from fcrm.fem import fem_modes

        fem = [fem_modes(c, modes=min(n, 3)) for c in cfgs]
    return plot_mode_shapes([modal_analysis(c, max(3, n)) for c in cfgs],
                            [f"m_t = {m:g} kg" for m in ms], modes=min(3, n), fem=fem)


@app.command("modes")
def modes_cmd(
    config: ConfigOpt = None,
    set_: SetOpt = None,
    method: Annotated[str, typer.Option(
        help="analytic | fem (under gravity also galerkin | exact; analytic -> galerkin)")
    ] = "analytic",
    json_: JsonOpt = False,
    plot: PlotOpt = None,
    payloads: Annotated[list[float] | None, typer.Option(
        "--payloads", help="Payload masses [kg] to overlay in --plot (e.g. 0 0.05 0.1).")] = None,
    extra: Annotated[list[str] | None, typer.Argument(hidden=True)] = None,
) -> None:
    """Natural frequencies, beta L and node positions of the first model.modes modes."""
    cfg = get_config(config, set_)
    gravity = cfg.gravity.active
    allowed = ("analytic", "fem", "galerkin", "exact") if gravity else ("analytic", "fem")
    require(method in allowed, f"--method: must be {' or '.join(allowed)} (got {method!r})")
    masses = list(payloads or []) + [float(v) for v in (extra or [])]
    for m in masses:
        require(m >= 0 and m == m, f"--payloads: masses must be >= 0 kg (got {m})")
    n = cfg.model.modes
    if cfg.model.planes == 2:
        spatial_modes_output(cfg, method, json_, plot)
        return
    if gravity:
        rows, ginfo = gravity_rows(cfg, method, n)
    else:
        rows, ginfo = modes_table_rows(cfg, method, n), {"static_tip_mm": 0.0}
    if plot is not None:
        from fcrm.plots.style import save_figure

        save_figure(mode_shape_figure(cfg, method, masses), plot)
    if json_:
        out = {"method": ginfo["method"] if gravity else method,
               "payload_kg": cfg.payload.mass, "modes": rows,
               "static_tip_mm": ginfo.pop("static_tip_mm")}
        emit_json(out | ({"gravity": ginfo} if gravity else {}))
        return
    title = f"{method} modes, m_t = {cfg.payload.mass:g} kg"
    if gravity:
        title = (f"{ginfo['method']} modes about the static equilibrium, m_t = "
                 f"{cfg.payload.mass:g} kg, static tip {ginfo['static_tip_mm']:.3f} mm")
    table = Table(title=title)
    for col in ("mode", "beta L", "frequency [Hz]", "nodes [mm]"):
        table.add_column(escape(col), justify="right")  # "[mm]" is not rich markup
    for r in rows:
        table.add_row(str(r["index"]), f"{r['beta_l']:.5f}", f"{r['frequency_hz']:.4f}",
                      ", ".join(f"{1e3 * v:.1f}" for v in r["nodes_m"] or []) or "-")
    Console().print(table)
    if gravity and "buckling" in ginfo:
        bk = ginfo["buckling"]
        Console().print(f"buckling: load factor {bk['load_factor']:.4g} (margin "
                        f"{100 * bk['margin']:.1f} %), critical payload "
                        f"{bk['critical_payload_kg']:.4g} kg")
    if plot is not None:
        Console(stderr=True).print(f"wrote {plot}")


def spatial_modes_output(cfg, method: str, json_: bool, plot: Path | None) -> None:
    """`fcrm modes` with model.planes = 2: the coupled modes of both planes and the twist,
    each with its kind and its strain-energy participation."""
    from fcrm.spatial import spatial_modes

    require(method == "analytic", f"--method: model.planes = 2 has the analytic modes only "
                                  f"(got {method!r})")
    require(not cfg.gravity.active, "gravity: model.planes = 2 does not take gravity yet "
                                    "(the modes about a sagged equilibrium are planar)")
    res = spatial_modes(cfg)
    if plot is not None:
        from fcrm.plots.style import save_figure

        save_figure(res.plot().figure, plot)
    d = res.to_dict()
    if json_:
        emit_json({"method": method, "payload_kg": cfg.payload.mass, "planes": 2,
                   "twist": d["twist"], "modes": d["modes"], "static_tip_mm": 0.0})
        return
    twist = "with twist" if d["twist"] else "torsionally rigid"
    table = Table(title=f"{method} modes in both planes ({twist}), m_t = "
                        f"{cfg.payload.mass:g} kg, offset ({cfg.payload.offset_y:g}, "
                        f"{cfg.payload.offset_z:g}) m")
    for col in ("mode", "frequency [Hz]", "kind", "in-plane [%]", "out-of-plane [%]",
                "twist [%]"):
        table.add_column(escape(col), justify="right")
    for r in d["modes"]:
        p = r["participation"]
        table.add_row(str(r["index"]), f"{r['frequency_hz']:.4f}", r["kind"],
                      *(f"{100 * p[k]:.1f}" for k in ("bending_in", "bending_out", "twist")))
    Console().print(table)
    if plot is not None:
        Console(stderr=True).print(f"wrote {plot}")


@app.command("identify")
def identify_cmd(
    frequencies: Annotated[list[float] | None, typer.Option(
        "--frequencies", help="Measured natural frequencies [Hz], modes 1, 2, ...")] = None,
    extra: Annotated[list[float] | None, typer.Argument(
        help="More frequencies [Hz] (so --frequencies 3.479 33.199 103.314 works)")] = None,
    record: IdentifyRecordOpt = None,
    columns: ColumnsOpt = None,
    units: UnitsOpt = None,
    axis: Annotated[str | None, typer.Option(
        "--axis", help="x, y, z, xyz (default: the most dynamic channel).")] = None,
    axis_name: AxisNameOpt = None,
    method: Annotated[str, typer.Option(
        "--method", help="auto | decay (tap test) | spectrum (chirp / ambient) | move (one "
        "move of a printer's axis).")] = "auto",
    n_modes: Annotated[int | None, typer.Option(
        "--modes", help="Number of modes to identify (default: all found).")] = None,
    min_frequency: Annotated[float | None, typer.Option(
        "--min-frequency", help="Lowest frequency searched [Hz].")] = None,
    max_frequency: Annotated[float | None, typer.Option(
        "--max-frequency", help="Highest frequency searched [Hz].")] = None,
    write_config: Annotated[Path | None, typer.Option(
        "--write-config", help="Write a TOML config with the fitted payload and the "
        "measured damping ratios (the damping alone where the arm does not explain the "
        "modes).")] = None,
    rotary_inertia: Annotated[bool, typer.Option(
        "--rotary-inertia", help="Also fit the payload rotary inertia.")] = False,
    stiffness: Annotated[bool, typer.Option("--stiffness", help="Also fit EI.")] = False,
    config: ConfigOpt = None,
    set_: SetOpt = None,
    json_: JsonOpt = False,
    plot: PlotOpt = None,
) -> None:
    """Fit the payload mass (and optionally J_t or EI) to measured frequencies or a record."""
    from fcrm.identify import identify_payload

    cfg = get_config(config, set_)
    freqs = list(frequencies or []) + list(extra or [])
    require((record is None) != (not freqs), "identify: give --frequencies or --record "
                                             "(one of them)")
    if record is not None:
        from fcrm.cli.measure_cmds import identify_record

        identify_record(cfg, record, columns=columns, units=units, axis=axis, method=method,
                        n_modes=n_modes, min_frequency=min_frequency,
                        max_frequency=max_frequency, rotary_inertia=rotary_inertia,
                        stiffness=stiffness, json_=json_, plot=plot, write_config=write_config,
                        axis_name=axis_name)
        return
    for flag, v in (("--plot", plot), ("--write-config", write_config), ("--columns", columns),
                    ("--units", units), ("--axis", axis), ("--modes", n_modes),
                    ("--axis-name", axis_name)):
        require(v is None, f"{flag}: needs --record")
    res = identify_payload(cfg, freqs, rotary_inertia=rotary_inertia, stiffness=stiffness)
    if json_:
        emit_json(res.to_dict())
        return
    from fcrm.cli.measure_cmds import print_payload

    con = Console()
    print_payload(con, res, rotary_inertia=rotary_inertia, stiffness=stiffness)
    table = Table()
    for col in ("mode", "measured [Hz]", "model [Hz]", "residual [%]"):
        table.add_column(escape(col), justify="right")  # "[mm]" is not rich markup
    for k, (fm, fo, r) in enumerate(zip(res.measured_hz, res.model_hz, res.residuals,
                                        strict=True)):
        table.add_row(str(k + 1), f"{fm:.4f}", f"{fo:.4f}", f"{100 * r:+.3f}")
    con.print(table)


