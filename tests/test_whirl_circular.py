"""The circular whirl of an isotropic arm under a rotating base acceleration (docs/spatial.md):
the one-harmonic solution against an independent integration of the model, the roots against
the one-mode closed form, the cubic model against the geometrically exact elastica in the
rotating frame (validation/whirl_exact.py)."""

import json
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from fcrm import load_config
from fcrm.errors import FcrmInputError
from fcrm.whirl import build_spatial_rom, out_of_plane_forcing
from fcrm.whirl.circular import circular_whirl

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "validation"))
import whirl_exact as wx  # noqa: E402

ARM = wx.ARM


def _cfg(**extra):
    return load_config(overrides=ARM | extra)


def test_one_harmonic_whirl_is_the_integrated_steady_state():
    cfg = _cfg(**{"damping.ratio": 0.1})
    rom = build_spatial_rom(cfg, 2)
    w1 = float(rom.natural_frequencies[0])
    f_hz, a = 0.8 * w1 / (2 * np.pi), 250.0
    res = circular_whirl(cfg, f_hz, a, modes=2)
    assert np.isfinite(res.tip_radius_m[0]).sum() == 1  # below resonance: one root
    amp = res.amplitudes[0, 0]
    assert 0.03 < res.tip_radius_m[0, 0] < 0.1  # nonlinear: tip radius 4-12 % of L
    om, fz, fy = 2 * np.pi * f_hz, rom.forcing, out_of_plane_forcing(rom)
    n2 = rom.modes

    def rhs(t, y):  # the model's equations with both lateral channels, written out here
        q, qd = y[:n2], y[n2:]
        mass = rom.mass + np.einsum("mikl,i,k->ml", rom.inertia, q, q)
        force = (rom.damping @ qd + rom.stiffness @ q
                 + np.einsum("mjkl,j,k,l->m", rom.cubic, q, q, q)
                 + np.einsum("mikl,i,k,l->m", rom.inertia, q, qd, qd)
                 + a * np.cos(om * t) * fz + a * np.sin(om * t) * fy)
        return np.concatenate([qd, np.linalg.solve(mass, -force)])

    period = 2 * np.pi / om
    t_end = 20 * period  # the free transient decays as exp(-zeta w1 t) = exp(-15.7) ~ 2e-7
    t = t_end - period + np.linspace(0.0, period, 41)
    sol = solve_ivp(rhs, (0.0, t_end), np.zeros(2 * n2), method="DOP853", rtol=1e-10,
                    atol=1e-13, t_eval=t)
    z = amp[None, :] * np.exp(1j * om * t)[:, None]
    pred = np.concatenate([z.real, z.imag], axis=1)
    err = np.max(abs(sol.y[:n2].T - pred)) / np.max(abs(pred))
    assert err < 1e-6
    tip = np.hypot(sol.y[:n2].T @ rom.tip_shape,
                   sol.y[:n2].T @ np.asarray(rom.meta["out_of_plane_tip_shape"]))
    np.testing.assert_allclose(tip, res.tip_radius_m[0, 0], rtol=1e-6)
    assert res.stable[0, 0] == 1.0


def test_roots_and_stability_against_the_one_mode_closed_form():
    cfg = _cfg(**{"damping.ratio": 0.0})
    rom = build_spatial_rom(cfg, 1)
    w, k3, f, tip = (rom.natural_frequencies[0], rom.cubic[0, 0, 0, 0], rom.forcing[0],
                     rom.tip_shape[0])
    om, a = 1.01 * w, 0.5
    # undamped, one mode: (w^2 - Om^2) A + k3 A^3 = -f a, A real (signed)
    amps = np.roots([k3, 0.0, w**2 - om**2, f * a])
    expect = np.sort(abs(amps[abs(amps.imag) < 1e-12].real) * tip)
    assert len(expect) == 3
    res = circular_whirl(cfg, om / (2 * np.pi), a, modes=1, max_tip_radius_m=0.4)
    np.testing.assert_allclose(res.tip_radius_m[0], expect, rtol=1e-9)
    # with small damping the Duffing picture: the middle root (a saddle) unstable
    res = circular_whirl(_cfg(**{"damping.ratio": 1e-4}), om / (2 * np.pi), a, modes=1,
                         max_tip_radius_m=0.4)
    assert res.stable[0].tolist() == [1.0, 0.0, 1.0]
    np.testing.assert_allclose(res.tip_radius_m[0], expect, rtol=2e-2)
    d = res.to_dict()
    json.dumps(d)
    assert d["stable"][0] == [True, False, True]
    assert res.to_xarray()["tip_radius"].shape == (1, 3)


def test_static_limit_is_bisshopp_drucker():
    shot, quadrature = wx.static_check(1.0)
    assert abs(shot - quadrature) < 1e-9
    assert abs(quadrature - 0.30172) < 1e-5  # Bisshopp & Drucker (1945), PL^2/EI = 1


@pytest.mark.parametrize("extra", [{}, {"payload.rotary_inertia": 1e-3,
                                        "payload.inertia_zz": 1e-3}])
def test_cubic_model_against_the_exact_elastica(extra):
    cfg = _cfg(**extra, **{"damping.ratio": 0.0})
    arm = wx.Arm.from_config(cfg)
    w1 = wx._linear_first(arm)
    rom = build_spatial_rom(cfg, 4)
    assert abs(rom.natural_frequencies[0] / w1 - 1) < 1e-6  # the linear limit agrees
    om = 0.5 * w1
    rows = {round(r[0], 2): r[4] for r in wx.compare(cfg, om, [0.1, 0.2, 0.3])}
    # the cubic model is exact to third order: its error grows like (w/L)^4
    assert 12.0 < rows[0.2] / rows[0.1] < 18.0
    assert 0.0 < rows[0.1] < 3e-4 and rows[0.3] < 0.015


def test_bad_input_is_one_line():
    with pytest.raises(FcrmInputError, match="beam.section: a circular whirl needs an isotropic"):
        circular_whirl(_cfg(**{"beam.width": 0.03}), 10.0, 1.0, modes=1)
    with pytest.raises(FcrmInputError, match="accel_m_s2"):
        circular_whirl(_cfg(), 10.0, -1.0, modes=1)
    with pytest.raises(FcrmInputError, match="frequency_hz"):
        circular_whirl(_cfg(), [10.0, 0.0], 1.0, modes=1)
