"""`fcrm floquet`: Floquet stability chart of the linearised N-mode model."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import numpy as np
import typer

from fcrm.cli.app import app
from fcrm.cli.common import ConfigOpt, JsonOpt, PlotOpt, SetOpt, emit_json, get_config, require


def _grid(flag: str, vals: list[float] | None, lo_min: float, strict: bool) -> np.ndarray:
    require(vals is not None and len(vals) == 3, f"{flag}: expected START STOP N")
    lo, hi, n = vals
    require(all(np.isfinite(v) for v in vals), f"{flag}: values must be finite")
    require(float(n).is_integer() and n >= 2, f"{flag}: N must be an integer >= 2 (got {n})")
    require(lo > lo_min if strict else lo >= lo_min,
            f"{flag}: start must be {'>' if strict else '>='} {lo_min} (got {lo})")
    require(hi > lo, f"{flag}: stop must exceed start (got {lo} .. {hi})")
    require(n <= 100000, f"{flag}: N must be <= 100000 (got {int(n)})")
    return np.linspace(lo, hi, int(n))


@app.command("floquet")
def floquet_cmd(
    config: ConfigOpt = None,
    set_: SetOpt = None,
    omega: Annotated[tuple[float, float, float] | None, typer.Option(
        "--omega", help="Axial excitation frequencies F1 F2 NF [Hz].")] = None,
    a0: Annotated[tuple[float, float, float] | None, typer.Option(
        "--a0", help="Axial amplitudes A1 A2 NA [m/s^2].")] = None,
    out: Annotated[Path | None, typer.Option("--out", help="Write the chart (NetCDF).")] = None,
    plot: PlotOpt = None,
    json_: JsonOpt = False,
) -> None:
    """Floquet chart over (Omega, a0) of the model.modes-mode arm: max |multiplier|, refined
    critical a0 per frequency, labelled instability tongues (2f_p/k, f_i +- f_j)."""
    from fcrm.floquet import stability_chart
    from fcrm.rom import build_rom

    f = _grid("--omega", omega, 0.0, strict=True)
    a = _grid("--a0", a0, 0.0, strict=False)
    cfg = get_config(config, set_)
    rom = build_rom(cfg, modes=cfg.model.modes)
    chart = stability_chart(rom, f, a)
    if out is not None:
        Path(out).parent.mkdir(parents=True, exist_ok=True)
        chart.to_xarray().to_netcdf(out, engine="scipy")
    if plot is not None:
        from fcrm.plots import save_figure

        save_figure(chart.plot(rom=rom).figure, plot)
    if json_:
        emit_json(chart.to_dict())
    else:
        typer.echo(f"modes: {rom.modes}, natural frequencies [Hz]: "
                   + ", ".join(f"{v:.3f}" for v in rom.natural_frequencies_hz))
        for r in chart.regions:
            typer.echo(f"  {r.label:>8s} ({r.kind}): near {r.frequency_hz:.3f} Hz "
                       f"(resonance {r.resonance_hz:.3f} Hz), from a0 = {r.a0_min_m_s2:.4g} m/s^2")
        if not chart.regions:
            typer.echo("  no instability in the range")

