"""`fcrm reproduce`: the paper reproduced, corrected and extended, as one HTML report."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated

import typer

from fcrm.cli.app import app
from fcrm.cli.common import ConfigOpt, JsonOpt, SetOpt, emit_json, get_config


@app.command("reproduce")
def reproduce_cmd(
    out: Annotated[Path, typer.Option("--out", help="Folder for report.html and its figures.")]
    = Path("out"),
    quick: Annotated[bool, typer.Option("--quick", help="Coarser grids (CI, < 30 s).")] = False,
    quiet: Annotated[bool, typer.Option("--quiet", help="No progress lines on stderr.")] = False,
    config: ConfigOpt = None,
    set_: SetOpt = None,
    json_: JsonOpt = False,
) -> None:
    """Recompute every figure and table of Ju et al. (2017), corrected and extended, into
    OUT/report.html (offline; PNG, SVG and CSV beside it). Prints the report's path.
    Exit status 1 if an analysis failed (the report still says which and why)."""
    from fcrm.report import reproduce

    cfg = get_config(config, set_) if (config is not None or set_) else None
    res = reproduce(out, quick=quick, progress=not quiet, config=cfg)
    if json_:
        emit_json({"report": str(res.html_path), "figures": list(res.figures),
                   "tables": list(res.tables), "elapsed_s": res.elapsed_s,
                   "timings_s": res.timings_s,
                   "missing": [{"key": m.key, "title": m.title, "reason": m.reason}
                               for m in res.missing],
                   "failed": [{"key": m.key, "title": m.title, "reason": m.reason}
                              for m in res.failed]})
    else:
        for m in res.missing:
            sys.stderr.write(f"missing: {m.title}: {m.reason}\n")
        for m in res.failed:
            sys.stderr.write(f"FAILED: {m.title}: {m.reason}\n")
        sys.stdout.write(f"{res.html_path.resolve()}\n")
    if res.failed:
        raise typer.Exit(1)
