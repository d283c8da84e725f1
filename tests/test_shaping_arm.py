"""Shapers verified on the paper's arm (issue 20): residual tip vibration after a lateral
move in the cubic and the exact model against the unshaped move and the linear prediction;
a payload schedule checked with frequencies from fcrm.modal."""

import numpy as np
import pytest

import fcrm
from fcrm.modal import modal_analysis
from fcrm.models import build_model
from fcrm.rom import build_rom
from fcrm.shaping import design_shapers, model_modes
from fcrm.shaping.verify import linear_move_residual, simulate_move
from fcrm.simulate import point_to_point


@pytest.fixture(scope="module")
def arm():
    cfg = fcrm.load_config(overrides={"payload.mass": 0.05})
    rec = design_shapers([model_modes(cfg)]).recommended
    return cfg, rec


@pytest.mark.parametrize("kinematics,profile", [("cubic", "trapezoidal"), ("cubic", "s-curve"),
                                                ("exact", "trapezoidal")])
def test_recommended_shaper_cuts_residual_20x(arm, kinematics, profile):
    cfg, rec = arm
    assert rec.meets
    model = build_model(cfg.with_overrides({"model.kinematics": kinematics}), modes=3)
    move = point_to_point(0.1, 0.5, 5.0, profile=profile, direction="lateral")
    rtol = 1e-9 if kinematics == "cubic" else 1e-7
    plain = simulate_move(model, move, rtol=rtol)
    shaped = simulate_move(model, move, rec.shaper, rtol=rtol)
    assert plain["bounded"] and shaped["bounded"]
    ratio = plain["residual_tip_mm"] / shaped["residual_tip_mm"]
    assert ratio >= 20.0, ratio
    # linear modal prediction (matrix exponential of the linear model, exact between the
    # move's breakpoints): the nonlinear runs agree within 5 %
    rom = build_rom(cfg, modes=3)
    lin_shaped = linear_move_residual(rom, move, rec.shaper)
    lin_plain = linear_move_residual(rom, move)
    assert shaped["residual_tip_mm"] == pytest.approx(lin_shaped, rel=0.05)
    assert plain["residual_tip_mm"] == pytest.approx(lin_plain, rel=0.05)


def test_linear_prediction_of_one_mode_closed_form():
    # one undamped-ish mode, a rest-to-rest trapezoid: residual amplitude of a train of
    # acceleration steps a_j at t_j is |f| |tip| / w^2 |sum a_j exp(i w t_j)| (damping 1e-9)
    cfg = fcrm.load_config(overrides={"payload.mass": 0.05, "model.modes": 1,
                                      "damping.ratio": 1e-9})
    rom = build_rom(cfg, modes=1)
    move = point_to_point(0.1, 0.5, 5.0, direction="lateral")  # steps +5, -5, -5, +5
    w = float(rom.natural_frequencies[0])
    steps = [(0.0, 5.0), (0.1, -5.0), (0.2, -5.0), (0.3, 5.0)]
    amp = abs(sum(a * np.exp(1j * w * t) for t, a in steps))
    ref = 1e3 * abs(rom.forcing[0] * rom.tip_shape[0]) / w**2 * amp
    assert linear_move_residual(rom, move) == pytest.approx(ref, rel=1e-3)


def test_payload_schedule_keeps_modes_1_and_2_below_tolerance():
    cfg = fcrm.load_config()
    masses = np.linspace(0.0, 0.1, 5)
    sets = [model_modes(cfg, m) for m in masses]
    design = design_shapers(sets, types=("zv", "mzv", "zvd", "ei"), tolerance=0.05)
    assert list(np.flatnonzero(design.matters) + 1)[:2] == [1, 2]
    assert len(design.payload_schedule) == masses.size
    zeta = 0.01  # the config's modal damping ratio
    for m, (mass, cand) in zip(masses, design.payload_schedule, strict=True):
        assert mass == pytest.approx(m)
        f = modal_analysis(cfg.with_overrides({"payload.mass": float(m)}), 3).frequencies_hz
        for k in (0, 1):
            assert float(cand.shaper.vibration(f[k], zeta)) <= 0.05, (m, k + 1)
