"""CLI: fcrm simulate / fcrm sweep-frequency JSON keys, files, and input errors."""

from __future__ import annotations

import json

import pytest

import fcrm.cli  # noqa: F401  (registers the commands)
from fcrm.cli import main


def _run(capsys, args):
    with pytest.raises(SystemExit) as exc:
        main(args)
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err


def test_simulate_json_out_and_plot(capsys, tmp_path):
    nc, png = tmp_path / "run.nc", tmp_path / "tip.png"
    code, out, _ = _run(capsys, ["simulate", "--duration", "1", "--method", "rk4", "--json",
                                 "--out", str(nc), "--plot", str(png)])
    assert code == 0
    d = json.loads(out)
    assert {"bounded", "tip_amplitude_mm", "period_s"} <= set(d["steady"])
    assert d["steady"]["bounded"] is True
    # defaults: a0 = 1.5 m/s^2 is below the ~20 m/s^2 threshold, so the 1 mm start decays
    assert d["steady"]["tip_amplitude_mm"] < 1e-3 and abs(d["max_tip_mm"] - 1.0) < 1e-9
    assert nc.stat().st_size > 0 and png.read_bytes()[:4] == b"\x89PNG"


def test_simulate_move(capsys):
    code, out, _ = _run(capsys, ["simulate", "--duration", "1.5", "--move", "0.1", "0.5", "5",
                                 "--profile", "s-curve", "--move-direction", "lateral",
                                 "--json"])
    assert code == 0
    d = json.loads(out)
    assert d["bounded"] and d["steady"]["period_s"] is None and d["max_tip_mm"] > 0.1


def test_sweep_frequency_json(capsys, tmp_path):
    png = tmp_path / "sweep.png"
    code, out, _ = _run(capsys, ["sweep-frequency", "--mode", "1", "--a0", "5", "--range",
                                 "13.5", "14.5", "--points", "3", "--max-periods", "100",
                                 "--plot", str(png), "--json"])
    assert code == 0
    d = json.loads(out)
    assert d["directions"] == ["up", "down"] and len(d["up"]["tip_amplitude_mm"]) == 3
    # a0 = 5 m/s^2 is below threshold: nothing grows from the 1 mm start
    assert all(v < 1.0 for v in d["up"]["tip_amplitude_mm"] + d["down"]["tip_amplitude_mm"])
    assert png.stat().st_size > 0


@pytest.mark.parametrize("args, flag", [
    (["simulate", "--duration", "-1"], "--duration"),
    (["simulate", "--method", "euler"], "--method"),
    (["sweep-frequency", "--range", "14", "13"], "--range"),
    (["sweep-frequency", "--direction", "left"], "--direction"),
])
def test_cli_input_errors(capsys, args, flag):
    code, _, err = _run(capsys, args)
    assert code == 2 and flag in err and err.count("\n") == 1
