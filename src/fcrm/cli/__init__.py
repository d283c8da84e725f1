"""fcrm command line: `fcrm COMMAND --help`. Bad input: one error line, exit status 2."""

from __future__ import annotations

import sys

import click

from fcrm.cli.app import app
from fcrm.errors import FcrmInputError

# each module registers its commands on `app`
from fcrm.cli import modal_cmds  # noqa: F401,E402
from fcrm.cli import rom_cmds  # noqa: F401,E402
from fcrm.cli import perturbation_cmds  # noqa: F401,E402
from fcrm.cli import simulate_cmds  # noqa: F401,E402
from fcrm.cli import floquet_cmds  # noqa: F401,E402
from fcrm.cli import continuation_cmds  # noqa: F401,E402
from fcrm.cli import sweep_cmds  # noqa: F401,E402
from fcrm.cli import envelope_cmds  # noqa: F401,E402
from fcrm.cli import report_cmds  # noqa: F401,E402
from fcrm.cli import explore_cmds  # noqa: F401,E402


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
