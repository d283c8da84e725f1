"""model.kinematics = "exact" through every time-domain analysis (issue 12, item 4):
fcrm.models.build_model, fcrm.simulate (simulate / steady_state / frequency_sweep), the CLI,
the sweep quantity steady_amplitude and shooting continuation.

Reference values are independent of the wiring under test: the exact model's own Newton
shooting (fcrm.exact.steady_exact: adaptive DOPRI5 period map), the multiple-scales
amplitude and the linear frequency-domain solution of the cubic model, Hill's method (harmonic
balance) for the branch point, Liouville's formula for the monodromy determinant, and the
converged corotational FE amplitude of docs/exact.md.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from fcrm.config import load_config
from fcrm.errors import FcrmInputError
from fcrm.exact import ExactModel, steady_exact
from fcrm.models import build_model
from fcrm.perturbation import critical_a0
from fcrm.perturbation import steady_amplitude as ms_amplitude
from fcrm.rom_types import ReducedOrderModel
from fcrm.simulate import frequency_sweep, point_to_point, simulate, steady_state

EXACT = {"model.kinematics": "exact"}
BASE1 = {"payload.mass": 0.05, "model.modes": 1, "damping.ratio": 0.01}
# the tests use N = 1 or N = 3 only: the cubic kernels compile once per N


def _pair(**over):
    cfg = load_config(overrides={"payload.mass": 0.05, "model.modes": 3, **over})
    return build_model(cfg), build_model(cfg.with_overrides(EXACT))


@pytest.fixture(scope="module")
def one_mode():
    """N = 1, m_t = 0.05 kg, zeta = 0.01: (cfg, cubic, exact, f1 [Hz], a0 = 1.1 a_c)."""
    cfg = load_config(overrides=BASE1)
    cu, ex = build_model(cfg), build_model(cfg.with_overrides(EXACT))
    return cfg, cu, ex, cu.natural_frequencies_hz[0], 1.1 * critical_a0(cu, 1)


@pytest.fixture(scope="module")
def orbit(one_mode):
    """The exact 2T orbit at Omega = 2 omega_1, a0 = 1.1 a_c (~0.4 L) by Newton shooting."""
    _, _, ex, f1, a0 = one_mode
    se = steady_exact(ex, axial=(a0, 2 * f1), q0=[0.16 / ex.tip_shape[0]], settle_periods=400)
    assert se.bounded and se.residual < 1e-9
    return se


def test_build_model_by_kinematics():
    cfg = load_config(overrides={"payload.mass": 0.05, "model.modes": 2})
    cu, ex = build_model(cfg), build_model(cfg.with_overrides(EXACT))
    assert isinstance(cu, ReducedOrderModel) and isinstance(ex, ExactModel)
    assert build_model(cfg, modes=3).modes == 3 and ex.modes == 2
    np.testing.assert_allclose(ex.natural_frequencies, cu.natural_frequencies, rtol=1e-12)
    np.testing.assert_allclose(ex.tip_shape, cu.tip_shape, rtol=1e-12)
    with pytest.raises(FcrmInputError, match="kinematics"):
        load_config(overrides={"model.kinematics": "quadratic"})


@pytest.mark.heavy
def test_small_amplitude_mode2_steady_state_agrees():
    # principal parametric resonance of mode 2 (zeta = 0.008, a0 = 1.1 a_c): a ~2.4 mm
    # (0.006 L) orbit whose backbone shift kappa_2 (w/L)^2 ~ 4e-3 exceeds mode 1's at 0.05 L.
    # zeta = 0.008 rather than 0.002: the transient (~1/zeta periods) is 4x shorter
    cu, ex = _pair(**{"damping.ratio": 0.008})
    f2 = cu.natural_frequencies_hz[1]
    a0 = 1.1 * critical_a0(cu, 2)
    amp = {}
    for name, m in (("cubic", cu), ("exact", ex)):
        q0 = np.array([0.0, 1e-3 / m.tip_shape[1], 0.0])
        st = steady_state(m, 2 * f2, a0, q0=q0, method="rk4", samples_per_period=30,
                          max_periods=20000)
        assert st.converged and st.period_multiple == 2 and st.warning is None
        amp[name] = st.tip_amplitude_mm
    assert abs(amp["exact"] / amp["cubic"] - 1) < 5e-3  # measured 3.7e-4
    # second method: first-order multiple scales of the cubic model
    assert abs(amp["exact"] / ms_amplitude(cu, 2, 2 * f2, a0) - 1) < 1e-2


def test_small_amplitude_mode1_branch_agrees():
    # mode 1, zeta = 0.002, a0 = 1.5 a_c: the stable branch born at the lower tongue boundary,
    # continued (shooting) to ~0.07 L in both models and compared at the same frequency
    from fcrm.continuation import PalcOptions, Shooting, continuation_diagram

    cfg = load_config(overrides={**BASE1, "damping.ratio": 0.002})
    cu, ex = build_model(cfg), build_model(cfg.with_overrides(EXACT))
    f1 = cu.natural_frequencies_hz[0]
    a0 = 1.5 * critical_a0(cu, 1)
    f_lo = 2 * f1 - 2 * np.sqrt(1.5**2 - 1) * 0.002 * f1  # first-order tongue boundary
    br = {}
    for name, m in (("cubic", cu), ("exact", ex)):
        res = continuation_diagram(m, Shooting(), "excitation.axial_frequency",
                                   (f_lo - 0.004, f_lo + 0.003), amplitude_m_s2=a0, n_scan=11,
                                   max_tip_mm=25.0, options=PalcOptions(ds0=0.05, ds_max=0.3))
        assert [b.kind for b in res.branches] == ["trivial", "periodic"]
        br[name] = res
    # the linearisations coincide: same branch point (FD monodromy vs variational equations)
    bp = [r.special_points[0].parameter for r in (br["cubic"], br["exact"])]
    assert abs(bp[1] - bp[0]) < 1e-9 * bp[0]
    bc, be = br["cubic"].branches[1], br["exact"].branches[1]
    assert bc.stable.all() and be.stable.all()
    lam, ac = bc.parameter[-1], bc.tip_amplitude_mm[-1]
    assert 0.05 < ac / (1e3 * cu.length) < 0.1
    i = np.argsort(be.parameter)  # a^2 is linear in the frequency near the bifurcation
    ae = np.sqrt(np.interp(lam, be.parameter[i], be.tip_amplitude_mm[i] ** 2))
    assert abs(ae / ac - 1) < 5e-3  # measured -4.5e-4


def test_large_amplitude_differs_as_documented():
    # docs/exact.md: zeta = 0.01, a0 = 1.1 x threshold, N = 3 with stiffness-proportional
    # damping: converged FE 160.85 mm, cubic model +11 %
    w = _pair()[0].natural_frequencies
    cu, ex = _pair(**{"damping.ratio": tuple(0.01 * w / w[0])})
    a0 = 1.1 * critical_a0(cu, 1)
    f = 2 * cu.natural_frequencies_hz[0]
    st = {m: steady_state(mod, f, a0, initial_tip_m=0.16, method="rk4")
          for m, mod in (("cubic", cu), ("exact", ex))}
    assert all(s.converged and s.period_multiple == 2 for s in st.values())
    amp_c, amp_e = st["cubic"].tip_amplitude_mm, st["exact"].tip_amplitude_mm
    assert abs(amp_e / 160.85 - 1) < 1e-2  # measured +0.1 %
    assert 0.05 < amp_c / amp_e - 1 < 0.2  # cubic overestimates; measured +11.6 %
    assert st["exact"].warning is None and "cubic" in st["cubic"].warning
    # the exact Newton-shooting orbit from the end state (independent integrator)
    y = st["exact"].final_state
    se = steady_exact(ex, axial=(a0, f), q0=y[:3], qd0=y[3:], settle_periods=0)
    assert abs(se.tip_amplitude_mm / amp_e - 1) < 1e-3


def test_steady_state_and_sweep_match_newton_shooting(one_mode, orbit):
    _, cu, ex, f1, a0 = one_mode
    for method in ("dopri5", "rk4"):
        st = steady_state(ex, 2 * f1, a0, initial_tip_m=0.16, method=method)
        assert st.converged and st.period_multiple == 2
        assert abs(st.tip_amplitude_mm / orbit.tip_amplitude_mm - 1) < 1e-4
    f = np.array([2 * f1, 2 * f1 + 0.02])
    sw = frequency_sweep(ex, f, a0, direction="up", initial_tip_m=0.16, max_periods=3000)
    assert sw.bounded.all() and sw.converged.all() and sw.warning is None
    se2 = steady_exact(ex, axial=(a0, f[1]), q0=orbit.state[:1], qd0=orbit.state[1:],
                       settle_periods=0)
    np.testing.assert_allclose(sw.branch("up"), [orbit.tip_amplitude_mm,
                                                 se2.tip_amplitude_mm], rtol=1e-3)


def test_lateral_forcing_matches_linear_solution():
    cfg = load_config(overrides={"model.modes": 3, **EXACT})
    ex, cu = build_model(cfg), build_model(cfg.with_overrides({"model.kinematics": "cubic"}))
    fl, al = 3.0, 0.01
    st = steady_state(ex, fl, 0.0, lateral_amplitude_m_s2=al, initial_tip_m=0.0,
                      max_periods=2000)
    w = 2 * np.pi * fl
    q = np.linalg.solve(cu.stiffness - w**2 * cu.mass + 1j * w * cu.damping, -cu.forcing * al)
    assert st.converged and st.period_multiple == 1
    assert abs(st.tip_amplitude_mm / (1e3 * abs(cu.tip_shape @ q)) - 1) < 2e-3


def test_simulate_result_fields(one_mode):
    _, _, ex, f1, a0 = one_mode
    r = simulate(ex, 0.5, axial=(3 * a0, 2 * f1), initial_tip_m=0.2, dt_s=2e-4, rtol=1e-11)
    assert r.bounded and r.status == "ok" and r.q.shape == (r.t.size, 1)
    assert abs(r.tip_deflection_m[0] - 0.2) < 1e-9  # exact y(L) of the initial state
    y = np.array([ex.tip(q)[0] for q in r.q[::50]])
    np.testing.assert_allclose(r.tip_deflection_m[::50], y, atol=1e-15)
    # tip acceleration: exact d2 y(L)/dt2 vs second differences of the dense output
    fd = (r.tip_deflection_m[2:] - 2 * r.tip_deflection_m[1:-1] + r.tip_deflection_m[:-2]) \
        / 2e-4**2
    scale = np.abs(r.tip_acceleration_m_s2).max()
    assert np.abs(fd - r.tip_acceleration_m_s2[1:-1]).max() < 1e-4 * scale
    np.testing.assert_allclose(r.base_axial_acceleration_m_s2,
                               3 * a0 * np.cos(4 * np.pi * f1 * r.t), atol=1e-12)
    # the same history from fcrm.exact.simulate_exact (harmonic-rows path)
    from fcrm.exact import simulate_exact

    ref = simulate_exact(ex, 0.5, axial=(3 * a0, 2 * f1), q0=r.q[0], t_eval=r.t, rtol=1e-11,
                         atol=1e-14)
    np.testing.assert_allclose(r.tip_deflection_m, ref.tip_deflection_m, atol=1e-8)


def test_simulate_move_and_limits():
    cu, ex = _pair()
    mv = point_to_point(0.3, 0.5, 5.0, ripple=((1, 0.01),))
    r = {m: simulate(mod, 1.0, motion=mv, initial_tip_m=0.0, dt_s=1e-3)
         for m, mod in (("cubic", cu), ("exact", ex))}
    assert r["exact"].bounded and r["exact"].base_position_m[-1] == pytest.approx(0.3)
    np.testing.assert_allclose(r["exact"].base_axial_acceleration_m_s2,
                               r["cubic"].base_axial_acceleration_m_s2, atol=1e-12)
    # axial move on a straight arm: no transverse motion in either model
    assert np.abs(r["exact"].tip_deflection_m).max() == 0.0
    lat = simulate(ex, 1.0, motion=point_to_point(0.3, 0.5, 5.0, direction="lateral"),
                   initial_tip_m=0.0, dt_s=1e-3)
    lc = simulate(cu, 1.0, motion=point_to_point(0.3, 0.5, 5.0, direction="lateral"),
                  initial_tip_m=0.0, dt_s=1e-3)
    peak = np.abs(lc.tip_deflection_m).max()
    assert peak > 1e-4 and np.abs(lat.tip_deflection_m - lc.tip_deflection_m).max() < 2e-2 * peak
    # a run past the tip limit stops there, reported unbounded
    big = simulate(ex, 5.0, axial=(30.0, 2 * ex.natural_frequencies_hz[0]),
                   initial_tip_m=0.05, tip_limit_m=0.1)
    assert not big.bounded and "tip limit" in big.status
    assert np.abs(big.tip_deflection_m).max() <= 0.1 and big.t[-1] < 5.0
    with pytest.raises(FcrmInputError, match="method"):
        simulate(ex, 1.0, method="euler")
    assert simulate(ex, 0.1, method="dop853").method == "dopri5"  # no DOP853 for exact


def _cli(capsys, args):
    import fcrm.cli

    with pytest.raises(SystemExit) as e:
        fcrm.cli.main(args)
    out = capsys.readouterr()
    return e.value.code, out.out, out.err


def _sets(d):
    return [x for k, v in d.items() for x in ("--set", f"{k}={v}")]


def test_cli_simulate_exact(capsys, one_mode, orbit):
    _, _, _, f1, a0 = one_mode
    args = ["simulate", "--duration", "0.5", "--initial-tip", "160", "--json",
            *_sets({**BASE1, **EXACT, "excitation.axial_amplitude": a0,
                    "excitation.axial_frequency": 2 * f1})]
    code, out, _ = _cli(capsys, args)
    assert code in (0, None)
    d = json.loads(out)
    assert d["kinematics"] == "exact" and d["bounded"]
    for k in ("bounded", "tip_amplitude_mm", "period_s", "converged", "period_multiple",
              "transient_s", "status", "warning"):
        assert k in d["steady"]
    assert d["steady"]["converged"] and d["steady"]["period_multiple"] == 2
    assert abs(d["steady"]["tip_amplitude_mm"] / orbit.tip_amplitude_mm - 1) < 1e-3
    code, out, _ = _cli(capsys, ["sweep-frequency", "--points", "2", "--max-periods", "20",
                                 "--json", *_sets({**BASE1, **EXACT})])
    d = json.loads(out)
    assert d["kinematics"] == "exact" and len(d["up"]["tip_amplitude_mm"]) == 2


def test_sweep_quantity_exact_base(tmp_path, one_mode, orbit):
    from fcrm.sweep import OK, parse_spec, run_sweep

    _, _, ex, f1, a0 = one_mode
    f = [2 * f1, 2 * f1 + 0.02]
    base = {**BASE1, "excitation.axial_amplitude": a0, "excitation.lateral_amplitude": 0.0}
    s = parse_spec({"axes": {"excitation.axial_frequency": f},
                    "base": {**base, "model.kinematics": "exact"},
                    "quantity": {"name": "steady_amplitude", "initial_tip_m": 0.16,
                                 "max_periods": 3000}})
    ds = run_sweep(s, tmp_path / "exact.zarr", executor="serial", progress=False).open().load()
    assert (ds["error"].values == OK).all()
    se2 = steady_exact(ex, axial=(a0, f[1]), q0=orbit.state[:1], qd0=orbit.state[1:],
                       settle_periods=0)
    # 1e-3 also tells the models apart: the N = 1 cubic model's amplitude is 3.6 % lower
    np.testing.assert_allclose(ds["steady_amplitude"].values,
                               [orbit.tip_amplitude_mm, se2.tip_amplitude_mm], rtol=1e-3)


def test_shooting_continuation_exact(one_mode, orbit):
    from fcrm.continuation import PalcOptions, Shooting, continue_branch

    _, _, ex, f1, a0 = one_mode
    b = continue_branch(ex, Shooting(), "excitation.axial_frequency", (2 * f1, 2.02 * f1),
                        amplitude_m_s2=a0, start=orbit.state, start_parameter=2 * f1,
                        options=PalcOptions(max_steps=2, ds0=0.05))
    assert len(b) == 3 and b.method == "shooting" and b.stable.all()
    for lam, amp, y in zip(b.parameter, b.tip_amplitude_mm, b.coefficients, strict=True):
        se = steady_exact(ex, axial=(a0, lam), q0=y[:1], qd0=y[1:], settle_periods=0)
        assert abs(amp / se.tip_amplitude_mm - 1) < 1e-4
        np.testing.assert_allclose(y, se.state, rtol=1e-6, atol=1e-9 * np.abs(y).max())
    # Liouville: det(monodromy) = exp(-int C / M(q(t)) dt) over the response period
    T = 2 / b.parameter[-1]
    y = b.coefficients[-1]
    r = simulate(ex, T, axial=(a0, b.parameter[-1]), q0=y[:1], qd0=y[1:], dt_s=T / 2000,
                 rtol=1e-11)
    c_over_m = ex.damping[0, 0] / np.array([ex.mass_matrix(q)[0, 0] for q in r.q])
    det = np.exp(-np.trapezoid(c_over_m, r.t))
    assert abs(np.prod(b.multipliers[-1]).real / det - 1) < 1e-6


def test_cli_continue_exact(capsys):
    sets = _sets({**BASE1, **EXACT, "damping.ratio": 0.002})
    code, _, err = _cli(capsys, ["continue", "--json", *sets])
    assert code == 2 and "--method shooting" in err and len(err.strip().splitlines()) == 1
    cfg = load_config(overrides={**BASE1, "damping.ratio": 0.002})
    cu = build_model(cfg)
    a0 = 1.5 * critical_a0(cu, 1)
    f = 2 * cu.natural_frequencies_hz[0]
    rng = ["--range", str(f - 0.03), str(f)]
    common = ["--json", "--points", "11", "--max-tip-mm", "5",
              *_sets({**BASE1, "damping.ratio": 0.002, "excitation.axial_amplitude": a0})]
    code, out, _ = _cli(capsys, ["continue", "--method", "shooting", *rng, *common,
                                 *_sets(EXACT)])
    d = json.loads(out)
    assert d["meta"]["kinematics"] == "exact" and d["meta"]["method"] == "shooting"
    # the branch point against Hill's method on the cubic model (same linearisation)
    code, out, _ = _cli(capsys, ["continue", "--method", "hb", *rng, *common])
    hb = json.loads(out)
    bp = [[s["parameter"] for s in x["special_points"] if s["type"] == "branch_point"][0]
          for x in (d, hb)]
    assert abs(bp[0] / bp[1] - 1) < 1e-7
