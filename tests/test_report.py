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
