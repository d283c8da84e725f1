"""Multiple-scales analysis of the paper's arm (build_rom) and the CLI commands."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import fcrm.cli  # noqa: F401  (registers the commands)
from fcrm.config import load_config
from fcrm.perturbation import (
    critical_a0,
    frequency_response,
    mode_coefficients,
    primary_resonance,
    steady_amplitude,
    transition_curve,
)
from fcrm.rom import build_rom, mode_summary

PAYLOADS = (0.0, 0.05, 0.1)


@pytest.fixture(scope="module")
def roms():
    return {m: build_rom(load_config(overrides={"payload.mass": m}), modes=3) for m in PAYLOADS}


def test_character_and_threshold_on_paper_arm(roms):
    rom = roms[0.0]
    c1, c2 = mode_coefficients(rom, 1), mode_coefficients(rom, 2)
    assert c1.character == "hardening" and c2.character == "softening"
    assert c1.frequency_hz == pytest.approx(7.09, abs=0.02)
    assert c2.frequency_hz == pytest.approx(44.4, abs=0.1)
    assert c1.coupling < 1e-10  # exact modes: the single-mode reduction is diagonal
    # threshold from the raw ROM matrices, a0_c = 4 zeta omega^2 M0_pp / G_pp
    for p in (1, 2, 3):
        i = p - 1
        w2 = rom.stiffness[i, i] / rom.mass[i, i]
        expect = 4 * rom.damping_ratios[i] * w2 * rom.mass[i, i] / abs(rom.parametric[i, i])
        assert critical_a0(rom, p) == pytest.approx(expect, rel=1e-10)
    assert 15 < critical_a0(rom, 1) < 25  # paper's a0 = 1.5 m/s^2 is far below threshold
    # the backbone coefficient agrees with the ROM's own per-mode summary
    for s in mode_summary(rom):
        assert mode_coefficients(rom, s["index"]).kappa == pytest.approx(
            s["backbone_coefficient"], rel=1e-10)


def test_below_threshold_only_trivial(roms):
    fr = frequency_response(roms[0.0], 1, 1.5)
    assert not fr.above_threshold
    assert [b.kind for b in fr.branches] == ["trivial"] and fr.branches[0].stable.all()
    assert steady_amplitude(roms[0.0], 1, 2 * 7.086, 1.5) == 0.0


@pytest.mark.parametrize("formulation", ["consistent", "ju2017"])
def test_invariant_under_epsilon(formulation):
    out = []
    for eps in (1.0, 0.1):
        cfg = load_config(overrides={"model.epsilon": eps, "model.formulation": formulation,
                                     "damping.ratio": 0.01})
        rom = build_rom(cfg, modes=2)
        c = mode_coefficients(rom, 1)
        a0 = 1.5 * critical_a0(rom, 1)
        out.append((critical_a0(rom, 1), c.kappa,
                    steady_amplitude(rom, 1, 2 * c.frequency_hz, a0),
                    transition_curve(rom, 1, [a0]).width_hz(a0)))
    np.testing.assert_allclose(out[0], out[1], rtol=1e-12)


def test_payload_trends(roms):
    """Heavier payload: lower threshold and, at a common a0, a wider tongue (modes 1, 2)."""
    for mode, a0 in ((1, 30.0), (2, 200.0)):
        crit = [critical_a0(roms[m], mode) for m in PAYLOADS]
        width = [transition_curve(roms[m], mode).width_hz(a0) for m in PAYLOADS]
        assert crit[0] > crit[1] > crit[2]
        assert width[0] < width[1] < width[2]
    # mode 1 hardening strengthens, mode 2 softening strengthens with the payload
    k1 = [mode_coefficients(roms[m], 1).kappa for m in PAYLOADS]
    k2 = [mode_coefficients(roms[m], 2).kappa for m in PAYLOADS]
    assert 0 < k1[0] < k1[1] < k1[2] and 0 > k2[0] > k2[1] > k2[2]


def test_primary_on_paper_arm_linear_limit(roms):
    """Weak lateral excitation: peak tip amplitude = |phi f| ay / (2 zeta omega^2 M0)."""
    rom = roms[0.0]
    pr = primary_resonance(rom, 1, 0.2)
    c = mode_coefficients(rom, 1)
    expect = 1e3 * c.tip_shape * abs(rom.forcing[0]) * 0.2 / (2 * c.zeta * c.omega**2
                                                              * rom.mass[0, 0])
    assert pr.peak[1] == pytest.approx(expect, rel=1e-10)
    assert pr.saddle_nodes == ()


# --- CLI ------------------------------------------------------------------------------------

def run_cli(capsys, *args):
    with pytest.raises(SystemExit) as exc:
        fcrm.cli.main(list(args))
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err


def test_cli_stability_json(capsys):
    code, out, _ = run_cli(capsys, "stability", "--mode", "1", "--json", "--points", "11")
    assert code == 0
    d = json.loads(out)
    assert d["mode"] == 1
    assert set(d["critical"]) == {"frequency_hz", "a0_m_s2"}
    # the first-order threshold from the raw ROM matrices, 4 zeta w^2 M0_11 / |G_11|, at 2 f1
    rom = build_rom(load_config(), modes=3)
    w2 = rom.stiffness[0, 0] / rom.mass[0, 0]
    expect = 4 * rom.damping_ratios[0] * w2 * rom.mass[0, 0] / abs(rom.parametric[0, 0])
    assert d["critical"]["a0_m_s2"] == pytest.approx(expect, rel=1e-9)
    assert d["critical"]["frequency_hz"] == pytest.approx(2 * rom.natural_frequencies_hz[0],
                                                          rel=1e-9)
    assert 20.0 < expect < 20.4  # docs: 20.19 m/s^2
    assert len(d["curve"]) == 22 and set(d["curve"][0]) == {"frequency_hz", "a0_m_s2"}


def test_cli_frc_json_and_plot(capsys, tmp_path):
    code, out, err = run_cli(capsys, "frc", "--mode", "1", "--json", "--points", "21")
    assert code == 0 and "below the critical" in err
    d = json.loads(out)
    assert {"branches", "backbone", "saddle_nodes"} <= set(d)
    b = d["branches"][0]
    assert {"frequency_hz", "tip_amplitude_mm", "stable"} <= set(b)
    png = tmp_path / "frc.png"
    code, out, _ = run_cli(capsys, "frc", "--mode", "2", "--a0", "250", "--range", "80", "98",
                           "--json", "--plot", str(png), "--payloads", "0", "0.05")
    assert code == 0 and png.stat().st_size > 1000
    d = json.loads(out)
    assert len(d["results"]) == 2
    kinds = [br["kind"] for br in d["results"][0]["branches"]]
    assert kinds.count("nontrivial") == 2 and d["results"][0]["character"] == "softening"


def test_cli_response_and_primary(capsys, tmp_path):
    code, out, _ = run_cli(capsys, "response", "--mode", "1", "--frequency", "14.3", "--json",
                           "--plot", str(tmp_path / "r.png"))
    d = json.loads(out)
    assert code == 0 and d["character"] == "subcritical"
    # fold at the critical a0; trivial unstable above a0_c sqrt(1 + (nu/mu)^2)
    rom = build_rom(load_config())
    w, zeta = rom.natural_frequencies[0], rom.damping_ratios[0]
    a0c = 4 * zeta * w**2 * rom.mass[0, 0] / rom.parametric[0, 0]
    nu = math.pi * 14.3 - w
    assert d["saddle_node"]["a0_m_s2"] == pytest.approx(a0c, rel=1e-9)
    assert d["bifurcation_a0_m_s2"] == pytest.approx(a0c * math.hypot(1, nu / (zeta * w)),
                                                     rel=1e-9)
    code, out, _ = run_cli(capsys, "primary", "--mode", "1", "--lateral", "0.2", "--json")
    d = json.loads(out)
    assert code == 0 and d["peak"]["tip_amplitude_mm"] > 0 and d["saddle_nodes"] == []


@pytest.mark.parametrize("args", [
    ("frc", "--mode", "0"), ("frc", "--mode", "41"), ("frc", "--a0", "-1"),
    ("frc", "--range", "5", "3"), ("stability", "--payloads", "-0.1"),
    ("response", "--frequency", "nan"), ("primary",), ("frc", "--payloads", "0", "x"),
    ("stability", "--a0-max", "1"),
])
def test_cli_bad_input_exit_2(capsys, args):
    code, out, err = run_cli(capsys, *args)
    assert code == 2 and err.startswith("error:") and len(err.strip().splitlines()) == 1


def test_critical_frequency_is_twice_natural(roms):
    for m in PAYLOADS:
        tc = transition_curve(roms[m], 2)
        assert tc.critical[0] == pytest.approx(2 * roms[m].natural_frequencies_hz[1],
                                               rel=1e-10)
        assert math.isclose(tc.width_hz(tc.critical[1]), 0.0, abs_tol=1e-9)


# --- cross-checks against the other solvers ---------------------------------------------------

@pytest.mark.parametrize("mode", [1, 2])
def test_transition_curve_against_floquet(mode):
    """Tongue edges of the 2-mode ROM at a0 = 1.5 a0_c from Floquet multipliers
    (fcrm.floquet) against the first-order multiple-scales edges, as a convergence study:
    the edge error relative to the half-width is O(eps) (it halves with zeta, measured ratio
    2.005), so its Richardson extrapolation 2 d(zeta/2) - d(zeta) must vanish (measured
    2e-5; an error of 1 % in the multiple-scales half-width leaves 1e-2). The Floquet
    critical a0 at 2 f_p equals the first-order threshold to O(zeta^2) (measured 2e-5)."""
    from scipy.optimize import brentq

    from fcrm.floquet import max_multiplier

    d = {}
    for z in (0.01, 0.005):
        rom = build_rom(load_config(overrides={"damping.ratio": z}), modes=2)
        a_c = critical_a0(rom, mode)
        a0 = 1.5 * a_c
        tc = transition_curve(rom, mode, [a0])
        lo, hi = tc.frequency_lower_hz[0], tc.frequency_upper_hz[0]
        centre, half = tc.critical[0], (hi - lo) / 2
        h = lambda f, rom=rom, a0=a0: max_multiplier(rom, f, a0) - 1.0  # noqa: E731
        up = brentq(h, centre, centre + 3 * half, xtol=1e-12)
        dn = brentq(h, centre - 3 * half, centre, xtol=1e-12)
        d[z] = np.array([(up - hi) / half, (dn - lo) / half])
        assert np.all(np.abs(d[z]) < 0.02)  # first order: within 2 % at zeta = 0.01
        f2 = 2 * rom.natural_frequencies_hz[mode - 1]
        g = lambda a, rom=rom, f2=f2: max_multiplier(rom, f2, a) - 1.0  # noqa: E731
        a_floquet = brentq(g, 0.5 * a_c, 1.5 * a_c, xtol=1e-12)
        assert a_floquet == pytest.approx(a_c, rel=1e-3)
    ratio = d[0.01] / d[0.005]
    assert np.all((ratio > 1.9) & (ratio < 2.1))  # O(eps) convergence to the first order
    assert np.all(np.abs(2 * d[0.005] - d[0.01]) < 1e-3)


def test_steady_amplitude_against_direct_simulation():
    """Mode 2 (softening) inside its tongue, tip amplitude ~1.8 % of L: the compiled
    simulation (fcrm.simulate.steady_state) of the 2-mode ROM agrees within 5 %."""
    from fcrm.simulate import steady_state

    rom = build_rom(load_config(), modes=2)
    c = mode_coefficients(rom, 2)
    a0 = 1.2 * critical_a0(rom, 2)
    f = c.hz_of_nu(0.00463 * c.omega)
    pred = steady_amplitude(rom, 2, f, a0)
    assert 0 < pred < 0.02 * 1e3 * rom.length
    q0 = np.array([0.0, pred / 1e3 / rom.tip_shape[1]])
    ss = steady_state(rom, f, a0, q0=q0, max_periods=20000)
    assert ss.bounded and ss.converged
    assert ss.tip_amplitude_mm == pytest.approx(pred, rel=0.05)
