"""The pieces several CLI commands and the config / sweep readers share (issue 17): the
payload commands' options declared once, the listing helper, the TOML reader.

The expected option lists are the public interface as documented (README, `fcrm <cmd>
--help` before the commands were registered by one factory), written out here by hand."""

from __future__ import annotations

import pytest
import typer.main

from fcrm.cli import common
from fcrm.cli.app import app
from fcrm.config import ConfigError, load_config, read_toml
from fcrm.errors import FcrmInputError
from fcrm.sweep import load_spec

SHARED = ["--points", "--payloads", "--config", "--set", "--json", "--plot"]
COMMANDS = {  # command: (its own options after --mode, default --points, --range around)
    "frc": (["--a0", "--range"], 401, "2 f_p"),
    "response": (["--frequency", "--a0-range"], 301, None),
    "stability": (["--a0-max"], 61, None),
    "primary": (["--lateral", "--range"], 401, "f_p"),
}


def _options(name: str) -> dict:
    cmd = typer.main.get_command(app).commands[name]
    return {p.opts[0]: p for p in cmd.params if p.opts}


@pytest.mark.parametrize("name", COMMANDS)
def test_payload_commands_keep_their_options(name):
    own, points, around = COMMANDS[name]
    opts = _options(name)
    assert list(opts) == ["--mode", *own, *SHARED]
    assert opts["--mode"].default == 1 and opts["--points"].default == points
    assert opts["--json"].default is False
    assert all(opts[k].default is None for k in ("--payloads", "--config", "--set", "--plot"))
    if around is not None:
        assert opts["--range"].help == (f"Excitation frequency window F1 F2 [Hz] (default "
                                        f"around {around}).")
    cmd = typer.main.get_command(app).commands[name]
    assert cmd.context_settings["allow_extra_args"]  # more masses after --payloads


def test_record_option_worded_once():
    helps = {_options(c)["--record"].help for c in ("identify", "shaper")}
    assert all(h.startswith("Accelerometer record (Klipper raw or PSD CSV, or a generic CSV)")
               for h in helps) and len(helps) == 2


def test_echo_lines(capsys):
    common.echo_lines(iter(()), "  none here")
    common.echo_lines((f"  line {i}" for i in range(2)), "  none here")
    assert capsys.readouterr().out == "  none here\n  line 0\n  line 1\n"


def test_read_toml_messages_and_types(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[beam\n")
    with pytest.raises(ConfigError, match=r"^path .*missing.toml: file not found$"):
        load_config(tmp_path / "missing.toml")
    with pytest.raises(ConfigError, match=r"^path .*bad.toml: invalid TOML \("):
        load_config(bad)
    # a sweep spec's errors stay FcrmInputError (not the config's subclass), named "spec"
    for path, text in ((tmp_path / "none.toml", "file not found"), (bad, "invalid TOML")):
        with pytest.raises(FcrmInputError, match=f"^spec .*: {text}") as info:
            load_spec(path)
        assert type(info.value) is FcrmInputError
    good = tmp_path / "good.toml"
    good.write_text('[payload]\nmass = 0.05\n')
    assert read_toml(good, "path") == {"payload": {"mass": 0.05}}


def test_help_keeps_lowercase_units():
    # rich markup reads "[m/s^2]" or "[kg]" as a style tag and drops it; the installed console
    # script's --help must print every unit its option texts declare
    import os
    import subprocess
    import sys
    from pathlib import Path

    exe = Path(sys.executable).with_name("fcrm")
    out = subprocess.run([str(exe), "frc", "--help"], capture_output=True, text=True,
                         env={**os.environ, "COLUMNS": "200"}, check=True).stdout
    declared = [_options("frc")[k].help for k in ("--a0", "--payloads")]
    assert "[m/s^2]" in declared[0] and "[kg]" in declared[1]
    for unit in ("[m/s^2]", "[kg]", "[Hz]"):
        assert unit in out, unit
