"""`fcrm reproduce --quick`: every figure exists, is non-empty and linked; no broken links;
the shipped copies of the docs equal docs/; captions carry numbers computed at run time."""

from __future__ import annotations

import re
from html.parser import HTMLParser
from pathlib import Path

import pytest

from fcrm.report._sync import assumptions_section

ROOT = Path(__file__).resolve().parents[1]


class _Links(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.refs: list[str] = []
        self.ids: set[str] = set()

    def handle_starttag(self, tag, attrs):
        for k, v in attrs:
            if k in ("href", "src") and v is not None:
                self.refs.append(v)
            if k == "id" and v:
                self.ids.add(v)


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    """`fcrm reproduce --out DIR --quick` through the CLI (as `make run` calls it)."""
    from typer.testing import CliRunner

    import fcrm.cli  # noqa: F401  (registers the commands)
    from fcrm.cli.app import app

    out = tmp_path_factory.mktemp("report")
    res = CliRunner().invoke(app, ["reproduce", "--out", str(out), "--quick", "--quiet"])
    return out, res, (out / "report.html").read_text(encoding="utf-8")


@pytest.mark.heavy
def test_cli_prints_report_path_and_succeeds(report):
    out, res, page = report
    assert res.exit_code == 0, res.output
    assert res.stdout.strip().splitlines()[-1] == str((out / "report.html").resolve())
    assert page.startswith("<!DOCTYPE html>") and page.rstrip().endswith("</html>")
    assert "failed." not in page, "an analysis raised while building the report"


@pytest.mark.heavy
def test_every_file_exists_nonempty_and_is_linked(report):
    out, _, page = report
    parser = _Links()
    parser.feed(page)
    refs = set(parser.refs)
    files = sorted(p for p in out.iterdir() if p.name != "report.html")
    assert len([p for p in files if p.suffix == ".png"]) >= 12, "figures missing"  # Figs. 2-13
    for f in files:
        assert f.stat().st_size > 0, f
        assert f.name in refs, f"{f.name} is not referenced from report.html"
    # every figure: PNG shown, SVG and data linked beside it
    imgs = [r for r in parser.refs if r.endswith(".png")]
    for png in imgs:
        stem = Path(png).stem
        assert f"{stem}.svg" in refs and any(r.startswith(stem) and r.endswith(".csv")
                                             for r in refs), stem
    for f in files:
        if f.suffix == ".png":
            assert f.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        if f.suffix == ".svg":
            assert b"<svg" in f.read_bytes()[:2000]


@pytest.mark.heavy
def test_all_planned_items_present(report):
    """Every planned figure and table of every group is in the page (as itself, not as a
    'missing' box): the modules it needs have all landed."""
    import importlib

    from fcrm.report import GROUPS

    _, _, page = report
    for _, _, _, name in GROUPS:
        mod = importlib.import_module(f"fcrm.report.{name}")
        for key, title in mod.PLANNED:
            assert f'id="{key}"' in page, key
            assert f'<div class="missing" id="{key}"' not in page, f"{title} is missing"


@pytest.mark.heavy
def test_no_broken_links(report):
    out, _, page = report
    parser = _Links()
    parser.feed(page)
    assert parser.refs
    for ref in parser.refs:
        if ref.startswith("#"):
            assert ref[1:] in parser.ids, f"dangling anchor {ref}"
            continue
        assert "://" not in ref and not ref.startswith("/"), f"not a relative link: {ref}"
        assert (out / ref).is_file(), f"broken link {ref}"


def test_shipped_docs_equal_repository_docs():
    from fcrm.report._docs import ASSUMPTIONS_MD, ERRATA_MD

    hint = "run `python -m fcrm.report._sync` to refresh src/fcrm/report/_docs.py"
    assert ERRATA_MD == (ROOT / "docs" / "errata.md").read_text(encoding="utf-8"), hint
    model = (ROOT / "docs" / "model.md").read_text(encoding="utf-8")
    assert ASSUMPTIONS_MD == assumptions_section(model), hint


@pytest.mark.heavy
def test_errata_and_assumptions_rendered(report):
    _, _, page = report
    from fcrm.report._docs import ERRATA_MD

    lines = ERRATA_MD.splitlines()
    n_rows = len([ln for ln in lines if re.match(r"\| \d+ \|", ln)])
    assert n_rows >= 10
    # every table row of the page (the paper's numbered errata, the measurement sources'
    # table), less the |---| rules: a header per table and one row per erratum
    n_table = len([ln for ln in lines if ln.startswith("|") and not re.match(r"\|\s*-", ln)])
    sec = page.split('id="errata"')[1].split('id="assumptions"')[0]
    assert n_table > n_rows
    assert sec.count("<tr>") == n_table
    assert "Inextensible" in page and "0.2 L" in page


@pytest.mark.heavy
def test_table1_numbers_are_computed(report):
    """Table 1 in the report shows the analytic frequency of the bare arm, checked here
    against the closed form f = (beta L)^2 / (2 pi L^2) sqrt(EI / rho A), beta L = 1.87510."""
    import math

    out, _, _ = report
    rows = (out / "table1_frequencies.csv").read_text().splitlines()
    head = rows[0].split(",")
    first = dict(zip(head, rows[1].split(","), strict=True))
    ei, rho_a, L = 25e9 * 4.5e-11, 2030 * 1.35e-4, 0.4
    f1 = 1.8751040687 ** 2 / (2 * math.pi * L * L) * math.sqrt(ei / rho_a)
    assert float(first["analytic_hz"]) == pytest.approx(f1, rel=1e-8)
    assert float(first["paper_hz"]) == 7.080


def test_missing_module_and_failure_are_reported_plainly(tmp_path):
    """A group whose module does not import, and one whose analysis raises, appear in the page
    with the reason instead of being skipped."""
    import types

    from fcrm.report import _run_group
    from fcrm.report._common import Context, MissingItem
    from fcrm.report.html import render_item

    ctx = Context(tmp_path, quick=True)
    absent = types.SimpleNamespace(REQUIRES=("fcrm.no_such_module",),
                                   PLANNED=[("figX", "Fig. X: something")],
                                   build=lambda c: pytest.fail("must not be called"))
    (item,) = _run_group(ctx, absent)
    assert isinstance(item, MissingItem) and not item.failed
    html = render_item(item)
    assert "Fig. X: something is missing" in html and "fcrm.no_such_module" in html

    def boom(c):
        raise RuntimeError("solver diverged")

    broken = types.SimpleNamespace(REQUIRES=(), PLANNED=[("figY", "Fig. Y")], build=boom)
    (item,) = _run_group(ctx, broken)
    assert item.failed and "solver diverged" in render_item(item)


def test_out_must_be_a_folder(tmp_path, capsys):
    import fcrm.cli

    f = tmp_path / "file.txt"
    f.write_text("x")
    with pytest.raises(SystemExit) as exc:
        fcrm.cli.main(["reproduce", "--out", str(f), "--quick", "--quiet"])
    assert exc.value.code == 2
    assert "--out" in capsys.readouterr().err


def test_markdown_subset():
    from fcrm.report.html import markdown_to_html

    html = markdown_to_html("# T\n\na *b* **c** `d<e`\n\n| x | y |\n|---|---|\n| 1 | 2 |\n\n"
                            "- one\n  cont\n- two\n")
    assert "<h2>T</h2>" in html and "<i>b</i>" in html and "<b>c</b>" in html
    assert "<code>d&lt;e</code>" in html
    assert "<th>x</th>" in html and "<td>2</td>" in html
    assert "<li>one cont</li>" in html and "<li>two</li>" in html


def test_threshold_statement_is_computed_at_run_time(tmp_path):
    """The headline threshold numbers follow the configured damping: with zeta = 0.02 the note
    states a0* = 4 zeta omega^2 M0_11 / G_11 (closed form from the model's matrices), twice the
    zeta = 0.01 value, and still says the paper's 1.5 m/s^2 is below every threshold."""
    from fcrm.config import load_config
    from fcrm.report import figures_perturbation as fp
    from fcrm.report._common import Context, NoteItem, fmt

    ctx = Context(tmp_path, quick=True, config=load_config(overrides={"damping.ratio": 0.02}))
    items = fp._threshold_items(ctx, fp._thresholds(ctx))
    note = next(it for it in items if isinstance(it, NoteItem))
    rom = ctx.rom(0.0)
    w = rom.natural_frequencies[0]
    a0 = 4 * 0.02 * w**2 * rom.mass[0, 0] / rom.parametric[0, 0]
    assert a0 == pytest.approx(2 * 20.19, rel=2e-3)  # docs/validation.md: 20.19 at zeta = 0.01
    assert fmt(a0, 4) in note.html
    assert "below every" in note.html


# --- each figure's data checked at a few points against an independent value ---------------

# independent references (closed forms, our own FE / right-hand sides / shooting), kept apart
# so that this module stays readable; tests/ is on sys.path (pytest's default prepend import)
from report_refs import (  # noqa: E402
    EI,
    G_STD,
    L_ARM,
    RHO_A,
    ZETA,
    a0_crit,
    elastica,
    fe_arm,
    fe_f1,
    half_hz,
    linear_multiplier,
    ripple_multiplier,
    s_curve_move_with_ripple,
    shoot,
    simulate_tip_mm,
    tip_mass_mode,
    zv_vibration,
)


def _csv(out, name):
    import csv

    with open(out / name, newline="") as f:
        return list(csv.DictReader(f))


def _cantilever(n):
    """Bare cantilever by closed form: (beta L roots by brentq, Eq. 28 shape function)."""
    import math

    from scipy.optimize import brentq

    h = lambda b: 1 + math.cos(b) * math.cosh(b)  # noqa: E731
    roots = [brentq(h, (k - 0.5) * math.pi - 0.6, (k - 0.5) * math.pi + 0.6, xtol=1e-15)
             for k in range(1, n + 1)]

    def shape(b, x, d=0):
        import numpy as np

        k = b / L_ARM
        s = (math.sinh(b) - math.sin(b)) / (math.cos(b) + math.cosh(b))
        t = k * np.asarray(x, dtype=float)
        if d == 0:
            return (np.cos(t) - np.cosh(t)) - s * (np.sin(t) - np.sinh(t))
        return k * ((-np.sin(t) - np.sinh(t)) - s * (np.cos(t) - np.cosh(t)))

    return roots, shape


@pytest.mark.heavy
def test_fig02_mode_shapes_are_the_closed_form(report):
    """Bare arm: phi sqrt(rho A L) of Eq. (28), mass-normalised by scipy quad, at 5 points."""
    import numpy as np
    from scipy.integrate import quad

    out, _, _ = report
    rows = [r for r in _csv(out, "fig02_mode_shapes.csv") if float(r["payload_kg"]) == 0.0]
    roots, shape = _cantilever(3)
    for mode, b in enumerate(roots, start=1):
        pts = [r for r in rows if int(r["mode"]) == mode]
        norm = np.sqrt(quad(lambda x, b=b: shape(b, x) ** 2, 0, L_ARM, epsabs=0,
                            epsrel=1e-13)[0] / L_ARM)
        for r in pts[:: max(1, len(pts) // 5)]:
            x = float(r["x_mm"]) * 1e-3
            got, ref = float(r["phi_sqrt_rhoAL"]), shape(b, x) / norm
            assert abs(abs(got) - abs(ref)) < 1e-8, (mode, x)  # sign: a convention


@pytest.mark.heavy
def test_fig03_fem_beside_analytic_shapes(report):
    import numpy as np

    out, _, _ = report
    rows = _csv(out, "fig03_mode_shapes_fem.csv")
    fem = np.array([float(r["fem"]) for r in rows])
    ana = np.array([float(r["analytic"]) for r in rows])
    assert np.abs(np.abs(fem) - np.abs(ana)).max() < 2e-3 * np.abs(ana).max()


@pytest.mark.heavy
def test_fig04_and_fig07_against_the_first_order_closed_form(report):
    """Bare arm, mode 1: tongue edges f = 2 f1 -+ (f1/2) sqrt(eps^2 - 16 zeta^2) with
    eps = a0 g / (L w^2), g = L int (L - x) phi'^2 / int phi^2 (scipy quad on Eq. 28), and
    the nontrivial branches on f = 2 f1 (1 + kappa (A/L)^2) -+ the same half-width."""
    import math

    import numpy as np
    from scipy.integrate import quad

    out, _, _ = report
    roots, shape = _cantilever(1)
    b = roots[0]
    w = b**2 / L_ARM**2 * math.sqrt(EI / RHO_A)
    f1 = w / (2 * math.pi)
    num = quad(lambda x: (L_ARM - x) * shape(b, x, 1) ** 2, 0, L_ARM, epsrel=1e-13)[0]
    den = quad(lambda x: shape(b, x) ** 2, 0, L_ARM, epsrel=1e-13)[0]
    g, zeta = L_ARM * num / den, 0.01

    def half(a0):
        eps = a0 * g / (L_ARM * w * w)
        return 0.5 * f1 * math.sqrt(eps * eps - 16 * zeta * zeta)

    thr = _csv(out, "table_thresholds.csv")
    row = next(r for r in thr if r["mode"] == "1" and float(r["payload_kg"]) == 0.0)
    assert float(row["a0_crit_consistent_m_s2"]) == pytest.approx(
        4 * zeta * w * w * L_ARM / g, rel=1e-9)
    edges = [r for r in _csv(out, "fig07_boundary_mode1.csv")
             if r["formulation"] == "consistent" and float(r["payload_kg"]) == 0.0
             and r["frequency_lower_hz"] != "nan"]
    assert len(edges) > 5
    for r in edges[::max(1, len(edges) // 5)]:
        a0 = float(r["a0_m_s2"])
        assert float(r["two_f_p_hz"]) == pytest.approx(2 * f1, rel=1e-9)
        assert float(r["frequency_lower_hz"]) == pytest.approx(2 * f1 - half(a0), rel=1e-9)
        assert float(r["frequency_upper_hz"]) == pytest.approx(2 * f1 + half(a0), rel=1e-9)
    kappa = next(float(r["backbone_coefficient"]) for r in _csv(out, "table_mode_summary.csv")
                 if r["mode"] == "1" and float(r["payload_kg"]) == 0.0
                 and r["formulation"] == "consistent")
    frc = [r for r in _csv(out, "fig04_parametric_mode1.csv")
           if r["panel"] == "a" and float(r["payload_kg"]) == 0.0]
    a0 = float(frc[0]["a0_m_s2"])
    # hardening: at one f the larger amplitude ("upper") lies on the branch born at the lower
    # edge (f = 2 f1 (1 + kappa (A/L)^2) - half-width), the smaller one on the other
    for branch, sign in (("lower", 1), ("upper", -1)):
        pts = [r for r in frc if r["branch"] == branch]
        amp = np.array([float(r["tip_amplitude_mm"]) for r in pts]) * 1e-3
        f = np.array([float(r["frequency_hz"]) for r in pts])
        pred = 2 * f1 * (1 + kappa * (amp / L_ARM) ** 2) + sign * half(a0)
        np.testing.assert_allclose(f, pred, rtol=1e-7)


@pytest.mark.heavy
def test_fig09_floquet_chart_against_scipy_monodromy(report):
    """Three chart points (m_t = 0.05 kg, 3 modes) against DOP853 on the variational
    equations of the same ROM."""
    import numpy as np
    from scipy.integrate import solve_ivp

    from fcrm.config import load_config
    from fcrm.rom import build_rom

    out, _, _ = report
    rows = [r for r in _csv(out, "fig09_floquet_chart.csv") if r["series"] == "floquet"]
    rom = build_rom(load_config(overrides={"payload.mass": 0.05}), modes=3)
    n = rom.modes
    mi = np.linalg.inv(rom.mass)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-mi @ rom.stiffness, -mi @ rom.damping]])
    B = np.zeros_like(A)
    B[n:, :n] = mi @ rom.parametric
    picks = [rows[len(rows) // 7], rows[len(rows) // 2 + 3], rows[-5]]
    for r in picks:
        f, a0 = float(r["frequency_hz"]), float(r["a0_m_s2"])
        s = solve_ivp(lambda t, y, f=f, a0=a0: ((A + a0 * np.cos(2 * np.pi * f * t) * B)
                                                @ y.reshape(2 * n, 2 * n)).ravel(),
                      (0, 1 / f), np.eye(2 * n).ravel(), method="DOP853", rtol=1e-11,
                      atol=1e-14)
        ref = np.abs(np.linalg.eigvals(s.y[:, -1].reshape(2 * n, 2 * n))).max()
        assert float(r["max_multiplier"]) == pytest.approx(ref, rel=1e-6), (f, a0)


@pytest.mark.heavy
def test_table1_and_gravity_data_agree_with_second_methods(report):
    """Table 1's FE column within 0.05 % of the analytic one; the gravity sag resonance's
    harmonic balance and time simulation within 0.5 %."""
    out, _, _ = report
    for r in _csv(out, "table1_frequencies.csv"):
        assert float(r["fem_hz"]) == pytest.approx(float(r["analytic_hz"]), rel=5e-4)
    for r in _csv(out, "grav3_sag_resonance.csv"):
        assert float(r["hb_tip_mm"]) == pytest.approx(float(r["simulated_tip_mm"]), rel=5e-3)


def _check_frc_rows(rows, md, a0, rtol=1e-6, backbone=True):
    """Frequency-response rows (branch, frequency_hz, tip_amplitude_mm) against the
    first-order closed form: nontrivial branches on f = 2 f_p (1 + kappa (A/L)^2) -+ half,
    the "upper" branch on the side the backbone bends away from (hardening: -half), backbone
    rows on f = 2 f_p (1 + kappa (A/L)^2), trivial rows at A = 0. The amplitude is solved for
    from each frequency and compared with the CSV's (relative to the branch's largest one:
    an amplitude 1 % off fails by four orders of magnitude). Returns the worst deviation."""
    import math

    import numpy as np

    sg = math.copysign(1.0, md["kappa"])
    half = half_hz(md, a0)
    worst = 0.0
    for branch, shift in (("upper", -sg * half), ("lower", sg * half),
                          ("backbone", 0.0))[:3 if backbone else 2]:
        pts = [r for r in rows if r["branch"] == branch]
        assert len(pts) > 5, branch
        f = np.array([float(r["frequency_hz"]) for r in pts])
        amp = np.array([float(r["tip_amplitude_mm"]) for r in pts])
        x = (f - shift) / (2 * md["f"]) - 1  # kappa (A/L)^2
        ref = 1e3 * L_ARM * np.sqrt(np.maximum(x / md["kappa"], 0.0))
        err = float(np.max(np.abs(amp - ref)) / np.max(amp))
        assert err < rtol, (branch, err)
        worst = max(worst, err)
    assert all(float(r["tip_amplitude_mm"]) == 0.0 for r in rows if r["branch"] == "trivial")
    return worst


@pytest.mark.heavy
def test_fig05_mode2_frequency_and_excitation_responses_closed_form(report):
    """Fig. 5 (mode 2, all payloads): panel a (corrected, a0 = 1.5 a0*) and panel c (the
    paper's coefficients at 1.5 their own a0*) on the first-order closed form with f_p, g_p
    and kappa_p from the tip-mass closed form (tip_mass_mode, independent of fcrm.modal and
    fcrm.rom); panel b (excitation response at fixed f) on
    a0 = (4 L omega / g) sqrt((zeta omega)^2 + (omega kappa (A/L)^2 - (pi f - omega))^2).
    Measured: 7e-8 of the largest amplitude (a, c: at the tongue edges, where A ~ sqrt(f - f_e)
    amplifies the rounding of f), 3e-14 (b); tolerance 1e-6 (an amplitude 1 % off fails)."""
    import math

    import numpy as np

    out, _, _ = report
    rows = _csv(out, "fig05_parametric_mode2.csv")
    for panel, form in (("a", "consistent"), ("c", "ju2017")):
        for mt in (0.0, 0.05, 0.1):
            md = tip_mass_mode(mt, 2, form)
            sel = [r for r in rows if r["panel"] == panel and float(r["payload_kg"]) == mt]
            assert {r["formulation"] for r in sel} == {form}
            a0 = float(sel[0]["a0_m_s2"])
            assert a0 == pytest.approx(1.5 * a0_crit(md), rel=1e-9)
            _check_frc_rows(sel, md, a0)
            for r in sel[::50]:
                assert float(r["detuning_hz"]) == pytest.approx(
                    float(r["frequency_hz"]) - 2 * md["f"], abs=1e-9)
    exc = _csv(out, "fig05_parametric_mode2_excitation.csv")
    for mt in (0.0, 0.05, 0.1):
        md = tip_mass_mode(mt, 2)
        w = md["omega"]
        sel = [r for r in exc if float(r["payload_kg"]) == mt and r["branch"] != "trivial"]
        assert len(sel) > 20
        f = float(sel[0]["frequency_hz"])
        # the panel's detuning: Omega/2 - omega = -0.5 zeta omega (softening side)
        assert math.pi * f - w == pytest.approx(-0.5 * ZETA * w, rel=1e-9)
        amp = np.array([float(r["tip_amplitude_mm"]) for r in sel]) * 1e-3
        a0 = np.array([float(r["a0_m_s2"]) for r in sel])
        ref = 4 * L_ARM * w / md["g"] * np.sqrt(
            (ZETA * w) ** 2 + (w * md["kappa"] * (amp / L_ARM) ** 2 - (math.pi * f - w)) ** 2)
        np.testing.assert_allclose(a0, ref, rtol=1e-6)


@pytest.mark.heavy
def test_fig06_three_levels_closed_form(report):
    """Fig. 6 (m_t = 0.05 kg, modes 1 and 2 at a0 = 1.2, 1.5, 2.0 a0*): the levels against
    a0* = 4 zeta omega^2 L / g_p and every branch against the first-order closed form, with
    the tip-mass closed form of tip_mass_mode. Measured: levels 2e-15, amplitudes 2e-14
    (mode 1) and 6e-8 (mode 2, at the tongue edges) of the largest; tolerance 1e-9 (levels),
    1e-6 (amplitudes)."""
    out, _, _ = report
    rows = _csv(out, "fig06_parametric_levels.csv")
    for mode in (1, 2):
        md = tip_mass_mode(0.05, mode)
        levels = sorted({float(r["a0_m_s2"]) for r in rows if r["mode"] == str(mode)})
        assert levels == pytest.approx([x * a0_crit(md) for x in (1.2, 1.5, 2.0)], rel=1e-9)
        for a0 in levels:
            sel = [r for r in rows if r["mode"] == str(mode) and float(r["a0_m_s2"]) == a0]
            _check_frc_rows(sel, md, a0, backbone=False)  # Fig. 6's CSV has no backbone
            for r in sel[::40]:
                assert float(r["detuning_hz"]) == pytest.approx(
                    float(r["frequency_hz"]) - 2 * md["f"], abs=1e-9)


@pytest.mark.heavy
def test_fig07_fig08_boundaries_all_payloads_both_formulations(report):
    """Figs. 7-8: every tongue edge of modes 1 and 2, for the three payloads and both
    formulations, on f = 2 f_p -+ (f_p/2) sqrt(eps^2 - 16 zeta^2), eps = a0 g_p/(L omega^2),
    g_p from the tip-mass closed form (ju2017: tip-mass term of G halved, as the paper prints
    it); no edge below a0*; the thresholds table against 4 zeta omega^2 L / g_p. Measured:
    edges 5e-10 of f (next to the tips, where the square root amplifies rounding), thresholds
    5e-15; tolerance 1e-8 (edges: a 1 % error in a0 at 2 a0* moves an edge by ~1e-4 of f),
    1e-9 (thresholds)."""
    import math

    out, _, _ = report
    thr = _csv(out, "table_thresholds.csv")
    for mode in (1, 2):
        rows = _csv(out, f"fig0{mode + 6}_boundary_mode{mode}.csv")
        for form in ("consistent", "ju2017"):
            for mt in (0.0, 0.05, 0.1):
                md = tip_mass_mode(mt, mode, form)
                t = next(r for r in thr if r["mode"] == str(mode)
                         and float(r["payload_kg"]) == mt)
                assert float(t[f"a0_crit_{form}_m_s2"]) == pytest.approx(a0_crit(md),
                                                                         rel=1e-9)
                sel = [r for r in rows if r["formulation"] == form
                       and float(r["payload_kg"]) == mt]
                assert len(sel) > 20
                n_edges = 0
                for r in sel:
                    a0 = float(r["a0_m_s2"])
                    assert float(r["two_f_p_hz"]) == pytest.approx(2 * md["f"], rel=1e-9)
                    half = half_hz(md, a0)
                    if math.isnan(half) or a0 < a0_crit(md) * (1 + 1e-9):
                        assert r["frequency_lower_hz"] == "nan" or abs(
                            float(r["frequency_upper_hz"]) - float(r["frequency_lower_hz"])) \
                            < 1e-6, (form, mt, a0)
                        continue
                    n_edges += 1
                    lo, up = float(r["frequency_lower_hz"]), float(r["frequency_upper_hz"])
                    assert lo == pytest.approx(2 * md["f"] - half, rel=1e-8)
                    assert up == pytest.approx(2 * md["f"] + half, rel=1e-8)
                assert n_edges > 10


@pytest.mark.heavy
def test_fig10_sweeps_and_continuation_against_floquet_and_shooting(report):
    """Fig. 10 (m_t = 0.05 kg, 3 modes, a0 = 1.5 a0*): (1) the multiple-scales rows on the
    first-order closed form (tolerance 1e-6 of the largest amplitude); (2) each continuation
    branch's start (tip 0) where the linear 3-mode model's largest Floquet multiplier (scipy)
    crosses 1: root from the multiplier at f (1 -+ 1e-6), tolerance 1e-9 f (measured
    4e-13 by brentq); (3) one stable continuation point per mode against a periodic orbit
    found by our own Newton shooting (scipy), which must be stable too: tolerance 1e-3 of
    the amplitude (measured 1.4e-7 mode 1; 1.9e-4 mode 2: the continuation's 5-harmonic balance
    truncation); (4) the mode-2 down-sweep at the same frequency (time simulation) against
    the same orbit, tolerance 1e-4 (measured 2e-6); outside the tongue, on the side where
    the trivial state is the only steady state, the sweeps stay below 1e-3 mm."""
    import math

    import numpy as np

    from fcrm.config import load_config
    from fcrm.rom import build_rom

    out, _, _ = report
    rows = _csv(out, "fig10_sweep_continuation.csv")
    rom = build_rom(load_config(overrides={"payload.mass": 0.05}), modes=3)
    for mode in (1, 2):
        md = tip_mass_mode(0.05, mode)
        a0 = 1.5 * a0_crit(md)
        mine = [r for r in rows if r["mode"] == str(mode)]
        _check_frc_rows([r for r in mine if r["method"] == "multiple_scales"], md, a0,
                        backbone=False)
        cont = [r for r in mine if r["method"] == "continuation"]
        starts = [float(r["frequency_hz"]) for r in cont if float(r["tip_amplitude_mm"]) == 0]
        assert len(starts) == 2
        for f0 in starts:
            fa, fb = f0 * (1 - 1e-6), f0 * (1 + 1e-6)
            ga, gb = (math.log(linear_multiplier(rom, x, a0)) for x in (fa, fb))
            assert ga * gb < 0, (mode, f0)  # the crossing lies within 1e-6 f0
            root = fa - ga * (fb - fa) / (gb - ga)
            assert abs(root - f0) < 1e-9 * f0, (mode, f0, root)
        # a stable continuation point (mode 1: ~100 mm; mode 2: the branch's end, where the
        # down-sweep has a point at the same frequency)
        stable = [r for r in cont if r["stable"] == "1" and float(r["tip_amplitude_mm"]) > 0]
        pick = (min(stable, key=lambda r: abs(float(r["tip_amplitude_mm"]) - 100.0))
                if mode == 1 else min(stable, key=lambda r: float(r["frequency_hz"])))
        f, amp = float(pick["frequency_hz"]), float(pick["tip_amplitude_mm"])
        # first guess: the first-order state of mode p alone at that amplitude
        w, mu = md["omega"], ZETA * md["omega"]
        p = md["g"] * a0 / (4 * L_ARM * w)
        g = math.atan2(mu / p, (w * md["kappa"] * (amp * 1e-3 / L_ARM) ** 2
                                - (math.pi * f - w)) / p)
        r0 = amp * 1e-3 / md["tip"]
        y0 = np.zeros(2 * rom.modes)
        y0[mode - 1], y0[rom.modes + mode - 1] = (r0 * math.cos(g / 2),
                                                  r0 * math.sin(g / 2) * math.pi * f)
        _, mono, ref = shoot(rom, f, a0, y0, rtol=1e-7)
        assert np.abs(np.linalg.eigvals(mono)).max() < 1 - 1e-3  # a stable orbit
        assert amp == pytest.approx(ref, rel=1e-3), (mode, f)
        if mode == 2:
            sw = next(r for r in mine if r["method"] == "sweep_down"
                      and float(r["frequency_hz"]) == pytest.approx(f, rel=1e-12))
            assert float(sw["tip_amplitude_mm"]) == pytest.approx(ref, rel=1e-4)
        # below the tongue of the hardening mode 1 / above that of the softening mode 2 the
        # trivial state is the only one (first order)
        lo, hi = sorted(starts)
        for r in mine:
            if r["method"].startswith("sweep_"):
                fr = float(r["frequency_hz"])
                if (fr < lo * (1 - 1e-3)) if mode == 1 else (fr > hi * (1 + 1e-3)):
                    assert float(r["tip_amplitude_mm"]) < 1e-3, (mode, r)


@pytest.mark.heavy
def test_fig12_envelope_against_floquet_and_modal_superposition(report):
    """Fig. 12: (1) the largest multiplier at three (speed, payload) points against our own
    monodromy (scipy) under the axial ripple built here from the drive's definition
    (tolerance 1e-9, measured 6e-16), and at slow speed against exp(-zeta omega_1 T), the
    decay of mode 1 over the ripple period (the ripple is then negligible: measured 3e-14,
    tolerance 1e-8); (2) two finite ripple margins s: the multiplier crosses 1 between
    (1 -+ 1e-5) s (measured: |mu| = 1 - 1.4e-12 at s); an infinite one (above the 1e3 cap):
    still stable at 1e3 times the ripple (|mu| = 0.963); (3) every tip amplitude against
    the modal superposition 0.2 m/s^2 x
    |sum_k phi_k(L) f_k / (omega_k^2 - omega^2 + 2 i zeta omega_k omega)| (lateral run-out
    at f_rot, tip-mass closed-form modes 1-3): tolerance 1e-9 away from resonance (measured
    1.3e-14), 1e-3 within 10 zeta f_k of a mode, where the envelope adds the multiple-scales
    primary-resonance correction (measured 4.1e-5: the amplitude is 1 % of L there)."""
    import math

    from fcrm.config import load_config
    from fcrm.rom import build_rom

    out, _, _ = report
    rows = {(round(float(r["speed_m_s"]), 9), float(r["payload_kg"])): r
            for r in _csv(out, "fig12_envelope.csv")}
    assert len(rows) >= 45
    roms = {m: build_rom(load_config(overrides={"payload.mass": m}), modes=3)
            for m in (0.0, 0.05, 0.1)}
    for v, m in ((0.02, 0.0), (0.3, 0.05), (0.26, 0.1)):
        got = float(rows[(v, m)]["max_multiplier"])
        assert got == pytest.approx(ripple_multiplier(roms[m], v), rel=1e-9), (v, m)
    md = tip_mass_mode(0.0, 1)
    decay = math.exp(-ZETA * md["omega"] * 0.01 / 0.02)  # T = lead / v
    assert float(rows[(0.02, 0.0)]["max_multiplier"]) == pytest.approx(decay, rel=1e-8)
    for v, m in ((0.26, 0.1), (0.14, 0.0)):
        s = float(rows[(v, m)]["margin"])
        assert 1 < s < 1e3
        assert ripple_multiplier(roms[m], v, (1 - 1e-5) * s) < 1 < ripple_multiplier(
            roms[m], v, (1 + 1e-5) * s), (v, m)
    assert rows[(0.3, 0.05)]["margin"] == "inf"
    assert ripple_multiplier(roms[0.05], 0.3, 1e3) < 1
    for (v, m), r in rows.items():
        modes = [tip_mass_mode(m, k) for k in (1, 2, 3)]
        w = 2 * math.pi * v / 0.01
        ref = 1e3 * 0.2 * abs(sum(md["tip_force"] / (md["omega"] ** 2 - w * w + 2j * ZETA
                                                    * md["omega"] * w) for md in modes))
        near = any(abs(w - md["omega"]) <= 10 * ZETA * md["omega"] for md in modes)
        assert float(r["tip_amplitude_mm"]) == pytest.approx(ref, rel=1e-3 if near else 1e-9), \
            (v, m)


@pytest.mark.heavy
def test_shaping_payload_zv_curve_against_klipper_formulas(report):
    """The standard ZV shaper's curve (tuned at mode 1 of 0.05 kg, zeta = 0.01): at every
    payload the worst residual vibration over the modes that matter, by the ZV formula and
    tip-mass closed-form frequencies; the modes that matter are those whose static tip
    participation |phi_k(L) f_k| / omega_k^2 (share of the sum over 3 modes) exceeds 1 % at
    some payload of the range: modes 1 and 2 (mode 2: 1.4 % bare). Tolerance 1e-9 (measured
    1.2e-14). The robust and scheduled curves come from an optimiser: only their claim (every
    point within the 5 % tolerance) is checked, not an independent value."""
    import numpy as np

    out, _, _ = report
    rows = _csv(out, "shaping_payload.csv")
    std = [r for r in rows if r["shaper"].startswith("standard: zv")]
    assert len(std) >= 5
    f0 = tip_mass_mode(0.05, 1)["f"]
    share = []
    for m in sorted({float(r["payload_kg"]) for r in std}):
        p = np.array([abs(md["tip_force"]) / md["omega"] ** 2
                      for md in (tip_mass_mode(m, k) for k in (1, 2, 3))])
        share.append(p / p.sum())
    matters = [k for k in range(3) if max(s[k] for s in share) > 0.01]
    assert matters == [0, 1]
    for r in std:
        m = float(r["payload_kg"])
        ref = max(zv_vibration(f0, ZETA, tip_mass_mode(m, k + 1)["f"], ZETA)
                  for k in matters)
        assert float(r["vibration"]) == pytest.approx(ref, rel=1e-9, abs=1e-12), m
    for r in rows:
        if not r["shaper"].startswith("standard"):
            assert float(r["vibration"]) <= 0.05 * (1 + 1e-9), r


@pytest.mark.heavy
def test_grav1_frequencies_thresholds_and_buckling_against_own_fe(report):
    """grav1 (no gravity, hanging, standing; payload 0 .. 0.98 of the standing arm's critical
    payload): f1 against our own 60-element FE with the geometric stiffness of
    N = (rho A (L - x) + m_t) g (FE converged to 7e-10 against the closed form; tolerance
    1e-6, measured 3e-9, 7e-8 for the standing arm at 0.98 of the critical payload, where
    f1 ~ sqrt(1 - m/m_c) amplifies any error 25 times); the 'none' rows also against the
    tip-mass brentq closed form (1e-7, measured 3e-9); the critical payload (the last grid
    payload / 0.98) against the FE buckling eigenproblem K - g (Ks + m Kt) (tolerance 1e-6,
    measured 2.5e-9); the principal-tongue threshold a0* = 4 zeta omega_0 omega_R L / g_1 of
    the single-mode reduction about the prestressed state, omega_R^2 = omega_0^2 -
    Rx''_s g_1 / L (unstressed tip-mass mode 1, closed form): tolerance 1e-7 (measured
    3e-14). The horizontal arm (exact model about a sag up to 0.55 L) is not checked here."""
    import math

    import numpy as np
    from scipy.linalg import eigh

    out, _, _ = report
    rows = _csv(out, "grav1_frequency_payload.csv")
    K, M, Ks, Kt = fe_arm()
    lam = eigh(G_STD * Kt, K - G_STD * Ks, eigvals_only=True)
    crit = 1 / lam.max()
    masses = sorted({float(r["payload_kg"]) for r in rows})
    assert masses[-1] / 0.98 == pytest.approx(crit, rel=1e-6)
    for o, ax in (("none", 0.0), ("hanging", -G_STD), ("standing", G_STD)):
        for r in (r for r in rows if r["orientation"] == o):
            m = float(r["payload_kg"])
            f1 = float(r["f1_hz"])
            assert f1 == pytest.approx(fe_f1(m, ax), rel=1e-6), (o, m)
            assert float(r["tongue_centre_hz"]) == pytest.approx(2 * f1, rel=1e-12)
            md = tip_mass_mode(m, 1)
            if o == "none":
                assert f1 == pytest.approx(md["f"], rel=1e-7), m
            w0 = md["omega"]
            wr = math.sqrt(w0 * w0 - ax * md["g"] / L_ARM)
            a0 = 4 * ZETA * w0 * wr * L_ARM / md["g"]
            assert float(r["threshold_a0_m_s2"]) == pytest.approx(a0, rel=1e-7), (o, m)
    assert np.isfinite([float(r["f1_hz"]) for r in rows]).all()


@pytest.mark.heavy
def test_grav2_tongue_edges_against_own_monodromy(report):
    """grav2 (m_t = 0.05 kg, Floquet critical a0 of the principal tongue against frequency):
    for no gravity, hanging and standing, at the tongue's bottom and on one flank, the
    largest multiplier (scipy monodromy of (M0, C, K - Rx''_s G, G), the prestressed
    gravity-free ROM assembled here; Rx''_s = -+ g) crosses 1 between (1 -+ 1e-4) times the
    CSV's a0 (measured: the brentq root is 3e-8 (bottom) and 6e-9 (flank) off; a 1 % error
    fails). The horizontal arm (about its sag) is not checked here."""
    import types

    from fcrm.config import load_config
    from fcrm.rom import build_rom

    out, _, _ = report
    rows = _csv(out, "grav2_tongues.csv")
    base = build_rom(load_config(overrides={"payload.mass": 0.05}), modes=3)
    for o, ax in (("none", 0.0), ("hanging", -G_STD), ("standing", G_STD)):
        rom = types.SimpleNamespace(mass=base.mass, damping=base.damping, modes=base.modes,
                                    stiffness=base.stiffness - ax * base.parametric,
                                    parametric=base.parametric)
        pts = [r for r in rows if r["orientation"] == o and r["critical_a0"] != "nan"]
        bottom = min(pts, key=lambda r: float(r["critical_a0"]))
        flank = min(pts, key=lambda r: abs(float(r["critical_a0"]) - 20.0))
        for r in (bottom, flank):
            f, a0 = float(r["frequency_hz"]), float(r["critical_a0"])
            assert (linear_multiplier(rom, f, (1 - 1e-4) * a0) < 1
                    < linear_multiplier(rom, f, (1 + 1e-4) * a0)), (o, f, a0)


@pytest.mark.heavy
def test_shaping_moves_against_own_simulation_and_closed_form(report):
    """Shaped and unshaped lateral moves (trapezoid 0.1 m, 0.5 m/s, 5 m/s^2: +5, 0, -5 m/s^2
    for 0.1 s each; the ZV shaper of mode 1 at 0.05 kg from the Klipper formulas, cubic
    3-mode model): (1) during the move (0.30 s; shaped 0.42 s) against scipy DOP853 on our
    own right-hand side: tolerance 1e-6 of the peak (measured 2.6e-8); (2) the
    whole record and the residual vibration (half peak-to-peak after the move ends) against
    the linear modal closed form (step responses of the tip-mass modes 1-3, no ROM):
    tolerance 5e-3 (measured 1.6e-3 unshaped, 4e-4 shaped: the cubic model's hardening
    shifts the phase of the 20 mm vibration by ~2e-3 over the record)."""
    import math

    import numpy as np

    from fcrm.config import load_config
    from fcrm.rom import build_rom

    out, _, _ = report
    rows = _csv(out, "shaping_moves.csv")
    rom = build_rom(load_config(overrides={"payload.mass": 0.05}), modes=3)
    modes = [tip_mass_mode(0.05, k) for k in (1, 2, 3)]
    df = math.sqrt(1 - ZETA**2)
    k = math.exp(-ZETA * math.pi / df)
    td = 1 / (modes[0]["f"] * df)
    base = [(0.0, 5.0), (0.1, -5.0), (0.2, -5.0), (0.3, 5.0)]  # jumps of Ry'' [m/s^2]
    runs = {"unshaped": base}
    shaped = {r["run"] for r in rows} - {"unshaped"}
    assert len(shaped) == 1 and next(iter(shaped)).startswith("zv @ 4.19")
    runs[next(iter(shaped))] = [(t + ti, a * ai) for ti, ai in ((0.0, 1 / (1 + k)),
                                                                 (0.5 * td, k / (1 + k)))
                                for t, a in base]
    for run, jumps in runs.items():
        sel = [r for r in rows if r["run"] == run and r["kinematics"] == "cubic"]
        t = np.array([float(r["time_s"]) for r in sel])
        w = np.array([float(r["tip_mm"]) for r in sel])
        peak = np.abs(w).max()
        early = t <= max(tj for tj, _ in jumps)  # the move itself
        sim = simulate_tip_mm(rom, t[early], lambda s, j=jumps: (
            0.0, sum(a for tj, a in j if tj <= s)), [tj for tj, _ in jumps], rtol=1e-7)
        assert np.abs(w[early] - sim).max() < 1e-6 * peak, run
        lin = np.zeros_like(t)
        for md in modes:
            om = md["omega"]
            od = om * df
            for tj, a in jumps:
                s = np.clip(t - tj, 0.0, None)
                lin -= 1e3 * md["tip_force"] * a * (1 - np.exp(-ZETA * om * s) * (
                    np.cos(od * s) + ZETA * om / od * np.sin(od * s))) / om**2
        assert np.abs(w - lin).max() < 5e-3 * peak, run
        after = t >= max(tj for tj, _ in jumps)
        assert 0.5 * np.ptp(w[after]) == pytest.approx(0.5 * np.ptp(lin[after]), rel=5e-3), run


@pytest.mark.heavy
def test_fig11_move_with_ripple_against_own_motion_and_simulation(report):
    """Fig. 11 (m_t = 0.05 kg, S-curve move of 0.4 m at v = f1 x lead, where the run-out
    hits mode 1, and at 2.5 times that): the speeds against f1 (tip-mass closed form) x
    lead; the CSV's base speed and lateral acceleration over the whole record against the
    move and ripple built here (s_curve_move_with_ripple; tolerance 1e-9, measured 0); the
    tip deflection over the first 1.0 s (resonant run, tip growing to 3.8 mm) and 0.5 s
    (fast run) against scipy DOP853 on our own right-hand side under that motion: tolerance
    1e-6 of the window's peak (measured 5e-10 and 3e-9). The rest of the 11 s record is not
    re-simulated (7 s of CPU)."""
    import numpy as np

    from fcrm.config import load_config
    from fcrm.rom import build_rom

    out, _, _ = report
    rows = _csv(out, "fig11_move_ripple.csv")
    rom = build_rom(load_config(overrides={"payload.mass": 0.05}), modes=3)
    v_res = tip_mass_mode(0.05, 1)["f"] * 0.01
    speeds = sorted({float(r["max_speed_m_s"]) for r in rows})
    assert speeds == pytest.approx([v_res, 2.5 * v_res], rel=1e-9)
    for v, horizon in zip(speeds, (1.0, 0.5), strict=True):
        sel = [r for r in rows if float(r["max_speed_m_s"]) == v]
        t = np.array([float(r["time_s"]) for r in sel])
        w = np.array([float(r["tip_deflection_mm"]) for r in sel])
        assert np.isfinite(w).all()
        state, accel, breaks = s_curve_move_with_ripple(v)
        assert t[-1] > breaks[-1]  # the record covers the move and the settling after it
        for r, ti in zip(sel, t, strict=True):
            assert float(r["base_speed_m_s"]) == pytest.approx(state(ti)[1], abs=1e-9)
            assert float(r["base_lateral_acceleration_m_s2"]) == pytest.approx(
                accel(ti)[1], abs=1e-9)
        win = t <= horizon
        sim = simulate_tip_mm(rom, t[win], accel, breaks, rtol=1e-7)
        assert np.abs(w[win] - sim).max() < 1e-6 * np.abs(w[win]).max(), v


@pytest.mark.heavy
def test_fig13_cubic_and_exact_against_own_shooting(report):
    """Fig. 13 (mode 1 at Omega = 2 omega_1, 2 modes, m_t = 0.05 kg): the a0 column against
    ratio x a0* (closed form); the cubic model's steady tip amplitude against our Newton
    shooting on the ROM (rom_accel) and the exact model's against our own elastica
    (elastica: Lagrange's equations of the inextensible arm written here, equal to
    fcrm.exact's accelerations to rounding), both orbits stable. Tolerance 1e-4 (measured:
    cubic 2.0e-5 and 5.7e-6, exact 7.4e-6 and 5.1e-6, the report's amplitudes being from
    sampled extremes and a settled simulation; the cubic / exact difference plotted is 11 %
    and 31 %)."""
    import math

    import numpy as np

    from fcrm.config import load_config
    from fcrm.rom import build_rom

    out, _, _ = report
    rows = _csv(out, "fig13_exact_vs_cubic.csv")
    assert len(rows) >= 2
    md = tip_mass_mode(0.05, 1)
    rom = build_rom(load_config(overrides={"payload.mass": 0.05}), modes=2)
    ela = elastica(0.05, 2)
    f = 2 * md["f"]
    for r in rows:
        a0 = float(r["a0_over_a0crit"]) * a0_crit(md)
        assert float(r["a0_m_s2"]) == pytest.approx(a0, rel=1e-9)
        for col, model in (("cubic_tip_mm", None), ("exact_tip_mm", ela)):
            amp = float(r[col])
            # first guess: the first-order state of mode 1 at exact tuning at that amplitude
            w = md["omega"]
            p = md["g"] * a0 / (4 * L_ARM * w)
            g = math.atan2(ZETA * w / p, w * md["kappa"] * (amp * 1e-3 / L_ARM) ** 2 / p)
            r0 = amp * 1e-3 / md["tip"]
            y0 = np.array([r0 * math.cos(g / 2), 0.0, r0 * math.sin(g / 2) * math.pi * f, 0.0])
            _, mono, ref = shoot(rom, f, a0, y0, rtol=1e-7, model=model)
            assert np.abs(np.linalg.eigvals(mono)).max() < 1 - 1e-3, (col, a0)
            assert amp == pytest.approx(ref, rel=1e-4), (col, a0)
        assert float(r["deviation"]) == pytest.approx(
            float(r["cubic_tip_mm"]) / float(r["exact_tip_mm"]) - 1, rel=1e-9)
