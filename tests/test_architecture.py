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
            "assert {'floquet', 'simulate', 'perturbation', 'continuation', 'exact'} <= set(dir(fcrm)); "
            "m = fcrm.floquet; assert m.__name__ == 'fcrm.floquet'; "
            "assert fcrm.simulate.__name__ == 'fcrm.simulate'; "
            "assert callable(fcrm.build_rom)\n"
            "try:\n    fcrm.no_such_thing\nexcept AttributeError as e:\n    print(e)\n"
            "else:\n    raise SystemExit('no AttributeError')")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert "no_such_thing" in out.stdout
