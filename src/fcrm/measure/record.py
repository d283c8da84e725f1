"""Accelerometer records: Klipper raw CSV, Klipper resonance PSD CSV, generic time/acc CSV.

Everything is converted to SI on reading: time [s] from the first sample, acceleration
[m/s^2], PSD [(m/s^2)^2/Hz]. Bad input raises RecordError, one line naming the file and the
column or the parameter.
"""

from __future__ import annotations

import io
import re
import warnings
from dataclasses import field, replace
from pathlib import Path

import numpy as np

from fcrm.errors import FcrmInputError
from fcrm.measure._docs import doc

G0 = 9.80665  # m/s^2 per g
UNITS = {"m/s2": 1.0, "mm/s2": 1e-3, "g": G0}
MIN_DURATION_S = 2.0
JITTER_TOLERANCE = 0.25  # of one sample interval: beyond this the record is resampled
MAX_GAP_SAMPLES = 10.0  # a gap longer than this many intervals is rejected, not bridged

KLIPPER_RAW = ("time", "accel_x", "accel_y", "accel_z")
KLIPPER_PSD = ("freq", "psd_x", "psd_y", "psd_z", "psd_xyz")


class RecordError(FcrmInputError):
    """Bad record input. `param` is the API parameter at fault (None: the file itself).

    Parameters
    ----------
    message : str
        One line naming the file or parameter and the constraint.
    param : str, optional
        The API parameter at fault (the CLI maps it to its flag).

    Examples
    --------
    >>> from fcrm.measure import RecordError, read_record
    >>> try:
    ...     read_record("no-such-file.csv")
    ... except RecordError as exc:
    ...     print(exc)
    no-such-file.csv: file not found
    """

    def __init__(self, message: str, param: str | None = None):
        super().__init__(message)
        self.param = param


@doc.result
class Record:
    """One accelerometer record in SI units.

    Read from a file by `read_record`, or built from arrays by `record_from_arrays`.

    Parameters
    ----------
    path : str
        File it was read from.
    format : str
        ``"klipper-raw"``, ``"klipper-psd"`` or ``"generic"``.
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
        (start from the first sample [s], length [s]) of each gap in the time stamps that was
        bridged, in order.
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


def _split(line: str) -> list[str]:
    line = line.strip().lstrip("#").strip()
    sep = "," if "," in line else (";" if ";" in line else None)
    return [s.strip() for s in line.split(sep)]


def _is_number(s: str) -> bool:
    try:
        float(s)
    except ValueError:
        return False
    return True


def _load_numbers(path: Path, text: str, header_lines: int, ncol: int) -> np.ndarray:
    body = text.split("\n", header_lines)[-1] if header_lines else text
    first = body.lstrip().split("\n", 1)[0]
    if not first.strip():
        raise RecordError(f"{path}: no data rows after the header")
    sep = "," if "," in first else (";" if ";" in first else None)
    # fast path: numpy's C parser over the whole body; any doubt -> the line-checked path
    if sep is not None and "#" not in body:
        with np.errstate(all="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            flat = np.fromstring(body.replace("\n", sep), sep=sep)
        rows = body.count("\n") + (not body.endswith("\n"))
        ncols = first.count(sep) + 1
        if flat.size == rows * ncols and rows > 0:
            data = flat.reshape(rows, ncols)
            if data.shape[1] < ncol:
                raise RecordError(f"{path}: rows have {data.shape[1]} columns, the header "
                                  f"names {ncol}")
            return data
    rows = [ln for ln in body.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    if not rows:
        raise RecordError(f"{path}: no data rows after the header")
    try:
        data = np.loadtxt(io.StringIO("\n".join(rows)), delimiter=sep, ndmin=2)
    except ValueError as exc:
        raise RecordError(f"{path}: not a numeric record ({str(exc).splitlines()[0]})") from None
    if data.shape[1] < ncol:
        raise RecordError(f"{path}: rows have {data.shape[1]} columns, the header names {ncol}")
    return data


def _units(path: Path, units: str | None, default: str) -> float:
    u = default if units is None else units.replace("²", "2").replace(" ", "")
    if u not in UNITS:
        raise RecordError(f"{path}: units {units!r} unknown (use m/s2, mm/s2 or g)", "units")
    return UNITS[u]


def _finite(path: Path, name: str, v: np.ndarray, first_line: int) -> None:
    bad = np.flatnonzero(~np.isfinite(v))
    if bad.size:
        raise RecordError(f"{path}: column {name}: NaN or inf sample at data row {bad[0] + 1} "
                          f"(line ~{bad[0] + first_line + 1})")


def _uniform(path: Path, tname: str, t: np.ndarray, acc: dict[str, np.ndarray],
             tolerance: float) -> tuple[dict[str, np.ndarray], float, bool, float, list[str]]:
    """Check the time column; resample onto a uniform grid if the jitter exceeds tolerance."""
    dt = np.diff(t)
    if np.any(dt <= 0):
        i = int(np.flatnonzero(dt <= 0)[0])
        raise RecordError(f"{path}: column {tname}: time not strictly increasing at data row "
                          f"{i + 2} ({t[i]!r} then {t[i + 1]!r})")
    n = t.size
    duration = t[-1] - t[0]
    h_med = float(np.median(dt))
    if duration + h_med < MIN_DURATION_S:
        raise RecordError(f"{path}: {duration + h_med:.3g} s of data; at least "
                          f"{MIN_DURATION_S:g} s are needed")
    # least-squares uniform grid t0 + i h through the stamps (jitter-free estimate of the rate)
    i = np.arange(n, dtype=float)
    h, c = np.polyfit(i, t - t[0], 1)
    jitter = float(np.max(np.abs(t - t[0] - (c + h * i))) / h)
    if jitter <= tolerance:
        return acc, 1.0 / h, False, jitter, []
    gap = int(np.argmax(dt))
    if dt[gap] > MAX_GAP_SAMPLES * h_med:
        raise RecordError(f"{path}: column {tname}: gap of {dt[gap]:.4g} s ({dt[gap] / h_med:.0f}"
                          f" samples) at data row {gap + 2}; split the record")
    from scipy.interpolate import CubicSpline

    # the least-squares interval h, not the median: jitter biases the median of differences
    m = int(np.floor(duration / h)) + 1
    tu = t[0] + h * np.arange(m)
    out = {k: CubicSpline(t, v)(tu) for k, v in acc.items()}
    note = (f"non-uniform sampling (time stamps deviate up to {jitter:.2f} intervals from a "
            f"uniform grid, tolerance {tolerance:g}): resampled by cubic spline at "
            f"{1 / h:.6g} Hz")
    return out, 1.0 / h, True, jitter, [note]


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
    """Read an accelerometer record; the format is detected from the header.

    Parameters
    ----------
    path : str or Path
        CSV file: Klipper raw (``#time,accel_x,accel_y,accel_z``, mm/s^2, time in s),
        Klipper resonance PSD (``freq,psd_x,psd_y,psd_z,psd_xyz``, (mm/s^2)^2/Hz) or generic
        (a time column [s] and one or more acceleration columns).
    columns : str or list of str, optional
        Generic CSV: ``"TIME,ACC[,ACC2...]"`` by header name or 0-based index. Default: the
        first column is time, the others are accelerations.
    units : {"m/s2", "mm/s2", "g"}, optional
        Acceleration unit in the file. Default: mm/s2 for Klipper files, m/s2 for generic.
    axis : str, optional
        Channel to analyse (``x``, ``y``, ``z``, ``xyz`` or a generic column name). Default:
        the channel with the most dynamic energy (variance), reported in ``axis_reason``.
    jitter_tolerance : float
        Largest deviation of the time stamps from a uniform grid, in sample intervals,
        accepted without resampling (larger: cubic-spline resampling, reported).
    axis_name : str, optional
        The printer axis the file belongs to (``"x"``, ``"y"``...). Default: from the file
        name (``resonances_y_...``, ``raw_data_x_...``, a ``_x_`` token), else None.

    Returns
    -------
    Record
        Channels in m/s^2 (or (m/s^2)^2/Hz) on a uniform time (or frequency) grid.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> import numpy as np
    >>> from fcrm.measure import read_record
    >>> t = np.arange(0.0, 2.0, 1e-3)
    >>> rows = "\\n".join(f"{s:.4f},{1e3 * np.sin(2 * np.pi * 20 * s):.3f},0,0" for s in t)
    >>> with tempfile.TemporaryDirectory() as d:
    ...     path = Path(d) / "raw_data_x.csv"
    ...     _ = path.write_text("#time,accel_x,accel_y,accel_z\\n" + rows + "\\n")
    ...     rec = read_record(path)
    >>> print(f"{rec.format}, axis {rec.axis}, peak {np.abs(rec.signal()).max():.2f} m/s^2")
    klipper-raw, axis x, peak 1.00 m/s^2
    """
    p = Path(path)
    rec = _read(p, columns, units, axis, jitter_tolerance)
    name = axis_name_from_path(p) if axis_name is None else axis_name.strip().lower()
    return replace(rec, axis_name=name or None,
                   units_source="given" if units is not None else rec.units_source)


def axis_name_from_path(path: str | Path) -> str | None:
    """The printer axis a file name names: ``resonances_y_...``, ``raw_data_x_...``,
    ``calibration_data_x_...`` or a ``_x_`` / ``_y_`` / ``_z_`` token; None if none.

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


def _read(p: Path, columns, units, axis, jitter_tolerance) -> Record:
    if not p.is_file():
        raise RecordError(f"{p}: file not found")
    try:
        text = p.read_text()
    except UnicodeDecodeError:
        raise RecordError(f"{p}: not an accelerometer record (not a text file)") from None
    lines = text.split("\n", 64)[:64]  # the header is near the top; the body may be large
    first = next((k for k, ln in enumerate(lines) if ln.strip()), None)
    if first is None:
        raise RecordError(f"{p}: empty file" if not text.strip() else
                          f"{p}: not an accelerometer record (no header in the first lines)")
    head = [s.lower() for s in _split(lines[first])]
    if tuple(head[:4]) == KLIPPER_RAW:
        return _read_klipper_raw(p, text, first, units, axis, jitter_tolerance)
    if tuple(head[:5]) == KLIPPER_PSD:
        return _read_klipper_psd(p, text, first, units, axis)
    return _read_generic(p, text, first, columns, units, axis, jitter_tolerance)


def _read_klipper_raw(p, text, first, units, axis, tol) -> Record:
    data = _load_numbers(p, text, first + 1, 4)
    scale = _units(p, units, "mm/s2")
    names = ("time", "x", "y", "z")
    for k, nm in enumerate(KLIPPER_RAW):
        _finite(p, nm, data[:, k], first + 1)
    t = data[:, 0]
    acc = {names[k]: data[:, k] * scale for k in (1, 2, 3)}
    acc, rate, res, jit, notes = _uniform(p, "time", t, acc, tol)
    ax, why = _pick_axis(p, acc, axis, psd=False)
    return Record(str(p), "klipper-raw", acc, ax, why, rate, float(t[0]), res, jit,
                  notes=tuple(notes))


def _read_klipper_psd(p, text, first, units, axis) -> Record:
    data = _load_numbers(p, text, first + 1, 5)
    scale = _units(p, units, "mm/s2") ** 2
    for k, nm in enumerate(KLIPPER_PSD):
        _finite(p, nm, data[:, k], first + 1)
    f = data[:, 0]
    if np.any(np.diff(f) <= 0) or f[0] < 0:
        raise RecordError(f"{p}: column freq: frequencies must be >= 0 and increasing")
    if f.size < 8:
        raise RecordError(f"{p}: {f.size} frequency bins; at least 8 are needed")
    if np.any(data[:, 1:5] < 0):
        raise RecordError(f"{p}: PSD values must be >= 0")
    ch = {ax: data[:, k] * scale for k, ax in ((1, "x"), (2, "y"), (3, "z"))}
    ax, why = _pick_axis(p, ch, axis, psd=True)
    if ax == "xyz":
        ch = dict(ch, xyz=data[:, 4] * scale)
    return Record(str(p), "klipper-psd", ch, ax, why, float("nan"), frequency_hz=f)


def _read_generic(p, text, first, columns, units, axis, tol) -> Record:
    head = _split(text.split("\n", first + 1)[first])
    has_header = not all(_is_number(s) for s in head)
    if has_header and not any(s.replace("_", "").isalnum() for s in head):
        raise RecordError(f"{p}: not an accelerometer record (header {head[:4]!r})")
    data = _load_numbers(p, text, first + int(has_header), len(head) if has_header else 2)
    names = head if has_header else [str(k) for k in range(data.shape[1])]
    if data.shape[1] < 2:
        raise RecordError(f"{p}: need a time column and at least one acceleration column")
    if columns is None:
        sel = list(range(data.shape[1]))
    else:
        wanted = columns.split(",") if isinstance(columns, str) else list(columns)
        wanted = [w.strip() for w in wanted if w.strip()]
        if len(wanted) < 2:
            raise RecordError(f"{p}: columns {columns!r}: give TIME,ACC[,ACC...]", "columns")
        sel = []
        for w in wanted:
            if w in names:
                sel.append(names.index(w))
            elif w.isdigit() and int(w) < data.shape[1]:
                sel.append(int(w))
            else:
                raise RecordError(f"{p}: column {w!r} not found (columns: {', '.join(names)})",
                                  "columns")
    scale = _units(p, units, "m/s2")
    for k in sel:
        _finite(p, names[k], data[:, k], first + int(has_header))
    t = data[:, sel[0]]
    acc = {names[k]: data[:, k] * scale for k in sel[1:]}
    acc, rate, res, jit, notes = _uniform(p, names[sel[0]], t, acc, tol)
    ax, why = _pick_axis(p, acc, axis, psd=False)
    return Record(str(p), "generic", acc, ax, why, rate, float(t[0]), res, jit,
                  notes=tuple(notes))


def record_from_arrays(time_s: np.ndarray, channels: dict[str, np.ndarray], *,
                       axis: str | None = None, name: str = "<arrays>",
                       jitter_tolerance: float = JITTER_TOLERANCE) -> Record:
    """A Record from in-memory samples: time [s] and accelerations [m/s^2] per channel, with
    the checks `read_record` applies (finite, >= 2 s, increasing time, jitter)."""
    p = Path(name)
    t = np.asarray(time_s, dtype=float)
    acc = {k: np.asarray(v, dtype=float) for k, v in channels.items()}
    if not acc:
        raise RecordError(f"{name}: no acceleration channel", "channels")
    for k, v in {"time": t, **acc}.items():
        if v.shape != t.shape:
            raise RecordError(f"{name}: column {k}: {v.shape} samples, time has {t.shape}")
        _finite(p, k, v, 0)
    acc, rate, res, jit, notes = _uniform(p, "time", t, acc, jitter_tolerance)
    ax, why = _pick_axis(p, acc, axis, psd=False)
    return Record(name, "generic", acc, ax, why, rate, float(t[0]), res, jit,
                  notes=tuple(notes))
