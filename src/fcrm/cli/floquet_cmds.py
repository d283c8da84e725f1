"""`fcrm floquet`: Floquet stability chart of the linearised N-mode model."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import numpy as np
import typer

from fcrm.cli import common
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


PRIMARY_MEASURE = ("tip_per_ripple_m_s2: linear tip amplitude about the static equilibrium "
                   "per unit axial ripple at resonance [m per m/s^2] (d_p / (2 zeta_p), "
                   "fcrm.gravity.charts.primary_bands); band: the half-power band "
                   "f_p (1 -+ zeta_p) [Hz]")


def primary_bands_of(cfg) -> list[dict]:
    """The sag-driven primary-resonance bands (Omega = omega_p about the static
    equilibrium) of the configured arm: empty without gravity or without a sag."""
    if not cfg.gravity.active:
        return []
    from fcrm.gravity import sag_model
    from fcrm.gravity.charts import primary_bands

    return primary_bands(sag_model(cfg, cfg.model.modes))


def draw_primary_bands(ax, bands: list[dict]) -> list:
    """Shade the primary bands [Hz] inside the Axes' frequency range, a dotted line at
    each resonance; returns the shaded patches (gid ``primary_band_<mode>``)."""
    lo, hi = ax.get_xlim()
    out = []
    for i, b in enumerate(bands):
        a, c = max(b["frequency_min_hz"], lo), min(b["frequency_max_hz"], hi)
        if a >= c:
            continue
        out.append(ax.axvspan(a, c, color="tab:orange", alpha=0.35, gid=f"primary_band_"
                              f"{b['mode']}", label="primary resonance (sag-driven)"
                              if i == 0 else None))
        if lo <= b["resonance_hz"] <= hi:
            ax.axvline(b["resonance_hz"], color="tab:orange", ls=":", lw=1.0)
            ax.annotate(f"f{b['mode']}", (b["resonance_hz"], ax.get_ylim()[1]),
                        textcoords="offset points", xytext=(2, -12), fontsize=8)
    ax.set_xlim(lo, hi)
    if out:
        ax.legend(loc="upper right", fontsize=8)
    return out


def floquet_figure(chart, rom, bands: list[dict]):
    """The --plot figure: the Floquet chart (tongues) and the primary bands beside them."""
    ax = chart.plot(rom=rom)
    draw_primary_bands(ax, bands)
    return ax.figure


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
    critical a0 per frequency, labelled instability tongues (2f_p/k, f_i +- f_j). Under
    gravity about the static equilibrium; with a sag also the primary-resonance bands
    (Omega = omega_p, the ripple forcing the sagged arm directly). With model.planes = 2 the
    chart of each bending plane (in-plane and out-of-plane tongues)."""
    from fcrm.floquet import stability_chart
    from fcrm.rom import build_rom

    f = _grid("--omega", omega, 0.0, strict=True)
    a = _grid("--a0", a0, 0.0, strict=False)
    cfg = get_config(config, set_)
    if cfg.model.planes == 2:
        _floquet_planes(cfg, f, a, out, plot, json_)
        return
    rom = build_rom(cfg, modes=cfg.model.modes)
    chart = stability_chart(rom, f, a)
    bands = primary_bands_of(cfg)
    if out is not None:
        Path(out).parent.mkdir(parents=True, exist_ok=True)
        chart.to_xarray().to_netcdf(out, engine="scipy")
    if plot is not None:
        from fcrm.plots import save_figure

        save_figure(floquet_figure(chart, rom, bands), plot)
    if json_:
        d = chart.to_dict()
        if cfg.gravity.active:
            for b in bands:
                b["in_range"] = bool(b["frequency_max_hz"] >= f[0]
                                     and b["frequency_min_hz"] <= f[-1])
            d["primary_bands"] = bands
            d["primary_band_measure"] = PRIMARY_MEASURE
        emit_json(d)
    else:
        from fcrm.continuation.model import linear_frequencies_hz

        about = " about the static equilibrium" if cfg.gravity.active else ""
        typer.echo(f"modes: {rom.modes}, natural frequencies{about} [Hz]: "
                   + ", ".join(f"{v:.3f}" for v in linear_frequencies_hz(rom)))
        for b in bands:
            typer.echo(f"  {b['label']}: {b['frequency_min_hz']:.4f} .. "
                       f"{b['frequency_max_hz']:.4f} Hz (resonance {b['resonance_hz']:.4f} Hz),"
                       f" tip {1e3 * b['tip_per_ripple_m_s2']:.4g} mm per m/s^2")
        common.echo_lines((f"  {r.label:>8s} ({r.kind}): near {r.frequency_hz:.3f} Hz "
                           f"(resonance {r.resonance_hz:.3f} Hz), from a0 = "
                           f"{r.a0_min_m_s2:.4g} m/s^2" for r in chart.regions),
                          "  no instability in the range")



def _floquet_planes(cfg, f: np.ndarray, a: np.ndarray, out: Path | None, plot: Path | None,
                    json_: bool) -> None:
    """`fcrm floquet` with model.planes = 2: the chart of each plane's linearisation about the
    rest state (fcrm.whirl.planes.plane_charts), with a plane dimension."""
    from fcrm.errors import FcrmInputError
    from fcrm.whirl import build_spatial_rom, check_isotropic
    from fcrm.whirl.planes import CROSS_PLANE_NOTE, PLANES, plane_charts, plane_rom

    try:
        check_isotropic(cfg)
        coupled = bool(cfg.model.twist)
    except FcrmInputError:  # an offset or spin inertia: the planes couple through the payload
        coupled = True
    if coupled:
        _floquet_coupled(cfg, f, a, out, plot, json_)
        return
    rom3 = build_spatial_rom(cfg, cfg.model.modes)
    roms = [plane_rom(rom3, p) for p in PLANES]
    charts = plane_charts(rom3, f, a)
    if out is not None:
        Path(out).parent.mkdir(parents=True, exist_ok=True)
        charts.to_xarray().to_netcdf(out, engine="scipy")
    if plot is not None:
        from fcrm.plots import save_figure

        save_figure(charts.plot(roms=roms)[0].figure, plot)
    if json_:
        emit_json(charts.to_dict())
        return
    typer.echo(f"modes: {rom3.meta['modes_per_plane']} per plane")
    for pl, r in zip(PLANES, roms, strict=True):
        typer.echo(f"  {pl.replace('_', '-')} natural frequencies [Hz]: "
                   + ", ".join(f"{v:.3f}" for v in r.natural_frequencies_hz))
    common.echo_lines((f"  {r['plane'].replace('_', '-'):>12s} {r['label']:>8s} ({r['kind']}): "
                       f"near {r['frequency_hz']:.3f} Hz (resonance {r['resonance_hz']:.3f} Hz), "
                       f"from a0 = {r['a0_min_m_s2']:.4g} m/s^2"
                       for r in charts.to_dict()["regions"]), "  no instability in the range")
    typer.echo(f"  note: {CROSS_PLANE_NOTE}")


def _floquet_coupled(cfg, f: np.ndarray, a: np.ndarray, out: Path | None, plot: Path | None,
                     json_: bool) -> None:
    """`fcrm floquet` with model.planes = 2 and an offset payload or the twist: the chart of
    the linearised arm on its coupled modes (fcrm.whirl.coupled_floquet), whose tongues
    include the combinations the offset opens between bending and twist."""
    from fcrm.floquet import stability_chart
    from fcrm.whirl.coupled_floquet import coupled_linear_rom

    rom = coupled_linear_rom(cfg)
    chart = stability_chart(rom, f, a)
    kinds = rom.meta["kinds"]
    if out is not None:
        Path(out).parent.mkdir(parents=True, exist_ok=True)
        ds = chart.to_xarray()
        ds.attrs["mode_kinds"] = ", ".join(kinds)
        ds.to_netcdf(out, engine="scipy")
    if plot is not None:
        from fcrm.plots import save_figure

        save_figure(floquet_figure(chart, rom, []), plot)
    if json_:
        d = chart.to_dict()
        d.update(planes=2, coupled=True, mode_kinds=kinds,
                 natural_frequencies_hz=(rom.natural_frequencies / (2 * np.pi)).tolist())
        emit_json(d)
        return
    typer.echo(f"coupled modes (both planes{', twist' if cfg.model.twist else ''}, the "
               "payload's offset): " + ", ".join(
                   f"{w / (2 * np.pi):.4g} Hz ({k})"
                   for w, k in zip(rom.natural_frequencies, kinds, strict=True)))
    common.echo_lines((f"  {r.label:>8s} ({r.kind}): near {r.frequency_hz:.3f} Hz "
                       f"(resonance {r.resonance_hz:.3f} Hz), from a0 = {r.a0_min_m_s2:.4g} "
                       "m/s^2" for r in chart.regions), "  no instability in the range")
