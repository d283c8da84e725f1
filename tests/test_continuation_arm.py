"""fcrm.continuation on the paper's arm (build_rom, payload 0.05 kg, 2 modes) near 2 f_1 at
1.5 x the parametric threshold: branch points vs the first-order transition curve, the fold
in a0, Hill vs shooting monodromy with the inertia nonlinearity, convergence in modes."""

import math

import numpy as np
import pytest

from fcrm.config import load_config
from fcrm.continuation import (
    HarmonicBalance,
    Shooting,
    continuation_diagram,
    continue_branch,
    trace_parametric_resonance,
)
from fcrm.continuation.analysis import make_problem, make_system
from fcrm.continuation.palc import Continuation
from fcrm.rom import build_rom


@pytest.fixture(scope="module")
def arm():
    cfg = load_config(None, {"payload.mass": 0.05})
    rom = build_rom(cfg, modes=2)
    w, z = rom.natural_frequencies[0], rom.damping_ratios[0]
    g = rom.parametric[0, 0] / rom.mass[0, 0]
    thr = 4 * z * w * w / g  # first-order threshold, ~8.4 m/s^2 here
    return cfg, rom, w, z, g, thr


@pytest.fixture(scope="module")
def trace(arm):
    _, rom, *_, thr = arm
    return trace_parametric_resonance(rom, 1, 1.5 * thr, (8.2, 8.6))


def test_threshold_is_the_documented_value(arm):
    assert arm[-1] == pytest.approx(8.4, rel=0.01)


def test_branch_points_on_first_order_transition_curve(arm, trace):
    _, rom, w, z, g, thr = arm
    h = 1.5 * thr * g
    s = math.sqrt((h / (2 * w)) ** 2 - 4 * (z * w) ** 2)  # sigma at the tongue boundaries
    bps = sorted((p for p in trace.special_points if p.type == "branch_point"),
                 key=lambda p: p.parameter)
    assert [p.branch for p in bps] == [0, 0]
    assert bps[0].parameter == pytest.approx((2 * w - s) / (2 * math.pi), rel=5e-4)
    assert bps[1].parameter == pytest.approx((2 * w + s) / (2 * math.pi), rel=5e-4)
    triv = trace.branches[0]
    assert triv.kind == "trivial" and np.all(triv.tip_amplitude_mm == 0)
    inside = (triv.parameter > bps[0].parameter) & (triv.parameter < bps[1].parameter)
    assert not triv.stable[inside].any() and triv.stable[~inside].all()
    # mode 1 hardening: the branch from the lower boundary is stable and bends right
    up = trace.branches[1]
    assert up.parameter[0] == pytest.approx(bps[0].parameter)
    assert up.stable[1:].all() and np.all(np.diff(up.parameter[1:]) > 0)
    assert up.stop == "max_tip_amplitude" and up.tip_amplitude_mm[-1] > 0.5e3 * rom.length
    assert not trace.branches[2].stable[2:].any()


def test_fold_in_axial_amplitude_near_twice_f1(arm):
    """Continuation in a0 at Omega = 1.002 x 2 f_1 from the tongue boundary: the unstable branch
    turns at a fold into the stable one; first order places the fold at
    a0 = 4 zeta w (Omega/2) M0/G (independent of the nonlinearity)."""
    _, rom, w, z, g, thr = arm
    f = 1.002 * 2 * rom.natural_frequencies_hz[0]
    res = continuation_diagram(rom, HarmonicBalance(5), "excitation.axial_amplitude",
                               (0.5 * thr, 2 * thr), frequency_hz=f)
    types = [p.type for p in res.special_points]
    assert types.count("fold") == 1 and types.count("branch_point") == 1
    fold = next(p for p in res.special_points if p.type == "fold")
    assert fold.parameter == pytest.approx(4 * z * w * math.pi * f / g, rel=0.03)
    b = res.branches[1]
    i = int(np.argmin(b.parameter))
    assert not b.stable[2:i - 1].any() and b.stable[i + 2:].all()


def test_hill_agrees_with_shooting_monodromy_on_the_arm(arm, trace):
    _, rom, *_, thr = arm
    pb = make_problem(rom, "excitation.axial_frequency", amplitude_m_s2=1.5 * thr)
    hb = make_system(pb, HarmonicBalance(5), 20.0)
    sh = make_system(pb, Shooting(), 20.0)
    checked = 0
    for b in trace.branches[1:]:
        for i in (5, 20):
            lam, Qc = b.parameter[i], b.coefficients[i]
            wb = pb.at(lam)[1].base_omega
            y0 = np.concatenate([hb.E[0] @ Qc, wb * (hb.E1[0] @ Qc)])
            xs, _ = Continuation(sh, 1.0, 20.0, 1.0).newton_fixed(sh.pack(y0), lam)
            assert np.abs(sh.coefficients(xs) - y0).max() < 1e-4 * np.abs(y0).max()
            mu_s, mu_h = sh.multipliers(xs, lam), hb.multipliers(hb.pack(Qc), lam)
            assert np.allclose(np.abs(mu_h), np.abs(mu_s), rtol=1e-5, atol=1e-7)
            assert (np.abs(mu_s).max() < 1) == b.stable[i]
            checked += 1
    assert checked == 4


def test_lateral_forced_response_through_fold_matches_shooting(arm):
    """Mode 2 is strongly softening: under lateral forcing its response folds over to the left
    at a few mm of tip deflection (mode 1 would need w/L ~ 0.7, beyond the model)."""
    cfg, rom, *_ = arm
    f2 = rom.natural_frequencies_hz[1]
    b = continue_branch(rom, HarmonicBalance(5), "excitation.lateral_frequency",
                        (0.95 * f2, 1.02 * f2), amplitude_m_s2=25.0)
    folds = [p for p in b.special_points if p.type == "fold"]
    assert len(folds) == 2 and b.stop == "range_boundary"
    top = min(folds, key=lambda p: p.parameter)
    # the peak sits next to the upper fold (not exactly on it: damping)
    assert top.parameter < f2 and top.tip_amplitude_mm == pytest.approx(
        b.tip_amplitude_mm.max(), rel=1e-2)
    assert abs(top.multiplier - 1) < 1e-6  # a fold has a multiplier +1
    back = np.flatnonzero(np.diff(b.parameter) < 0)
    assert back.size >= 2 and b.stable[back[-1] + 2:].all()  # stable again past the fold
    pb = make_problem(rom, "excitation.lateral_frequency", amplitude_m_s2=25.0)
    sh = make_system(pb, Shooting(), 20.0)
    hb = make_system(pb, HarmonicBalance(5), 20.0)
    for i in (int(np.argmax(b.tip_amplitude_mm)), len(b) // 2):
        lam, Qc = b.parameter[i], b.coefficients[i]
        wb = pb.at(lam)[1].base_omega
        y0 = np.concatenate([hb.E[0] @ Qc, wb * (hb.E1[0] @ Qc)])
        xs, _ = Continuation(sh, 1.0, 60.0, 1.0).newton_fixed(sh.pack(y0), lam)
        assert sh.tip_amplitude_mm(xs, lam) == pytest.approx(b.tip_amplitude_mm[i], rel=1e-4)
        assert (np.abs(sh.multipliers(xs, lam)).max() < 1) == b.stable[i]


def test_more_modes_change_the_parametric_branch_little(trace, arm):
    """Convergence in modes at 8.31 Hz on the stable branch: 3 modes vs 2 within 0.5 %."""
    cfg, rom2, *_, thr = arm
    rom3 = build_rom(cfg, modes=3)
    r3 = trace_parametric_resonance(rom3, 1, 1.5 * thr, (8.2, 8.6), n_scan=81)
    amps = []
    for r in (trace, r3):
        b = r.branches[1]
        o = np.argsort(b.parameter)
        amps.append(np.interp(8.31, b.parameter[o], b.tip_amplitude_mm[o]))
    assert amps[1] == pytest.approx(amps[0], rel=5e-3) and amps[0] > 50
