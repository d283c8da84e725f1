"""`fcrm reproduce`: the paper's figures and tables recomputed, corrected and extended, as one
offline HTML report with every figure as PNG + SVG and the data behind it as CSV.

Each figure group lives in its own module (figures_*.py) with PLANNED (the items it makes),
REQUIRES (the analysis modules it calls) and build(ctx). A group whose modules do not import
is not skipped silently: its planned items appear in the report as missing, with the reason.
"""

from __future__ import annotations

import importlib
import sys
import time
import traceback
from dataclasses import dataclass
from pathlib import Path

from fcrm.errors import FcrmInputError
from fcrm.report._common import Context, FigureItem, MissingItem, NoteItem, TableItem
from fcrm.report.html import Section, markdown_to_html, render_page

__all__ = ["ReportResult", "reproduce", "GROUPS"]

#: The report's sections: (anchor, section title, introduction, figure module).
GROUPS: tuple[tuple[str, str, str, str], ...] = (
    ("modes", "Modes of the arm with payload (Figs. 2-3, Table 1)",
     "<p>Analytic modes with the tip-mass boundary conditions (<code>fcrm.modal</code>) and an "
     "independent finite-element model (<code>fcrm.fem</code>).</p>", "figures_modes"),
    ("parametric", "Principal parametric resonance (Figs. 4-8)",
     "<p>First-order multiple scales of one mode at a time (<code>fcrm.perturbation</code>), "
     "in physical units: excitation frequency Ω/2π [Hz], axial base acceleration amplitude a0 "
     "[m/s²], tip amplitude [mm]. Solid: stable, dashed: unstable, dash-dot: backbone (the "
     "paper's spine line).</p>", "figures_perturbation"),
    ("beyond", "Beyond the paper",
     "<p>Checks of the perturbation results by other methods, and the arm in operation.</p>",
     "figures_beyond"),
    ("exact", "Large deflection: cubic versus geometrically exact kinematics (Fig. 13)",
     "<p>The arm's parametric vibration saturates only at large deflection; the cubic model is "
     "compared with the geometrically exact one (<code>fcrm.exact</code>).</p>",
     "figures_exact"),
    ("shaping", "Vibration control: input shapers for the arm's moves",
     "<p>Input shaping of the commanded acceleration (<code>fcrm.shaping</code>, "
     "<code>fcrm shaper</code>), verified on the nonlinear models.</p>", "figures_shaping"),
    ("gravity", "Gravity: hanging, standing and horizontal arms",
     "<p>The paper leaves gravity out. Gravity is a constant base acceleration "
     "(<code>[gravity]</code>, <code>fcrm.gravity</code>): prestress, sag, buckling, and the "
     "analyses about the static equilibrium.</p>", "figures_gravity"),
    ("design", "Sizing the arm (fcrm design)",
     "<p>The lightest arm, and the mass / cycle-time trade-off, that meets requirements on the "
     "first frequency, sag, the drive's ripple margin and the shaped move's residual "
     "(<code>fcrm.design</code>).</p>", "figures_design"),
    ("spatial", "The square arm against the strip",
     "<p>The arm bending in both planes (<code>fcrm.whirl</code>): a square or nearly square "
     "arm, whose two bending frequencies are equal or close, can leave the plane of its "
     "parametric vibration and whirl; the paper's strip, whose two bending frequencies differ "
     "about 34-fold, stays planar.</p>", "figures_spatial"),
)


@dataclass(frozen=True)
class ReportResult:
    """What `reproduce` wrote: the report's path, its files and the items missing or failed.

    Parameters
    ----------
    html_path : Path
        The report, ``out_dir/report.html``.
    files : tuple of Path
        Every figure (PNG + SVG), table and data file (CSV) written.
    figures : tuple of str
        Keys of the figures drawn.
    tables : tuple of str
        Keys of the tables written.
    missing : tuple of MissingItem
        Planned items whose analysis module is not available (with the reason).
    failed : tuple of MissingItem
        Items whose analysis raised (with the error).
    elapsed_s : float
        Wall-clock time of the whole report [s].
    timings_s : dict
        Wall-clock time per figure group [s].

    Examples
    --------
    >>> from fcrm.report import reproduce
    >>> result = reproduce("out/", quick=True)  # doctest: +SKIP
    >>> result.html_path, len(result.failed)  # doctest: +SKIP
    (PosixPath('out/report.html'), 0)
    """

    html_path: Path
    files: tuple[Path, ...]
    figures: tuple[str, ...]
    tables: tuple[str, ...]
    missing: tuple[MissingItem, ...]
    failed: tuple[MissingItem, ...]
    elapsed_s: float
    timings_s: dict


def _import_group(name: str):
    return importlib.import_module(f"fcrm.report.{name}")


def _missing_modules(requires: tuple[str, ...]) -> str | None:
    for mod in requires:
        try:
            importlib.import_module(mod)
        except ImportError as exc:
            return f"Module {mod} is not available ({type(exc).__name__}: {exc})."
    return None


def _run_group(ctx: Context, mod) -> list:
    why = _missing_modules(tuple(getattr(mod, "REQUIRES", ())))
    if why is not None:
        return [MissingItem(k, t, why + " This item is drawn once the module lands.")
                for k, t in mod.PLANNED]
    try:
        return list(mod.build(ctx))
    except FcrmInputError:
        raise
    except Exception as exc:  # a bug in an analysis: report it, do not hide it
        ctx.log(traceback.format_exc())
        reason = f"{type(exc).__name__}: {exc}"
        return [MissingItem(k, t, "The analysis raised " + reason, failed=True)
                for k, t in mod.PLANNED]


def _meta(ctx: Context, elapsed: float, quick: bool) -> str:
    import numpy as np

    import fcrm

    cfg = ctx.config
    zeta = cfg.damping.ratios([1.0])[0] if cfg.damping.dimensionless is None else float("nan")
    return (f"fcrm {getattr(fcrm, '__version__', '')} · generated "
            f"{time.strftime('%Y-%m-%d %H:%M:%S')} in {elapsed:.1f} s"
            f"{' · quick mode (coarse grids)' if quick else ''} · the paper's arm: "
            f"L = {cfg.beam.length:g} m, ρ = {cfg.beam.density:g} kg/m³, "
            f"A = {cfg.beam.section_area:g} m², E = {cfg.beam.youngs_modulus:g} Pa, "
            f"I = {cfg.beam.section_second_moment:g} m⁴, modal damping ratio ζ = {zeta:g}, "
            f"payloads 0, 0.05, 0.1 kg · numpy {np.__version__}")


def reproduce(out_dir: str | Path, quick: bool = False, progress: bool = True,
              config=None) -> ReportResult:
    """Recompute the figures and tables of Ju et al. (2017) as an offline HTML report.

    Every figure and table of the paper, corrected, plus the checks beyond the paper, go to
    ``out_dir/report.html`` with PNG/SVG/CSV files beside it.

    Parameters
    ----------
    out_dir : str or Path
        Output folder (created if missing).
    quick : bool
        Coarser grids (for CI and the documentation site).
    progress : bool
        One line per step on stderr.
    config : Config, optional
        The arm (default: the paper's arm, ``fcrm.config.load_config()``).

    Returns
    -------
    ReportResult
        ``html_path``, the files written, and the items missing or failed.

    Examples
    --------
    >>> from fcrm.report import reproduce
    >>> result = reproduce("out/", quick=True)  # doctest: +SKIP
    """
    from fcrm.config import load_config
    from fcrm.report._docs import ASSUMPTIONS_MD, ERRATA_MD

    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise FcrmInputError(f"--out: {out} exists and is not a folder")
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()

    def log(msg: str) -> None:
        if progress:
            sys.stderr.write(f"[{time.perf_counter() - t0:6.1f} s] {msg}\n")
            sys.stderr.flush()

    ctx = Context(out, bool(quick), load_config() if config is None else config, log=log)
    sections, notes, timings = [], [], {}
    for anchor, title, intro, modname in GROUPS:
        t = time.perf_counter()
        log(f"{title} ...")
        items = _run_group(ctx, _import_group(modname))
        timings[anchor] = time.perf_counter() - t
        notes += [it for it in items if isinstance(it, NoteItem)]
        sections.append(Section(anchor, title, intro,
                                tuple(it for it in items if not isinstance(it, NoteItem))))
    sections.append(Section("errata", "Errata: where fcrm differs from the paper",
                            "<p class=\"meta\">From docs/errata.md (a copy ships with the "
                            "package).</p>" + markdown_to_html(ERRATA_MD, heading_offset=2), ()))
    sections.append(Section("assumptions", "Assumptions and limits of the model",
                            markdown_to_html(ASSUMPTIONS_MD) + _limits_html(), ()))
    items = [it for s in sections for it in s.items]
    missing = [it for it in items if isinstance(it, MissingItem) and not it.failed]
    failed = [it for it in items if isinstance(it, MissingItem) and it.failed]
    elapsed = time.perf_counter() - t0
    page = render_page("fcrm: Ju et al. (2017) reproduced, corrected and extended",
                       _meta(ctx, elapsed, quick), sections, notes, missing + failed)
    html_path = out / "report.html"
    html_path.write_text(page, encoding="utf-8")
    files = [html_path]
    for it in items:
        if isinstance(it, FigureItem):
            files += [out / f for f in it.files]
        elif isinstance(it, TableItem):
            files.append(out / it.csv)
    log(f"done: {html_path}")
    return ReportResult(html_path, tuple(files),
                        tuple(it.key for it in items if isinstance(it, FigureItem)),
                        tuple(it.key for it in items if isinstance(it, TableItem)),
                        tuple(missing), tuple(failed), elapsed, timings)


def _limits_html() -> str:
    return (
        "<h3>Limits of the analyses in this report</h3><ul>"
        "<li>Figs. 4-8 use first-order multiple scales of <i>one</i> mode: valid for small "
        "damping, small detuning and amplitudes where the cubic terms are a small correction. "
        "Coupling to other modes (combination resonances) is only in the Floquet chart and the "
        "simulations.</li>"
        "<li>The cubic model is trusted up to a tip deflection of about 0.2 L (80 mm for the "
        "paper's arm); the figures mark that level. Mode 1 of this arm is only weakly hardening, "
        "so its parametric responses reach that level close above threshold: those parts of "
        "the curves show the trend, not a quantitative amplitude.</li>"
        "<li>The Floquet chart is the stability of the trivial state of the linearised N-mode "
        "model; it does not give amplitudes.</li>"
        "<li>Damping is linear modal damping ζ = 0.01 in every mode unless configured; the "
        "paper's 'damping 0.1' is an ε-scaled dimensionless value whose physical size is not "
        "defined without ε (erratum 9).</li>"
        "<li>The paper's Table 1 payloads do not match its frequencies (erratum 11); this "
        "report uses the stated payloads 0, 0.05 and 0.1 kg throughout.</li></ul>")
