"""Gravity (issue 21): effective backbone coefficient about the sag (quadratic terms).

Reference: the free periodic orbit (nonlinear normal mode) of the full ROM about the
equilibrium, found by shooting on the compiled time integrator (symmetric orbit: q'(T/2) = 0),
independent of the Lindstedt-Poincare algebra.
"""

import math

import numpy as np
import pytest
from scipy.linalg import eigh, null_space
from scipy.optimize import fsolve

from fcrm.config import load_config
from fcrm.gravity.backbone import effective_backbone
from fcrm.gravity.sag import sag_model, simulate_about_equilibrium
from fcrm.rom import build_rom, mode_summary


def _cfg(orientation):
    return load_config(overrides={"payload.mass": 0.05, "gravity.orientation": orientation,
                                  "model.modes": 3, "damping.ratio": 0.0})


def test_without_gravity_the_backbone_is_the_straight_arms():
    c = _cfg("none")
    bb = effective_backbone(sag_model(c), 1)
    ref = mode_summary(build_rom(c))[0]["backbone_coefficient"]
    assert bb.backbone_coefficient == pytest.approx(ref, rel=1e-10)
    assert bb.cubic_only == pytest.approx(ref, rel=1e-10)


def test_backbone_about_the_sag_matches_the_shooting_nnm():
    c = _cfg("horizontal")
    sm, rom = sag_model(c), build_rom(c)
    bb = effective_backbone(sm, 1)
    # the quadratic terms matter: more than 10 % of kappa
    assert abs(bb.backbone_coefficient / bb.cubic_only - 1) > 0.1
    _, vecs = eigh(0.5 * (sm.stiffness + sm.stiffness.T), 0.5 * (sm.mass + sm.mass.T))
    v = vecs[:, 0]
    perp = null_space((sm.mass @ v)[None])
    wl = 0.01
    amp = wl * c.beam.length / float(v @ rom.tip_shape)

    def half(x):
        per = x[-1]
        res, _ = simulate_about_equilibrium(rom, c, per / 2, q0=sm.q0 + amp * v + perp @ x[:-1],
                                            rtol=1e-12, atol=1e-15, dt_s=per / 2)
        return 1e3 * res.qd[-1]

    x = fsolve(half, [0.0, 0.0, 2 * math.pi / bb.omega_rad_s], xtol=1e-13)
    assert np.max(np.abs(half(x))) < 1e-9
    shift = 2 * math.pi / x[-1] / bb.omega_rad_s - 1
    # O((w/L)^4) remainder: 1e-3 of the shift at w/L = 0.01 (0.6 % at 0.04)
    assert shift == pytest.approx(bb.backbone_coefficient * wl**2, rel=1e-2)


@pytest.mark.parametrize("orientation", ["hanging", "standing"])
def test_axial_gravity_backbone_needs_the_quartic_foreshortening(orientation):
    """Vertical arm: the backbone coefficient with the axial load's quartic foreshortening
    term (-1/2 g H[q,q,q]) against the free periodic orbit of the geometrically exact model
    (shooting, w/L = 0.01): 1 %; the ROM without that term is off by far more."""
    from fcrm.exact import build_exact_model
    from fcrm.gravity.sag import expand_about_equilibrium

    c = _cfg(orientation)
    sm = sag_model(c)
    bb = effective_backbone(sm, 1)
    straight = build_rom(c.with_overrides({"gravity.orientation": "none"}))  # no H term
    plain = effective_backbone(expand_about_equilibrium(straight, sm.axial_m_s2, 0.0), 1)
    exact = build_exact_model(c)
    _, vecs = eigh(0.5 * (sm.stiffness + sm.stiffness.T), 0.5 * (sm.mass + sm.mass.T))
    v = vecs[:, 0]
    perp = null_space((sm.mass @ v)[None])
    wl = 0.01
    amp = wl * c.beam.length / float(v @ sm.rom.tip_shape)

    def half(x):
        res, _ = simulate_about_equilibrium(exact, c, x[-1] / 2, q0=amp * v + perp @ x[:-1],
                                            rtol=1e-12, atol=1e-15, dt_s=x[-1] / 2)
        return 1e3 * res.qd[-1]

    x = fsolve(half, [0.0, 0.0, 2 * math.pi / bb.omega_rad_s], xtol=1e-13)
    kappa_exact = (2 * math.pi / x[-1] / bb.omega_rad_s - 1) / wl**2
    assert bb.backbone_coefficient == pytest.approx(kappa_exact, rel=1e-2)
    assert abs(plain.backbone_coefficient / kappa_exact - 1) > 0.3
