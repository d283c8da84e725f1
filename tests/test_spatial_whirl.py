"""The nonlinear model of an isotropic arm in both planes and its whirling (docs/spatial.md).

1. The 2-plane Lagrangian (inextensible, cubic order, base motion in x, y, z) derived by sympy
   for two shape functions per plane, against the code's tensors.
2. With v = 0 the in-plane block is the planar model; the planar subspace is invariant.
3. Whirl: the out-of-plane Floquet multipliers of planar orbits against direct simulation.
"""

import numpy as np
import pytest
import sympy as sp

from fcrm import build_rom, load_config
from fcrm.errors import FcrmInputError
from fcrm.quadrature import composite_gauss
from fcrm.rom import galerkin_tensors
from fcrm.simulate import simulate, steady_state
from fcrm.whirl import build_spatial_rom, plane_split, whirl_multipliers
from fcrm.whirl.rom3d import spatial_tensors

X, T = sp.symbols("x t", real=True)
RHOA, EI, MT, JT = sp.Rational(13, 10), sp.Rational(7, 5), sp.Rational(3, 10), sp.Rational(1, 20)
PHIS = [X**2, X**3 - X**2 / 3]
SQUARE = {"beam.section": "rect_tube", "beam.width": 0.02, "beam.height": 0.02,
          "beam.wall": 0.0015, "beam.material": "aluminium_6061", "beam.length": 0.8,
          "payload.mass": 0.1}


def _xint(expr, upper):
    """int_0^upper of a polynomial in X (upper: 1 or the symbol X)."""
    poly = sp.Poly(sp.expand(expr), X)
    return poly.integrate().as_expr().subs(X, upper) - poly.integrate().as_expr().subs(X, 0)


def _lagrange_equations():
    """Lagrange's equations with q, q', q'' and the base velocities V and accelerations A as
    plain symbols: d/dt F = F_q q' + F_q' q'' + F_V A."""
    n = len(PHIS)
    q = sp.symbols(f"qw0:{n} qv0:{n}", real=True)
    qd = sp.symbols(f"dw0:{n} dv0:{n}", real=True)
    qdd = sp.symbols(f"aw0:{n} av0:{n}", real=True)
    vel = sp.symbols("Vx Vy Vz", real=True)
    acc = sp.symbols("Ax Ay Az", real=True)

    def field(c):
        return sum(p * ci for p, ci in zip(PHIS, c, strict=True))

    w, v, wd, vd = field(q[:n]), field(q[n:]), field(qd[:n]), field(qd[n:])
    wx, vx, wdx, vdx = (sp.diff(f, X) for f in (w, v, wd, vd))
    ud = -_xint(wx * wdx + vx * vdx, X)  # u = -1/2 int (v'^2 + w'^2)
    vel2 = (vel[0] + ud) ** 2 + (vel[1] + vd) ** 2 + (vel[2] + wd) ** 2
    tkin = sp.Rational(1, 2) * RHOA * _xint(vel2, 1) + sp.Rational(1, 2) * MT * vel2.subs(X, 1)
    # tip tangent (1 + u', v', w'): |t_dot|^2 to quartic order in the Lagrangian
    sv, sw, dsv, dsw = (f.subs(X, 1) for f in (vx, wx, vdx, wdx))
    tkin += sp.Rational(1, 2) * JT * (dsv**2 + dsw**2 + (sv * dsv + sw * dsw) ** 2)
    wxx, vxx = sp.diff(w, X, 2), sp.diff(v, X, 2)
    kappa2 = vxx**2 + wxx**2 + (vx * vxx + wx * wxx) ** 2
    lag = sp.expand(tkin - sp.Rational(1, 2) * EI * _xint(kappa2, 1))
    eqs = []
    for i in range(2 * n):
        p = sp.diff(lag, qd[i])
        dt = (sum(sp.diff(p, q[j]) * qd[j] + sp.diff(p, qd[j]) * qdd[j] for j in range(2 * n))
              + sum(sp.diff(p, vel[j]) * acc[j] for j in range(3)))
        eqs.append(sp.lambdify(q + qd + qdd + vel + acc, dt - sp.diff(lag, q[i]), "math"))
    return eqs


def _code_tensors():
    panels, order = 2, 16
    x, w = composite_gauss(1.0, panels, order)
    val = [np.array([np.broadcast_to(sp.lambdify(X, sp.diff(p, X, d), "numpy")(x), x.shape)
                     for p in PHIS]) for d in range(3)]
    t0 = np.array([float(p.subs(X, 1)) for p in PHIS])
    t1 = np.array([float(sp.diff(p, X).subs(X, 1)) for p in PHIS])
    c = galerkin_tensors(x, w, *val, t0, t1, length=1.0, mass_per_length=float(RHOA),
                         bending_stiffness=float(EI), tip_mass=float(MT),
                         tip_rotary_inertia=float(JT), panels=panels, order=order)
    c["damping"] = np.zeros_like(c["mass"])
    d1 = float(EI) * np.einsum("aq,bq,cq,dq,q->abcd", val[1], val[2], val[1], val[2], w)
    return spatial_tensors(c, d1)


def test_symbolic_two_plane_lagrangian_matches_tensors():
    eqs = _lagrange_equations()
    c = _code_tensors()
    n2 = 2 * len(PHIS)
    fy = np.concatenate([np.zeros(n2 // 2), c["forcing"][: n2 // 2]])
    rng = np.random.default_rng(5)
    for _ in range(4):
        qv, qd, qdd = rng.normal(size=(3, n2)) * 0.6
        base = rng.normal(size=6)  # base velocities (must drop out) and accelerations
        sym = [e(*qv, *qd, *qdd, *base) for e in eqs]
        ax, ay, az = base[3:]
        mq = c["mass"] + np.einsum("mikl,i,k->ml", c["inertia"], qv, qv)
        code = (mq @ qdd + c["stiffness"] @ qv - ax * c["parametric"] @ qv
                + az * c["forcing"] + ay * fy
                + np.einsum("mjkl,j,k,l->m", c["cubic"], qv, qv, qv)
                + np.einsum("mikl,i,k,l->m", c["inertia"], qv, qd, qd))
        np.testing.assert_allclose(code, sym, rtol=1e-10, atol=1e-10)


def _square(**extra):
    return load_config(overrides=SQUARE | {"damping.ratio": 0.003} | extra)


def test_in_plane_block_is_the_planar_model_and_bad_input():
    cfg = _square()
    rom, rom3 = build_rom(cfg, 3), build_spatial_rom(cfg, 3)
    n = 3
    for name in ("mass", "damping", "stiffness", "parametric"):
        a = getattr(rom3, name)
        np.testing.assert_allclose(a[:n, :n], getattr(rom, name), rtol=1e-12, atol=0)
        np.testing.assert_allclose(a[n:, n:], getattr(rom, name), rtol=1e-12, atol=0)
        assert not a[:n, n:].any()
    for name in ("cubic", "inertia"):
        a, b = getattr(rom3, name)[:n, :n, :n, :n], getattr(rom, name)
        assert np.abs(a - b).max() <= 1e-12 * np.abs(b).max()
    np.testing.assert_array_equal(rom3.forcing[:n], rom.forcing)
    for bad, key in (({"beam.section": "rect", "beam.width": 0.03, "beam.thickness": 0.004},
                      "beam.section"), ({"payload.offset_y": 0.01}, "payload.offset_y"),
                     ({"payload.inertia_xx": 1e-5}, "payload.inertia_xx"),
                     ({"payload.inertia_zz": 1e-5}, "payload.inertia_zz")):
        with pytest.raises(FcrmInputError, match=key):
            build_spatial_rom(load_config(overrides=SQUARE | bad), 1)


def test_planar_subspace_is_invariant():
    cfg = _square()
    rom, rom3 = build_rom(cfg, 2), build_spatial_rom(cfg, 2)
    f1 = rom.natural_frequencies_hz[0]
    q0 = np.array([0.02, 0.001])
    kw = dict(axial=(300.0, 2 * f1), lateral=(1.0, f1), rtol=1e-10)
    r2 = simulate(rom, 10 / f1, q0=q0, qd0=np.zeros(2), **kw)
    r3 = simulate(rom3, 10 / f1, q0=np.r_[q0, 0, 0], qd0=np.zeros(4), **kw)
    assert r3.bounded and not r3.q[:, 2:].any()
    np.testing.assert_allclose(r3.q[:, :2], r2.q, rtol=0, atol=1e-9 * np.abs(r2.q).max())


def _minor_axis(w, v):
    """Minor half-axis [m] of the tip's path (w, v) over a stretch: 0 for planar motion."""
    return float(np.linalg.svd(np.column_stack([w - w.mean(), v - v.mean()]),
                               compute_uv=False)[-1] * np.sqrt(2 / len(w)))


def test_whirl_multipliers_against_simulation():
    """One mode per plane: by the symmetry about the arm's axis the out-of-plane multipliers
    of a planar orbit under axial excitation are 1 (the rotated orbit) and exp(-2 zeta w T_r)
    (the angular momentum about the axis decays at 2 zeta w, Noether); a small whirling
    perturbation of the orbit, simulated in the full nonlinear model, decays at the rate of
    the computed multiplier."""
    excitation = "axial"
    cfg = _square()
    rom = build_rom(cfg, 1)
    f1, w1 = rom.natural_frequencies_hz[0], rom.natural_frequencies[0]
    f, a = (2 * f1, 300.0) if excitation == "axial" else (f1, 5.0)
    r = whirl_multipliers(cfg, f, a, excitation=excitation, modes=1)
    assert r["status"] == "ok" and r["planar_tip_amplitude_mm"] > 10 and not r["whirls"]
    period = r["period_multiple"] / f
    if excitation == "axial":
        assert abs(r["neutral_multiplier"] - 1) < 1e-7
        assert abs(r["max_multiplier"] - np.exp(-2 * 0.003 * w1 * period)) < 1e-7
    # the orbit plus a small out-of-plane velocity (a whirl): its minor axis over time
    st = steady_state(rom, f, *((a, 0.0) if excitation == "axial" else (0.0, a)))
    rom3 = build_spatial_rom(cfg, 1)
    q0, qd0 = st.final_state
    eps = 1e-4 * abs(q0) * w1 + 1e-4 * abs(qd0)
    k = 12
    sim = simulate(rom3, (k + 1) * period, axial=(a, f) if excitation == "axial" else None,
                   lateral=(a, f) if excitation == "lateral" else None,
                   q0=np.array([q0, 0.0]), qd0=np.array([qd0, eps]), rtol=1e-11,
                   dt_s=period / 100)
    w, v = plane_split(rom3, sim.q)
    m0, m1 = _minor_axis(w[:100], v[:100]), _minor_axis(w[-100:], v[-100:])
    predicted = r["max_multiplier"] ** k
    assert abs(m1 / m0 / predicted - 1) < 0.05, (m1 / m0, predicted)
