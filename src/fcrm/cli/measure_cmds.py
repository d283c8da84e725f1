"""`fcrm identify --record FILE` (record -> modes -> payload) and `fcrm psd` (Welch PSD of a
record, Klipper's preset) (docs/measure.md)."""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from fcrm.cli.app import app
from fcrm.cli.common import (
    AxisNameOpt,
    ColumnsOpt,
    JsonOpt,
    PlotOpt,
    UnitsOpt,
    emit_json,
    record_keywords,
    require,
)
from fcrm.config import Config
from fcrm.errors import FcrmInputError

# library parameter -> CLI flag, for error messages
FLAGS = {"columns": "--columns", "units": "--units", "axis": "--axis", "n_modes": "--modes",
         "axis_name": "--axis-name",
         "method": "--method", "min_frequency_hz": "--min-frequency",
         "max_frequency_hz": "--max-frequency", "segment_s": "--segment", "overlap": "--overlap",
         "window": "--window"}


def _flagged(exc: FcrmInputError, path: Path) -> FcrmInputError:
    """The same one-line error with the library's parameter names replaced by CLI flags
    (after the file name the message starts with, which is left as it is)."""
    msg = str(exc)
    if not getattr(exc, "param", None):
        return exc
    head = f"{path}: " if msg.startswith(f"{path}: ") else ""
    rest = msg[len(head):]
    for name in sorted(FLAGS, key=len, reverse=True):
        rest = re.sub(rf"(?<![\w-]){name}(?![\w])", FLAGS[name], rest)
    return FcrmInputError(head + rest)


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int | float):
        return repr(float(v)) if isinstance(v, float) else str(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k} = {_toml_value(x)}" for k, x in v.items()
                               if x is not None) + "}"
    raise TypeError(f"no TOML form for {v!r}")


def config_toml(cfg: Config, header: str = "") -> str:
    """A TOML config (all SI) that loads back to cfg."""
    data = cfg.model_dump(exclude_none=True)
    lines = [f"# {ln}" for ln in header.splitlines()]
    for section, body in data.items():
        if not body:
            continue
        tables = {k: v for k, v in body.items()
                  if isinstance(v, list | tuple) and v and isinstance(v[0], dict)}
        lines.append(f"\n[{section}]")
        for k, v in body.items():
            if k not in tables:
                lines.append(f"{k} = {_toml_value(v)}")
        for k, items in tables.items():
            for item in items:
                lines.append(f"\n[[{section}.{k}]]")
                lines += [f"{kk} = {_toml_value(vv)}" for kk, vv in item.items()
                          if vv is not None]
    return "\n".join(lines) + "\n"


def identify_record(cfg: Config, record: Path, *, columns: str | None, units: str | None,
                    axis: str | None, method: str, n_modes: int | None,
                    min_frequency: float | None, max_frequency: float | None,
                    rotary_inertia: bool, stiffness: bool, json_: bool, plot: Path | None,
                    write_config: Path | None, axis_name: str | None = None) -> None:
    """Read the record, identify its modes, fit the payload with SDs where the arm explains
    the modes (fcrm.identify.payload_verdict); print / write.

    Where the arm does not explain the modes the JSON has ``"payload": null`` and
    ``"payload_reason"``, the table the modes alone with the reason, and --write-config writes
    the measured damping ratios on the given arm without a payload (said on stderr and in the
    file's header)."""
    from fcrm.identify import identify_payload
    from fcrm.measure import identify_modes, read_record

    for name, path in (("--plot", plot), ("--write-config", write_config)):
        if path is not None:
            require(path.parent.is_dir(), f"{name} {path}: directory does not exist")
    if write_config is not None:
        require(write_config.suffix == ".toml", f"--write-config {write_config}: must end .toml")
    try:
        rec = read_record(record, columns=columns, units=units, axis=axis,
                          **record_keywords(axis_name))
        ident = identify_modes(rec, n_modes=n_modes, method=method,
                               min_frequency_hz=min_frequency, max_frequency_hz=max_frequency)
    except FcrmInputError as exc:
        raise _flagged(exc, record) from None
    require(len(ident.modes) > 0, f"--record {record}: no mode identified "
                                  f"({ident.method} method)")
    f = [m.frequency_hz for m in ident.modes]
    sd = [max(m.frequency_sd_hz, 1e-12 * m.frequency_hz) for m in ident.modes]
    fit = identify_payload(cfg, f, rotary_inertia=rotary_inertia, stiffness=stiffness,
                           frequency_sd_hz=sd)
    out = {"record": ident.record, "method": ident.method,
           "modes": [m.to_dict() for m in ident.modes], **fit.to_dict()}
    zetas = [m.damping_ratio for m in ident.modes]
    if plot is not None:
        from fcrm.plots.style import save_figure

        ax = ident.plot()
        save_figure(ax.figure, plot)
    wrote_note = ""
    if write_config is not None:
        over: dict = {"damping.ratio": zetas}
        if fit.explained:
            over.update({"payload.mass": fit.mass, "payload.rotary_inertia": fit.rotary_inertia})
            if stiffness:
                over["beam.youngs_modulus"] = (fit.bending_stiffness
                                               / cfg.beam.section_second_moment)
            head = (f"fcrm identify --record {record.name}: payload fitted to {len(f)} modes "
                    f"({ident.method} method), damping.ratio measured per mode")
        else:
            head = (f"fcrm identify --record {record.name}: damping.ratio measured per mode "
                    f"({ident.method} method); no payload: {fit.verdict.reason}")
            wrote_note = " (the measured damping ratios only: no payload, the arm does not " \
                         "explain the modes)"
        write_config.write_text(config_toml(cfg.with_overrides(over), head))
    if json_:
        emit_json(out)
        if wrote_note:
            Console(stderr=True).print(f"wrote {escape(str(write_config))}{wrote_note}")
        return
    con = Console()
    r = ident.record
    rate, span = r.get("rate_hz"), r.get("duration_s")
    size = (f"{r['samples']} samples, {rate:.6g} Hz, {span:.4g} s"
            if isinstance(rate, float) and math.isfinite(rate) and math.isfinite(span or math.nan)
            else f"{r['samples']} frequency bins")  # a PSD record has no sampling rate
    con.print(f"record            {escape(str(record))}: {r['format']}, {size}, axis {r['axis']} "
              f"({escape(r.get('axis_reason', ''))})")
    for note in r.get("notes", []):
        con.print(f"note              {escape(note)}")
    print_payload(con, fit, rotary_inertia=rotary_inertia, stiffness=stiffness)
    table = Table(title=f"modes ({ident.method} method)" + ("" if fit.explained else
                                                           ", no payload (above)"))
    cols = ["mode", "measured [Hz]", "sd [Hz]", "damping ratio", "sd"]
    if fit.explained:
        cols += ["model [Hz]", "residual [%]"]
    for col in cols:
        table.add_column(escape(col), justify="right")
    for m, fo, res in zip(ident.modes, fit.model_hz, fit.residuals, strict=True):
        row = [str(m.index), f"{m.frequency_hz:.4f}", f"{m.frequency_sd_hz:.2g}",
               f"{m.damping_ratio:.5f}", f"{m.damping_sd:.2g}"]
        if fit.explained:
            row += [f"{fo:.4f}", f"{100 * res:+.3f}"]
        table.add_row(*row)
    con.print(table)
    for path in (plot, write_config):
        if path is not None:
            note = wrote_note if path is write_config else ""
            Console(stderr=True).print(f"wrote {escape(str(path))}{note}")


def _no_payload(fit) -> str:
    """The reason a payload is not reported, with what the user can do about it."""
    misfit = "does not explain" in (fit.verdict.reason or "")
    if fit.verdict.builtin_arm:
        hint = (" (a record of another structure: describe its arm with --config / --set to fit "
                "a payload)")
    elif misfit and "bending_stiffness" not in fit.fitted:
        hint = " (fit EI too with --stiffness, or check the arm's dimensions and material)"
    else:
        hint = ""
    return f"{fit.verdict.reason}{hint}"


def print_payload(con: Console, fit, *, rotary_inertia: bool = False,
                  stiffness: bool = False) -> None:
    """The payload lines of `fcrm identify`: the arm the fit assumed and how well it explains
    the modes (one line), then the payload with its SD or the reason it is not reported."""
    if fit.verdict is not None:
        con.print(f"payload fit       {escape(fit.verdict.summary())}")
    if not fit.explained:
        con.print(f"payload           not reported: {escape(_no_payload(fit))}")
        return
    mass_sd = fit.sd.get("mass") if fit.sd else None
    con.print(f"payload mass      {fit.mass:.6g}"
              + (f" ± {mass_sd:.2g}" if mass_sd is not None else "") + " kg")
    if rotary_inertia:
        con.print(f"rotary inertia    {fit.rotary_inertia:.6g} kg m^2")
    if stiffness:
        con.print(f"EI                {fit.bending_stiffness:.6g} N m^2")


@app.command("psd")
def psd_cmd(
    record: Annotated[Path, typer.Option("--record", help="Accelerometer record (CSV).")],
    klipper: Annotated[bool, typer.Option(
        "--klipper", help="Klipper's settings: Kaiser beta 6, 2^k >= 0.5 s segments, 50 % "
        "overlap (--window/--segment/--overlap ignored).")] = False,
    window: Annotated[str, typer.Option(
        "--window", help="scipy.signal window (kaiser:BETA for a Kaiser window).")] = "hann",
    segment: Annotated[float | None, typer.Option(
        "--segment", help="Segment length [s] (default: 0.5 s rounded up to 2^k samples).")
    ] = None,
    overlap: Annotated[float, typer.Option("--overlap", help="Overlap fraction [0, 1).")] = 0.5,
    axis: Annotated[str | None, typer.Option(
        "--axis", help="x, y, z or xyz (sum of the axes); default: the most dynamic.")] = None,
    columns: ColumnsOpt = None,
    units: UnitsOpt = None,
    axis_name: AxisNameOpt = None,
    out: Annotated[Path | None, typer.Option(
        "--out", help="Write the PSD as Klipper's CSV (freq,psd_x,psd_y,psd_z,psd_xyz; "
        "(mm/s^2)^2/Hz) for a Klipper or xyz record, else freq,psd.")] = None,
    max_frequency: Annotated[float, typer.Option(
        "--max-frequency", help="Highest frequency written / drawn [Hz].")] = 200.0,
    json_: JsonOpt = False,
    plot: PlotOpt = None,
) -> None:
    """Welch PSD of an accelerometer record (SI units; Klipper's preset with --klipper)."""
    from fcrm.measure import read_record, welch_psd

    for name, path in (("--plot", plot), ("--out", out)):
        if path is not None:
            require(path.parent.is_dir(), f"{name} {path}: directory does not exist")
    require(math.isfinite(max_frequency) and max_frequency > 0,
            f"--max-frequency: must be > 0 (got {max_frequency})")
    try:
        rec = read_record(record, columns=columns, units=units, axis=axis,
                          **record_keywords(axis_name))
        require(not rec.is_psd, f"--record {record}: already a PSD file")
        kw = {"klipper": klipper, "window": window, "segment_s": segment, "overlap": overlap}
        spec = welch_psd(rec, axis=rec.axis, **kw)
        per_axis = {a: welch_psd(rec, axis=a, **kw) for a in rec.channels} \
            if len(rec.channels) > 1 else {}
    except FcrmInputError as exc:
        raise _flagged(exc, record) from None
    keep = spec.frequency_hz <= max_frequency
    if out is not None:
        f = spec.frequency_hz[keep]
        if set(per_axis) == {"x", "y", "z"}:
            cols = [1e6 * per_axis[a].psd[keep] for a in "xyz"]
            rows = zip(f, *cols, sum(cols), strict=True)
            head = "freq,psd_x,psd_y,psd_z,psd_xyz"
        else:
            rows = zip(f, 1e6 * spec.psd[keep], strict=True)
            head = "freq,psd"
        out.write_text(head + "\n" + "".join(
            f"{r[0]:.1f}," + ",".join(f"{v:.3e}" for v in r[1:]) + "\n" for r in rows))
    if plot is not None:
        from fcrm.plots.style import new_figure, save_figure

        fig, ax = new_figure()
        for a, sp in (per_axis or {rec.axis: spec}).items():
            ax.semilogy(sp.frequency_hz[keep], sp.psd[keep], lw=1.0, label=f"PSD {a}")
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel("PSD [(m/s²)²/Hz]")
        ax.legend()
        save_figure(fig, plot)
    if json_:
        emit_json({"record": rec.summary(), "settings": spec.settings, "axis": spec.axis,
                   "frequency_hz": spec.frequency_hz[keep], "psd_m2_s4_hz": spec.psd[keep]})
        return
    con = Console()
    peak = int(spec.frequency_hz[keep].size and (spec.psd[keep]).argmax())
    con.print(f"{escape(str(record))}: {rec.format}, axis {spec.axis}, "
              f"{spec.settings['segments']} segments of {spec.settings['segment_samples']} "
              f"samples ({spec.resolution_hz:.4g} Hz bins), window {spec.settings['window']}")
    con.print(f"largest PSD {spec.psd[keep][peak]:.4g} (m/s^2)^2/Hz at "
              f"{spec.frequency_hz[keep][peak]:.4g} Hz")
    for path in (out, plot):
        if path is not None:
            Console(stderr=True).print(f"wrote {escape(str(path))}")
