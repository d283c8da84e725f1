"""The typer application object; command modules register on it."""

from __future__ import annotations

import platform
import re
from importlib import metadata
from typing import Annotated, Any

import typer
from typer.core import TyperGroup

# a tuple option's help names what the user types: "F1 F2 [Hz]", "M1 M2 NM", "F1..F2"
_NAMES = re.compile(r"(?<![\w.])([A-Z][A-Z0-9]*(?:(?: |\.\.)[A-Z][A-Z0-9]*)+)(?![\w.])")
# a repeatable KEY=VALUE option's help shows an example: "e.g. --set payload.mass=0.05"
_ASSIGNMENT = re.compile(r"--[\w-]+ [\w.]+=\S")


def _type_names(param: Any) -> list[str]:
    """The element type names of a tuple or list option (float, int, ...), by whichever
    click typer runs on (its own TypeDescriptor, or click's ParamType)."""
    kind = getattr(param, "type", None)
    types = getattr(kind, "types", None)
    if types:  # click's Tuple
        return [getattr(t, "name", "value") for t in types]
    ann = getattr(getattr(param, "type_descriptor", None), "annotation", None)
    args = getattr(ann, "__args__", None) or ()
    if args:
        return [getattr(a, "__name__", "value") for a in args]
    return [getattr(kind, "name", None) or "value"] * max(param.nargs, 1)


def user_metavar(param: Any) -> str | None:
    """What a user types after the option, for --help (None: leave typer's display).

    A flag shows nothing (not ``<bool>``); a tuple option the names its help gives (``M1 M2
    NM`` for ``--payloads``, ``F1 F2`` for a window) or its element types (``FLOAT FLOAT``); a
    repeatable ``--set key=value`` option ``KEY=VALUE``, another repeatable option its element
    type (``<float>...``, not ``<list[float]>``). Options that already carry a metavar keep it.
    """
    if getattr(param, "param_type_name", "") != "option" or param.metavar is not None:
        return None
    if getattr(param, "is_flag", False) or getattr(param, "count", False):
        return ""
    help_ = param.help or ""
    if param.nargs > 1:
        for m in _NAMES.finditer(help_):
            names = re.split(r" |\.\.", m.group(1))
            if len(names) == param.nargs:
                return " ".join(names)
        return " ".join(n.upper() for n in _type_names(param)[:param.nargs])
    if getattr(param, "multiple", False):
        return "KEY=VALUE" if _ASSIGNMENT.search(help_) else f"<{_type_names(param)[0]}>..."
    return None


def apply_user_metavars(command: Any, ctx: Any) -> None:
    """Set `user_metavar` on every option of `command` (its --help option included), once."""
    if getattr(command, "_fcrm_metavars", False):
        return
    params = list(command.params)
    try:
        help_option = command.get_help_option(ctx)
    except Exception:  # noqa: BLE001  (a click without it: the help option shows no type)
        help_option = None
    for param in params + ([help_option] if help_option is not None else []):
        metavar = user_metavar(param)
        if metavar is not None:
            param.metavar = metavar
    command._fcrm_metavars = True


class FcrmGroup(TyperGroup):
    """typer's group, whose commands' --help shows what a user types after each option (no
    ``<bool>`` after a flag, ``M1 M2 NM`` rather than ``<float,float,float>...``): fixed once
    here for every command, whichever module registered it."""

    def get_command(self, ctx: Any, cmd_name: str) -> Any:
        command = super().get_command(ctx, cmd_name)
        if command is not None:
            apply_user_metavars(command, ctx)
        return command

    def get_params(self, ctx: Any) -> list:
        apply_user_metavars(self, ctx)
        return super().get_params(ctx)


app = typer.Typer(
    name="fcrm",
    cls=FcrmGroup,
    help="Nonlinear dynamics and stability of flexible Cartesian robot arms.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    # markdown, not rich markup: rich reads a lowercase unit such as [m/s^2] or [kg] as a style
    # tag and drops it from --help; markdown keeps brackets and rewraps docstring paragraphs
    rich_markup_mode="markdown",
)

# the dependencies whose releases have changed fcrm's behaviour or output (bug reports need them)
KEY_DEPENDENCIES = ("numpy", "scipy", "numba", "typer", "click", "rich", "pydantic", "xarray",
                    "zarr", "dask", "matplotlib")


def version_text() -> str:
    """`fcrm X.Y.Z` and one `name version` line per key dependency (click: the one typer uses)."""
    def ver(dist: str) -> str:
        try:
            return metadata.version(dist)
        except metadata.PackageNotFoundError:
            return "not installed"

    lines = [f"fcrm {ver('fcrm')}", f"python {platform.python_version()}"]
    for dist in KEY_DEPENDENCIES:
        if dist == "click":
            try:
                import typer._click  # noqa: F401  (typer >= 0.2x vendors click)
                lines.append(f"click vendored in typer {ver('typer')}")
                continue
            except ImportError:
                pass
        lines.append(f"{dist} {ver(dist)}")
    return "\n".join(lines)


def _version_callback(value: bool) -> None:
    if value:
        typer.echo(version_text())
        raise typer.Exit(0)


@app.callback()
def _root(
    version: Annotated[bool, typer.Option(
        "--version", help="Print fcrm's version and its key dependencies' versions, then exit.",
        callback=_version_callback, is_eager=True)] = False,
) -> None:
    """Nonlinear dynamics and stability of flexible Cartesian robot arms."""
