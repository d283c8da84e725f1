"""What every record reader shares: RecordError, acceleration units, numbers in messages."""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from fcrm.errors import FcrmInputError

G0 = 9.80665  # m/s^2 per g (standard gravity)
# the unit spellings accepted (after _unit_key: lower case, no spaces, ^ and ² dropped)
UNITS = {"m/s2": 1.0, "mm/s2": 1e-3, "g": G0}
_ALIASES = {"m/s2": 1.0, "ms-2": 1.0, "m/s/s": 1.0, "m.s-2": 1.0, "mps2": 1.0, "m/sec2": 1.0,
            "mm/s2": 1e-3, "mms-2": 1e-3, "mm/s/s": 1e-3, "mm.s-2": 1e-3, "mm/sec2": 1e-3,
            "cm/s2": 1e-2, "g": G0, "gn": G0, "g0": G0, "gee": G0, "mg": 1e-3 * G0}
KNOWN_UNITS = "m/s2, mm/s2, cm/s2, g or mg"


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


def num(x: float, digits: int = 12) -> str:
    """A number as a person writes it: ``1234.57``, not ``np.float64(1234.57)``."""
    x = float(x)
    if not np.isfinite(x):
        return str(x)
    return f"{x:.{digits}g}"


def _unit_key(u: str) -> str:
    k = u.strip().lower().replace("²", "2").replace("^", "").replace(" ", "")
    return k.replace("·", ".").replace("sec", "s")


def unit_scale(u: str) -> float | None:
    """Factor from the unit ``u`` to m/s^2, or None if it is not an acceleration unit."""
    return _ALIASES.get(_unit_key(u))


def units_factor(path: Path | str, units: str | None, stated: str | None, default: str,
                 what: str = "the file states") -> tuple[float, str, str]:
    """(factor to m/s^2, unit, units_source) from the units= argument, else the unit the
    file states, else the format's default. An unknown unit is a one-line RecordError."""
    if units is not None:
        s = unit_scale(units)
        if s is None:
            raise RecordError(f"{path}: units {units!r} unknown (use {KNOWN_UNITS})", "units")
        return s, units, "given"
    if stated is not None and stated.strip() and stated.strip().upper() != "NONE":
        s = unit_scale(stated)
        if s is None:
            raise RecordError(f"{path}: {what} the unit {stated.strip()!r}, not an acceleration "
                              f"unit: give the acceleration unit with units ({KNOWN_UNITS})",
                              "units")
        return s, stated.strip(), "file"
    return unit_scale(default), default, "default"


_BRACKET = re.compile(r"^(.*?)\s*[\[(]\s*([^\])]*?)\s*[\])]\s*$")


def split_unit(name: str) -> tuple[str, str | None]:
    """``"acc_x [g]"`` -> (``"acc_x"``, ``"g"``); ``"t"`` -> (``"t"``, None)."""
    m = _BRACKET.match(name)
    if m and m.group(1) and m.group(2):
        return m.group(1), m.group(2)
    return name, None


def finite(path: Path | str, name: str, v: np.ndarray, lines: np.ndarray | None = None) -> None:
    """A one-line RecordError at the first NaN or inf sample of a column."""
    bad = np.flatnonzero(~np.isfinite(v))
    if bad.size:
        where = f"data row {bad[0] + 1}"
        if lines is not None and bad[0] < len(lines):
            where += f" (line {int(lines[bad[0]])})"
        raise RecordError(f"{path}: column {name}: NaN or inf sample at {where}")


@dataclass
class Raw:
    """Samples as a file holds them, before the time base and the units (internal)."""

    format: str
    time_s: np.ndarray  # time stamps [s] (PSD files: the bin frequencies [Hz])
    channels: dict[str, np.ndarray]  # in the file's unit
    units: dict[str, str | None]  # the unit each channel states (None: not stated)
    notes: list[str] = field(default_factory=list)
    time_name: str = "time"
    lines: np.ndarray | None = None  # 1-based line of each sample (text files)
    default_unit: str = "m/s2"
    extra: dict = field(default_factory=dict)
