"""Records as data acquisition systems write them, read by the field's own readers: LabVIEW
measurement files (.lvm, lvm_read), TDMS (npTDMS), Universal File Format dataset 58 (pyuff).

Each reader returns the raw material `read_record` finishes the same way for every format:
time stamps [s], channels in the file's unit, the unit each channel states, and notes."""

from __future__ import annotations

import contextlib
import io
import warnings
from pathlib import Path

import numpy as np

from fcrm.measure._read_common import Raw, RecordError, unit_scale
from fcrm.measure._read_text import TIME_UNITS


def _quiet(fn, *args, **kw):
    """Call a third-party reader with its prints and warnings kept from the user."""
    with warnings.catch_warnings(), contextlib.redirect_stdout(io.StringIO()), \
            np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        return fn(*args, **kw)


def _select(p: Path, names: list[str], wanted: list[str] | None, what: str) -> list[str]:
    if not wanted:
        return names
    out = []
    for w in wanted:
        if w in names:
            out.append(w)
        elif w.isdigit() and int(w) < len(names):
            out.append(names[int(w)])
        else:
            raise RecordError(f"{p}: {what} {w!r} not found (channels: {', '.join(names)})",
                              "columns")
    return out


def _unique(names: list[str]) -> list[str]:
    seen: dict[str, int] = {}
    out = []
    for nm in names:
        nm = nm.strip() or "channel"
        seen[nm] = seen.get(nm, 0) + 1
        out.append(nm if seen[nm] == 1 else f"{nm}_{seen[nm]}")
    return out


def _prop(seg: dict, key: str, k: int):
    v = seg.get(key)
    if isinstance(v, list | tuple):
        return v[k] if k < len(v) else None
    return v


def read_lvm(p: Path, wanted: list[str] | None) -> Raw:
    """LabVIEW measurement file: the first segment; X from an X column, else X0 + k Delta_X;
    the unit of each channel from its Y_Unit_Label."""
    import lvm_read

    try:
        d = _quiet(lvm_read.read, str(p), read_from_pickle=False, dump_file=False)
        seg = d[0]
        data = np.asarray(seg["data"], dtype=float)
        cols = list(seg.get("Channel names") or [])
    except Exception as exc:  # the reader's own errors, whatever their type
        msg = str(exc).splitlines()[0][:80] if str(exc) else type(exc).__name__
        raise RecordError(f"{p}: not a readable LabVIEW measurement file ({msg})") from None
    if data.ndim != 2 or data.shape[0] == 0:
        raise RecordError(f"{p}: LabVIEW file with no data rows")
    cols = (cols + [f"channel {k}" for k in range(len(cols), data.shape[1])])[:data.shape[1]]
    xcols = [k for k, c in enumerate(cols) if c.strip().lower() == "x_value"]
    ycols = [k for k in range(data.shape[1]) if k not in xcols]
    if not ycols:
        raise RecordError(f"{p}: LabVIEW file without a data channel")
    names = _unique([cols[k] for k in ycols])
    units = {nm: _prop(seg, "Y_Unit_Label", m) for m, nm in enumerate(names)}
    chosen = _select(p, names, [w for w in wanted or [] if w.lower() not in
                                ("x_value", "time")], "channel")
    notes = []
    if len(segs := [k for k in d if isinstance(k, int)]) > 1:
        notes.append(f"{len(segs)} segments in the file: the first one read")
    if xcols:
        t = data[:, xcols[0]]
        dx = _prop(seg, "Delta_X", 0)
        if dx is not None and np.isfinite(dx) and t.size > 1:
            notes.append(f"time from the X column ({(t[-1] - t[0]) / (t.size - 1):.9g} s a "
                         f"sample; the header's Delta_X {dx:g} s)")
    else:
        dx, x0 = _prop(seg, "Delta_X", 0), _prop(seg, "X0", 0)
        if dx is None or not np.isfinite(dx) or dx <= 0:
            raise RecordError(f"{p}: LabVIEW file with neither an X column nor a Delta_X > 0")
        x0 = 0.0 if x0 is None or not np.isfinite(x0) else float(x0)
        t = x0 + float(dx) * np.arange(data.shape[0])
    ch = {nm: data[:, ycols[names.index(nm)]] for nm in chosen}
    return Raw("lvm", t, ch, {nm: units[nm] for nm in chosen}, notes, "X_Value")


def _is_acc_unit(u) -> bool:
    return isinstance(u, str) and unit_scale(u) is not None


def read_tdms(p: Path, wanted: list[str] | None) -> Raw:
    """TDMS: the first group with acceleration channels (an acceleration unit_string, or
    'acc' in the name), waveform timing (wf_increment, wf_start_offset) or a time channel."""
    from nptdms import TdmsFile

    try:
        f = _quiet(TdmsFile.read, str(p))
        groups = [(g.name, list(g.channels())) for g in f.groups()]
    except Exception as exc:
        msg = str(exc).splitlines()[0][:80] if str(exc) else type(exc).__name__
        raise RecordError(f"{p}: not a readable TDMS file ({msg})") from None
    groups = [(g, chs) for g, chs in groups if chs]
    if not groups:
        raise RecordError(f"{p}: TDMS file without channels")
    full = {f"{g}/{c.name}": (g, c) for g, chs in groups for c in chs}
    if wanted:
        picked = []
        for w in wanted:
            hit = [k for k, (g, c) in full.items() if w in (k, c.name)]
            if not hit:
                raise RecordError(f"{p}: channel {w!r} not found (channels: "
                                  f"{', '.join(full)})", "columns")
            picked.append(hit[0])
        chans = [full[k][1] for k in picked]
    else:
        def accel(c) -> bool:
            return (_is_acc_unit(c.properties.get("unit_string"))
                    or "acc" in c.name.lower())

        def timed(c) -> bool:
            return "wf_increment" in c.properties

        chans = []
        for pick in (lambda c: accel(c) and not _is_time(c), lambda c: timed(c)):
            for _, chs in groups:
                chans = [c for c in chs if pick(c)]
                if chans:
                    break
            if chans:
                break
        if not chans:
            raise RecordError(f"{p}: no acceleration channel found in the TDMS file (none has "
                              f"an acceleration unit_string, 'acc' in its name or waveform "
                              f"timing); name the channels with columns")
    n = len(chans[0])
    if any(len(c) != n for c in chans):
        raise RecordError(f"{p}: the TDMS channels {', '.join(c.name for c in chans)} differ "
                          f"in length: pick channels of one acquisition with columns", "columns")
    c0 = chans[0]
    inc = c0.properties.get("wf_increment")
    if inc is not None:
        if not (np.isfinite(inc) and inc > 0):
            raise RecordError(f"{p}: channel {c0.name}: wf_increment {inc!r} is not a time "
                              f"step > 0")
        t = float(c0.properties.get("wf_start_offset", 0.0) or 0.0) + float(inc) * np.arange(n)
        tname = "wf_increment"
    else:
        group = next(g for g, chs in groups if any(c is c0 for c in chs))
        tc = [c for c in dict(groups)[group] if _is_time(c) and len(c) == n]
        if not tc:
            raise RecordError(f"{p}: channel {c0.name}: no wf_increment and no time channel of "
                              f"{n} samples in group {group!r}")
        t, tname = np.asarray(tc[0][:], dtype=float), tc[0].name
    names = _unique([c.name for c in chans])
    ch = {nm: np.asarray(c[:], dtype=float) for nm, c in zip(names, chans, strict=True)}
    units = {nm: c.properties.get("unit_string") for nm, c in zip(names, chans, strict=True)}
    return Raw("tdms", t, ch, units, [], tname)


def _is_time(c) -> bool:
    return c.name.strip().lower() in ("time", "t", "time_s", "timestamp", "x_value")


_DIRS = {1: "x", 2: "y", 3: "z", -1: "-x", -2: "-y", -3: "-z", 4: "rx", 5: "ry", 6: "rz"}


def read_uff58(p: Path, wanted: list[str] | None) -> Raw:
    """UFF dataset 58, time responses (function type 1) on one abscissa: each response
    (node, direction) is a channel; unit from the ordinate's axis units label."""
    import pyuff

    try:
        sets = _quiet(lambda: pyuff.UFF(str(p)).read_sets())
    except Exception as exc:
        msg = str(exc).splitlines()[0][:80] if str(exc) else type(exc).__name__
        raise RecordError(f"{p}: not a readable Universal File ({msg})") from None
    sets = [sets] if isinstance(sets, dict) else list(sets)
    d58 = [s for s in sets if s.get("type") == 58]
    if not d58:
        raise RecordError(f"{p}: no dataset 58 (function at nodal DOF) in the Universal File")
    resp = [s for s in d58 if s.get("func_type") == 1]
    if not resp:
        raise RecordError(f"{p}: its datasets 58 are function type "
                          f"{d58[0].get('func_type')}, not time responses (type 1)")
    nodes = {s.get("rsp_node") for s in resp}
    names = _unique([_DIRS.get(s.get("rsp_dir"), str(s.get("rsp_dir"))) if len(nodes) == 1
                     else f"{s.get('rsp_node')}{_DIRS.get(s.get('rsp_dir'), s.get('rsp_dir'))}"
                     for s in resp])
    chosen = _select(p, names, wanted, "channel")
    sets_by = dict(zip(names, resp, strict=True))
    first = sets_by[chosen[0]]
    y0 = np.asarray(first["data"])
    if np.iscomplexobj(y0):
        raise RecordError(f"{p}: dataset 58 {chosen[0]}: complex ordinates, not a time record")
    n = y0.size
    ch, units = {}, {}
    for nm in chosen:
        s = sets_by[nm]
        y = np.asarray(s["data"])
        if y.size != n or np.iscomplexobj(y):
            raise RecordError(f"{p}: datasets 58 {chosen[0]} and {nm} differ in length or type"
                              f": pick one acquisition with columns", "columns")
        ch[nm] = y.astype(float)
        units[nm] = s.get("ordinate_axis_units_lab")
    if first.get("abscissa_spacing", 1) == 1 and first.get("abscissa_inc"):
        t = float(first.get("abscissa_min", 0.0)) + float(first["abscissa_inc"]) * np.arange(n)
    else:
        t = np.asarray(first["x"], dtype=float)
    notes = []
    unit_t = str(first.get("abscissa_axis_units_lab", "s")).strip()
    if unit_t.lower() in TIME_UNITS or unit_t in TIME_UNITS:
        t = t * TIME_UNITS.get(unit_t, TIME_UNITS.get(unit_t.lower(), 1.0))
    elif unit_t.upper() != "NONE" and unit_t:
        notes.append(f"abscissa unit {unit_t!r} not a time unit: read as seconds")
    return Raw("uff58", t, ch, units, notes, "abscissa")
