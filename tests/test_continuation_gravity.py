"""Continuation about the static equilibrium under gravity.

A model built under [gravity] carries its static load and equilibrium q0 (fcrm.statics);
harmonic balance and shooting then solve for the motion about q0 (fcrm.continuation.model).
References, each computed independently of the continuation code:

(a) horizontal arm, axial ripple near Omega = omega_1 at small amplitude: the single-harmonic
    linear solve (Kt - Omega^2 M1 + i Omega C) Y = a G q0 built here from the expansion of
    fcrm.statics (M1, Kt, G q0), and fcrm.gravity.linear_periodic_response (its harmonic
    balance with the parametric coupling): 1 %;
(b) harmonic balance against shooting (time integration of the full equations, the static
    load as in fcrm.simulate) on the same gravity branch: 1e-4; both against
    fcrm.simulate.steady_state (cubic ROM and exact model): 1e-4;
(c) hanging arm: the trivial branch's branch point against the edge of the principal
    parametric tongue of the prestressed arm from fcrm.floquet (monodromy by Taylor series):
    1e-3;
plus the residual about q0 against the expansion's quadratic terms term for term, and
`fcrm continue` under horizontal gravity (exit 0, JSON).
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq

from fcrm.config import load_config
from fcrm.continuation import (
    HarmonicBalance,
    PalcOptions,
    Shooting,
    continuation_diagram,
    continue_branch,
)
from fcrm.continuation.analysis import make_problem
from fcrm.continuation.model import linear_frequencies_hz, residual
from fcrm.errors import FcrmInputError
from fcrm.floquet import max_multiplier
from fcrm.gravity import linear_periodic_response, sag_model
from fcrm.models import build_model
from fcrm.rom import build_rom
from fcrm.simulate import steady_state

FCRM = Path(sys.executable).with_name("fcrm")
A_SMALL = 0.05  # m/s^2 of axial ripple: ~0.2 mm at resonance, nonlinear terms ~1e-6 relative


@pytest.fixture(scope="module")
def horizontal():
    cfg = load_config(overrides={"gravity.orientation": "horizontal", "payload.mass": 0.05,
                                 "model.modes": 2})
    return cfg, build_rom(cfg), sag_model(cfg)


def test_residual_is_the_expansion_about_the_sag(horizontal):
    # r(y) of the continuation equals the SagModel form term for term (exact identity):
    # M1 y'' + C y' + Kt y + nonlinear(y) - a_x G y - a_x G q0 + a_y f
    _, rom, sm = horizontal
    rng = np.random.default_rng(1)
    q0 = sm.q0
    y, v, a = (rng.normal(size=(5, 2)) * s for s in (0.2 * np.abs(q0).max(), 3.0, 300.0))
    ax, ay = rng.normal(size=5), rng.normal(size=5)
    got = residual(rom, y, v, a, ax, ay)
    ref = np.array([sm.mass @ a[t] + rom.damping @ v[t] + sm.stiffness @ y[t]
                    + sm.nonlinear_force(y[t], v[t], a[t]) - ax[t] * (rom.parametric @ y[t])
                    - ax[t] * sm.direct_axial + ay[t] * rom.forcing for t in range(5)])
    assert np.allclose(got, ref, rtol=1e-10, atol=1e-10 * np.abs(ref).max())


def test_sag_driven_primary_resonance_matches_the_linear_response(horizontal):
    _, rom, sm = horizontal
    f1 = linear_frequencies_hz(rom)[0]
    assert abs(f1 / sm.natural_frequencies_hz[0] - 1) < 1e-12
    br = continue_branch(rom, HarmonicBalance(4), "excitation.axial_frequency",
                         (0.9 * f1, 1.1 * f1), amplitude_m_s2=A_SMALL)
    assert br.stop == "range_boundary" and br.stable.all()
    # the response period is the ripple's (sag-driven, not half-frequency)
    assert np.allclose(br.period_s, 1.0 / br.parameter, rtol=1e-12)
    # the resonance is at omega_1 about the equilibrium: peak within the branch's spacing
    k = int(np.argmax(br.tip_amplitude_mm))
    assert 0 < k < len(br) - 1 and br.parameter[k - 1] < f1 < br.parameter[k + 1]
    m1, c, kt, gq0 = sm.mass, rom.damping, sm.stiffness, sm.direct_axial
    for f, amp in zip(br.parameter[::2], br.tip_amplitude_mm[::2], strict=True):
        om = 2 * math.pi * f
        y = np.linalg.solve(kt - om ** 2 * m1 + 1j * om * c, A_SMALL * gq0)
        one_harmonic = 1e3 * abs(rom.tip_shape @ y)
        hb_linear = 1e3 * linear_periodic_response(sm, f, A_SMALL).tip_amplitude_m
        # the issue asks 1 %; measured 2.8e-7 and 1.1e-6 (the quadratic terms at 0.2 mm)
        assert abs(amp / one_harmonic - 1) < 1e-4
        assert abs(amp / hb_linear - 1) < 1e-4


def _hb_state(coeffs: np.ndarray, omega: float) -> np.ndarray:
    """(q(0), q'(0)) of the HB orbit q = a0 + sum a_k cos k w t + b_k sin k w t."""
    h = (coeffs.shape[0] - 1) // 2
    k = np.arange(1, h + 1)[:, None]
    return np.concatenate([coeffs[0] + coeffs[1::2].sum(0), omega * (k * coeffs[2::2]).sum(0)])


def test_harmonic_balance_against_shooting_on_the_gravity_branch(horizontal):
    # a larger ripple (~3 mm at resonance) so the quadratic terms show: HB (H = 6) and the
    # shooting period map (RK4, rtol 1e-8) on the same orbits
    _, rom, _ = horizontal
    f1 = linear_frequencies_hz(rom)[0]
    a0 = 1.0
    br = continue_branch(rom, HarmonicBalance(6), "excitation.axial_frequency",
                         (0.97 * f1, 1.03 * f1), amplitude_m_s2=a0)
    assert br.tip_amplitude_mm.max() > 2.0
    picks = np.unique(np.linspace(1, len(br) - 2, 3).astype(int))
    for i in picks:
        f = float(br.parameter[i])
        y0 = _hb_state(br.coefficients[i], 2 * math.pi * f)
        # one PALC step to the range's end: the point of interest is the converged start
        sh = continue_branch(rom, Shooting(rtol=1e-8), "excitation.axial_frequency",
                             (f, 1.0001 * f), amplitude_m_s2=a0, start=y0, start_parameter=f,
                             options=PalcOptions(ds0=2.0, ds_max=2.0))
        assert sh.parameter[0] == f
        assert abs(sh.tip_amplitude_mm[0] / br.tip_amplitude_mm[i] - 1) < 1e-4
        assert np.allclose(sh.coefficients[0], y0, rtol=0,
                           atol=1e-4 * np.abs(y0).max())
        assert sh.stable[0] == br.stable[i]


@pytest.mark.heavy
def test_amplitudes_are_steady_states_about_the_equilibrium(horizontal):
    # the time integration of fcrm.simulate.steady_state (a model built under gravity: it
    # starts at q0 and measures about the mean) for the cubic ROM (against HB) and the exact
    # model (against shooting on the exact equations); measured 3.7e-6 and 3.6e-6
    cfg, rom, _ = horizontal
    f, a0 = 4.0, 0.2
    one_step = PalcOptions(ds0=2.0, ds_max=2.0)
    hb = continue_branch(rom, HarmonicBalance(4), "excitation.axial_frequency",
                         (f, 1.0001 * f), amplitude_m_s2=a0, options=one_step)
    st = steady_state(rom, f, a0, initial_tip_m=0.0)
    assert st.status == "ok" and st.period_s == pytest.approx(1.0 / f, rel=1e-12)
    assert abs(st.tip_amplitude_mm / hb.tip_amplitude_mm[0] - 1) < 1e-4
    exact = build_model(cfg.with_overrides({"model.kinematics": "exact"}))
    sh = continue_branch(exact, Shooting(rtol=1e-7), "excitation.axial_frequency",
                         (f, 1.0001 * f), amplitude_m_s2=a0, options=one_step)
    st = steady_state(exact, f, a0, initial_tip_m=0.0)
    assert st.status == "ok" and sh.stable[0] and sh.period_s[0] == pytest.approx(1.0 / f)
    assert abs(st.tip_amplitude_mm / sh.tip_amplitude_mm[0] - 1) < 1e-4
    # the exact arm's response differs from the cubic ROM's (large sag: 0.11 % here)
    assert abs(sh.tip_amplitude_mm[0] / hb.tip_amplitude_mm[0] - 1) > 1e-4


def test_hanging_arm_branch_point_is_the_floquet_tongue_edge():
    cfg = load_config(overrides={"gravity.orientation": "hanging", "payload.mass": 0.05,
                                 "model.modes": 2})
    rom = build_rom(cfg)
    bare = build_rom(cfg.with_overrides({"gravity.orientation": "none"}))
    f1 = linear_frequencies_hz(rom)[0]
    assert f1 > bare.natural_frequencies_hz[0] * 1.01  # tension raises it (~2 %)
    a0 = 10.0
    res = continuation_diagram(rom, HarmonicBalance(5), "excitation.axial_frequency",
                               (1.9 * f1, 2.1 * f1), amplitude_m_s2=a0, n_scan=41,
                               max_tip_mm=5.0)
    bps = sorted(p.parameter for p in res.special_points
                 if p.type == "branch_point" and p.branch == 0)
    assert len(bps) == 2

    def g(f: float) -> float:
        return max_multiplier(rom, f, a0) - 1.0

    inside = 2 * f1 * 1.0005  # inside the tongue near its centre
    assert g(inside) > 0
    edges = [brentq(g, 1.9 * f1, inside, xtol=1e-10), brentq(g, inside, 2.1 * f1, xtol=1e-10)]
    for bp, edge in zip(bps, edges, strict=True):
        # the issue asks 1e-3; measured 5.5e-13 (H = 5; H = 1: 3.3e-5, H = 3: 8.8e-11)
        assert abs(bp / edge - 1) < 1e-8
    # the trivial branch is unstable between them and the bifurcating branch leaves q0 = 0
    tb = res.branches[0]
    mid = (tb.parameter > bps[0]) & (tb.parameter < bps[1])
    assert mid.any() and not tb.stable[mid].any() and tb.stable[~mid].all()
    assert len(res.branches) >= 2 and res.branches[1].tip_amplitude_mm.max() > 0.1


def test_sag_branch_period_doubles_at_the_equilibrium_tongue_edges(horizontal):
    # horizontal arm, ripple near 2 f1: the forced (sag-driven) orbit at the excitation
    # period loses stability through mu = -1 where the equilibrium's Floquet tongue begins;
    # the forced amplitude (~0.4 mm) shifts it slightly (measured 2.8e-5, 3.8e-5)
    _, rom, sm = horizontal
    f1 = linear_frequencies_hz(rom)[0]
    a0 = 15.0
    res = continuation_diagram(rom, HarmonicBalance(4), "excitation.axial_frequency",
                               (1.95 * f1, 2.05 * f1), amplitude_m_s2=a0)
    assert len(res.branches) == 1 and res.branches[0].kind == "periodic"
    pds = [p for p in res.special_points if p.type == "period_doubling"]
    assert len(pds) == 2
    lin = sm.linear_rom()

    def g(f: float) -> float:
        return max_multiplier(lin, f, a0) - 1.0

    edges = [brentq(g, 1.95 * f1, 2 * f1, xtol=1e-10), brentq(g, 2 * f1, 2.05 * f1, xtol=1e-10)]
    for p, edge in zip(pds, edges, strict=True):
        assert abs(p.parameter / edge - 1) < 1e-4
        assert abs(p.multiplier + 1) < 1e-6


def test_model_and_config_must_agree_on_gravity(horizontal):
    cfg, rom, _ = horizontal
    bare = build_rom(cfg.with_overrides({"gravity.orientation": "none"}))
    with pytest.raises(FcrmInputError) as exc:
        make_problem(bare, "excitation.axial_frequency", config=cfg)
    msg = str(exc.value)
    assert "\n" not in msg and msg.startswith("rom: built without gravity")
    with pytest.raises(FcrmInputError) as exc:
        make_problem(rom, "payload.mass", config=cfg.with_overrides(
            {"gravity.orientation": "none"}))
    assert str(exc.value).startswith("config: payload.mass")
    # consistent inputs are accepted; the sag makes the axial ripple a direct force
    pb = make_problem(rom, "excitation.axial_frequency", config=cfg)
    assert pb.excitation.direct and pb.excitation.period_s == 1.0 / pb.excitation.frequency_hz


def test_cli_continue_under_horizontal_gravity(tmp_path):
    assert FCRM.exists(), f"console script {FCRM} not installed (pip install -e .)"
    out = subprocess.run([str(FCRM), "continue", "--set", "gravity.orientation=horizontal",
                          "--set", "payload.mass=0.05", "--set", "model.modes=2",
                          "--set", "excitation.axial_amplitude=0.05", "--harmonics", "3",
                          "--parameter", "excitation.axial_frequency", "--range", "4.0", "4.4",
                          "--json"], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    d = json.loads(out.stdout)
    assert d["meta"]["gravity_m_s2"]["lateral"] == pytest.approx(-9.80665)
    assert d["meta"]["static_tip_mm"] < -10.0
    (br,) = d["branches"]
    assert br["kind"] == "periodic" and br["stop"] == "range_boundary"
    assert max(br["tip_amplitude_mm"]) > 0.1  # the primary resonance at f1 ~ 4.19 Hz
