"""Low excitation frequencies: a fixed-step integrator must not turn a numerical instability of
the highest mode into an 'unbounded' response (the CLI's steady part used RK4 at 50 steps per
period: at 4.19 Hz the 103 Hz third mode had w h = 3.1, past RK4's 2.83)."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import numpy as np
import pytest

from fcrm import build_rom, load_config
from fcrm.errors import FcrmInputError
from fcrm.simulate import steady_state

FCRM = Path(__file__).resolve().parents[1] / ".venv" / "bin" / "fcrm"


def _linear_tip_amplitude(rom, f_hz: float, a_lat: float) -> float:
    # M q'' + C q' + K q = -a F cos(W t): the linear steady amplitude at the tip, by hand
    w = 2 * np.pi * f_hz
    h = rom.stiffness - w**2 * rom.mass + 1j * w * rom.damping
    q = np.linalg.solve(h, -a_lat * rom.forcing)
    return float(abs(rom.tip_shape @ q))


def test_rk4_too_coarse_is_refused_not_unbounded():
    rom = build_rom(load_config(None, {"payload.mass": 0.05}))
    with pytest.raises(FcrmInputError, match="samples_per_period"):
        steady_state(rom, 4.19, 0.0, lateral_amplitude_m_s2=0.05, method="rk4",
                     samples_per_period=50)


def test_cli_steady_part_at_the_first_natural_frequency():
    cfg = load_config(None, {"payload.mass": 0.05})
    rom = build_rom(cfg)
    f1 = float(rom.natural_frequencies_hz[0])
    a = 0.02  # small: the cubic terms change the amplitude by far less than 1 %
    out = subprocess.run(
        [str(FCRM), "simulate", "--duration", "1", "--json", "--set", "payload.mass=0.05",
         "--set", "excitation.axial_amplitude=0", "--set", f"excitation.lateral_amplitude={a}",
         "--set", f"excitation.lateral_frequency={f1 * 1.02:.6f}"],
        capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    steady = json.loads(out.stdout)["steady"]
    assert steady["bounded"] and steady["converged"]
    ref = 1e3 * _linear_tip_amplitude(rom, round(f1 * 1.02, 6), a)
    assert steady["tip_amplitude_mm"] == pytest.approx(ref, rel=1e-2)
