"""The layers of the data flow (pyproject's import-linter contracts) and the package surface."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_import_contracts_kept():
    # the same check as `make lint`; a broken contract names the offending import
    from importlinter.cli import lint_imports

    assert lint_imports(config_filename=str(ROOT / "pyproject.toml")) == 0


def test_subpackages_load_lazily():
    code = ("import sys, fcrm; assert 'numba' not in sys.modules; "
            "assert {'floquet', 'simulate', 'perturbation', 'continuation', 'exact'} "
            "<= set(dir(fcrm)); "
            "m = fcrm.floquet; assert m.__name__ == 'fcrm.floquet'; "
            "assert fcrm.simulate.__name__ == 'fcrm.simulate'; "
            "assert callable(fcrm.build_rom)\n"
            "try:\n    fcrm.no_such_thing\nexcept AttributeError as e:\n    print(e)\n"
            "else:\n    raise SystemExit('no AttributeError')")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert "no_such_thing" in out.stdout


def test_every_subpackage_is_in_the_layers():
    # a module left out of the layers contract is not checked at all: list each one
    import pkgutil
    import tomllib

    import fcrm

    cfg = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["importlinter"]
    layers = next(c for c in cfg["contracts"] if c["type"] == "layers")["layers"]
    listed = {m.strip() for layer in layers for m in layer.replace("|", ":").split(":")}
    present = {f"fcrm.{m.name}" for m in pkgutil.iter_modules(fcrm.__path__)}
    assert present - listed == set()
    cli_free = next(c for c in cfg["contracts"] if c["name"] == "Only the CLI imports the CLI")
    assert present - set(cli_free["source_modules"]) == {"fcrm.cli", "fcrm.errors",
                                                          "fcrm.quadrature", "fcrm.plots",
                                                          "fcrm.jsonable"}


def test_rom_and_statics_load_no_analysis():
    # what fcrm.rom applies under gravity (fcrm.statics) sits below it: building a ROM under
    # gravity loads neither fcrm.gravity nor any analysis (also not through a lazy import)
    code = ("import sys, fcrm\n"
            "rom = fcrm.build_rom(fcrm.load_config(overrides={'gravity.orientation': "
            "'horizontal'}), modes=2)\n"
            "from fcrm.rom import mode_summary\n"
            "mode_summary(rom)\n"
            "assert 'static_q' in rom.meta\n"
            "up = ('gravity', 'models', 'exact', 'simulate', 'floquet', 'perturbation', "
            "'continuation', 'envelope')\n"
            "print(sorted(m for m in sys.modules if m.split('.')[0] == 'fcrm' and "
            "len(m.split('.')) > 1 and m.split('.')[1] in up))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"
