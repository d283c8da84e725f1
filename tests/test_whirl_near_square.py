"""A nearly square arm in both planes: the anisotropic quartic energy, the one-to-one
modulation equations and the onset of whirling (docs/spatial.md).

1. The quartic bending energy with the twist condensed, derived by sympy from the section's
   rotation matrix (torsionally rigid) and by minimising over a free twist field (finite GJ),
   against `quartic_tensor`.
2. Multiple scales against the integrated model: the planar response (steady_state), the
   out-of-plane exponent of an isotropic arm (closed form -2 zeta omega), the whirl onset of a
   nearly square arm (Floquet multipliers of the planar orbit) and the growth or decay of an
   out-of-plane perturbation in a direct simulation on both sides of the onset.
3. The nonplanar fixed points: the polynomial root set against multi-start Newton.
"""

import numpy as np
import pytest
import sympy as sp

from fcrm import build_rom, load_config
from fcrm.errors import FcrmInputError
from fcrm.simulate import simulate, steady_state
from fcrm.whirl import build_spatial_rom, one_to_one, plane_split, whirl_multipliers
from fcrm.whirl._curvature import quartic_tensor
from fcrm.whirl._floquet import monodromy

NEAR_SQUARE = {"beam.section": "rect_tube", "beam.width": 0.0195, "beam.height": 0.02,
               "beam.wall": 0.0015, "beam.material": "aluminium_6061", "beam.length": 0.8,
               "payload.mass": 0.1, "damping.ratio": 0.003}
X, E = sp.symbols("x e", positive=True)
PHIS = [X**2, X**3 - X**2 / 3]  # shape functions of both planes on L = 1
QV, QW = [sp.Rational(3, 7), sp.Rational(-2, 5)], [sp.Rational(5, 9), sp.Rational(1, 4)]
DIN, DOUT = sp.Rational(7, 5), sp.Rational(11, 5)


def _trunc(f, order=4):
    """f (polynomial in E) without the powers of E above `order`."""
    f = sp.expand(f)
    return sum(f.coeff(E, k) * E**k for k in range(order + 1))


def _sin(a):  # a = O(E): the series to E^4 (standard)
    return _trunc(a - a**3 / 6)


def _cos(a):
    return _trunc(1 - a**2 / 2 + a**4 / 24)


def _rot(axis, a):
    c, s = _cos(a), _sin(a)
    m = {"z": [[c, -s, 0], [s, c, 0], [0, 0, 1]], "y": [[c, 0, s], [0, 1, 0], [-s, 0, c]],
         "x": [[1, 0, 0], [0, c, -s], [0, s, c]]}[axis]
    return sp.Matrix(m)


def _fields():
    v = E * sum(c * p for c, p in zip(QV, PHIS, strict=True))
    w = E * sum(c * p for c, p in zip(QW, PHIS, strict=True))
    return v, w


def _rigid_quartic_energy():
    """V4 of a torsionally rigid arm from R = Rz(psi) Ry(theta) Rx(phi), omega_x = 0 (the
    section frame follows the centre line without twisting), curvatures R^T R'."""
    v, w = _fields()
    vp, wp = sp.diff(v, X), sp.diff(w, X)
    # tangent (cos psi cos th, sin psi cos th, -sin th) = (1 + u', v', w'): asin series
    th = _trunc(-(wp + wp**3 / 6))
    z = _trunc(vp * (1 + wp**2 / 2))  # v' / cos th
    psi = _trunc(z + z**3 / 6)
    p, pd = sp.symbols("p pd")  # phi = E^2 P(x) and P'(x), solved for below
    rot = _rot("z", psi) * _rot("y", th) * _rot("x", E**2 * p)
    drot = sp.diff(rot, X) + sp.diff(rot, p) * pd  # phi(x) = E^2 P(x)
    k = (rot.T * drot).applyfunc(_trunc)
    assert sp.expand(rot[:, 0][1] - vp).coeff(E, 1) == 0  # the tangent's y part is v'
    twist_rate = sp.solve(sp.expand(k[2, 1]).coeff(E, 2), pd)[0]  # omega_x = 0
    p_x = sp.integrate(twist_rate, (X, 0, X))

    def sub(f):
        return _trunc(f.subs(pd, twist_rate).subs(p, p_x))

    k_eta, k_zeta = sub(k[0, 2]), sub(k[1, 0])
    assert sp.expand(k_eta.coeff(E, 1) + sp.diff(w, X, 2) / E) == 0
    dens = sp.expand(_trunc(DIN * k_eta**2 + DOUT * k_zeta**2) / 2).coeff(E, 4)
    return float(sp.integrate(dens, (X, 0, 1)))


def _condensed_twist_correction(gj):
    """Minimum over a free twist phi (a polynomial field: the exact minimiser is one) of
    int 1/2 GJ (phi' + v''w')^2 + (EI_out - EI_in) v''w'' phi, minus its GJ -> inf value."""
    v, w = _fields()
    wp, vpp, wpp = sp.diff(w, X) / E, sp.diff(v, X, 2) / E, sp.diff(w, X, 2) / E
    cs = sp.symbols("c1:7")
    phi = sum(c * X**j for j, c in enumerate(cs, start=1))
    energy = sp.integrate(sp.expand(gj / 2 * (sp.diff(phi, X) + vpp * wp) ** 2
                                    + (DOUT - DIN) * vpp * wpp * phi), (X, 0, 1))
    sol = sp.solve([sp.diff(energy, c) for c in cs], cs)
    rigid = sp.integrate(sp.expand((DOUT - DIN) * vpp * wpp * (-sp.integrate(
        (vpp * wp).subs(X, sp.Symbol("s")), (sp.Symbol("s"), 0, X)))), (X, 0, 1))
    return float(energy.subs(sol) - rigid)


def _poly_shapes(x, d):
    return np.array([np.polyval(np.polyder(c, d) if d else c, x)
                     for c in ([1, 0, 0], [1, -1 / 3, 0, 0])])


def _tensor_energy(gj):
    d = quartic_tensor(1.0, _poly_shapes, 2, float(DIN), float(DOUT), gj)
    q = np.array([float(c) for c in QW + QV])
    return 0.5 * float(np.einsum("abcd,a,b,c,d->", d, q, q, q, q))


def test_quartic_energy_from_the_section_rotation():
    assert abs(_tensor_energy(np.inf) / _rigid_quartic_energy() - 1) < 1e-12
    gj = 0.37
    assert abs((_tensor_energy(gj) - _tensor_energy(np.inf)) / _condensed_twist_correction(gj)
               - 1) < 1e-12


def _eq(**extra):
    return one_to_one(load_config(overrides=NEAR_SQUARE | extra))


def test_planar_response_and_isotropic_exponent():
    """The in-plane fixed point against the integrated planar model, to the order kept
    (relative O((w_tip / L)^2, a0 g / omega^2), here a few percent), and the out-of-plane
    exponent of a square arm: -2 zeta omega exactly (angular momentum decays)."""
    cfg = load_config(overrides=NEAR_SQUARE)
    eq, rom = one_to_one(cfg), build_rom(cfg, 1)
    f = 40.2
    for a0 in (252.0, 280.0):
        ms = 1e3 * abs(max(eq.planar_amplitudes(f, a0, 0), key=abs) * eq.tip_shape[0])
        st = steady_state(rom, f, a0, initial_tip_m=0.05)
        assert st.period_multiple == 2
        assert abs(ms / st.tip_amplitude_mm - 1) < 0.08, (ms, st.tip_amplitude_mm)
    sq = _eq(**{"beam.width": 0.02})
    w = sq.omega_rad_s[0]
    assert abs(sq.whirl_exponent(w / np.pi, 300.0) / (-2 * 0.003 * w) - 1) < 1e-9


def test_whirl_onset_against_floquet_and_simulation():
    """Out-of-plane softer by 2 % in frequency: the in-plane orbit whirls above an a0 that
    multiple scales and the Floquet multipliers of the integrated orbit put within 3 %; a
    small out-of-plane perturbation of the orbit, simulated in the full nonlinear model, is
    the monodromy matrix's prediction after 16 response periods (to 5 %): it decays below the
    onset and grows above it."""
    cfg = load_config(overrides=NEAR_SQUARE)
    f = 40.2
    onset = _eq().onset_a0(f, 400.0)
    assert onset is not None

    def mu(a0):
        r = whirl_multipliers(cfg, f, a0, modes=1, initial_tip_m=0.05)
        assert r["status"] == "ok" and r["period_multiple"] == 2
        return r

    lo, hi = 0.985 * onset, 1.03 * onset
    assert not mu(lo)["whirls"] and mu(hi)["whirls"]
    rom, rom3 = build_rom(cfg, 1), build_spatial_rom(cfg, 1)
    period, k = 2 / f, 16
    for a0, grows in ((lo, False), (1.08 * onset, True)):
        st = steady_state(rom, f, a0, initial_tip_m=0.05)
        q0, qd0 = st.final_state
        y0 = np.array([q0, 0.0, qd0, 0.0])
        _, p = monodromy(rom3, y0, period, f, a0, 0.0, 400)
        p_out = p[np.ix_([1, 3], [1, 3])]
        assert (max(abs(np.linalg.eigvals(p_out))) > 1) == grows
        d0 = np.array([1e-4 * q0, 0.0])
        sim = simulate(rom3, k * period, axial=(a0, f), q0=np.array([q0, d0[0]]),
                       qd0=np.array([qd0, d0[1]]), rtol=1e-11, dt_s=period / 100)
        i = int(np.argmin(np.abs(sim.t - k * period)))
        simulated = np.array([sim.q[i, 1], sim.qd[i, 1]])
        predicted = np.linalg.matrix_power(p_out, k) @ d0
        assert np.linalg.norm(simulated - predicted) < 0.05 * np.linalg.norm(predicted)
        _, v = plane_split(rom3, sim.q)
        if grows:
            assert np.abs(v[-100:]).max() > 2 * np.abs(v[:100]).max()


def test_nonplanar_fixed_points_none_missed():
    """The polynomial root set contains every fixed point multi-start Newton finds, and the
    nonplanar branch leaves the in-plane one at the onset (a pitchfork: |A_v| -> 0)."""
    eq = _eq()
    f = 40.2
    onset = eq.onset_a0(f, 400.0)
    for a0 in (1.001 * onset, 1.2 * onset, 300.0):
        pts = eq.fixed_points(f, a0)
        scale = max(np.abs(p["amplitudes"]).max() for p in pts)
        rng = np.random.default_rng(0)
        for _ in range(60):
            s = rng.normal(size=4) * scale * rng.uniform(0.1, 2.0)
            a = eq._newton(s, f, a0, scale)
            if a is None:
                continue
            assert any(np.allclose(np.abs(a), np.abs(p["amplitudes"]), rtol=1e-6,
                                   atol=1e-8 * scale) for p in pts), a
    near = [p for p in eq.fixed_points(f, 1.001 * onset) if p["kind"] == "nonplanar"]
    assert near
    small = min(near, key=lambda p: p["tip_amplitude_mm"][1])
    planar = [p for p in eq.fixed_points(f, 1.001 * onset) if p["kind"] == "planar_in"][0]
    assert small["tip_amplitude_mm"][1] < 0.1 * planar["tip_amplitude_mm"][0]


def test_bad_input():
    with pytest.raises(FcrmInputError, match="^beam.section: the first twist frequency"):
        one_to_one(load_config(overrides={
            "beam.section": "rect", "beam.width": 0.06, "beam.thickness": 0.001,
            "beam.material": "aluminium_6061", "beam.length": 0.5}))
    with pytest.raises(FcrmInputError, match="^mode: must be 1 to 1"):
        one_to_one(load_config(overrides=NEAR_SQUARE), mode=2)


def test_whirl_command_multiple_scales(capsys):
    import json

    from fcrm.cli import main

    sets = [x for k, v in NEAR_SQUARE.items() for x in ("--set", f"{k}={v}")]
    with pytest.raises(SystemExit) as ok:
        main(["whirl", *sets, "--omega", "40.0", "40.2", "2", "--a0", "250", "300", "2",
              "--method", "multiple-scales", "--json"])
    assert ok.value.code in (0, None)
    out = json.loads(capsys.readouterr().out)
    assert out["method"] == "multiple-scales" and [r[1] for r in out["whirls"]] == [False, True]
    for bad in (["--method", "nonsense"], ["--method", "multiple-scales", "--lateral"]):
        with pytest.raises(SystemExit) as exc:
            main(["whirl", *sets, "--omega", "40", "41", "2", "--a0", "250", "300", "2", *bad])
        err = capsys.readouterr().err
        assert exc.value.code == 2 and len(err.strip().splitlines()) == 1, err


@pytest.mark.heavy
def test_nonplanar_branch_meets_the_planar_one_at_the_whirl_onset():
    """Shooting continuation of the nonplanar orbits (started from multiple scales) against
    two independent results: the branch ends on the planar one (out-of-plane amplitude 0) at
    the frequency where the planar orbit's out-of-plane Floquet multiplier crosses 1, to
    0.01 % (the branch's points are interpolated); its orbit at 40.3 Hz is multiple scales'
    nonplanar fixed point to 2 % in both planes, and harmonic balance's (5 harmonics) is
    shooting's to 1e-5; all are unstable (away from the pitchfork,
    where the critical multiplier tends to 1)."""
    from scipy.optimize import brentq

    from fcrm.whirl import nonplanar_branch

    cfg = load_config(overrides=NEAR_SQUARE)
    a0 = 300.0
    onset = brentq(lambda f: whirl_multipliers(cfg, f, a0, modes=1, initial_tip_m=0.05)
                   ["max_multiplier"] - 1.0, 40.145, 40.2, xtol=1e-5)
    br = nonplanar_branch(cfg, a0, (40.14, 40.32), start_frequency_hz=40.3)
    assert abs(br.pitchfork_frequency_hz() / onset - 1) < 1e-4
    fp = [p for p in _eq().fixed_points(40.3, a0) if p["kind"] == "nonplanar"]
    i = int(np.argmin(np.abs(br.branch.parameter - 40.3)))
    assert abs(br.branch.parameter[i] - 40.3) < 1e-9
    got = np.array([br.branch.tip_amplitude_mm[i], br.out_of_plane_tip_amplitude_mm[i]])
    assert np.all(np.abs(got / fp[0]["tip_amplitude_mm"] - 1) < 0.02), got
    away = br.out_of_plane_tip_amplitude_mm > 10.0  # at the pitchfork |mu| -> 1 either side
    assert away.sum() > 10 and not br.branch.stable[away].any() and not fp[0]["stable"]
    # harmonic balance (5 harmonics, Hill's stability) on the same branch: the same orbits
    from fcrm.continuation import HarmonicBalance

    hb = nonplanar_branch(cfg, a0, (40.14, 40.32), start_frequency_hz=40.3,
                          method=HarmonicBalance(5))
    assert abs(hb.pitchfork_frequency_hz() / br.pitchfork_frequency_hz() - 1) < 1e-5
    j = int(np.argmin(np.abs(hb.branch.parameter - 40.3)))
    assert np.allclose([hb.branch.tip_amplitude_mm[j], hb.out_of_plane_tip_amplitude_mm[j]],
                       got, rtol=1e-5)
    far = hb.out_of_plane_tip_amplitude_mm > 10.0
    assert not hb.branch.stable[far].any()
    d = br.to_dict()
    assert d["pitchfork_frequency_hz"] == br.pitchfork_frequency_hz()
    assert br.to_xarray()["tip_amplitude"].dims == ("point", "plane")


def test_nonplanar_command(capsys):
    import json

    from fcrm.cli import main

    sets = [x for k, v in NEAR_SQUARE.items() for x in ("--set", f"{k}={v}")]
    with pytest.raises(SystemExit) as ok:
        main(["nonplanar", *sets, "--a0", "300", "--omega", "40.14", "40.2", "--json"])
    assert ok.value.code in (0, None)
    out = json.loads(capsys.readouterr().out)
    assert 40.14 < out["pitchfork_frequency_hz"] < 40.16
    with pytest.raises(SystemExit) as bad:
        main(["nonplanar", *sets, "--omega", "40.2", "40.3", "--start", "41"])
    assert bad.value.code == 2 and "--start" in capsys.readouterr().err
