"""Continuation refuses gravity instead of answering about the straight arm.

fcrm.continuation builds its own equations (harmonic balance and shooting on the residual
about q = 0 with no constant base acceleration): a model built under [gravity] carries a static
load and equilibrium in its meta (fcrm.statics) that these equations would silently drop. Every
entry point must stop with one FcrmInputError line naming the parameter (rom, or config), and
`fcrm continue` under gravity with exit status 2 and one line naming the config key.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from fcrm.config import load_config
from fcrm.continuation import (
    HarmonicBalance,
    Shooting,
    continuation_diagram,
    continue_branch,
    trace_parametric_resonance,
)
from fcrm.continuation.analysis import make_problem
from fcrm.errors import FcrmInputError
from fcrm.models import build_model
from fcrm.rom import build_rom

G0 = 9.80665  # standard gravity [m/s^2]: the default magnitude of gravity.orientation
FCRM = Path(sys.executable).with_name("fcrm")


@pytest.fixture(scope="module")
def hanging():
    cfg = load_config(overrides={"gravity.orientation": "hanging", "payload.mass": 0.05})
    return cfg, build_rom(cfg, modes=2)


def _one_line(exc: pytest.ExceptionInfo) -> str:
    msg = str(exc.value)
    assert "\n" not in msg
    return msg


@pytest.mark.parametrize("call", ["branch", "diagram", "trace", "shooting"])
def test_rom_built_under_gravity_is_refused(hanging, call):
    cfg, rom = hanging
    with pytest.raises(FcrmInputError) as exc:
        if call == "branch":
            continue_branch(rom, HarmonicBalance(3), "excitation.lateral_frequency", (3.5, 5.0),
                            amplitude_m_s2=0.5)
        elif call == "diagram":
            continuation_diagram(rom, HarmonicBalance(3), "excitation.axial_frequency",
                                 (13.0, 15.0), config=cfg, n_scan=11)
        elif call == "trace":
            trace_parametric_resonance(rom, 1, 12.0, (13.0, 15.0), n_scan=11)
        else:
            continue_branch(rom, Shooting(), "excitation.axial_amplitude", (0.0, 10.0),
                            frequency_hz=14.0)
    msg = _one_line(exc)
    assert msg.startswith("rom: built under gravity")
    # hanging: gravity along the arm towards the tip, i.e. a base acceleration of -g
    assert f"Rx''_s = {-G0:.6g}" in msg and "Ry''_s = 0 m/s^2" in msg
    assert "gravity." in msg  # says which config keys to change


def test_payload_continuation_under_gravity_is_refused(hanging):
    # payload.mass rebuilds the ROM from the config: the config's gravity is refused too
    cfg, _ = hanging
    bare = build_rom(cfg.with_overrides({"gravity.orientation": "none"}), modes=2)
    with pytest.raises(FcrmInputError) as exc:
        continue_branch(bare, HarmonicBalance(3), "payload.mass", (0.0, 0.1), config=cfg,
                        frequency_hz=14.0, amplitude_m_s2=10.0)
    msg = _one_line(exc)
    assert msg.startswith("config: gravity is set")
    assert f"axial {G0:.6g}" in msg


def test_exact_model_under_gravity_is_refused():
    cfg = load_config(overrides={"gravity.orientation": "horizontal", "payload.mass": 0.05,
                                 "model.kinematics": "exact", "model.modes": 2})
    model = build_model(cfg)
    with pytest.raises(FcrmInputError) as exc:
        continue_branch(model, Shooting(), "excitation.axial_frequency", (13.0, 15.0),
                        amplitude_m_s2=10.0)
    msg = _one_line(exc)
    # horizontal: gravity along -w, i.e. a lateral base acceleration of +g
    assert msg.startswith("rom: built under gravity") and f"Ry''_s = {G0:.6g}" in msg


def test_without_gravity_the_problem_is_accepted(hanging):
    # the guard is about the static load only: the same arm without gravity, and the linear
    # model about the equilibrium (its static load already applied, so dropped from meta)
    from fcrm.gravity import sag_model

    cfg, _ = hanging
    bare_cfg = cfg.with_overrides({"gravity.orientation": "none"})
    bare = build_rom(bare_cfg, modes=2)
    pb = make_problem(bare, "excitation.axial_frequency", config=bare_cfg)
    assert pb.rom is bare
    about = sag_model(cfg, modes=2).linear_rom()
    assert make_problem(about, "excitation.axial_frequency", amplitude_m_s2=5.0).rom is about


def test_cli_continue_under_gravity_exits_2_with_one_line(tmp_path):
    assert FCRM.exists(), f"console script {FCRM} not installed (pip install -e .)"
    out = subprocess.run([str(FCRM), "continue", "--set", "gravity.orientation=hanging",
                          "--mode", "1", "--range", "13", "15", "--points", "11"],
                         cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert out.returncode == 2, out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1, out.stderr
    assert lines[0].startswith("error: gravity: fcrm continue leaves the static load out")
    assert "gravity.orientation=none" in lines[0]
    assert "Traceback" not in out.stderr and out.stdout == ""
    assert list(tmp_path.iterdir()) == []
