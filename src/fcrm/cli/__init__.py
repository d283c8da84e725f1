"""fcrm command line: `fcrm COMMAND --help`. Bad input: one error line, exit status 2."""

from __future__ import annotations

import sys

import click

# each module registers its commands on `app`
from fcrm.cli import (
    continuation_cmds,  # noqa: F401,E402
    envelope_cmds,  # noqa: F401,E402
    explore_cmds,  # noqa: F401,E402
    floquet_cmds,  # noqa: F401,E402
    modal_cmds,  # noqa: F401,E402
    perturbation_cmds,  # noqa: F401,E402
    report_cmds,  # noqa: F401,E402
    rom_cmds,  # noqa: F401,E402
    simulate_cmds,  # noqa: F401,E402
    sweep_cmds,  # noqa: F401,E402
)
from fcrm.cli.app import app
from fcrm.errors import FcrmInputError


def main(argv: list[str] | None = None) -> None:
    """Console entry point."""
    try:
        rv = app(args=argv, standalone_mode=False)
    except FcrmInputError as exc:
        sys.stderr.write(f"error: {exc}\n")
        sys.exit(2)
    except click.exceptions.Exit as exc:
        sys.exit(exc.exit_code)
    except click.exceptions.Abort:
        sys.stderr.write("aborted\n")
        sys.exit(130)
    except click.ClickException as exc:
        sys.stderr.write(f"error: {exc.format_message()}\n")
        sys.exit(2)
    sys.exit(rv if isinstance(rv, int) else 0)
