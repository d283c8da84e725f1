"""The typer application object; command modules register on it."""

import typer

app = typer.Typer(
    name="fcrm",
    help="Nonlinear dynamics and stability of flexible Cartesian robot arms.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)
