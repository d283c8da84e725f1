"""The linear response to a base move of the arm in three dimensions with an offset payload,
against an independent 3D finite-element model (validation/spatial_fe.py: frame elements,
the payload as a rigid body) integrated by solve_ivp on its own modes; and without offset
against the planar model."""

import math
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import eigh

from fcrm import build_rom, load_config
from fcrm.errors import FcrmInputError
from fcrm.excitation import point_to_point
from fcrm.shaping.verify import RESIDUAL_PERIODS, linear_move_residual
from fcrm.whirl.coupled_move import coupled_move_response

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "validation"))
from load import load  # noqa: E402

_fe = load("spatial_fe")
ARM = {"beam.section": "rect_tube", "beam.width": 0.03, "beam.height": 0.02,
       "beam.wall": 0.002, "beam.material": "aluminium_6061", "beam.length": 0.5,
       "payload.mass": 0.3, "payload.offset_y": 0.025, "payload.offset_z": 0.015,
       "payload.inertia_xx": 2e-4, "payload.inertia_yy": 1.5e-4, "payload.inertia_zz": 1e-4,
       "model.planes": 2, "model.twist": True, "model.modes": 2, "damping.ratio": 0.02}
D, A = 0.1, 5.0  # a triangular move: 0.1 m at 5 m/s^2


def _fe_response(cfg, count, angle, axial, elements=32):
    """Tip (v, w, theta) half peak-to-peak [mm, mm, mrad] after the move, FE modes + solve_ivp."""
    beam = cfg.beam
    props = beam.properties()
    e, rho, g = beam.youngs_modulus, beam.density, beam.shear_modulus
    ke, me = _fe.element_matrices(beam.length / elements, e * props["area"],
                                  e * props["second_moment_out_of_plane"],
                                  e * props["second_moment"], g * props["torsion_constant"],
                                  rho * props["area"],
                                  rho * (props["second_moment"]
                                         + props["second_moment_out_of_plane"]))
    n = 6 * (elements + 1)
    k, m = np.zeros((n, n)), np.zeros((n, n))
    for el in range(elements):
        sl = slice(6 * el, 6 * el + 12)
        k[sl, sl] += ke
        m[sl, sl] += me
    m[-6:, -6:] += _fe.payload_mass(cfg)
    free = [i for i in range(6, n) if i % 6 != 0]
    r = np.zeros(n)  # the base's rigid translation
    if axial:
        r[0::6] = 1.0
    else:
        r[1::6], r[2::6] = math.sin(angle), math.cos(angle)
    w2, phi = eigh(k[np.ix_(free, free)], m[np.ix_(free, free)], subset_by_index=[0, count - 1])
    gam = phi.T @ (m[free] @ r)  # modal participation of the base acceleration
    w = np.sqrt(w2)
    th = math.sqrt(D / A)
    z = 0.02

    def rhs(t, y):
        acc = A if t < th else (-A if t < 2 * th else 0.0)
        eta, deta = y[:count], y[count:]
        return np.concatenate([deta, -2 * z * w * deta - w2 * eta - gam * acc])

    end = 2 * th + RESIDUAL_PERIODS * 2 * np.pi / w[0]
    s = solve_ivp(rhs, (0, end), np.zeros(2 * count), method="DOP853", rtol=1e-10,
                  atol=1e-13, t_eval=np.linspace(2 * th, end, 20001), max_step=th / 200)
    tipdofs = [free.index(n - 6 + j) for j in (1, 2, 3)]
    tip = phi[tipdofs] @ s.y[:count]
    return 1e3 * 0.5 * np.ptp(tip, axis=1)


@pytest.mark.parametrize("angle_deg, axial", [(0.0, False), (60.0, False), (0.0, True)])
def test_offset_payload_move_against_the_3d_finite_elements(angle_deg, axial):
    cfg = load_config(overrides=ARM)
    move = point_to_point(D, 1.01 * math.sqrt(D * A), A,
                          direction="axial" if axial else "lateral")
    r = coupled_move_response(cfg, move, angle_deg)
    count = len(r.frequencies_hz)
    fe = _fe_response(cfg, count, math.radians(angle_deg), axial)
    got = np.array([r.residual["v_mm"], r.residual["w_mm"], r.residual["theta_mrad"]])
    big = fe > 1e-3 * fe.max()
    assert np.all(np.abs(got[big] / fe[big] - 1) < 2e-3), (got, fe)  # measured <= 4.1e-4
    assert np.all(got[~big] < 2e-3 * fe.max())
    assert r.residual["theta_mrad"] > 1e-3 * max(r.residual["v_mm"], r.residual["w_mm"])


def test_without_offset_the_in_plane_response_is_the_planar_one():
    cfg = load_config(overrides={k: v for k, v in ARM.items() if not k.startswith("payload.")
                                 or k == "payload.mass"} | {"model.twist": False})
    move = point_to_point(D, 1.01 * math.sqrt(D * A), A, direction="lateral")
    r = coupled_move_response(cfg, move, 0.0, modes=2)
    planar = linear_move_residual(build_rom(cfg, 2), move)
    assert abs(r.residual["w_mm"] / planar - 1) < 5e-3  # both sample the peak: 0.3 % apart
    assert r.residual["v_mm"] < 1e-12 and r.residual["theta_mrad"] < 1e-12
    with pytest.raises(FcrmInputError, match="^motion"):
        from fcrm.excitation import axial
        coupled_move_response(cfg, axial(1.0, 10.0))


def test_coupled_move_command(capsys):
    import json

    from fcrm.cli import main

    sets = [x for k, v in ARM.items() for x in ("--set", f"{k}={v}")]
    with pytest.raises(SystemExit) as ok:
        main(["coupled-move", *sets, "--distance", "0.1", "--accel", "5", "--json"])
    assert ok.value.code in (0, None)
    out = json.loads(capsys.readouterr().out)
    assert out["residual"]["theta_mrad"] > 0 and len(out["kinds"]) == 6
    with pytest.raises(SystemExit) as bad:
        main(["coupled-move", *sets, "--distance", "-1"])
    assert bad.value.code == 2 and "--distance" in capsys.readouterr().err
