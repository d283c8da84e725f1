"""Text tables as real records come: Klipper raw and resonance CSV of every version, generic
CSV (comma, ``;`` with or without decimal commas, tab or spaces; CRLF; a UTF-8 BOM; comment
lines ``#``; blank and empty ``,,`` rows; a header or none)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from fcrm.measure._read_common import Raw, RecordError, split_unit, unit_scale

KLIPPER_RAW = ("time", "accel_x", "accel_y", "accel_z")
KLIPPER_PSD = ("freq", "psd_x", "psd_y", "psd_z", "psd_xyz")
TIME_UNITS = {"s": 1.0, "sec": 1.0, "ms": 1e-3, "us": 1e-6, "µs": 1e-6, "μs": 1e-6}


@dataclass
class Table:
    """A numeric table read from text (internal)."""

    names: list[str] | None  # header tokens, None: no header
    data: np.ndarray  # (rows, columns)
    lines: np.ndarray  # 1-based line number of each data row
    units_row: list[str] | None = None  # a row of units under the header, if any
    notes: list[str] = field(default_factory=list)


def read_text(p: Path) -> str:
    """The file's text (a UTF-8 BOM dropped; Latin-1 if it is not UTF-8)."""
    raw = p.read_bytes()
    if b"\x00" in raw[:65536]:
        raise RecordError(f"{p}: not an accelerometer record (not a text file)")
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        return raw.decode("latin-1")


def _sep(line: str) -> str | None:
    for s in ("\t", ";", ","):
        if s in line:
            return s
    return None


def _tokens(line: str, sep: str | None = None) -> list[str]:
    sep = _sep(line) if sep is None else sep
    toks = [s.strip().strip('"').strip() for s in line.split(sep)]
    while len(toks) > 1 and not toks[-1]:  # a trailing delimiter
        toks.pop()
    return toks


def _number(s: str, comma: bool) -> bool:
    try:
        float(s.replace(",", ".") if comma else s)
    except ValueError:
        return False
    return True


def _is_data(line: str) -> bool:
    sep = _sep(line)
    toks = _tokens(line, sep)
    comma = sep in (";", "\t")
    return bool(toks) and all(_number(t, comma) for t in toks if t) and any(toks)


def _is_header(toks: list[str]) -> bool:
    return (len(toks) >= 2 and not any("=" in t for t in toks)
            and any(t and not _number(t, False) for t in toks))


def _is_units_row(toks: list[str]) -> bool:
    return all(not t or unit_scale(t) is not None or t.strip("[]() ").lower() in TIME_UNITS
               for t in (x.strip("[]() ") for x in toks))


def parse_table(p: Path, text: str) -> Table:
    """Find the header and the data rows and parse the numbers; a one-line RecordError for
    every malformed input (empty, header only, a missing or extra field, a word for a
    number)."""
    lines = text.splitlines()
    header: list[str] | None = None
    units_row, from_comment = None, False
    start = None
    for idx, ln in enumerate(lines):
        s = ln.strip()
        if not s or not s.strip(",;\t "):
            continue
        if s.startswith("#"):
            toks = _tokens(s.lstrip("#").strip())
            if (_is_header(toks) and not _is_data(s.lstrip("#"))
                    and not any(":" in t for t in toks)):  # not "# Sensor: ADXL345, ..."
                header, units_row, from_comment = toks, None, True
            continue
        if _is_data(s):
            start = idx
            break
        toks = _tokens(s)
        if header is not None and _is_units_row(toks) and len(toks) == len(header):
            units_row = toks
        else:
            header, units_row, from_comment = toks, None, False
    if start is None:
        if header is None:
            raise RecordError(f"{p}: empty file" if not text.strip(" \t\r\n,;#") else
                              f"{p}: not a numeric record (no data rows)")
        shown = ",".join(header)[:60]
        raise RecordError(f"{p}: not a numeric record: no data rows after the header {shown!r}")
    sep = _sep(lines[start].strip())
    comma = sep in (";", "\t") and "," in lines[start]
    rows, where, empty = [], [], 0
    for idx in range(start, len(lines)):
        s = lines[idx].strip()
        if not s or s.startswith("#"):
            continue
        if not s.strip(",;\t "):
            empty += 1
            continue
        if sep is not None:
            s = s.rstrip(sep).rstrip()
        if '"' in s:  # a spreadsheet's quoted fields
            s = s.replace('"', "")
        rows.append(s.replace(",", ".") if comma else s)
        where.append(idx + 1)
    lines_no = np.asarray(where)
    try:
        data = np.loadtxt(rows, delimiter=sep, ndmin=2, comments=None, dtype=float)
    except ValueError:
        _bad_row(p, rows, lines_no, sep)
        raise  # pragma: no cover (_bad_row raises)
    notes = []
    if from_comment and len(header) != data.shape[1]:  # a comment, not the column names
        header, units_row = None, None
    if empty:
        notes.append(f"{empty} empty row{'s' if empty > 1 else ''} (delimiters only) skipped")
    if comma:
        notes.append("decimal commas read as decimal points")
    return Table(header, data, lines_no, units_row, notes)


def _bad_row(p: Path, rows: list[str], lines: np.ndarray, sep: str | None) -> None:
    ncol = len(rows[0].split(sep))
    for r, ln in zip(rows, lines, strict=True):
        toks = [t.strip() for t in r.split(sep)]
        if len(toks) != ncol:
            raise RecordError(f"{p}: line {ln}: {len(toks)} fields, the first data row has "
                              f"{ncol} (a column missing?)")
        for t in toks:
            if not _number(t, False):
                what = "an empty field" if not t else f"{t[:20]!r} is not a number"
                raise RecordError(f"{p}: line {ln}: {what}")
    raise RecordError(f"{p}: not a numeric record")


def header_kind(text: str) -> str:
    """``"klipper-raw"``, ``"klipper-psd"`` or ``"generic"`` from the header in the first
    lines of the text."""
    for ln in text.splitlines()[:200]:
        s = ln.strip().lstrip("#").strip()
        if not s:
            continue
        head = tuple(t.lower() for t in _tokens(s))
        if head[:4] == KLIPPER_RAW:
            return "klipper-raw"
        if head[:5] == KLIPPER_PSD:
            return "klipper-psd"
        if _is_data(s):
            break
    return "generic"


def column_units(names: list[str], units_row: list[str] | None
                 ) -> tuple[list[str], list[str | None]]:
    """Column names without their bracketed unit, and the units (header or units row)."""
    base, units = [], []
    for k, nm in enumerate(names):
        b, u = split_unit(nm)
        if u is None and units_row is not None and k < len(units_row) and units_row[k]:
            u = units_row[k].strip("[]() ")
        base.append(b)
        units.append(u)
    return base, units


def _columns(p: Path, tab: Table, need: int, what: str) -> None:
    if tab.data.shape[1] < need:
        raise RecordError(f"{p}: rows have {tab.data.shape[1]} columns, {what} {need} "
                          f"(a column missing?)")


def read_klipper_raw(p: Path, text: str) -> Raw:
    """Klipper's raw accelerometer CSV (``#time,accel_x,accel_y,accel_z``, mm/s^2), with the
    statistics lines (``##drops=...``) of its 2020 format and any comments."""
    tab = parse_table(p, text)
    _columns(p, tab, 4, "the header names")
    ch = {ax: tab.data[:, k] for k, ax in ((1, "x"), (2, "y"), (3, "z"))}
    return Raw("klipper-raw", tab.data[:, 0], ch, dict.fromkeys(ch), tab.notes, "time",
               tab.lines, "mm/s2", {"column_names": dict(zip(ch, KLIPPER_RAW[1:], strict=True))})


def read_klipper_psd(p: Path, text: str) -> Raw:
    """Klipper's resonance / calibration CSV (``freq,psd_x,psd_y,psd_z,psd_xyz``,
    (mm/s^2)^2/Hz); the shaper columns that may follow are kept by name only."""
    tab = parse_table(p, text)
    _columns(p, tab, 5, "the header names")
    names = tab.names or list(KLIPPER_PSD)
    extra = [nm for nm in names[5:] if nm]
    ch = {ax: tab.data[:, k] for k, ax in ((1, "x"), (2, "y"), (3, "z"), (4, "xyz"))}
    notes = list(tab.notes)
    if extra:
        notes.append(f"{len(extra)} columns after psd_xyz not read (Klipper's shaper responses:"
                     f" {', '.join(extra[:8])}{', ...' if len(extra) > 8 else ''})")
    return Raw("klipper-psd", tab.data[:, 0], ch, dict.fromkeys(ch), notes, "freq", tab.lines,
               "mm/s2", {"shaper_columns": extra})


def read_generic(p: Path, text: str, columns: str | list[str] | None) -> Raw:
    """A generic table: a time column [s] and acceleration columns, with or without a header
    (units in brackets after a name, ``acc_x [g]``, or in a row under the header)."""
    tab = parse_table(p, text)
    ncol = tab.data.shape[1]
    if tab.names is not None and len(tab.names) < ncol:
        raise RecordError(f"{p}: rows have {ncol} columns, the header names {len(tab.names)}")
    if tab.names is not None:
        _columns(p, tab, len(tab.names), "the header names")
        names, units = column_units(tab.names, tab.units_row)
    else:
        names, units = [str(k) for k in range(ncol)], [None] * ncol
    if ncol < 2:
        raise RecordError(f"{p}: need a time column and at least one acceleration column")
    if columns is None:
        sel = list(range(len(names)))
    else:
        wanted = columns.split(",") if isinstance(columns, str) else list(columns)
        wanted = [w.strip() for w in wanted if w.strip()]
        if len(wanted) < 2:
            raise RecordError(f"{p}: columns {columns!r}: give TIME,ACC[,ACC...]", "columns")
        sel = []
        for w in wanted:
            if w in names:
                sel.append(names.index(w))
            elif tab.names is not None and w in tab.names:
                sel.append(tab.names.index(w))
            elif w.isdigit() and int(w) < len(names):
                sel.append(int(w))
            else:
                raise RecordError(f"{p}: column {w!r} not found (columns: {', '.join(names)})",
                                  "columns")
    t = tab.data[:, sel[0]]
    tu = units[sel[0]]
    if tu is not None:
        scale = TIME_UNITS.get(tu, TIME_UNITS.get(tu.lower()))
        if scale is None:
            raise RecordError(f"{p}: column {names[sel[0]]}: time unit {tu!r} unknown (use s, "
                              f"ms or us)")
        t = t * scale
    acc = {names[k]: tab.data[:, k] for k in sel[1:]}
    return Raw("generic", t, acc, {names[k]: units[k] for k in sel[1:]}, tab.notes,
               names[sel[0]], tab.lines, "m/s2")
