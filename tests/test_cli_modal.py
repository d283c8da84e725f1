"""CLI: fcrm modes / identify / rom."""

import json
import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq

import fcrm.cli

# the paper arm (README): L, rho A, EI
L, RHO_A, EI = 0.4, 2030 * 1.35e-4, 25e9 * 4.5e-11


def cantilever_beta_l(n: int) -> np.ndarray:
    """Roots of 1 + cos b cosh b = 0 (bare cantilever), brentq."""
    h = lambda b: 1 + math.cos(b) * math.cosh(b)  # noqa: E731
    return np.array([brentq(h, (k - 0.5) * math.pi - 0.6, (k - 0.5) * math.pi + 0.6,
                            xtol=1e-15) for k in range(1, n + 1)])


def cantilever_shape(b: float, x: np.ndarray | float, d: int = 0):
    """The paper's Eq. (28) mode shape of the bare cantilever (or its d-th derivative)."""
    k = b / L
    s = (math.sinh(b) - math.sin(b)) / (math.cos(b) + math.cosh(b))
    c = [np.cos, lambda t: -np.sin(t), lambda t: -np.cos(t)][d]
    ch = [np.cosh, np.sinh, np.cosh][d]
    sn = [np.sin, np.cos, lambda t: -np.sin(t)][d]
    sh = [np.sinh, np.cosh, np.sinh][d]
    t = k * np.asarray(x)
    return k**d * ((c(t) - ch(t)) - s * (sn(t) - sh(t)))


def run(args, capsys):
    with pytest.raises(SystemExit) as exc:
        fcrm.cli.main(args)
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err


def test_modes_json_keys(capsys):
    code, out, _ = run(["modes", "--json", "--set", "model.modes=4"], capsys)
    d = json.loads(out)
    assert code == 0 and d["method"] == "analytic" and len(d["modes"]) == 4
    assert set(d["modes"][0]) >= {"index", "beta_l", "frequency_hz", "omega_rad_s", "nodes_m"}
    assert d["modes"][0]["beta_l"] == pytest.approx(1.87510, abs=1e-5)
    # values: beta L, f = (beta L)^2 / (2 pi L^2) sqrt(EI / rho A) and the nodes of Eq. (28)
    b = cantilever_beta_l(4)
    for m, bk in zip(d["modes"], b, strict=True):
        assert m["beta_l"] == pytest.approx(bk, rel=1e-10)
        f = bk**2 / (2 * math.pi * L**2) * math.sqrt(EI / RHO_A)
        assert m["frequency_hz"] == pytest.approx(f, rel=1e-9)
        assert m["omega_rad_s"] == pytest.approx(2 * math.pi * f, rel=1e-9)
        xs = np.linspace(1e-6, L, 4001)
        ph = cantilever_shape(bk, xs)
        nodes = [brentq(lambda x, bk=bk: cantilever_shape(bk, x), xs[i], xs[i + 1], xtol=1e-14)
                 for i in range(xs.size - 1) if ph[i] * ph[i + 1] < 0]
        assert len(m["nodes_m"]) == len(nodes) == m["index"] - 1
        np.testing.assert_allclose(m["nodes_m"], nodes, rtol=1e-8)


def test_modes_fem_and_plot(capsys, tmp_path):
    code, out, _ = run(["modes", "--method", "fem", "--json"], capsys)
    d = json.loads(out)
    assert code == 0 and d["method"] == "fem"
    f = cantilever_beta_l(3) ** 2 / (2 * math.pi * L**2) * math.sqrt(EI / RHO_A)
    fem = [m["frequency_hz"] for m in d["modes"][:3]]
    np.testing.assert_allclose(fem, f, rtol=5e-4)  # FE discretisation (docs: 0.05 %)
    png = tmp_path / "modes.png"
    code, _, _ = run(["modes", "--plot", str(png), "--payloads", "0", "0.05", "0.1"], capsys)
    assert code == 0 and png.stat().st_size > 10_000


def test_identify_recovers_a_known_payload(capsys):
    """Frequencies of a 0.07 kg payload computed by the FE model, fitted by the analytic one."""
    from fcrm import load_config
    from fcrm.fem import fem_modes

    f = fem_modes(load_config(overrides={"payload.mass": 0.07}), elements=80,
                  modes=3).frequencies_hz
    code, out, _ = run(["identify", "--json", "--frequencies", *[f"{v:.6f}" for v in f]], capsys)
    d = json.loads(out)
    assert code == 0 and d["payload"]["mass"] == pytest.approx(0.07, rel=1e-4)
    assert max(abs(r) for r in d["residuals"]) < 1e-5


def test_identify_bad_input(capsys):
    code, _, err = run(["identify", "--frequencies", "5", "--frequencies", "3"], capsys)
    assert code == 2 and "--frequencies" in err


def test_rom_json(capsys):
    code, out, _ = run(["rom", "--json", "--set", "model.modes=2"], capsys)
    d = json.loads(out)
    assert code == 0 and [m["character"] for m in d["modes"]] == ["hardening", "softening"]
    assert set(d["modes"][0]) >= {"index", "omega_rad_s", "parametric_gain",
                                  "backbone_coefficient", "character"}
    assert len(d["tensors"]["cubic"]) == 2
    # values: q'' + w^2 q - (Rx''/L) g q = 0 with g = L int (L - x) phi'^2 / int phi^2 (bare
    # arm: rho A cancels), by scipy quad on the paper's Eq. (28) shapes
    for m, bk in zip(d["modes"], cantilever_beta_l(2), strict=True):
        num = quad(lambda x, bk=bk: (L - x) * cantilever_shape(bk, x, 1) ** 2, 0, L,
                   epsabs=0, epsrel=1e-12)[0]
        den = quad(lambda x, bk=bk: cantilever_shape(bk, x) ** 2, 0, L, epsabs=0,
                   epsrel=1e-12)[0]
        assert m["parametric_gain"] == pytest.approx(L * num / den, rel=1e-8)
        assert m["omega_rad_s"] == pytest.approx(bk**2 / L**2 * math.sqrt(EI / RHO_A),
                                                 rel=1e-9)
    # the mass matrix of mass-normalised modes is the identity
    np.testing.assert_allclose(d["tensors"]["mass"], np.eye(2), atol=1e-9)


def test_mode_shape_plot_with_fem_overlay(tmp_path):
    """The FE shapes drawn over the analytic ones (the paper's Fig. 3 beside Fig. 2)."""
    from fcrm import load_config
    from fcrm.fem import fem_modes
    from fcrm.modal import modal_analysis
    from fcrm.plots.modes import plot_mode_shapes
    from fcrm.plots.style import save_figure

    cfgs = [load_config(overrides={"payload.mass": m}) for m in (0.0, 0.1)]
    fig = plot_mode_shapes([modal_analysis(c, 3) for c in cfgs], ["0", "0.1"], modes=3,
                           fem=[fem_modes(c, modes=3) for c in cfgs])
    out = save_figure(fig, tmp_path / "f.png", formats=("svg",))
    assert all(p.stat().st_size > 5_000 for p in out)
