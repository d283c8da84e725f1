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


def test_cli_prints_report_path_and_succeeds(report):
    out, res, page = report
    assert res.exit_code == 0, res.output
    assert res.stdout.strip().splitlines()[-1] == str((out / "report.html").resolve())
    assert page.startswith("<!DOCTYPE html>") and page.rstrip().endswith("</html>")
    assert "failed." not in page, "an analysis raised while building the report"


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


def test_errata_and_assumptions_rendered(report):
    _, _, page = report
    from fcrm.report._docs import ERRATA_MD

    n_rows = len([ln for ln in ERRATA_MD.splitlines() if re.match(r"\| \d+ \|", ln)])
    assert n_rows >= 10
    sec = page.split('id="errata"')[1].split('id="assumptions"')[0]
    assert sec.count("<tr>") == n_rows + 1  # header + one row per erratum
    assert "Inextensible" in page and "0.2 L" in page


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

L_ARM, RHO_A, EI = 0.4, 2030 * 1.35e-4, 25e9 * 4.5e-11  # the paper arm (README)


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


def test_fig03_fem_beside_analytic_shapes(report):
    import numpy as np

    out, _, _ = report
    rows = _csv(out, "fig03_mode_shapes_fem.csv")
    fem = np.array([float(r["fem"]) for r in rows])
    ana = np.array([float(r["analytic"]) for r in rows])
    assert np.abs(np.abs(fem) - np.abs(ana)).max() < 2e-3 * np.abs(ana).max()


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


def test_table1_and_gravity_data_agree_with_second_methods(report):
    """Table 1's FE column within 0.05 % of the analytic one; the gravity sag resonance's
    harmonic balance and time simulation within 0.5 %."""
    out, _, _ = report
    for r in _csv(out, "table1_frequencies.csv"):
        assert float(r["fem_hz"]) == pytest.approx(float(r["analytic_hz"]), rel=5e-4)
    for r in _csv(out, "grav3_sag_resonance.csv"):
        assert float(r["hb_tip_mm"]) == pytest.approx(float(r["simulated_tip_mm"]), rel=5e-3)
