"""CLI commands of the multiple-scales analysis: `fcrm frc`, `fcrm response`, `fcrm stability`,
`fcrm primary` (JSON on stdout with --json, figure with --plot)."""

from __future__ import annotations

import inspect
import math
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Annotated, NamedTuple

import numpy as np
import typer

from fcrm.cli import common
from fcrm.cli.app import app
from fcrm.cli.common import ConfigOpt, JsonOpt, PlotOpt, SetOpt, emit_json, require
from fcrm.errors import FcrmInputError

ModeOpt = Annotated[int, typer.Option("--mode", help="Mode number p (1 = fundamental).")]
PayloadsOpt = Annotated[list[float] | None, typer.Option(
    "--payloads", help="Overlay several payload masses [kg] (space separated after the flag).")]
PointsOpt = Annotated[int, typer.Option("--points", help="Number of grid points.")]


def _payload_list(payloads: list[float] | None, extra: list[str] | None) -> list[float | None]:
    require(not extra or payloads, f"unexpected arguments: {' '.join(extra or [])}")
    vals = list(payloads or [])
    for x in extra or []:
        try:
            vals.append(float(x))
        except ValueError:
            raise FcrmInputError(f"--payloads: masses must be numbers (got {x!r})") from None
    for m in vals:
        require(math.isfinite(m) and m >= 0, f"--payloads: masses must be >= 0 (got {m})")
    return vals or [None]


def _roms(config, set_, mode: int, payloads: list[float | None]):
    """(label, rom) per payload; the model keeps at least `mode` modes."""
    from fcrm.rom import build_rom

    require(1 <= mode <= 40, f"--mode: must be between 1 and 40 (got {mode})")
    cfg = common.get_config(config, set_)
    out = []
    for m in payloads:
        c = cfg if m is None else cfg.with_overrides({"payload.mass": m})
        out.append((f"m_t = {c.payload.mass:g} kg", c,
                    build_rom(c, modes=max(mode, c.model.modes))))
    return out


def _grid(flag: str, window: tuple[float, float] | None, points: int,
          strict_lo: bool) -> np.ndarray | None:
    """The --range / --a0-range grid (None: the analysis picks its default window)."""
    require(points >= 2, f"--points: must be >= 2 (got {points})")
    if window is None:
        return None
    common.check_range(flag, window[0], window[1], points, strict_lo=strict_lo)
    return np.linspace(window[0], window[1], points)


def _each(run: _Run, analyse) -> tuple[list, list[str]]:
    """analyse(label, cfg, rom) for each payload's model, in order: (results, labels)."""
    return [analyse(*item) for item in run.items], [item[0] for item in run.items]


def _emit(results: list, labels: list[str], run: _Run, plotter, describe) -> None:
    """Figure (plotter(results, labels, path): each result's plot() on one Axes), then
    JSON or one text line per payload."""
    if run.plot is not None:
        plotter(results, labels, run.plot)
    if run.json_:
        out = [dict(r.to_dict(), label=lab) for r, lab in zip(results, labels, strict=True)]
        emit_json(out[0] if len(out) == 1 else {"mode": run.mode, "results": out})
    else:
        for r, lab in zip(results, labels, strict=True):
            sys.stdout.write(f"{lab}: mode {run.mode}{describe(r)}\n")


def _extra_args(ctx: typer.Context) -> list[str]:
    """Extra positional values after --payloads (typer options take one value each)."""
    return list(ctx.args)


class _Run(NamedTuple):
    """What the options every payload command shares give its analysis."""

    items: list  # (label, cfg, rom) per payload (`_roms`)
    mode: int
    points: int
    window: np.ndarray | None  # the --range frequencies [Hz]; None: around the resonance
    json_: bool
    plot: Path | None


def _payload_command(name: str, points: int, window: str | None = None
                     ) -> Callable[[Callable], Callable]:
    """Register the decorated analysis as the command `name` over one or several payloads.

    Its options are --mode, then the analysis' own (its keyword-only parameters, typer
    annotated), then --range when the command sweeps a frequency window (by default around
    `window`, e.g. "2 f_p"), then those all four commands share: --points (default
    `points`), --payloads, --config, --set, --json, --plot. The analysis is called as
    ``analysis(run, **own)`` with the `_Run` of those shared options.
    """
    kw = inspect.Parameter.KEYWORD_ONLY
    shared = [("points", PointsOpt, points), ("payloads", PayloadsOpt, None),
              ("config", ConfigOpt, None), ("set_", SetOpt, None), ("json_", JsonOpt, False),
              ("plot", PlotOpt, None)]
    if window is not None:
        shared.insert(0, ("range_", Annotated[tuple[float, float] | None, typer.Option(
            "--range", help=f"Excitation frequency window F1 F2 [Hz] (default around {window}).")],
            None))
    head = [inspect.Parameter("ctx", inspect.Parameter.POSITIONAL_OR_KEYWORD,
                              annotation=typer.Context),
            inspect.Parameter("mode", kw, annotation=ModeOpt, default=1)]

    def register(analysis: Callable) -> Callable:
        own = [p for p in inspect.signature(analysis, eval_str=True).parameters.values()
               if p.kind is kw]

        def command(ctx, mode, points, payloads, config, set_, json_, plot, range_=None,
                    **options):
            items = _roms(config, set_, mode, _payload_list(payloads, _extra_args(ctx)))
            f = None if window is None else _grid("--range", range_, points, strict_lo=True)
            analysis(_Run(items, mode, points, f, json_, plot), **options)

        command.__signature__ = inspect.Signature(  # what typer reads
            [*head, *own, *(inspect.Parameter(n, kw, annotation=a, default=d)
                            for n, a, d in shared)])
        command.__doc__ = analysis.__doc__
        # extra positional values after --payloads are its further masses
        app.command(name, context_settings={"allow_extra_args": True,
                                            "ignore_unknown_options": False})(command)
        return analysis

    return register


@_payload_command("frc", points=401, window="2 f_p")
def frc_cmd(run: _Run, *, a0: Annotated[float | None, typer.Option(
        "--a0", help="Axial acceleration amplitude [m/s^2] (default excitation.axial_amplitude)."
    )] = None) -> None:
    """Principal parametric resonance: frequency-response curves (all branches, stability)."""
    from fcrm.perturbation import frequency_response

    def analyse(label: str, cfg, rom):
        amp = cfg.excitation.axial_amplitude if a0 is None else a0
        require(math.isfinite(amp) and amp >= 0, f"--a0: must be >= 0 (got {amp})")
        res = frequency_response(rom, run.mode, amp, run.window)
        if not res.above_threshold:
            sys.stderr.write(f"note: {label}: a0 = {amp:g} m/s^2 is below the critical "
                             f"{res.critical_a0_m_s2:.4g} m/s^2 of mode {run.mode}; only the "
                             "trivial state exists\n")
        return res

    results, labels = _each(run, analyse)
    from fcrm.plots import overlay

    _emit(results, labels, run, overlay, lambda r: (
        f" ({r.coefficients.frequency_hz:.4f} Hz, {r.coefficients.character}, "
        f"kappa = {r.coefficients.kappa:.4g}), a0 = {r.a0_m_s2:g} m/s^2, critical a0 = "
        f"{r.critical_a0_m_s2:.4g} m/s^2, "
        f"jumps: {[round(j['frequency_hz'], 4) for j in r.jumps]}"))


@_payload_command("response", points=301)
def response_cmd(
    run: _Run, *,
    frequency: Annotated[float | None, typer.Option(
        "--frequency", help="Excitation frequency [Hz] (default excitation.axial_frequency).")
    ] = None,
    a0_range: Annotated[tuple[float, float] | None, typer.Option(
        "--a0-range", help="a0 window A1 A2 [m/s^2] (default 0 .. 3x the bifurcation a0).")
    ] = None,
) -> None:
    """Excitation-response curve (amplitude vs a0) at fixed frequency, with the saddle node."""
    from fcrm.perturbation import excitation_response

    a = _grid("--a0-range", a0_range, run.points, strict_lo=False)

    def analyse(label: str, cfg, rom):
        fz = cfg.excitation.axial_frequency if frequency is None else frequency
        require(math.isfinite(fz) and fz > 0, f"--frequency: must be > 0 (got {fz})")
        return excitation_response(rom, run.mode, fz, a)

    results, labels = _each(run, analyse)
    from fcrm.plots import overlay

    def describe(r) -> str:
        sn = "none" if r.saddle_node is None else \
            f"a0 = {r.saddle_node[0]:.4g} m/s^2, {r.saddle_node[1]:.4g} mm"
        return (f" at {r.frequency_hz:g} Hz: {r.character}, trivial unstable above "
                f"a0 = {r.bifurcation_a0_m_s2:.4g} m/s^2, saddle node {sn}")

    _emit(results, labels, run, overlay, describe)


@_payload_command("stability", points=61)
def stability_cmd(run: _Run, *, a0_max: Annotated[float | None, typer.Option(
        "--a0-max", help="Largest a0 [m/s^2] of the curve (default ~3.2x critical).")] = None,
) -> None:
    """Transition curves: instability region of the trivial state in the (Omega, a0) plane."""
    from fcrm.perturbation import transition_curve

    require(run.points >= 2, f"--points: must be >= 2 (got {run.points})")
    results, labels = [], []
    for label, cfg, rom in run.items:
        base = transition_curve(rom, run.mode)
        a0c = base.critical[1]
        top = a0c * math.sqrt(10.0) if a0_max is None else a0_max
        require(math.isfinite(top) and top > a0c,
                f"--a0-max: must exceed the critical a0 {a0c:.4g} m/s^2 (got {top})")
        s = np.linspace(0.0, math.sqrt((top / a0c) ** 2 - 1.0), run.points)
        tc = transition_curve(rom, run.mode, a0c * np.sqrt(1.0 + s**2))
        results.append(tc)
        labels.append(label)
        amp = cfg.excitation.axial_amplitude
        tc_w = tc.width_hz(amp)
        if not run.json_:
            sys.stdout.write(
                f"{label}: mode {run.mode}: critical a0 = {a0c:.4g} m/s^2 at "
                f"{tc.critical[0]:.4f} Hz; width at a0 = {amp:g} m/s^2: {tc_w:.4g} Hz\n")
    if run.plot is not None:
        from fcrm.plots import overlay
        overlay(results, labels, run.plot)
    if run.json_:
        out = [dict(r.to_dict(), label=lab) for r, lab in zip(results, labels, strict=True)]
        if len(out) == 1:
            emit_json(out[0])
        else:
            emit_json({"mode": run.mode, "critical": out[0]["critical"], "curve": out[0]["curve"],
                       "results": out})


@_payload_command("primary", points=401, window="f_p")
def primary_cmd(run: _Run, *, lateral: Annotated[float | None, typer.Option(
        "--lateral", help="Lateral acceleration amplitude [m/s^2] (default "
        "excitation.lateral_amplitude).")] = None) -> None:
    """Primary resonance to lateral base excitation: Duffing frequency response, stability."""
    from fcrm.perturbation import primary_resonance

    def analyse(label: str, cfg, rom):
        ay = cfg.excitation.lateral_amplitude if lateral is None else lateral
        require(math.isfinite(ay) and ay > 0,
                f"--lateral: lateral acceleration amplitude must be > 0 (got {ay}; set "
                "--lateral or excitation.lateral_amplitude)")
        return primary_resonance(rom, run.mode, ay, run.window)

    results, labels = _each(run, analyse)
    from fcrm.plots import overlay

    _emit(results, labels, run, overlay, lambda r: (
        f": peak {r.peak[1]:.4g} mm at {r.peak[0]:.5g} Hz; saddle nodes "
        f"{[(round(fx, 4), round(ax, 4)) for fx, ax in r.saddle_nodes]}"))
