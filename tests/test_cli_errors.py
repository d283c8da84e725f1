"""The installed `fcrm` console script on a newcomer's mistakes: one stderr line, exit 2.

Each case runs the real entry point in a subprocess (what a user's shell does), so a typer or
click release that changes its exception classes fails here by name instead of showing users
a traceback. The subprocesses start together and are each waited on to completion."""

from __future__ import annotations

import subprocess
import sys
from importlib import metadata
from pathlib import Path

import pytest

FCRM = Path(sys.executable).with_name("fcrm")

# (case id, argv, text the one error line must contain). Library-side range and choice checks
# (FcrmInputError) are covered in-process by the command tests; these are the parser's mistakes.
CASES = [
    ("unknown-command", ["bogus"], "bogus"),
    ("unknown-option", ["modes", "--bogus"], "--bogus"),
    ("option-without-value", ["simulate", "--duration"], "--duration"),
    ("wrong-type", ["simulate", "--duration", "abc"], "--duration"),
    ("too-few-values", ["floquet", "--omega", "2", "1"], "--omega"),
    ("missing-required-option", ["sweep", "spec.toml"], "--out"),
    ("missing-config-file", ["modes", "--config", "missing.toml"], "missing.toml"),
    ("malformed-toml", ["modes", "--config", "bad.toml"], "bad.toml"),
    ("unknown-config-key", ["modes", "--config", "unknown.toml"], "beam.lenght"),
    ("unknown-set-key", ["modes", "--set", "beam.lenght=2"], "beam.lenght"),
    ("set-not-a-number", ["modes", "--set", "payload.mass=abc"], "payload.mass"),
]


@pytest.fixture(scope="module")
def results(tmp_path_factory) -> dict[str, subprocess.CompletedProcess]:
    assert FCRM.exists(), f"console script {FCRM} not installed (pip install -e .)"
    cwd = tmp_path_factory.mktemp("cli_errors")
    (cwd / "bad.toml").write_text("[beam]\nlength = \n")
    (cwd / "unknown.toml").write_text("[beam]\nlenght = 0.4\n")
    (cwd / "spec.toml").write_text("")
    runs = {"--version": ["--version"], "bare": []} | {c[0]: c[1] for c in CASES}
    procs = {k: subprocess.Popen([str(FCRM), *argv], cwd=cwd, stdout=subprocess.PIPE,
                                 stderr=subprocess.PIPE, text=True) for k, argv in runs.items()}
    out = {}
    for k, p in procs.items():
        stdout, stderr = p.communicate(timeout=120)  # waits for exit, not for a count of lines
        out[k] = subprocess.CompletedProcess(runs[k], p.returncode, stdout, stderr)
    return out


@pytest.mark.parametrize(("case", "needle"), [(c[0], c[2]) for c in CASES],
                         ids=[c[0] for c in CASES])
def test_usage_error_is_one_line_and_exit_2(results, case, needle):
    r = results[case]
    lines = r.stderr.splitlines()
    assert r.returncode == 2, (r.returncode, r.stderr[-2000:])
    assert len(lines) == 1 and lines[0].startswith("error: "), r.stderr[-2000:]
    assert needle in lines[0]
    assert "Traceback" not in r.stderr and r.stdout == ""


def test_version_names_fcrm_and_key_dependencies(results):
    r = results["--version"]
    assert r.returncode == 0 and r.stderr == ""
    lines = r.stdout.splitlines()
    assert lines[0] == f"fcrm {metadata.version('fcrm')}"
    for dist in ("numpy", "scipy", "numba", "typer", "pydantic", "xarray", "zarr"):
        assert f"{dist} {metadata.version(dist)}" in lines, dist
    assert any(ln.startswith("click ") for ln in lines)


def test_bare_command_prints_help(results):
    r = results["bare"]
    assert r.returncode == 0 and r.stderr == ""
    assert "Usage" in r.stdout and "simulate" in r.stdout and "--version" in r.stdout


def test_one_line_folds_multiline_messages():
    from fcrm.cli.common import one_line

    assert one_line("a\n  b\n\nc\n") == "a; b; c"
