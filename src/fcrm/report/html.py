"""The report page: one self-contained HTML file (inline CSS, no scripts, no network), figures
as PNG files beside it (SVG and CSV linked), captions, tables, errata, assumptions and limits."""

from __future__ import annotations

import html
import re
from dataclasses import dataclass
from pathlib import Path

from fcrm.report._common import FigureItem, MissingItem, NoteItem, TableItem

CSS = """
body{font-family:system-ui,-apple-system,"Segoe UI",Roboto,sans-serif;max-width:1100px;
margin:2em auto;padding:0 1em;line-height:1.45;color:#222}
h1{font-size:1.6em}h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:2em}
figure{margin:1.5em 0;padding:0}figure img{max-width:100%;height:auto;border:1px solid #eee}
figcaption{font-size:.92em;margin-top:.4em}
.links{font-size:.85em;color:#555}.links a{margin-right:.8em}
table{border-collapse:collapse;margin:.8em 0;font-size:.9em}
th,td{border:1px solid #ccc;padding:.25em .5em;text-align:left;vertical-align:top}
th{background:#f4f4f4}
.missing{border-left:4px solid #c33;background:#fdf0f0;padding:.5em 1em;margin:1em 0}
.note{border-left:4px solid #d90;background:#fff8e8;padding:.5em 1em;margin:1em 0}
.meta{font-size:.9em;color:#555}code{background:#f4f4f4;padding:0 .2em}
"""


@dataclass(frozen=True)
class Section:
    """A report section: anchor, title, introduction (HTML) and its items."""

    anchor: str
    title: str
    intro: str
    items: tuple


# --- a small Markdown subset (what docs/*.md use): headings, paragraphs, lists, tables ----

def _inline(text: str) -> str:
    parts = re.split(r"(`[^`]*`)", text)
    out = []
    for p in parts:
        if p.startswith("`") and p.endswith("`") and len(p) >= 2:
            out.append(f"<code>{html.escape(p[1:-1])}</code>")
            continue
        s = html.escape(p, quote=False)
        s = re.sub(r"\*\*(.+?)\*\*", r"<b>\1</b>", s)
        s = re.sub(r"(?<![\w*])\*(?!\s)(.+?)(?<!\s)\*(?![\w*])", r"<i>\1</i>", s)
        out.append(s)
    return "".join(out)


def _cells(line: str) -> list[str]:
    return [c.strip() for c in line.strip().strip("|").split("|")]


def markdown_to_html(md: str, heading_offset: int = 1) -> str:
    """Convert the Markdown subset of fcrm's docs to HTML (headings shifted by
    heading_offset levels so that a document's '#' nests under the report's h2)."""
    lines = md.splitlines()
    out: list[str] = []
    para: list[str] = []
    i = 0

    def flush() -> None:
        if para:
            out.append(f"<p>{_inline(' '.join(para))}</p>")
            para.clear()

    while i < len(lines):
        line = lines[i]
        s = line.strip()
        if not s:
            flush()
            i += 1
            continue
        m = re.match(r"(#{1,6})\s+(.*)", s)
        if m:
            flush()
            lvl = min(len(m.group(1)) + heading_offset, 6)
            out.append(f"<h{lvl}>{_inline(m.group(2))}</h{lvl}>")
            i += 1
            continue
        if s.startswith("|") and i + 1 < len(lines) and re.match(r"^\|[\s:|-]+\|$",
                                                                lines[i + 1].strip()):
            flush()
            head = _cells(s)
            rows = []
            i += 2
            while i < len(lines) and lines[i].strip().startswith("|"):
                rows.append(_cells(lines[i]))
                i += 1
            out.append("<table><tr>" + "".join(f"<th>{_inline(c)}</th>" for c in head)
                       + "</tr>" + "".join("<tr>" + "".join(f"<td>{_inline(c)}</td>" for c in r)
                                           + "</tr>" for r in rows) + "</table>")
            continue
        if re.match(r"[-*]\s+", s):
            flush()
            items: list[str] = []
            while i < len(lines) and lines[i].strip():
                t = lines[i].strip()
                if re.match(r"[-*]\s+", t):
                    items.append(re.sub(r"^[-*]\s+", "", t))
                elif items:
                    items[-1] += " " + t
                i += 1
            out.append("<ul>" + "".join(f"<li>{_inline(t)}</li>" for t in items) + "</ul>")
            continue
        if line.startswith("    "):  # indented block: keep as preformatted
            flush()
            block = []
            while i < len(lines) and (lines[i].startswith("    ") or not lines[i].strip()):
                block.append(lines[i][4:])
                i += 1
            out.append("<pre>" + html.escape("\n".join(block).rstrip()) + "</pre>")
            continue
        para.append(s)
        i += 1
    flush()
    return "\n".join(out)


# --- report items ---------------------------------------------------------------------------

def _links(files: tuple[str, ...]) -> str:
    names = {".svg": "SVG", ".png": "PNG"}
    return "".join(f'<a href="{html.escape(f)}">'
                   f'{html.escape(names.get(Path(f).suffix, "data: " + Path(f).name))}</a>'
                   for f in files)


def _figure(it: FigureItem) -> str:
    png = next(f for f in it.files if f.endswith(".png"))
    ref = f" ({it.paper})" if it.paper else " (beyond the paper)"
    return (f'<figure id="{it.key}"><img src="{html.escape(png)}" alt="{html.escape(it.title)}">'
            f"<figcaption><b>{html.escape(it.title)}</b>{html.escape(ref)}. {it.caption}"
            f'<div class="links">{_links(it.files)}</div></figcaption></figure>')


def _table(it: TableItem) -> str:
    head = "".join(f"<th>{html.escape(h)}</th>" for h in it.header)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>"
                   for r in it.rows)
    return (f'<div id="{it.key}"><h3>{html.escape(it.title)}</h3><table><tr>{head}</tr>{body}'
            f'</table><p>{it.caption}</p><div class="links">{_links((it.csv,))}</div></div>')


def _missing(it: MissingItem) -> str:
    what = "failed" if it.failed else "is missing"
    return (f'<div class="missing" id="{it.key}"><b>{html.escape(it.title)} {what}.</b> '
            f"{html.escape(it.reason)}</div>")


def _note(it: NoteItem) -> str:
    return f'<div class="note" id="{it.key}"><b>{html.escape(it.title)}.</b> {it.html}</div>'


def render_item(it) -> str:
    if isinstance(it, FigureItem):
        return _figure(it)
    if isinstance(it, TableItem):
        return _table(it)
    if isinstance(it, MissingItem):
        return _missing(it)
    if isinstance(it, NoteItem):
        return _note(it)
    raise TypeError(f"unknown report item {it!r}")


def render_page(title: str, meta_html: str, sections: list[Section], notes: list[NoteItem],
                missing: list[MissingItem]) -> str:
    """The whole page as one string."""
    toc = "".join(f'<li><a href="#{s.anchor}">{html.escape(s.title)}</a></li>' for s in sections)
    body = []
    if missing:
        body.append('<div class="missing"><b>Incomplete report:</b> '
                    + "; ".join(html.escape(m.title) for m in missing)
                    + ". Each is explained where it would appear.</div>")
    body += [_note(n) for n in notes]
    body.append(f"<h2>Contents</h2><ul>{toc}</ul>")
    for s in sections:
        body.append(f'<h2 id="{s.anchor}">{html.escape(s.title)}</h2>{s.intro}')
        body += [render_item(it) for it in s.items]
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>{html.escape(title)}</title><style>{CSS}</style></head><body>"
            f"<h1>{html.escape(title)}</h1><p class=\"meta\">{meta_html}</p>"
            + "\n".join(body) + "</body></html>\n")
