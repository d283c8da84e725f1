"""The README's config example is a valid fcrm config (documentation that cannot rot)."""

import re
from pathlib import Path

from fcrm import load_config


def test_readme_config_example_loads(tmp_path):
    text = (Path(__file__).parents[1] / "README.md").read_text()
    block = re.search(r"```toml\n(.*?)```", text, re.S).group(1)
    p = tmp_path / "arm.toml"
    p.write_text(block)
    cfg = load_config(p)
    assert cfg.payload.mass == 0.05 and cfg.beam.section_area == 0.0675 * 0.002
    assert cfg.model.formulation == "consistent" and cfg.drive.screw_lead == 0.01


def readme_cli_lines() -> list[list[str]]:
    """The `fcrm ...` lines of the README's CLI section, continuations joined, comments cut."""
    import shlex

    text = (Path(__file__).parents[1] / "README.md").read_text().replace("\\\n", " ")
    lines = []
    for line in text.splitlines():
        if line.startswith("    fcrm "):
            lines.append(shlex.split(line.split("#", 1)[0])[1:])
    return lines


def test_readme_cli_lines_name_real_commands_and_options():
    """Every README command line parses: the command exists, each option and value is valid."""
    import typer.main

    import fcrm.cli  # noqa: F401  (registers the commands)
    from fcrm.cli.app import app

    group = typer.main.get_command(app)
    lines = readme_cli_lines()
    assert len(lines) > 20
    for args in lines:
        if args[0].startswith("-"):  # fcrm --version
            continue
        cmd = group.get_command(None, args[0])
        assert cmd is not None, args
        with cmd.make_context(args[0], args[1:], resilient_parsing=False):
            pass


def _run_json(args, capsys):
    import json

    import fcrm.cli

    try:
        fcrm.cli.main([*args, "--json"])
    except SystemExit as exc:
        assert exc.code == 0, (args, capsys.readouterr().err)
    return json.loads(capsys.readouterr().out)


def test_readme_frc_and_continue_show_what_they_promise(tmp_path, capsys):
    """The README's frc line (a0 above the built-in arm's threshold) draws the resonance's
    branches, and its continue line traces periodic branches, not the trivial state alone."""
    lines = {a[0]: a for a in readme_cli_lines() if a[0] in ("frc", "continue")}
    frc = [str(tmp_path / "frc.png") if a == "frc.png" else a for a in lines["frc"]]
    d = _run_json(frc, capsys)
    assert d["above_threshold"] and d["a0_m_s2"] > d["critical_a0_m_s2"]
    assert any(b["kind"] != "trivial" and any(v is not None for v in b["tip_amplitude_mm"])
               for b in d["branches"])
    assert (tmp_path / "frc.png").stat().st_size > 10_000
    d = _run_json(lines["continue"], capsys)
    assert any(b["kind"] == "periodic" for b in d["branches"])
