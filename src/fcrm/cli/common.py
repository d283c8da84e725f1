"""Shared CLI pieces: --config/--set options, config loading, JSON output, input errors.

The exception classes of the installed typer/click, whichever click it uses: typer >= 0.2x
vendors click as `typer._click` (its exceptions do not derive from the standalone click's),
older typer raises `click`'s own. Catching both keeps `fcrm.cli.main`'s one-line, exit-2
contract on every install the version bounds allow."""

from __future__ import annotations

import importlib
import json
import math
import re
import sys
from collections.abc import Iterable
from pathlib import Path
from typing import Annotated, Any

import typer

from fcrm.config import Config, load_config, parse_assignments
from fcrm.errors import FcrmInputError
from fcrm.jsonable import to_jsonable

ConfigOpt = Annotated[
    Path | None, typer.Option("--config", help="TOML file describing the arm (SI units).")
]
SetOpt = Annotated[
    list[str] | None,
    typer.Option("--set", help="Override a config key, e.g. --set payload.mass=0.05 (repeatable)."),
]
JsonOpt = Annotated[bool, typer.Option("--json", help="Print machine-readable JSON on stdout.")]
PlotOpt = Annotated[Path | None, typer.Option("--plot", help="Write a figure (PNG or SVG).")]
# how an accelerometer record is read (fcrm psd, fcrm identify): one wording
ColumnsOpt = Annotated[str | None, typer.Option(
    "--columns", help="Generic CSV: TIME,ACC[,ACC...] column names or indices.")]
UnitsOpt = Annotated[str | None, typer.Option(
    "--units", help="Acceleration unit in the record, e.g. m/s2, mm/s2 or g (default: the "
    "unit the file states, else its format's).")]
AxisNameOpt = Annotated[str | None, typer.Option(
    "--axis-name", help="The printer axis the record belongs to (x, y, ...; default: from the "
    "file name, e.g. resonances_y_*.csv).")]


def record_keywords(axis_name: str | None) -> dict[str, Any]:
    """Extra keywords of fcrm.measure.read_record from the record options: axis_name only where
    given (a reader without the keyword then says so in one line)."""
    if axis_name is None:
        return {}
    import inspect

    from fcrm.measure import read_record

    if "axis_name" not in inspect.signature(read_record).parameters:
        raise FcrmInputError("--axis-name: this fcrm's record reader does not take an axis "
                             "name; leave --axis-name out")
    return {"axis_name": axis_name}


def record_option(use: str) -> Any:
    """The optional --record of a command that reads an accelerometer record (the formats
    fcrm.measure reads, worded once); `use` ends the help: what the command makes of it."""
    return Annotated[Path | None, typer.Option("--record", help="Accelerometer record (Klipper "
                                               f"raw or PSD CSV, or a generic CSV){use}")]


# the commands that take model.planes = 2 (the others refuse it in one line; every command of
# fcrm.cli.spatial_cmds takes it too), and of those the ones that also take model.twist = true
# (the nonlinear model in both planes condenses the twist)
PLANES_2_COMMANDS = ("modes", "whirl", "floquet", "simulate", "rom", "sweep-frequency",
                     "continue", "envelope", "shaper", "stress")
TWIST_COMMANDS = ("modes", "coupled-move", "floquet")
SPATIAL_MODULE = "fcrm.cli.spatial_cmds"


def planes_2_commands() -> tuple[str, ...]:
    """The commands that take model.planes = 2: `PLANES_2_COMMANDS` and the two-plane
    analyses of fcrm.cli.spatial_cmds (fcrm whirl, ...), in that order."""
    from fcrm.cli.app import app

    spatial = [c.name or c.callback.__name__ for c in app.registered_commands
               if c.callback is not None and c.callback.__module__ == SPATIAL_MODULE]
    return tuple(dict.fromkeys([*PLANES_2_COMMANDS, *spatial]))


def current_command() -> str | None:
    """The name of the fcrm command being run (None outside a command), by whichever click
    typer runs on."""
    for mod in ("typer._click.globals", "click.globals"):
        try:
            ctx = importlib.import_module(mod).get_current_context(silent=True)
        except (ImportError, AttributeError):
            continue
        if ctx is not None:
            return ctx.info_name
    return None


def check_planes(cfg: Config, command: str | None = None, planes_ok: bool = False) -> None:
    """Refuse model.planes = 2 (unless planes_ok) or model.twist = true in one line where
    `command` (default: the one being run) does not support it, naming the commands that do."""
    command = current_command() if command is None else command
    if command is None:
        return
    supported = planes_2_commands()
    if cfg.model.planes == 2 and not planes_ok and command not in supported:
        raise FcrmInputError(f"model.planes: 2 is not supported by fcrm {command} yet (it is "
                             f"by: {', '.join(supported)})")
    if cfg.model.twist and command not in TWIST_COMMANDS:
        raise FcrmInputError(f"model.twist: true is not supported by fcrm {command} (the "
                             "nonlinear model in both planes condenses the twist; it is by: "
                             f"{', '.join(TWIST_COMMANDS)}); leave model.twist false")


def get_config(config: Path | None, set_: list[str] | None, *,
               planes_ok: bool | None = None) -> Config:
    """Validated config from --config and --set (raises FcrmInputError).

    model.planes = 2 and model.twist = true are refused unless the running command takes
    them (`planes_2_commands`, `TWIST_COMMANDS`); planes_ok=True: the command takes
    model.planes = 2 (model.twist = true is still refused but by `TWIST_COMMANDS`)."""
    cfg = load_config(config, parse_assignments(set_))
    check_planes(cfg, planes_ok=bool(planes_ok))
    return cfg


def echo_lines(lines: Iterable[str], none: str) -> None:
    """Print each of `lines` on stdout, or `none` where there are none (a listing says so)."""
    printed = False
    for line in lines:
        typer.echo(line)
        printed = True
    if not printed:
        typer.echo(none)


def require(cond: bool, message: str) -> None:
    """Raise a one-line input error unless cond holds."""
    if not cond:
        raise FcrmInputError(message)


def check_range(name: str, lo: float, hi: float, n: int | None = None, lo_min: float = 0.0,
                strict_lo: bool = False) -> None:
    """Validate a grid given as (lo, hi[, n]) for the flag `name`."""
    for v in (lo, hi):
        require(math.isfinite(v), f"{name}: values must be finite (got {v})")
    require(lo > lo_min if strict_lo else lo >= lo_min,
            f"{name}: start must be {'>' if strict_lo else '>='} {lo_min} (got {lo})")
    require(hi > lo, f"{name}: stop must exceed start (got {lo} .. {hi})")
    if n is not None:
        require(n >= 2, f"{name}: number of points must be >= 2 (got {n})")


_clean = to_jsonable  # the one JSON convention, shared with the explorer


def emit_json(obj: Any) -> None:
    """Print obj as JSON (NaN/inf become null) on stdout."""
    sys.stdout.write(json.dumps(_clean(obj), indent=2) + "\n")


def _classes(*dotted: str) -> tuple[type[BaseException], ...]:
    out: list[type[BaseException]] = []
    for name in dotted:
        mod, _, attr = name.rpartition(".")
        try:
            cls = getattr(importlib.import_module(mod), attr)
        except (ImportError, AttributeError):
            continue
        if isinstance(cls, type) and issubclass(cls, BaseException) and cls not in out:
            out.append(cls)
    return tuple(out)


# every "the user typed something wrong" class (UsageError, BadParameter, NoSuchOption, FileError
# all derive from ClickException in both clicks)
USAGE = _classes("typer._click.exceptions.ClickException", "click.exceptions.ClickException")
NO_ARGS_HELP = _classes("typer._click.exceptions.NoArgsIsHelpError",
                        "click.exceptions.NoArgsIsHelpError")
EXIT = _classes("typer.exceptions.Exit", "typer._click.exceptions.Exit",
                "click.exceptions.Exit")
ABORT = _classes("typer.exceptions.Abort", "typer._click.exceptions.Abort",
                 "click.exceptions.Abort")


# Library errors name API parameters; the CLI speaks of its flags. The one mapping, applied by
# fcrm.cli.main where an FcrmInputError is printed: a leading "name:" / "name value:" and any
# "name='value'" hint in the message become the flag.
PARAMETER_FLAGS = {
    "range": "--range", "parameter": "--parameter", "method": "--method", "mode": "--mode",
    "harmonics": "--harmonics", "speeds_m_s": "--speeds", "speed_m_s": "--speeds",
    "payloads_kg": "--payloads", "frequencies_hz": "--frequencies", "overrides": "--set",
    "path": "--config",
}


def cli_message(message: str) -> str:
    """A library error message with its API parameter names as the CLI's flags."""
    m = re.match(r"([a-z_][a-z0-9_]*)(?=[ :])", message)
    if m and m.group(1) in PARAMETER_FLAGS:
        message = PARAMETER_FLAGS[m.group(1)] + message[m.end():]

    def hint(k: re.Match) -> str:
        flag = PARAMETER_FLAGS.get(k.group(1))
        return f"{flag} {k.group(2)}" if flag else k.group(0)

    return re.sub(r"\b([a-z_][a-z0-9_]*)='([^']*)'", hint, message)


def one_line(message: str) -> str:
    """A message folded onto one line (TOML and pydantic messages may span several)."""
    return "; ".join(part.strip() for part in message.strip().splitlines() if part.strip())
