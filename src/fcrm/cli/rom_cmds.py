"""`fcrm rom`: per-mode summary and the Galerkin tensors."""

from __future__ import annotations

from typing import Annotated

import typer
from rich.console import Console
from rich.table import Table

from fcrm.cli.app import app
from fcrm.cli.common import ConfigOpt, JsonOpt, SetOpt, emit_json, get_config


@app.command("rom")
def rom_cmd(
    config: ConfigOpt = None,
    set_: SetOpt = None,
    json_: JsonOpt = False,
    dimensionless: Annotated[bool, typer.Option(
        "--dimensionless", help="Tensors in tau = t/T, eta = x/L.")] = False,
) -> None:
    """Reduced-order model: frequencies, parametric gains, backbone coefficients, tensors.
    With model.planes = 2 those of each bending plane (in-plane, out-of-plane)."""
    from fcrm.rom import build_rom, dimensionless_form, mode_summary, quadrature_convergence

    cfg = get_config(config, set_)
    if cfg.model.planes == 2:
        from fcrm.cli.rom_planes import print_planes, rom_planes

        d = rom_planes(cfg, dimensionless)
        if json_:
            emit_json(d)
        else:
            print_planes(d)
        return
    rom = build_rom(cfg)
    summary = mode_summary(rom)
    shown = dimensionless_form(rom, cfg) if dimensionless else rom
    if json_:
        emit_json({
            "formulation": rom.formulation, "payload_kg": cfg.payload.mass,
            "time_scale_s": rom.time_scale, "units": "dimensionless" if dimensionless else "SI",
            "modes": summary,
            "quadrature_relative_change": quadrature_convergence(cfg),
            "tensors": {k: getattr(shown, k).tolist() for k in (
                "mass", "damping", "stiffness", "parametric", "forcing", "cubic", "inertia",
                "tip_shape")},
        })
        return
    t = Table(title=f"{rom.formulation} ROM, m_t = {cfg.payload.mass:g} kg, "
                    f"{rom.modes} modes")
    for col in ("mode", "f [Hz]", "zeta", "parametric gain g_p", "backbone kappa_p",
                "character"):
        t.add_column(col, justify="right")
    for s in summary:
        t.add_row(str(s["index"]), f"{s['frequency_hz']:.4f}", f"{s['damping_ratio']:.4g}",
                  f"{s['parametric_gain']:.5g}", f"{s['backbone_coefficient']:.5g}",
                  s["character"])
    Console().print(t)
