"""Every command's --help shows what a user types after each option: nothing after a flag
(no ``<bool>``), the names of a tuple option's values (``--payloads M1 M2 NM``, not
``<float,float,float>...``), ``KEY=VALUE`` for ``--set``."""

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

FCRM = Path(sys.executable).with_name("fcrm")
# wide enough that rich never folds a type column (a folded "<float,float,float>" would hide)
ENV = dict(os.environ, COLUMNS="220", TERM="dumb", NO_COLOR="1")

# one process prints every command's --help through the console script's entry point
_ALL_HELPS = r"""
import contextlib, io, json, sys
import typer.main
import fcrm.cli
from fcrm.cli.app import app

names = sorted(typer.main.get_command(app).commands)
out = {}
for args in [["--help"]] + [[n, "--help"] for n in names]:
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        try:
            fcrm.cli.main(args)
        except SystemExit as exc:
            assert exc.code == 0, (args, exc.code)
    out[" ".join(args[:-1]) or "fcrm"] = buf.getvalue()
sys.stdout.write(json.dumps(out))
"""


@pytest.fixture(scope="module")
def helps():
    run = subprocess.run([sys.executable, "-c", _ALL_HELPS], capture_output=True, text=True,
                         env=ENV, timeout=120, check=False)
    assert run.returncode == 0, run.stderr
    return json.loads(run.stdout)


def _row(text, option):
    """The --help row of `option`: the text between the option and its help."""
    m = re.search(rf"^\W*{re.escape(option)}\s+(.*?)\s{{2,}}", text, re.M)
    assert m, (option, text)
    return m.group(1)


def test_every_command_help_shows_what_a_user_types(helps):
    assert len(helps) > 15  # the root and every command
    for name, text in helps.items():
        assert "Usage:" in text, name
        for bad in ("<bool>", "<float,float", "<int,int"):
            assert bad not in text, (name, bad, text)
        options = text.split("Options", 1)[-1]  # typer's <list[float]> stays on arguments
        assert "<list[" not in options, (name, text)


def test_tuple_options_show_their_values_names(helps):
    assert _row(helps["shaper"], "--payloads") == "M1 M2 NM"
    assert _row(helps["shaper"], "--band") == "F1 F2"
    assert _row(helps["envelope"], "--speeds") == "V1 V2 NV"
    assert _row(helps["frc"], "--range") == "F1 F2"
    assert _row(helps["floquet"], "--a0") == "A1 A2 NA"
    assert _row(helps["simulate"], "--move") == "DIST VMAX ACC"
    assert _row(helps["frc"], "--set") == "KEY=VALUE"
    assert _row(helps["frc"], "--payloads") == "<float>..."
    # a flag is followed directly by its help
    assert re.search(r"--json\s+Print machine-readable", helps["frc"])
    assert re.search(r"--help\s+Show this message", helps["fcrm"])


def test_console_script_help_in_a_subprocess():
    """The installed console script itself (not only its entry point)."""
    run = subprocess.run([str(FCRM), "shaper", "--help"], capture_output=True, text=True,
                         env=ENV, timeout=60, check=False)
    assert run.returncode == 0, run.stderr
    assert "M1 M2 NM" in run.stdout and "<bool>" not in run.stdout
    assert "<float,float,float>" not in run.stdout


def test_user_metavar_rules():
    from fcrm.cli.app import user_metavar

    class Opt:  # the attributes user_metavar reads, as click and typer give them
        param_type_name = "option"
        metavar = None
        is_flag = False
        count = False
        multiple = False
        nargs = 1
        help = ""
        type = None

    flag = type("Flag", (Opt,), {"is_flag": True})()
    assert user_metavar(flag) == ""
    window = type("Window", (Opt,), {"nargs": 2, "help": "Design over F1..F2 [Hz]."})()
    assert user_metavar(window) == "F1 F2"
    # no names in the help: the element types, as click writes them
    types = type("T", (), {"types": [type("F", (), {"name": "float"})(),
                                     type("I", (), {"name": "integer"})()]})()
    bare = type("Bare", (Opt,), {"nargs": 2, "help": "A range [Hz] (SI units).",
                                 "type": types})()
    assert user_metavar(bare) == "FLOAT INTEGER"
    given = type("Given", (Opt,), {"nargs": 2, "metavar": "LO HI"})()
    assert user_metavar(given) is None  # a declared metavar is kept
    plain = Opt()
    assert user_metavar(plain) is None  # typer's own <float>, <path> stay
