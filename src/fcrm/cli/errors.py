"""The exception classes of the installed typer/click, whichever click it uses.

typer >= 0.20-ish vendors click as `typer._click` (its exceptions do not derive from the
standalone click's), older typer raises `click`'s own. Catching both keeps `fcrm.cli.main`'s
one-line, exit-2 contract on every install the version bounds allow."""

from __future__ import annotations

import importlib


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


def one_line(message: str) -> str:
    """A message folded onto one line (TOML and pydantic messages may span several)."""
    return "; ".join(part.strip() for part in message.strip().splitlines() if part.strip())
