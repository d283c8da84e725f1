"""fcrm command line: `fcrm COMMAND --help`. Bad input: one error line, exit status 2."""

from __future__ import annotations

import sys
from importlib import import_module

from fcrm.cli.app import app
from fcrm.cli.common import ABORT, EXIT, NO_ARGS_HELP, USAGE, cli_message, one_line
from fcrm.errors import FcrmInputError

# each module registers its commands on `app` when imported
for _name in ("continuation", "design", "envelope", "explore", "floquet", "measure", "modal",
              "perturbation", "report", "rom", "shaper", "simulate", "spatial", "sweep"):
    import_module(f"fcrm.cli.{_name}_cmds")


def main(argv: list[str] | None = None) -> None:
    """Console entry point: exit 0 on success, 2 with one stderr line on any usage error."""
    from threadpoolctl import threadpool_limits

    try:
        # one BLAS thread: the commands' matrices are small (a Hankel or a Jacobian of a few
        # hundred columns), and on a busy 2-core machine a second BLAS thread spinning against
        # the other load made `fcrm identify` of a LabVIEW record 3.5x slower (6.5 s vs 1.8 s)
        with threadpool_limits(limits=1, user_api="blas"):
            rv = app(args=argv, prog_name="fcrm", standalone_mode=False)
    except FcrmInputError as exc:
        sys.stderr.write(f"error: {one_line(cli_message(str(exc)))}\n")
        sys.exit(2)
    except NO_ARGS_HELP as exc:
        # bare `fcrm` / `fcrm sweep`: the help text is what the user asked for, not an error
        sys.stdout.write(exc.format_message().rstrip() + "\n")
        sys.exit(0)
    except EXIT as exc:
        sys.exit(exc.exit_code)
    except ABORT:
        sys.stderr.write("aborted\n")
        sys.exit(130)
    except USAGE as exc:
        sys.stderr.write(f"error: {one_line(exc.format_message())}\n")
        sys.exit(2)
    sys.exit(rv if isinstance(rv, int) else 0)
