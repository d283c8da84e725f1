"""The built-in sweep quantities on the paper's arm, checked against a second method."""

from __future__ import annotations

import numpy as np
import pytest

from fcrm.config import load_config
from fcrm.rom import build_rom
from fcrm.sweep import OK, UNBOUNDED, error_messages, parse_spec, run_sweep


def sweep(tmp_path, name, axes, **q):
    s = parse_spec({"axes": axes, "quantity": {"name": name, **q}})
    res = run_sweep(s, tmp_path / f"{name}.zarr", executor="serial", progress=False)
    return res.open().load()


def test_critical_a0_is_the_floquet_threshold(tmp_path):
    zetas, masses = [0.005, 0.01, 0.02], [0.0, 0.05]
    ds = sweep(tmp_path, "critical_a0", {"damping.ratio": zetas, "payload.mass": masses}, mode=1)
    a0 = ds["critical_a0"].values
    assert (ds["error"].values == OK).all() and ds["critical_a0"].attrs["units"] == "m/s^2"
    # first order: a0_c = 4 zeta omega^2 M0/G is linear in zeta
    np.testing.assert_allclose(a0[1] / a0[0], 2.0, rtol=1e-12)
    np.testing.assert_allclose(a0[2] / a0[1], 2.0, rtol=1e-12)
    assert 15.0 < a0[1, 0] < 25.0  # ~20 m/s^2 for the paper arm, zeta = 0.01
    # second method: exact Floquet multipliers at Omega = 2 omega_1 straddle 1 around a0_c
    from fcrm.floquet import max_multiplier

    for j, m in enumerate(masses):
        cfg = load_config(overrides={"payload.mass": m, "damping.ratio": 0.01})
        rom = build_rom(cfg)
        f2 = 2 * rom.natural_frequencies[0] / (2 * np.pi)
        assert max_multiplier(rom, f2, 0.9 * a0[1, j]) < 1.0 < max_multiplier(rom, f2,
                                                                             1.1 * a0[1, j])


def test_max_multiplier_grid_matches_direct_calls(tmp_path):
    cfg = load_config()
    rom = build_rom(cfg)
    f1 = rom.natural_frequencies[0] / (2 * np.pi)
    freqs, amps = [1.5 * f1, 2 * f1], [5.0, 30.0]
    ds = sweep(tmp_path, "max_multiplier", {"excitation.axial_frequency": freqs,
                                            "excitation.axial_amplitude": amps})
    mm = ds["max_multiplier"].values
    from fcrm.floquet import max_multiplier

    for i, f in enumerate(freqs):
        for j, a in enumerate(amps):
            assert mm[i, j] == max_multiplier(rom, f, a)
    # inside the principal tongue only (a0 = 30 > a0_c ~ 20 at 2 f1)
    assert mm[1, 1] > 1.0 and mm[1, 0] < 1.0 and mm[0, 0] < 1.0


def test_steady_amplitude_matches_linear_solution(tmp_path):
    # small lateral forcing off resonance: the linear frequency-domain solution
    fl, al = [3.0, 10.0], 0.01
    s = parse_spec({"axes": {"excitation.lateral_frequency": fl},
                    "base": {"excitation.axial_amplitude": 0.0,
                             "excitation.lateral_amplitude": al},
                    "quantity": {"name": "steady_amplitude", "max_periods": 2000}})
    ds = run_sweep(s, tmp_path / "lin.zarr", executor="serial", progress=False).open().load()
    rom = build_rom(load_config())
    for i, f in enumerate(fl):
        w = 2 * np.pi * f
        q = np.linalg.solve(rom.stiffness - w**2 * rom.mass + 1j * w * rom.damping,
                            -rom.forcing * al)
        want = abs(rom.tip_shape @ q) * 1e3  # mm
        assert ds["error"].values[i] == OK
        np.testing.assert_allclose(ds["steady_amplitude"].values[i], want, rtol=2e-3)
    assert ds["steady_amplitude"].attrs["units"] == "mm"


def test_steady_amplitude_diverging_point_is_flagged(tmp_path):
    s = parse_spec({"axes": {"excitation.axial_amplitude": [4000.0]},
                    "base": {"excitation.axial_frequency": 14.17,
                             "excitation.lateral_amplitude": 0.0},
                    "quantity": {"name": "steady_amplitude", "max_periods": 400}})
    ds = run_sweep(s, tmp_path / "div.zarr", executor="serial", progress=False).open().load()
    assert ds["error"].values[0] == UNBOUNDED
    assert np.isnan(ds["steady_amplitude"].values[0])
    assert "unbounded" in error_messages(ds)[(0,)].lower()


@pytest.mark.parametrize("q, msg", [({"max_periods": 0}, "max_periods"),
                                    ({"initial_tip_m": "x"}, "initial_tip_m"),
                                    ({"mode": 1}, "unknown key")])
def test_steady_amplitude_params_validated(q, msg):
    from fcrm.errors import FcrmInputError

    with pytest.raises(FcrmInputError, match=msg):
        parse_spec({"axes": {"payload.mass": [0.0]},
                    "quantity": {"name": "steady_amplitude", **q}})
