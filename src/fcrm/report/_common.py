"""Report building blocks: the run context (configs and models, built once), figure / table
records, and the writers for figure files (PNG + SVG) and their data (CSV)."""

from __future__ import annotations

import csv
import math
import traceback
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from fcrm.config import Config, load_config

CONSISTENT, JU2017 = "consistent", "ju2017"


@dataclass(frozen=True)
class _Item:
    """What every item of the report has: its key and its title."""

    key: str
    title: str


@dataclass(frozen=True)
class FigureItem(_Item):
    """One figure of the report: files are names relative to the report folder (PNG first)."""

    caption: str
    files: tuple[str, ...]
    paper: str = ""  # "Fig. 4" or "" (beyond the paper)


@dataclass(frozen=True)
class TableItem(_Item):
    """One table: header and rows of already formatted cells; csv: file name of its data."""

    caption: str
    header: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    csv: str
    paper: str = ""


@dataclass(frozen=True)
class NoteItem(_Item):
    """A highlighted statement (HTML) shown in the report's summary at the top."""

    html: str


@dataclass(frozen=True)
class MissingItem(_Item):
    """A planned figure or table that could not be made, and why (shown in the report)."""

    reason: str
    failed: bool = False  # True: the analysis raised (a bug); False: its module is not there


@dataclass
class Context:
    """Everything the figure groups share: output folder, grid resolution, the base config and
    a cache of reduced-order models keyed by (payload [kg], formulation, modes)."""

    out_dir: Path
    quick: bool
    config: Config = field(default_factory=load_config)
    _roms: dict = field(default_factory=dict)
    log: Callable[[str], None] = lambda msg: None

    def cfg(self, payload_kg: float, formulation: str = CONSISTENT) -> Config:
        """The base config with payload.mass [kg] and model.formulation set."""
        return self.config.with_overrides({"payload.mass": float(payload_kg),
                                           "model.formulation": formulation})

    def rom(self, payload_kg: float, formulation: str = CONSISTENT, modes: int = 3):
        """Reduced-order model (cached) of the arm with payload_kg [kg]."""
        from fcrm.rom import build_rom

        key = (float(payload_kg), formulation, int(modes))
        if key not in self._roms:
            self._roms[key] = build_rom(self.cfg(payload_kg, formulation), modes=modes)
        return self._roms[key]

    def n(self, full: int, quick: int) -> int:
        """Grid size: `full` points, or `quick` with --quick."""
        return quick if self.quick else full

    def path(self, name: str) -> Path:
        return self.out_dir / name


def save(ctx: Context, fig, stem: str) -> tuple[str, str]:
    """Write fig as STEM.png and STEM.svg beside the report; close it."""
    from fcrm.plots.style import save_figure

    save_figure(fig, ctx.path(stem + ".png"), formats=("svg",))
    return stem + ".png", stem + ".svg"


def _cell(v) -> str:
    if isinstance(v, bool | np.bool_):
        return "1" if v else "0"
    if isinstance(v, float | np.floating):
        return "nan" if math.isnan(v) else ("inf" if math.isinf(v) and v > 0 else
                                            "-inf" if math.isinf(v) else repr(float(v)))
    return str(v)


def write_csv(ctx: Context, name: str, header: Sequence[str], rows: Iterable[Sequence]) -> str:
    """Write rows under header to NAME (comma separated, full precision); return NAME."""
    with ctx.path(name).open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(list(header))
        for r in rows:
            w.writerow([_cell(v) for v in r])
    return name


def series_rows(series: str, x: np.ndarray, y: np.ndarray, stable=None, **extra) -> list[list]:
    """Long-format CSV rows (series, x, y, stable, extra columns...) of one curve."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    st = np.ones(x.shape, bool) if stable is None else np.asarray(stable, bool)
    ext = list(extra.values())
    return [[series, x[k], y[k], bool(st[k]), *ext] for k in range(x.size)]


def fmt(v: float, digits: int = 3) -> str:
    """A number for a caption or table: `digits` significant figures, no exponent for
    ordinary magnitudes."""
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "n/a"
    if math.isinf(v):
        return "unbounded"
    v = float(v)
    if v == 0:
        return "0"
    mag = math.floor(math.log10(abs(v)))
    if -4 <= mag < 6:
        return f"{v:.{max(digits - 1 - mag, 0)}f}"
    return f"{v:.{digits - 1}e}"


def pct(v: float, digits: int = 2) -> str:
    """A signed percentage of the fraction v."""
    return f"{100 * v:+.{digits}f} %"


def payload_label(mt: float) -> str:
    return f"$m_t$ = {mt:g} kg"


def guarded(ctx: Context, key: str, title: str, fn: Callable[[Context], object]) -> list:
    """fn(ctx) as a list of items; if it raises, one failed MissingItem that says why (the
    traceback goes to the progress log), so one broken analysis does not hide the others."""
    from fcrm.errors import FcrmInputError

    try:
        out = fn(ctx)
    except FcrmInputError:
        raise
    except Exception as exc:
        ctx.log(traceback.format_exc())
        return [MissingItem(key, title, f"The analysis raised {type(exc).__name__}: {exc}",
                            failed=True)]
    return list(out) if isinstance(out, list | tuple) else [out]
