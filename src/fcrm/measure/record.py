"""Accelerometer records as real machines write them: Klipper raw and resonance CSV, generic
tables, LabVIEW .lvm, TDMS, Universal File Format 58.

Everything is converted to SI on reading: time [s] from the first sample, acceleration
[m/s^2], PSD [(m/s^2)^2/Hz], on a uniform grid (gaps in the time stamps bridged and masked,
jitter resampled, clipped runs masked: see fcrm.measure._timebase). Bad input raises
RecordError, one line naming the file and the column or the parameter.
"""

from __future__ import annotations

import re
from dataclasses import field, replace
from pathlib import Path

import numpy as np

from fcrm.measure._docs import doc
from fcrm.measure._read_common import G0, UNITS, Raw, RecordError, finite, num, units_factor
from fcrm.measure._timebase import MIN_SAMPLES, clipped_runs, uniform_grid

__all__ = ["G0", "JITTER_TOLERANCE", "MIN_SAMPLES", "UNITS", "Record", "RecordError",
           "axis_name_from_path", "read_record", "record_from_arrays"]

JITTER_TOLERANCE = 0.25  # of one sample interval: beyond this the record is resampled
FORMATS = ("klipper-raw", "klipper-psd", "generic", "lvm", "tdms", "uff58")
_SUFFIX = {".lvm": "lvm", ".tdms": "tdms", ".uff": "uff58", ".unv": "uff58", ".uf": "uff58"}


@doc.result
class Record:
    """One accelerometer record in SI units.

    Read from a file by `read_record`, or built from arrays by `record_from_arrays`.

    Parameters
    ----------
    path : str
        File it was read from.
    format : str
        ``"klipper-raw"``, ``"klipper-psd"``, ``"generic"``, ``"lvm"``, ``"tdms"`` or
        ``"uff58"``.
    channels : dict of str to ndarray
        Time records: acceleration per axis [m/s^2] on the uniform grid ``time_s``.
        PSD records: PSD per axis [(m/s^2)^2/Hz] on ``frequency_hz``.
    axis : str
        The channel analyses use (``"xyz"``: all axes together).
    axis_reason : str
        Why that channel (given, or the one with the most dynamic energy).
    rate_hz : float
        Sampling rate [Hz] (PSD records: the rate implied by the bins is unknown, NaN).
    time_offset_s : float
        Time stamp of the first sample in the file [s] (Klipper's clock does not start at 0).
    resampled : bool
        Whether non-uniform time stamps were interpolated onto a uniform grid.
    max_jitter : float
        Largest deviation of the file's time stamps from the uniform grid [sample intervals].
    frequency_hz : ndarray or None
        PSD records: the bin frequencies [Hz]; None for time records.
    notes : tuple of str
        What reading the file changed or assumed.
    mask : ndarray or None
        (samples,) bool on the uniform grid: True where the sample is a measured one fit for
        analysis, False where it was bridged across a gap or is clipped. None: every sample is
        good.
    gaps_s : tuple of (float, float)
        Each gap in the time stamps that was bridged, in order: (time of the last sample
        before it, from the first sample [s]; time without a sample, to the next one [s]).
    clipped_s : tuple of (float, float)
        (start [s], end [s]) of each run of clipped samples (stuck at a channel's extreme).
    axis_name : str or None
        The printer axis the file belongs to (``"x"``, ``"y"``, ...) from its name
        (``resonances_y_...``, ``raw_data_x_...``) or given; None when unknown.
    units_source : str
        Where the unit came from: ``"file"`` (stated in it), ``"given"`` (``units=``) or
        ``"default"`` (the format's usual unit).

    %(ex_tap)s
    >>> print(f"{rec.duration_s:.1f} s at {rec.rate_hz:.0f} Hz, axis {rec.axis}")
    3.0 s at 1000 Hz, axis x
    """

    path: str
    format: str
    channels: dict[str, np.ndarray]
    axis: str
    axis_reason: str
    rate_hz: float
    time_offset_s: float = 0.0
    resampled: bool = False
    max_jitter: float = 0.0
    frequency_hz: np.ndarray | None = None
    notes: tuple[str, ...] = field(default=())
    mask: np.ndarray | None = None
    gaps_s: tuple[tuple[float, float], ...] = field(default=())
    clipped_s: tuple[tuple[float, float], ...] = field(default=())
    axis_name: str | None = None
    units_source: str = "default"

    @property
    def is_psd(self) -> bool:
        """True for a PSD record (no time history).

        %(ex_tap)s
        >>> rec.is_psd
        False
        """
        return self.format == "klipper-psd"

    @property
    def samples(self) -> int:
        """Samples per channel (PSD records: frequency bins).

        %(ex_tap)s
        >>> rec.samples
        3000
        """
        return int(next(iter(self.channels.values())).size)

    @property
    def duration_s(self) -> float:
        """Record length N / rate [s] (NaN for a PSD record).

        %(ex_tap)s
        >>> print(f"{rec.duration_s:.3f} s")
        3.000 s
        """
        return float("nan") if self.is_psd else self.samples / self.rate_hz

    @property
    def time_s(self) -> np.ndarray:
        """Uniform sample times from 0 [s].

        %(ex_tap)s
        >>> print(f"{rec.time_s[1]:.4f} s")
        0.0010 s
        """
        return np.arange(self.samples) / self.rate_hz

    def signal(self, axis: str | None = None) -> np.ndarray:
        """Return the acceleration of one channel, mean removed [m/s^2].

        Parameters
        ----------
        axis : str, optional
            Channel name; ``"xyz"``: the projection on the principal direction of the dynamic
            motion (the axis the arm vibrates along). Default: ``self.axis``.

        Returns
        -------
        numpy.ndarray
            (samples,) acceleration [m/s^2].

        Raises
        ------
        RecordError
            For a PSD record or an unknown channel.

        %(ex_tap)s
        >>> bool(abs(rec.signal().mean()) < 1e-9)
        True
        """
        axis = self.axis if axis is None else axis
        if self.is_psd:
            raise RecordError(f"{self.path}: a PSD record has no time history")
        if axis == "xyz":
            a = np.array([v - v.mean() for v in self.channels.values()])
            _, _, vt = np.linalg.svd(a @ a.T)
            return vt[0] @ a
        _check_axis(self, axis)
        v = self.channels[axis]
        return v - v.mean()

    def summary(self) -> dict:
        """Describe the record as a JSON-ready dict.

        Returns
        -------
        dict
            Keys format, samples, rate_hz [Hz], duration_s [s], axis, axis_reason, time_offset_s
            [s], resampled, max_jitter_samples, notes, gaps (count, longest_s, total_s,
            list of [start_s, length_s]), clipped (count, total_s, list of [start_s, end_s]),
            bridged_or_clipped_samples, axis_name and units_source.

        %(ex_tap)s
        >>> rec.summary()["format"]
        'generic'
        """
        return {"format": self.format, "samples": self.samples, "rate_hz": self.rate_hz,
                "duration_s": self.duration_s, "axis": self.axis,
                "axis_reason": self.axis_reason, "time_offset_s": self.time_offset_s,
                "resampled": self.resampled, "max_jitter_samples": self.max_jitter,
                "notes": list(self.notes),
                "gaps": {"count": len(self.gaps_s),
                         "longest_s": max((g[1] for g in self.gaps_s), default=0.0),
                         "total_s": float(sum(g[1] for g in self.gaps_s)),
                         "list_s": [list(g) for g in self.gaps_s]},
                "clipped": {"count": len(self.clipped_s),
                            "total_s": float(sum(e - b for b, e in self.clipped_s)),
                            "list_s": [list(c) for c in self.clipped_s]},
                "bridged_or_clipped_samples": (0 if self.mask is None
                                               else int(self.mask.size - self.mask.sum())),
                "axis_name": self.axis_name, "units_source": self.units_source}


def _check_axis(rec: Record, axis: str) -> None:
    names = list(rec.channels) + ["xyz"]
    if axis not in names:
        raise RecordError(f"{rec.path}: axis {axis!r} not in the record (choose from "
                          f"{', '.join(names)})", "axis")


def _pick_axis(path: Path, channels: dict[str, np.ndarray], axis: str | None, psd: bool
               ) -> tuple[str, str]:
    names = list(channels)
    if axis is not None:
        if axis not in names + (["xyz"] if len(names) > 1 else []):
            raise RecordError(f"{path}: axis {axis!r} not in the record (choose from "
                              f"{', '.join(names + ['xyz'])})", "axis")
        return axis, "given"
    if psd:
        energy = {k: float(np.sum(v)) for k, v in channels.items()}
    else:
        energy = {k: float(np.var(v)) for k, v in channels.items()}
    best = max(energy, key=energy.get)
    return best, (f"most dynamic energy ({', '.join(f'{k}: {v:.3g}' for k, v in energy.items())}"
                  f" {'(m/s^2)^2' if not psd else '(m/s^2)^2/Hz x bins'})")


def read_record(path: str | Path, *, columns: str | list[str] | None = None,
                units: str | None = None, axis: str | None = None,
                jitter_tolerance: float = JITTER_TOLERANCE,
                axis_name: str | None = None) -> Record:
    """Read an accelerometer record; the format is detected from the suffix and the header.

    Parameters
    ----------
    path : str or Path
        Klipper raw CSV (``#time,accel_x,accel_y,accel_z``, mm/s^2, time in s; statistics
        lines ``##drops=...`` and comments allowed), Klipper resonance or calibration CSV
        (``freq,psd_x,psd_y,psd_z,psd_xyz`` [, shaper columns], (mm/s^2)^2/Hz), a generic
        table (a time column [s] and acceleration columns; comma, ``;`` (decimal commas too),
        tab or space delimited; a header or none, ``acc [g]`` units in it), a LabVIEW
        measurement file (``.lvm``), TDMS (``.tdms``) or a Universal File of datasets 58
        (``.uff``, ``.unv``).
    columns : str or list of str, optional
        Generic tables: ``"TIME,ACC[,ACC2...]"`` by header name or 0-based index (default:
        the first column is time, the others accelerations). LVM, TDMS, UFF: the channels to
        read, by name (default: the acceleration channels).
    units : str, optional
        Acceleration unit in the file (m/s2, mm/s2, cm/s2, g, mg): overrides a unit the file
        states. Default: the file's own (LVM ``Y_Unit_Label``, TDMS ``unit_string``, UFF axis
        label, a generic header's ``[g]``), else mm/s2 for Klipper files and m/s2 otherwise.
    axis : str, optional
        Channel to analyse (``x``, ``y``, ``z``, ``xyz`` or a channel name). Default: the
        channel with the most dynamic energy (variance), reported in ``axis_reason``.
    jitter_tolerance : float
        Largest deviation of the time stamps from a uniform grid, in sample intervals,
        accepted without resampling (larger: cubic-spline resampling, reported).
    axis_name : str, optional
        The printer axis the file belongs to (``"x"``, ``"y"``...). Default: from the file
        name (``resonances_y_...``, ``raw_data_x_...``, a ``_x_`` token), else None.

    Returns
    -------
    Record
        Channels in m/s^2 (or (m/s^2)^2/Hz) on a uniform time (or frequency) grid; gaps
        bridged and clipped runs found are in ``notes``, ``gaps_s``, ``clipped_s``, ``mask``.

    Raises
    ------
    RecordError
        One line naming the file and what is wrong: empty, header only, a column missing,
        NaN, an unknown unit, fewer than MIN_SAMPLES samples, time stamps repeated or going
        back, a gap longer than a quarter of the record.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> import numpy as np
    >>> from fcrm.measure import read_record
    >>> t = np.arange(0.0, 1.1, 1e-3)  # 1.1 s of a move ringing at 30 Hz
    >>> rows = "\\n".join(f"{s:.4f},{1e3 * np.sin(2 * np.pi * 30 * s):.3f},0,0" for s in t)
    >>> with tempfile.TemporaryDirectory() as d:
    ...     path = Path(d) / "raw_data_x_20240101.csv"
    ...     _ = path.write_text("##drops=0,overflows=0\\n#time,accel_x,accel_y,accel_z\\n"
    ...                         + rows + "\\n")
    ...     rec = read_record(path)
    >>> print(f"{rec.format}, axis {rec.axis}, printer axis {rec.axis_name}, "
    ...       f"peak {np.abs(rec.signal()).max():.2f} m/s^2")
    klipper-raw, axis x, printer axis x, peak 1.00 m/s^2
    """
    p = Path(path)
    rec = _read(p, columns, units, axis, jitter_tolerance)
    name = axis_name_from_path(p) if axis_name is None else axis_name.strip().lower()
    return replace(rec, axis_name=name or None)


def axis_name_from_path(path: str | Path) -> str | None:
    """The printer axis a file name names (x, y or z); None if it names none.

    The names read: ``resonances_y_...``, ``raw_data_x_...``, ``calibration_data_x_...`` or a
    ``_x_`` / ``_y_`` / ``_z_`` token.

    Parameters
    ----------
    path : str or Path
        The record's file name (the folders are not looked at).

    Returns
    -------
    str or None
        ``"x"``, ``"y"``, ``"z"`` (or ``"a"``, ``"b"`` for a second carriage), or None.

    Examples
    --------
    >>> from fcrm.measure.record import axis_name_from_path
    >>> axis_name_from_path("/tmp/resonances_y_20220317_143943.csv")
    'y'
    >>> axis_name_from_path("raw_data_x_20240101.csv"), axis_name_from_path("tap.csv")
    ('x', None)
    """
    stem = Path(path).name.lower()
    m = re.match(r"(?:resonances|raw_data|calibration_data|shaper_calibrate)_([xyzab])(?:[_.]|$)",
                 stem)
    if m:
        return m.group(1)
    m = re.search(r"(?:^|[_\-.])([xyz])(?:[_\-.])", stem)
    return m.group(1) if m else None


def _read(p: Path, columns, units, axis, tol) -> Record:
    from fcrm.measure import _read_daq as daq
    from fcrm.measure import _read_text as txt

    if not p.is_file():
        raise RecordError(f"{p}: file not found")
    wanted = None
    if columns is not None:
        wanted = [w.strip() for w in (columns.split(",") if isinstance(columns, str)
                                      else columns) if str(w).strip()]
    kind = _SUFFIX.get(p.suffix.lower())
    if kind is not None and p.stat().st_size == 0:
        raise RecordError(f"{p}: empty file")
    if kind == "lvm":
        raw = daq.read_lvm(p, wanted)
    elif kind == "tdms":
        raw = daq.read_tdms(p, wanted)
    elif kind == "uff58":
        raw = daq.read_uff58(p, wanted)
    else:
        text = txt.read_text(p)
        head = txt.header_kind(text)
        if head == "klipper-raw":
            raw = txt.read_klipper_raw(p, text)
        elif head == "klipper-psd":
            return _finish_psd(p, txt.read_klipper_psd(p, text), units, axis)
        else:
            raw = txt.read_generic(p, text, columns)
    return _finish(p, raw, units, axis, tol)


def _scale(p: Path, raw: Raw, units: str | None) -> tuple[float, str, str]:
    stated = {u for u in raw.units.values() if u is not None and u.strip()}
    if units is None and len(stated) > 1:
        raise RecordError(f"{p}: the channels state different units ({', '.join(sorted(stated))})"
                          f": read them one unit at a time with columns", "columns")
    what = {"lvm": "Y_Unit_Label states", "tdms": "unit_string states",
            "uff58": "the ordinate axis label states"}.get(raw.format, "the header states")
    return units_factor(p, units, next(iter(stated), None), raw.default_unit, what)


def _finish(p: Path, raw: Raw, units: str | None, axis: str | None, tol: float,
            name: str | None = None) -> Record:
    """Units, finite values, time base, clipping and the axis: the same for every format."""
    label = str(p) if name is None else name
    if not raw.channels:
        raise RecordError(f"{label}: no acceleration channel", "channels")
    finite(label, raw.time_name, raw.time_s, raw.lines)
    for k, v in raw.channels.items():
        finite(label, raw.extra.get("column_names", {}).get(k, k), v, raw.lines)
    factor, unit, source = _scale(p, raw, units)
    runs = {k: clipped_runs(v) for k, v in raw.channels.items()}
    acc = {k: v * factor for k, v in raw.channels.items()}
    tb = uniform_grid(label, raw.time_name, raw.time_s, acc, tol, raw.lines)
    notes = list(raw.notes) + tb.notes
    if source == "file" or (source == "default" and not raw.format.startswith("klipper")):
        origin = "stated in the file" if source == "file" else "not stated: the default"
        notes.append(f"acceleration unit {unit} ({origin})")
    h = 1.0 / tb.rate_hz
    mask = tb.mask
    spans = []
    for k, rs in runs.items():
        if not rs:
            continue
        mask = np.ones(len(next(iter(tb.channels.values()))), dtype=bool) if mask is None \
            else mask.copy() if mask is tb.mask else mask
        for s, e in rs:
            mask[tb.slots[s]:tb.slots[e] + 1] = False
            spans.append((float(tb.slots[s] * h), float(tb.slots[e] * h)))
        n = sum(e - s + 1 for s, e in rs)
        v = raw.channels[k]
        notes.append(f"channel {k}: {len(rs)} clipped run{'s' if len(rs) > 1 else ''} "
                     f"(samples stuck at its extreme {num(v.max() * factor, 6)} or "
                     f"{num(v.min() * factor, 6)} m/s^2), {n} samples: left out (mask False)")
    clipped = []
    for s, e in sorted(spans):
        if clipped and s <= clipped[-1][1] + h:
            clipped[-1] = (clipped[-1][0], max(clipped[-1][1], e))
        else:
            clipped.append((s, e))
    ax, why = _pick_axis(p, tb.channels, axis, psd=False)
    return Record(label, raw.format, tb.channels, ax, why, tb.rate_hz, float(raw.time_s[0]),
                  tb.resampled, tb.max_jitter, notes=tuple(notes), mask=mask,
                  gaps_s=tb.gaps_s, clipped_s=tuple(clipped), units_source=source)


def _finish_psd(p: Path, raw: Raw, units: str | None, axis: str | None) -> Record:
    f = raw.time_s
    finite(p, "freq", f, raw.lines)
    for k, v in raw.channels.items():
        finite(p, "psd_" + k, v, raw.lines)
    factor, _, source = units_factor(p, units, None, "mm/s2")
    if np.any(np.diff(f) <= 0) or f[0] < 0:
        i = int(np.flatnonzero(np.diff(f) <= 0)[0]) + 1 if np.any(np.diff(f) <= 0) else 0
        raise RecordError(f"{p}: column freq: frequencies must be >= 0 and increasing (line "
                          f"{int(raw.lines[i])}: {num(f[i])} Hz)")
    if f.size < 8:
        raise RecordError(f"{p}: {f.size} frequency bins; at least 8 are needed")
    if any(np.any(v < 0) for v in raw.channels.values()):
        raise RecordError(f"{p}: PSD values must be >= 0")
    ch = {k: v * factor ** 2 for k, v in raw.channels.items()}
    xyz = ch.pop("xyz")
    ax, why = _pick_axis(p, ch, axis, psd=True)
    if ax == "xyz":
        ch = dict(ch, xyz=xyz)
    return Record(str(p), "klipper-psd", ch, ax, why, float("nan"), frequency_hz=f,
                  notes=tuple(raw.notes), units_source=source)


def record_from_arrays(time_s: np.ndarray, channels: dict[str, np.ndarray], *,
                       axis: str | None = None, name: str = "<arrays>",
                       jitter_tolerance: float = JITTER_TOLERANCE,
                       axis_name: str | None = None) -> Record:
    """A Record from in-memory samples: time [s] and accelerations [m/s^2] per channel.

    With the checks and the time base `read_record` applies (finite, at least MIN_SAMPLES
    samples, increasing time, gaps bridged, jitter resampled, clipping found).

    Parameters
    ----------
    time_s : ndarray
        (samples,) time stamps [s].
    channels : dict of str to ndarray
        (samples,) acceleration per channel [m/s^2].
    axis : str, optional
        Channel to analyse (default: the one with the most dynamic energy).
    name : str
        What error messages and ``path`` call the record.
    jitter_tolerance : float
        As in `read_record` [sample intervals].
    axis_name : str, optional
        The printer axis the record belongs to.

    Returns
    -------
    Record
        Format ``"generic"``.

    Examples
    --------
    >>> import numpy as np
    >>> from fcrm.measure.record import record_from_arrays
    >>> t = np.arange(4000) / 4000.0
    >>> keep = (t < 0.3) | (t >= 0.307)  # the bus stalled for 7 ms
    >>> rec = record_from_arrays(t[keep], {"x": np.sin(2 * np.pi * 12 * t[keep])})
    >>> print(f"{rec.rate_hz:.6f} Hz, {len(rec.gaps_s)} gap of {rec.gaps_s[0][1] * 1e3:.2f} ms,"
    ...       f" {int((~rec.mask).sum())} samples bridged")
    4000.000000 Hz, 1 gap of 7.25 ms, 28 samples bridged
    """
    t = np.asarray(time_s, dtype=float)
    acc = {k: np.asarray(v, dtype=float) for k, v in channels.items()}
    for k, v in {"time": t, **acc}.items():
        if v.shape != t.shape or v.ndim != 1:
            raise RecordError(f"{name}: column {k}: {v.shape} samples, time has {t.shape}")
    raw = Raw("generic", t, acc, dict.fromkeys(acc), [], "time")
    rec = _finish(Path(name), raw, "m/s2", axis, jitter_tolerance, name=name)
    return replace(rec, axis_name=axis_name, units_source="given")
