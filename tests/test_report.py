"""`fcrm reproduce --quick`: every figure exists, is non-empty and linked; no broken links;
the shipped copies of the docs equal docs/; captions carry numbers computed at run time."""

from __future__ import annotations

import re
from html.parser import HTMLParser
from pathlib import Path

import pytest

from fcrm.report import reproduce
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
    out = tmp_path_factory.mktemp("report")
    res = reproduce(out, quick=True, progress=False)
    return out, res, res.html_path.read_text(encoding="utf-8")


def test_report_written_without_failures(report):
    out, res, page = report
    assert res.html_path == out / "report.html"
    assert not res.failed, [f"{m.title}: {m.reason}" for m in res.failed]
    assert page.startswith("<!DOCTYPE html>") and page.rstrip().endswith("</html>")


def test_every_figure_file_exists_nonempty_and_is_linked(report):
    out, res, page = report
    parser = _Links()
    parser.feed(page)
    refs = set(parser.refs)
    assert res.figures, "no figure was made"
    for f in res.files:
        assert f.exists() and f.stat().st_size > 0, f
        if f.name != "report.html":
            assert f.name in refs, f"{f.name} is not referenced from report.html"
    # every figure has PNG, SVG and its data
    for key in res.figures:
        names = {Path(p).suffix for p in refs if Path(p).name.startswith(key)}
        assert {".png", ".svg", ".csv"} <= names, (key, names)
    # SVGs are SVG, PNGs are PNG
    for f in res.files:
        if f.suffix == ".png":
            assert f.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        if f.suffix == ".svg":
            assert b"<svg" in f.read_bytes()[:2000]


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
