"""The typer application object; command modules register on it."""

from __future__ import annotations

import platform
from importlib import metadata
from typing import Annotated

import typer

app = typer.Typer(
    name="fcrm",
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
