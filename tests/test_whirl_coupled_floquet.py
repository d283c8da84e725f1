"""The Floquet chart of the linearised arm in three dimensions with an offset payload: its
parametric matrix against an independent 3D frame-element model with the geometric stiffness
of the axial inertial load and the payload's second-order axial position, both charted by
fcrm.floquet; centred, the planar model's."""

import sys
from pathlib import Path

import numpy as np
from scipy.linalg import eigh

from fcrm import build_rom, load_config
from fcrm.floquet import max_multiplier_grid
from fcrm.rom_types import ReducedOrderModel
from fcrm.whirl.coupled_floquet import coupled_linear_rom

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "validation"))
from load import load  # noqa: E402
from test_whirl_coupled_move import ARM as _MOVE_ARM  # noqa: E402

_fe = load("spatial_fe")
# the arm of the move test (30 x 20 tube, 0.3 kg payload offset 25 / 15 mm), lighter damped
ARM = _MOVE_ARM | {"damping.ratio": 0.002}


def _hermite_slopes(h, s):
    """d/dx of the cubic Hermite functions at s in [0, 1] of an element of length h."""
    return np.array([(-6 * s + 6 * s * s) / h, 1 - 4 * s + 3 * s * s,
                     (6 * s - 6 * s * s) / h, -2 * s + 3 * s * s])


def _fe_rom(cfg, count, elements=48):
    """The FE arm's lowest `count` modes as a linear ReducedOrderModel: K, M from
    validation/spatial_fe.py, G = int N(x) (v'^2 + w'^2) by 3-point Gauss per element (exact)
    plus the payload's -m Hessian of theta_x (e_z theta_z + e_y theta_y) at the tip."""
    beam, p = cfg.beam, cfg.payload
    props = beam.properties()
    e, rho, gm = beam.youngs_modulus, beam.density, beam.shear_modulus
    L, h = beam.length, beam.length / elements
    ke, me = _fe.element_matrices(h, e * props["area"], e * props["second_moment_out_of_plane"],
                                  e * props["second_moment"], gm * props["torsion_constant"],
                                  rho * props["area"],
                                  rho * (props["second_moment"]
                                         + props["second_moment_out_of_plane"]))
    n = 6 * (elements + 1)
    k, m, g = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n))
    gs, gw = np.polynomial.legendre.leggauss(3)
    flip = np.diag([1.0, -1.0, 1.0, -1.0])  # theta_y = -w'
    for el in range(elements):
        sl = slice(6 * el, 6 * el + 12)
        k[sl, sl] += ke
        m[sl, sl] += me
        kg = np.zeros((4, 4))
        for s, wt in zip(0.5 * (gs + 1), 0.5 * gw, strict=True):
            x = (el + s) * h
            d = _hermite_slopes(h, s)
            kg += wt * h * (rho * props["area"] * (L - x) + p.mass) * np.outer(d, d)
        for idx, t in (([1, 5, 7, 11], np.eye(4)), ([2, 4, 8, 10], flip)):
            ix = np.ix_([6 * el + i for i in idx], [6 * el + i for i in idx])
            g[ix] += t @ kg @ t
    m[-6:, -6:] += _fe.payload_mass(cfg)
    tx, ty, tz = n - 3, n - 2, n - 1  # theta_x, theta_y, theta_z of the tip node
    g[tx, tz] = g[tz, tx] = g[tx, tz] - p.mass * p.offset_z
    g[tx, ty] = g[ty, tx] = g[tx, ty] - p.mass * p.offset_y
    free = [i for i in range(6, n) if i % 6 != 0]
    w2, phi = eigh(k[np.ix_(free, free)], m[np.ix_(free, free)], subset_by_index=[0, count - 1])
    gmod = phi.T @ g[np.ix_(free, free)] @ phi
    w = np.sqrt(w2)
    z = 0.002
    return ReducedOrderModel(mass=np.eye(count), damping=np.diag(2 * z * w),
                             stiffness=np.diag(w2), parametric=gmod, forcing=np.zeros(count),
                             cubic=np.zeros((count,) * 4), inertia=np.zeros((count,) * 4),
                             tip_shape=np.zeros(count), length=L, natural_frequencies=w,
                             damping_ratios=np.full(count, z))


def test_offset_payload_chart_against_the_3d_finite_elements():
    cfg = load_config(overrides=ARM)
    rom = coupled_linear_rom(cfg)
    fe = _fe_rom(cfg, rom.modes)
    f = rom.natural_frequencies / (2 * np.pi)
    assert np.allclose(f, fe.natural_frequencies / (2 * np.pi), rtol=1e-4)
    # the parametric matrix in the modal basis: equal up to each mode's sign
    s = np.sign(np.diag(rom.parametric) * np.diag(fe.parametric))
    assert np.all(s > 0)
    scale = np.sqrt(np.outer(np.diag(rom.stiffness), np.diag(rom.stiffness)))
    off = np.abs(rom.parametric) / scale > 1e-3 * np.abs(np.diag(rom.parametric)
                                                         / np.diag(rom.stiffness)).max()
    ratio = np.abs(rom.parametric[off]) / np.abs(fe.parametric[off])
    assert np.all(np.abs(ratio - 1) < 1e-4), ratio  # measured 3.4e-6
    # the chart at the principal tongue of mode 1 and the combination tongue of the two coupled
    # modes 3 and 4 (bending-twist, coupled parametrically only by the offset)
    freqs = [2 * f[0], f[2] + f[3]]
    a0 = np.array([0.0, 2000.0, 20000.0, 60000.0])
    mu, mu_fe = max_multiplier_grid(rom, freqs, a0), max_multiplier_grid(fe, freqs, a0)
    assert mu[1, -1] > 1.0  # the combination tongue opens
    assert np.allclose(mu, mu_fe, rtol=1e-5), (mu, mu_fe)  # measured 4e-7


def test_centred_payload_is_the_planar_model():
    cfg = load_config(overrides={k: v for k, v in ARM.items() if not k.startswith("payload.")
                                 or k == "payload.mass"} | {"model.twist": False})
    rom = coupled_linear_rom(cfg, 4)
    planar = build_rom(cfg, 2)
    in_plane = [i for i, k in enumerate(rom.meta["kinds"]) if k == "bending_in"]
    g = rom.parametric[np.ix_(in_plane, in_plane)]
    sign = np.sign(np.diag(g))
    assert np.allclose(np.abs(g), np.abs(planar.parametric), rtol=1e-8, atol=1e-10)
    assert np.all(sign > 0)
    out = [i for i, k in enumerate(rom.meta["kinds"]) if k == "bending_out"]
    assert np.allclose(rom.parametric[np.ix_(in_plane, out)], 0.0, atol=1e-9)
    # no combination tongue between the planes: the offset-free chart at f1_in + f1_out
    f = rom.natural_frequencies / (2 * np.pi)
    mu = max_multiplier_grid(rom, [f[in_plane[0]] + f[out[0]]], [0.0, 5000.0])
    assert mu[0, 1] < 1.0


def test_floquet_command_charts_the_coupled_modes(capsys):
    import json

    import pytest

    from fcrm.cli import main

    sets = [x for k, v in ARM.items() for x in ("--set", f"{k}={v}")]
    with pytest.raises(SystemExit) as ok:
        main(["floquet", *sets, "--omega", "700", "740", "41", "--a0", "0", "5000", "11",
              "--json"])
    assert ok.value.code in (0, None)
    out = json.loads(capsys.readouterr().out)
    assert out["coupled"] and "coupled" in out["mode_kinds"]
    assert any(r["kind"].startswith("combination") for r in out["regions"])
