"""fcrm.config (a package) and fcrm.perturbation.parametric (solvers; result types in
_parametric_results) keep every import path they had before the split (issue 17)."""

from __future__ import annotations

import ast
import pickle
from pathlib import Path

import fcrm
import fcrm.config
import fcrm.perturbation
import fcrm.perturbation.parametric as parametric

SRC = Path(fcrm.__file__).resolve().parent

# every module-level name of the single-file fcrm/config.py, but its stdlib/pydantic imports
OLD_CONFIG_NAMES = (
    "ConfigError", "FcrmInputError", "_number", "_integer", "Num", "Int", "Positive",
    "NonNegative", "_Frozen", "Beam", "Payload", "Damping", "Excitation", "Model", "Harmonic",
    "Drive", "STANDARD_GRAVITY", "_ORIENTATIONS", "Gravity", "Config", "parse_value",
    "parse_assignments", "_ALIASES", "_apply", "_validate", "read_toml", "load_config",
    "DEFAULT",
)
# public names added since (sections and materials of the arm): documented additions
NEW_CONFIG_NAMES = ("DIMENSIONS", "MATERIALS", "MATERIAL_KEYS", "Material", "PAPER_THICKNESS",
                    "PAPER_WIDTH", "SHAPES", "section_properties")
PARAMETRIC_CLASSES = ("Branch", "TransitionCurve", "FrequencyResponse", "ExcitationResponse")


def test_config_keeps_every_name():
    missing = [n for n in OLD_CONFIG_NAMES if not hasattr(fcrm.config, n)]
    assert missing == []
    # the documented names are the public ones, each once
    assert len(set(fcrm.config.__all__)) == len(fcrm.config.__all__)
    assert set(fcrm.config.__all__) <= set(OLD_CONFIG_NAMES) | set(NEW_CONFIG_NAMES)


def test_config_classes_defined_once():
    # one class object per name, whichever path imports it: pydantic validation and pickling
    # see the same type
    for name in ("Config", "Beam", "Gravity", "Drive", "Harmonic", "ConfigError"):
        cls = getattr(fcrm.config, name)
        assert cls.__module__.startswith("fcrm.config._")
        assert getattr(__import__(cls.__module__, fromlist=[name]), name) is cls
    assert fcrm.Config is fcrm.config.Config and fcrm.load_config is fcrm.config.load_config
    assert isinstance(fcrm.config.DEFAULT, fcrm.config.Config)
    assert fcrm.config.DEFAULT.drive.harmonics[0].__class__ is fcrm.config.Harmonic
    cfg = fcrm.load_config(overrides={"payload.mass": 0.05, "gravity.orientation": "hanging"})
    back = pickle.loads(pickle.dumps(cfg))
    assert back == cfg and type(back) is fcrm.config.Config


def test_config_init_only_reexports():
    tree = ast.parse((SRC / "config" / "__init__.py").read_text())
    body = tree.body[1:]  # after the docstring
    assert isinstance(tree.body[0], ast.Expr) and isinstance(tree.body[0].value, ast.Constant)
    assert all(isinstance(s, ast.ImportFrom) for s in body[:-1])
    last = body[-1]
    assert isinstance(last, ast.Assign) and last.targets[0].id == "__all__"


def test_parametric_reexports_its_results():
    for name in PARAMETRIC_CLASSES:
        cls = getattr(parametric, name)
        assert cls is getattr(fcrm.perturbation, name)
        assert cls.__module__ == "fcrm.perturbation._parametric_results"
    # the private helpers fcrm.perturbation.primary imports from here
    from fcrm.perturbation.parametric import _finite_array, _scalar, _tolist  # noqa: F401

    assert parametric.frequency_response.__module__ == "fcrm.perturbation.parametric"


def test_parametric_results_pickle():
    rom = fcrm.build_rom(fcrm.load_config(overrides={"payload.mass": 0.05}), modes=1)
    frc = fcrm.perturbation.frequency_response(rom, 1, a0_m_s2=12.0,
                                               frequencies_hz=[8.2, 8.3, 8.4])
    back = pickle.loads(pickle.dumps(frc))
    assert type(back) is parametric.FrequencyResponse
    assert back.to_dict() == frc.to_dict()
