"""Gravity (issue 21): config, static sag, buckling, modes about the equilibrium.

References are independent of the code under test: closed forms (cantilever sag, Euler's
tip-load column, Greenhill's self-weight column), the Hermite FE with its geometric
stiffness, and the corotational FE at large sag.
"""

import json
import math

import numpy as np
import pytest

import fcrm.cli
from fcrm.config import ConfigError, load_config
from fcrm.gravity import (
    buckling,
    fem_buckling_factor,
    fem_static_tip,
    static_acceleration,
    static_equilibrium,
)
from fcrm.gravity.modes import modes_about_equilibrium
from fcrm.gravity.statics import corotational_static_tip

G = 9.80665


def cfg(**kw):
    return load_config(overrides={k.replace("__", "."): v for k, v in kw.items()})


def run(args, capsys):
    with pytest.raises(SystemExit) as exc:
        fcrm.cli.main(args)
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err


# --- config -----------------------------------------------------------------------------

def test_orientations_fill_the_components():
    assert static_acceleration(cfg()) == (0.0, 0.0)
    assert cfg(gravity__orientation="hanging").gravity.axial_m_s2 == G
    assert cfg(gravity__orientation="standing").gravity.axial_m_s2 == -G
    c = cfg(gravity__orientation="horizontal", gravity__g=9.81)
    assert (c.gravity.axial_m_s2, c.gravity.lateral_m_s2) == (0.0, -9.81)
    c = cfg(gravity__axial=1.0, gravity__lateral=2.0)
    assert static_acceleration(c, 0.5, 0.0) == (-0.5, -2.0)  # gravity = base accel -g


@pytest.mark.parametrize("text, key", [
    ('[gravity]\norientation = "hanging"\naxial = 9.8\n', "gravity"),
    ('[gravity]\norientation = "upside-down"\n', "gravity.orientation"),
    ("[gravity]\naxial = nan\n", "gravity.axial"),
    ("[gravity]\nlateral = inf\n", "gravity.lateral"),
])
def test_bad_gravity_input_is_one_line_exit_2(tmp_path, capsys, text, key):
    p = tmp_path / "arm.toml"
    p.write_text(text)
    with pytest.raises(ConfigError) as exc:
        load_config(p)
    assert str(exc.value).startswith(key)
    code, out, err = run(["modes", "--config", str(p)], capsys)
    assert code == 2 and err.count("\n") == 1 and key in err and "Traceback" not in err


def test_default_has_no_gravity_and_modes_unchanged(capsys):
    code, out, _ = run(["modes", "--json"], capsys)
    d = json.loads(out)
    assert code == 0 and d["static_tip_mm"] == 0.0 and "gravity" not in d
    assert d["modes"][0]["beta_l"] == pytest.approx(1.87510407, abs=1e-7)


# --- static sag ---------------------------------------------------------------------------

def _sag_closed_form(c):
    b = c.beam
    g = -c.gravity.lateral_m_s2
    ei, L = b.bending_stiffness, b.length
    return -(c.payload.mass * g * L**3 / (3 * ei) + b.mass_per_length * g * L**4 / (8 * ei))


@pytest.mark.parametrize("mt", [0.0, 0.05])
def test_small_sag_matches_the_closed_form(mt):
    """At small sag (g = 0.01 m/s^2: w/L ~ 1e-5) the nonlinear equilibria reduce to
    m_t g L^3 / (3 EI) + rho A g L^4 / (8 EI)."""
    c = cfg(payload__mass=mt, gravity__orientation="horizontal", gravity__g=0.01)
    ref = _sag_closed_form(c)
    assert fem_static_tip(c, elements=10) == pytest.approx(ref, rel=1e-9)
    for kin in ("cubic", "exact"):
        eq = static_equilibrium(c, modes=8, kinematics=kin)
        assert eq.tip_m == pytest.approx(ref, rel=1e-4)
        assert eq.residual < 1e-10


def test_horizontal_paper_arm_sags_about_4_percent():
    c = cfg(payload__mass=0.05, gravity__orientation="horizontal")
    eq = static_equilibrium(c, modes=6)
    assert eq.tip_m / c.beam.length == pytest.approx(-0.042, abs=0.002)
    # the nonlinear sag is a little smaller than the linear one (O((w/L)^2))
    assert 0 < 1 - eq.tip_m / _sag_closed_form(c) < 5e-3


def test_large_sag_exact_model_matches_corotational_fe():
    """Sag of 24 % of L (g = 60 m/s^2): exact model (5 modes) vs corotational FE (80
    elements; its discretisation error, from 40/80/160, is 2.4e-5)."""
    c = cfg(payload__mass=0.05, gravity__orientation="horizontal", gravity__g=60.0)
    ref, _ = corotational_static_tip(c, elements=80)
    assert abs(ref) / c.beam.length > 0.2
    eq = static_equilibrium(c, modes=5, kinematics="exact")
    assert eq.tip_m == pytest.approx(ref, rel=1e-3)
    # the cubic model is off by O((w/L)^2) here: the test would notice a mix-up
    assert abs(static_equilibrium(c, modes=5).tip_m / ref - 1) > 1e-3


# --- buckling -----------------------------------------------------------------------------

def test_buckling_closed_forms():
    """Tip load only: P_c = pi^2 EI / (4 L^2); self-weight only: (q L^3)_c = 7.837 EI
    (Greenhill), both from the FE geometric stiffness."""
    c = cfg()
    ei, L = c.beam.bending_stiffness, c.beam.length
    p = fem_buckling_factor(c, lambda x: np.ones_like(x))
    assert p == pytest.approx(math.pi**2 * ei / (4 * L**2), rel=1e-6)
    q = fem_buckling_factor(c, lambda x: L - x)
    assert q * L**3 / ei == pytest.approx(7.837, rel=1e-3)
    assert fem_buckling_factor(c, lambda x: -(L - x)) == math.inf  # tension never buckles


def test_standing_arm_critical_payload_and_galerkin_buckling():
    c = cfg(payload__mass=0.05, gravity__orientation="standing")
    b = buckling(c)
    assert 1.5 < b.critical_payload_kg < 2.0 and not b.buckled
    # at the critical payload the load factor is 1 (combined load, two eigenproblems)
    at = buckling(c.with_overrides({"payload.mass": b.critical_payload_kg}))
    assert at.load_factor == pytest.approx(1.0, rel=1e-9)
    # Galerkin buckling of the combined load against the FE: det(K - lambda g G) = 0
    from scipy.linalg import eigh

    from fcrm.rom import build_rom

    rom = build_rom(c, modes=6)
    lam = 1.0 / eigh(G * rom.parametric, rom.stiffness, eigvals_only=True)[-1]
    assert lam == pytest.approx(b.load_factor, rel=1e-4)


def test_buckled_standing_arm_is_exit_2_with_the_critical_payload(capsys):
    code, _, err = run(["modes", "--set", "gravity.orientation=standing",
                        "--set", "payload.mass=2"], capsys)
    assert code == 2 and err.count("\n") == 1
    assert "gravity: the arm buckles under its own weight and payload (critical payload" in err
    crit = buckling(cfg(gravity__orientation="standing")).critical_payload_kg
    assert f"{crit:.4g} kg" in err


# --- modes about the equilibrium ---------------------------------------------------------

@pytest.mark.parametrize("orientation, sign", [("hanging", 1), ("standing", -1)])
def test_axial_gravity_frequencies_galerkin_vs_fe(orientation, sign):
    """Galerkin with geometric stiffness against the FE with N(x) = (rho A (L - x) + m_t) g,
    both converged (FE 40 vs 80 elements, Galerkin 6 vs 10 modes)."""
    c = cfg(payload__mass=0.05, gravity__orientation=orientation)
    fe40 = modes_about_equilibrium(c, "fem", count=3, elements=40).frequencies_hz
    fe80 = modes_about_equilibrium(c, "fem", count=3, elements=80).frequencies_hz
    assert np.max(np.abs(fe40 / fe80 - 1)) < 1e-6
    g6 = modes_about_equilibrium(c, "galerkin", modes=6, count=3).frequencies_hz
    g10 = modes_about_equilibrium(c, "galerkin", modes=10, count=3).frequencies_hz
    assert np.max(np.abs(g6 / g10 - 1)) < 1e-6
    assert np.max(np.abs(g10 / fe80 - 1)) < 1e-4
    bare = modes_about_equilibrium(cfg(payload__mass=0.05), "fem", count=3).frequencies_hz
    shift = fe80[0] / bare[0] - 1
    assert sign * shift == pytest.approx(0.023, abs=0.002)  # the issue's +-2.3 %


def test_horizontal_frequencies_about_the_sag_exact_vs_corotational():
    c = cfg(payload__mass=0.05, gravity__orientation="horizontal", gravity__g=60.0)
    co = modes_about_equilibrium(c, "fem", count=2, elements=80).frequencies_hz
    ex = modes_about_equilibrium(c, "exact", modes=5, count=2).frequencies_hz
    # corotational lumped mass: error ~3e-4 at 80 elements (40 vs 80 differ by 3e-4 in mode 2)
    assert np.max(np.abs(ex / co - 1)) < 5e-4


def test_modes_json_reports_static_tip_and_margin(capsys):
    code, out, _ = run(["modes", "--json", "--set", "gravity.orientation=horizontal",
                        "--set", "payload.mass=0.05", "--set", "model.modes=6"], capsys)
    d = json.loads(out)
    c = cfg(payload__mass=0.05, gravity__orientation="horizontal")
    assert code == 0 and d["static_tip_mm"] == pytest.approx(
        1e3 * static_equilibrium(c, modes=6).tip_m, rel=1e-9)
    code, out, _ = run(["modes", "--json", "--set", "gravity.orientation=standing",
                        "--set", "payload.mass=0.05"], capsys)
    d = json.loads(out)
    assert d["gravity"]["buckling"]["critical_payload_kg"] == pytest.approx(
        buckling(cfg(payload__mass=0.05, gravity__orientation="standing")).critical_payload_kg)
