"""CLI command `fcrm shaper`: input shapers for the arm (fcrm.shaping), from the model, a
measured record or both; and `shaper_from_flag` for `fcrm simulate --shaper`."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated

import numpy as np
import typer

from fcrm.cli import common
from fcrm.cli.app import app
from fcrm.cli.common import ConfigOpt, JsonOpt, PlotOpt, SetOpt, emit_json, get_config, require

ShaperRecordOpt = common.record_option("; with --config/--set/--payloads the record "
                                       "calibrates the model.")


def shaper_from_flag(text: str, cfg):
    """`--shaper TYPE@F` (mode 1's damping of the model) or `--shaper recommended`."""
    from fcrm.shaping import STANDARD_TYPES, design_shapers, model_modes, standard_shaper
    from fcrm.shaping.shapers import check_frequency, check_type

    modes = model_modes(cfg)
    if text == "recommended":
        return design_shapers([modes]).recommended.shaper
    kind, sep, freq = text.partition("@")
    require(bool(sep), f"--shaper: expected TYPE@F or 'recommended' (got {text!r})")
    check_type("--shaper", kind, STANDARD_TYPES)
    try:
        f = float(freq)
    except ValueError:
        f = math.nan
    return standard_shaper(kind, check_frequency("--shaper", f), float(modes.damping[0]))


def _read(record: Path, axis_name: str | None):
    """The record, read with --axis-name where the reader takes it."""
    from fcrm import measure

    require(Path(record).is_file(), f"--record: no such file {record}")
    try:
        return measure.read_record(record, axis_name=axis_name)
    except TypeError:  # a reader without the axis_name keyword
        return measure.read_record(record)


def _identify(rec):
    """Modes of the record, or (None, why) when none is identified."""
    from fcrm import measure
    from fcrm.errors import FcrmInputError

    try:
        ident = measure.identify_modes(rec)
    except FcrmInputError as e:
        return None, str(e)
    if not ident.modes:
        return None, f"no mode identified in {rec.path}"
    return ident, None


def _peak_modes(f, p, why: str):
    """With no identified mode: the scored PSD's peak as one mode at damping 0.1 (Klipper's
    design damping), so that the modal candidates still have a mode to be scored on."""
    from fcrm.shaping import ModeSet

    k = int(np.argmax(p))
    return ModeSet(np.array([float(f[k])]), np.array([0.1]), np.array([1.0]),
                   np.array([0.0]), None, "record (PSD peak: " + why + ")")


def _mode_sets(cfg, record, payloads, use_model: bool, axis_name=None):
    """ModeSets from the model, the record, or the record calibrating the model; with a
    record also the record and its scored PSD (f, p) for Klipper's estimator."""
    from fcrm.shaping import (
        calibrated_modes,
        klipper_psd,
        model_modes,
        record_band_hz,
        record_modes,
    )

    masses = None
    if payloads is not None:
        m1, m2, nm = payloads
        for v in (m1, m2):
            require(math.isfinite(v) and v >= 0, f"--payloads: masses must be >= 0 kg (got {v})")
        require(m2 > m1, f"--payloads: M2 must exceed M1 (got {m1} .. {m2})")
        require(float(nm).is_integer() and 2 <= nm <= 200,
                f"--payloads: NM must be an integer between 2 and 200 (got {nm:g})")
        masses = np.linspace(m1, m2, int(nm))
    if record is None:
        if masses is None:
            return [model_modes(cfg)], None, None, None
        return [model_modes(cfg, m) for m in masses], None, None, None
    rec = _read(record, axis_name)
    scored = klipper_psd(rec)
    ident, why = _identify(rec)
    if not use_model:
        if ident is None:
            return [_peak_modes(*scored, why)], None, rec, scored
        return [record_modes(ident)], ident, rec, scored
    require(ident is not None, f"--record: {why}")
    band = record_band_hz(ident)
    sets = calibrated_modes(cfg, ident, masses)
    if masses is not None:
        base = model_modes(cfg)
        lo, hi = band
        inside = [s for s in sets if np.any((s.frequencies_hz[base.mattering()] >= lo)
                                            & (s.frequencies_hz[base.mattering()] <= hi))]
        require(bool(inside), f"--payloads: no mode of the arm over {masses[0]:g}..{masses[-1]:g}"
                f" kg lies in the record's band {lo:.3g}..{hi:.3g} Hz")
    return sets, ident, rec, scored


def _spectrum(design, scored, tol, scv, ms, replace_recommended: bool):
    """Klipper's pick and fcrm's design against the measured PSD; with replace_recommended the
    spectrum design becomes the recommendation (scored on the modes too)."""
    import dataclasses

    from fcrm.shaping import design_for_spectrum, evaluate, klipper_pick, klipper_score

    f, p = scored
    kp = klipper_pick(f, p, scv_mm_s=scv)
    extra = [(f"modal {c.shaper.label()}", c.shaper) for c in design.candidates]
    sd = design_for_spectrum(f, p, klipper=kp, extra=extra, scv_mm_s=scv)
    if replace_recommended:
        rec = evaluate(sd.recommended.shaper, design.modes, design.matters, tol, scv, ms)
        warn = None if rec.meets else (
            f"the recommended shaper (designed against the measured spectrum) leaves V = "
            f"{rec.worst:.3g} on an identified mode at its identified damping")
        design = dataclasses.replace(design, recommended=rec, warning=warn,
                                     candidates=design.candidates + (rec,))
    scores = {id(c): klipper_score(c.shaper, f, p, scv) for c in design.candidates}
    return design, kp, sd, scores


def _axial_load(cfg, design, accel: float, tol: float) -> dict:
    """Frequency shift under the move's axial acceleration (+- accel) and whether the
    recommended shaper still keeps the modes that matter at V <= tol."""
    from fcrm.shaping import axial_frequencies

    rec = design.recommended.shaper
    out = {"acceleration_m_s2": accel, "cases": []}
    holds = True
    ref = design.modes[0]
    idx = np.flatnonzero(design.matters)
    for sgn, name in ((1.0, "accelerating"), (-1.0, "decelerating")):
        f = axial_frequencies(cfg, sgn * accel, ref.payload_kg, ref.modes)
        v = [float(rec.vibration(f[k], ref.damping[k])) if np.isfinite(f[k]) else math.inf
             for k in idx]
        ok = all(x <= tol for x in v)
        holds &= ok
        out["cases"].append({"phase": name, "axial_acceleration_m_s2": sgn * accel,
                             "frequencies_hz": f.tolist(),
                             "shift_percent": (100 * (f / ref.frequencies_hz - 1)).tolist(),
                             "vibration": dict(zip([int(k + 1) for k in idx], v, strict=True)),
                             "holds": ok})
    out["holds"] = holds
    return out


def _forbidden(cfg, speeds, design) -> list:
    from fcrm.envelope import operating_envelope

    v1, v2, nv = speeds
    require(math.isfinite(v1) and v1 > 0 and v2 > v1,
            f"--speeds: need 0 < V1 < V2 (got {v1} .. {v2})")
    require(float(nv).is_integer() and 2 <= nv <= 2000,
            f"--speeds: NV must be an integer between 2 and 2000 (got {nv:g})")
    pay = sorted({s.payload_kg for s in design.modes if s.payload_kg is not None}) or [
        cfg.payload.mass]
    env = operating_envelope(cfg, np.linspace(v1, v2, int(nv)), pay)
    return [{k: b[k] for k in ("payload_kg", "speed_min_m_s", "speed_max_m_s", "label")
             if k in b} for b in env.forbidden_bands]


@app.command("shaper")
def shaper_cmd(
    record: ShaperRecordOpt = None,
    payloads: Annotated[tuple[float, float, float] | None, typer.Option(
        "--payloads", help="Payload range M1 M2 NM [kg]: one robust shaper and a schedule.")
    ] = None,
    types: Annotated[str, typer.Option(
        "--types", help="Candidate types, comma-separated.")
    ] = "zv,mzv,zvd,ei,2hump_ei,3hump_ei,si",
    type_: Annotated[str | None, typer.Option(
        "--type", help="One shaper TYPE (with --frequency, --damping) to evaluate.")] = None,
    frequency: Annotated[float | None, typer.Option(
        "--frequency", help="Design frequency of --type [Hz].")] = None,
    damping: Annotated[float | None, typer.Option(
        "--damping", help="Design damping ratio of --type / --band (default: mode 1's).")
    ] = None,
    band: Annotated[tuple[float, float] | None, typer.Option(
        "--band", help="Design one SI shaper for V <= tolerance over F1..F2 [Hz].")] = None,
    tolerance: Annotated[float, typer.Option(
        "--vibration-tolerance", help="Largest residual vibration V allowed (0..1).")] = 0.05,
    scv: Annotated[float, typer.Option(
        "--scv", help="Square-corner velocity for the smoothing figures [mm/s].")] = 5.0,
    max_smoothing: Annotated[float | None, typer.Option(
        "--max-smoothing", help="Smoothing limit for max_accel [mm] (default 0.12).")] = None,
    move_accel: Annotated[float | None, typer.Option(
        "--move-acceleration", help="Axial acceleration of the moves [m/s^2]: frequency shift "
        "and whether the recommended shaper still holds.")] = None,
    speeds: Annotated[tuple[float, float, float] | None, typer.Option(
        "--speeds", help="Traverse speeds V1 V2 NV [m/s]: list the drive's forbidden bands.")
    ] = None,
    axis_name: Annotated[str | None, typer.Option(
        "--axis-name", metavar="x|y|z", help="Printer axis of the record: names the keys of the "
        "Klipper config (default: from the file name, resonances_y_... is y).")] = None,
    plot: PlotOpt = None,
    config: ConfigOpt = None,
    set_: SetOpt = None,
    json_: JsonOpt = False,
) -> None:
    """Input shapers for the arm: candidates, residual vibration per mode, the recommended
    shaper (every mode that matters at V <= tolerance, least duration), robust over a payload
    range and a payload schedule, Klipper's smoothing, max_accel and config."""
    from fcrm.shaping import (
        ALL_TYPES,
        design_shapers,
        klipper_config,
        si_shaper,
        standard_shaper,
    )
    from fcrm.shaping.shapers import (
        TARGET_SMOOTHING_MM,
        check_damping,
        check_frequency,
        check_tolerance,
        check_type,
    )

    tol = check_tolerance("--vibration-tolerance", tolerance)
    require(math.isfinite(scv) and scv >= 0, f"--scv: must be >= 0 mm/s (got {scv})")
    ms = TARGET_SMOOTHING_MM if max_smoothing is None else max_smoothing
    require(math.isfinite(ms) and ms > 0, f"--max-smoothing: must be > 0 mm (got {ms})")
    kinds = [t.strip() for t in types.split(",") if t.strip()]
    require(bool(kinds), "--types: need at least one shaper type")
    for t in kinds:
        check_type("--types", t, ALL_TYPES)
    fixed = None
    if band is not None:
        require(type_ is None and frequency is None, "--band: not together with --type")
        check_frequency("--band", band[0])
        check_frequency("--band", band[1])
        require(band[1] > band[0], f"--band: F2 must exceed F1 (got {band[0]} .. {band[1]})")
        if damping is not None:
            check_damping("--damping", damping)
    elif type_ is not None or frequency is not None or damping is not None:
        require(type_ is not None and frequency is not None,
                "--type: needs --frequency (and optionally --damping)")
        check_type("--type", type_, tuple(t for t in ALL_TYPES if t != "si"))
        check_frequency("--frequency", frequency)
        if damping is not None:
            check_damping("--damping", damping)
    if move_accel is not None:
        require(math.isfinite(move_accel) and move_accel > 0,
                f"--move-acceleration: must be > 0 m/s^2 (got {move_accel})")
    cfg = get_config(config, set_)
    use_model = record is None or bool(config or set_ or payloads)
    if axis_name is not None:
        require(axis_name.strip().lower() in ("x", "y", "z"),
                f"--axis-name: x, y or z (got {axis_name!r})")
        axis_name = axis_name.strip().lower()
    if cfg.model.planes == 2:
        from fcrm.cli import shaper_planes

        if type_ is not None:
            fixed = standard_shaper(type_, frequency, 0.0 if damping is None else damping)
        shaper_planes.run(cfg, payloads, kinds, tol, scv, ms, fixed, axis_name,
                          {"--record": record, "--speeds": speeds,
                           "--move-acceleration": move_accel, "--band": band}, json_,
                          emit_json, lambda d, o: _print(d, o))
        return
    sets, ident, rec, scored = _mode_sets(cfg, record, payloads, use_model, axis_name)
    z = float(sets[0].damping[0]) if damping is None else damping
    if type_ is not None:
        fixed = standard_shaper(type_, frequency, z)
    elif band is not None:
        fixed = si_shaper([(band[0], band[1], z)], tol)
    design = design_shapers(sets, kinds, tol, scv, ms, fixed=fixed)
    kp = sd = None
    scores: dict = {}
    if scored is not None:
        design, kp, sd, scores = _spectrum(design, scored, tol, scv, ms,
                                           replace_recommended=not use_model and fixed is None)
    out = design.to_dict()
    axis = (axis_name or (None if rec is None else getattr(rec, "axis_name", None))
            or _axis_from_name(record) or "x")
    out["axis_name"] = axis
    out["klipper_config"] = klipper_config(design.recommended.shaper, axis)
    if kp is not None:
        for row, c in zip(out["candidates"], design.candidates, strict=True):
            row["klipper_remaining_vibrations"] = scores[id(c)].remaining_vibrations
        out["recommended"]["klipper_remaining_vibrations"] = scores[
            id(design.recommended)].remaining_vibrations
        out["klipper"] = kp.to_dict()
        spec = sd.to_dict()
        spec.pop("klipper")
        out["spectrum"] = spec
        std = sd.standard[1].shaper
        out["klipper_config_standard"] = klipper_config(std, axis)
    else:
        out["klipper"] = out["spectrum"] = None
    out["source"] = sets[0].source
    out["record"] = None if ident is None else ident.to_dict()
    out["axial_load"] = None if move_accel is None or not use_model else _axial_load(
        cfg, design, move_accel, tol)
    out["forbidden_speeds"] = None if speeds is None else _forbidden(cfg, speeds, design)
    if plot is not None:
        _plot(design, plot, sd)
        out["plot"] = str(plot)
    if json_:
        emit_json(out)
        return
    _print(design, out, kp, sd, scores)


def _axis_from_name(record) -> str | None:
    """The printer axis from a Klipper file name (resonances_y_..., raw_data_x_...)."""
    import re

    if record is None:
        return None
    m = re.search(r"(?:^|_)([xyz])(?:_|\.|$)", Path(record).name.lower())
    return m.group(1) if m else None


def _plot(design, path: Path, sd=None) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from fcrm.plots.shaping import plot_payload

    two = len(design.modes) > 1
    n = 1 + int(two) + int(sd is not None)
    fig, axes = plt.subplots(1, n, figsize=(6.5 * n if n > 1 else 7.5, 4.5))
    axes = np.atleast_1d(axes)
    design.plot(axes[0])
    if two:
        plot_payload(design, axes[1])
    if sd is not None:
        sd.plot(axes[-1])
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _print(design, out: dict, kp=None, sd=None, scores=None) -> None:
    from rich.console import Console
    from rich.markup import escape
    from rich.table import Table

    idx = [int(k) for k in np.flatnonzero(design.matters)]
    table = Table(title=f"input shapers (V <= {100 * design.tolerance:g} % on modes "
                        f"{', '.join(str(k + 1) for k in idx)})")
    cols = ["shaper", "duration [ms]"] + [f"V mode {k + 1} [%]" for k in idx] + [
        "smoothing [mm]", "max accel [mm/s2]", "ok"] + (
        ["Klipper remaining [%]"] if kp is not None else [])
    for c in cols:
        table.add_column(escape(c), justify="right")
    for c in design.candidates:
        mark = "*" if c is design.recommended else ""
        table.add_row(mark + c.shaper.label(), f"{1e3 * c.shaper.duration_s:.1f}",
                      *[f"{100 * c.residual[k]['vibration']:.2f}" for k in idx],
                      f"{c.smoothing_mm:.3g}", f"{c.max_accel_mm_s2:.0f}",
                      "yes" if c.meets else "no",
                      *([f"{100 * scores[id(c)].remaining_vibrations:.2f}"]
                        if kp is not None else []))
    con = Console()
    con.print(table)
    con.print(f"recommended: {escape(design.recommended.shaper.label())}")
    if kp is not None:
        for line in _klipper_lines(design, kp, sd, scores):
            con.print(escape(line))
    for m, c in design.payload_schedule:
        con.print(f"  payload {m:.4g} kg: {escape(c.shaper.label())} "
                  f"({1e3 * c.shaper.duration_s:.1f} ms)")
    if out["klipper_config"]:
        con.print(escape(out["klipper_config"]))
    elif out.get("klipper_config_standard"):
        con.print("for a firmware that takes one standard shaper per axis (Klipper):")
        con.print(escape(out["klipper_config_standard"]))
    if out.get("axial_load"):
        for case in out["axial_load"]["cases"]:
            con.print(f"{case['phase']} at {case['axial_acceleration_m_s2']:g} m/s2: mode 1 "
                      f"shifts {case['shift_percent'][0]:+.3g} %, shaper "
                      f"{'holds' if case['holds'] else 'no longer holds'}")
    if out.get("forbidden_speeds") is not None:
        for b in out["forbidden_speeds"]:
            con.print(f"avoid {b['speed_min_m_s']:.4g}..{b['speed_max_m_s']:.4g} m/s "
                      f"(payload {b['payload_kg']:g} kg)")
    if design.warning:
        con.print(f"warning: {escape(design.warning)}")


def _klipper_lines(design, kp, sd, scores) -> list[str]:
    """Klipper's pick for the same file, fcrm's, and both scores."""
    def fig(k) -> str:
        return (f"remaining vibrations {100 * k.remaining_vibrations:.1f} %, smoothing "
                f"{k.smoothing_mm:.3f} mm, max_accel {k.max_accel_mm_s2:.0f} mm/s2")

    k = kp.recommended
    r = scores[id(design.recommended)]
    c = sd.comparison()
    lines = [f"Klipper's calibration would pick: {k.shaper.label()} ({fig(k)})",
             f"fcrm's pick by Klipper's estimator: {design.recommended.shaper.label()} "
             f"({fig(r)})"]
    if c["wins"] == "klipper":
        lines.append("no fcrm design beats Klipper's pick on this spectrum: it is recommended")
    else:
        lines.append(f"designed against the spectrum ({c['family']}): remaining vibrations "
                     f"{c['remaining_vibrations_change_pp']:+.2f} percentage points, smoothing "
                     f"{100 * (c['smoothing_ratio'] - 1):+.1f} % against Klipper's pick")
    return lines
