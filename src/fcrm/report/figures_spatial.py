"""The square arm against the strip: the Floquet charts of both bending planes of the paper's
strip and of a square tube of the same mass per length, and the whirling chart of a nearly
square tube by multiple scales (`fcrm.whirl`)."""

from __future__ import annotations

import numpy as np

from fcrm.report._common import Context, FigureItem, TableItem, fmt, guarded, save, write_csv

PLANNED = [("spatial_planes", "The square arm against the strip: the parametric tongues of "
                              "both bending planes"),
           ("spatial_table", "The square arm against the strip: the two bending planes"),
           ("spatial_whirl", "Whirling of a nearly square tube under axial excitation "
                             "(multiple scales)")]
REQUIRES = ("fcrm.whirl",)

PAYLOAD = 0.05  # [kg], on both arms
WALL = 0.001  # [m], the square tube's wall
NEAR_SQUARE = {"beam.section": "rect_tube", "beam.width": 0.0195, "beam.height": 0.02,
               "beam.wall": 0.0015, "beam.length": 0.8, "beam.material": "aluminium_6061",
               "payload.mass": 0.1, "damping.ratio": 0.003, "model.modes": 1}


def square_of_same_mass(ctx: Context):
    """The paper's strip and a square tube of the same material, length, payload and mass per
    length (wall `WALL`: outer side b from 4 b t - 4 t^2 = A_strip)."""
    strip = ctx.config.with_overrides({"payload.mass": PAYLOAD})
    b = strip.beam
    if b.shape != "rect":
        strip = strip.with_overrides({"beam.section": "rect", "beam.width": b.width,
                                      "beam.thickness": b.thickness})
    area = strip.beam.section_area
    side = (area + 4 * WALL**2) / (4 * WALL)
    square = strip.with_overrides({"beam.section": "rect_tube", "beam.width": side,
                                   "beam.height": side, "beam.wall": WALL})
    return strip, square


def _arms(ctx: Context) -> list:
    from fcrm.errors import FcrmInputError
    from fcrm.plots.style import new_figure
    from fcrm.whirl import build_spatial_rom, check_out_of_plane, plane_charts, plane_rom

    arms = dict(zip(("strip", "square tube"), square_of_same_mass(ctx), strict=True))
    fig, ax = new_figure(2, 2, width=12.0, height=8.0)
    rows, cells, chart_rows = [], [], []
    for r, (name, cfg) in enumerate(arms.items()):
        rom3 = build_spatial_rom(cfg, 2)
        roms = [plane_rom(rom3, pl) for pl in ("in_plane", "out_of_plane")]
        f_w, f_v = (float(rm.natural_frequencies_hz[0]) for rm in roms)
        w1 = roms[0].natural_frequencies[0]
        g1 = roms[0].parametric[0, 0] / roms[0].mass[0, 0]
        a_crit = 4 * roms[0].damping_ratios[0] * w1**2 / abs(g1)  # multiple scales at 2 f1
        f = np.linspace(1.6 * f_w, 2.4 * f_w, ctx.n(61, 21))
        a = np.linspace(0.0, 4.0 * a_crit, ctx.n(17, 7))
        ch = plane_charts(rom3, f, a, critical_rtol=1e-3)
        ch.plot(ax[r], roms=roms)
        for p, (pl, c) in enumerate(zip(("in-plane", "out-of-plane"), ch.charts, strict=True)):
            ax[r, p].set_title(f"{name}: {pl} bending (f1 {fmt(f_v if p else f_w, 4)} Hz)",
                               fontsize=9)
            chart_rows += [[name, pl, fj, ai, c.max_multiplier[j, i]]
                           for j, fj in enumerate(f) for i, ai in enumerate(a)]
        crit = ch.to_dict()["critical_a0_by_plane_m_s2"]
        lowest = [min((x for x in c if x is not None), default=None) for c in crit]
        try:
            check_out_of_plane(rom3)
            whirl = ("cannot whirl under axial excitation (isotropic: the angular momentum "
                     "about the axis decays)" if abs(f_v / f_w - 1) < 1e-9 else "assessed")
        except FcrmInputError:  # the model refuses out-of-plane motion: say why
            f_t = rom3.meta["twist_separation"] * float(np.max(rom3.natural_frequencies_hz))
            whirl = (f"planar: its bending frequencies differ {fmt(f_v / f_w, 3)}-fold (no "
                     f"one-to-one resonance); its first twist frequency ({fmt(f_t, 3)} Hz) "
                     f"lies among its bending ones, so its out-of-plane motion is "
                     f"lateral-torsional, outside the nonlinear model in both planes")
        s = cfg.beam
        size = (f"{fmt(1e3 * s.width, 4)} x {fmt(1e3 * s.thickness, 3)} mm strip"
                if name == "strip" else
                f"{fmt(1e3 * s.width, 4)} x {fmt(1e3 * s.height, 4)} x {fmt(1e3 * WALL, 2)} mm")
        rows.append([name, size, s.density * s.section_area, f_w, f_v, f_v / f_w,
                     lowest[0], lowest[1], whirl])
        cells.append((name, size, fmt(s.density * s.section_area, 4), fmt(f_w, 4), fmt(f_v, 4),
                      fmt(f_v / f_w, 3),
                      *("none in range" if x is None else fmt(x, 3) for x in lowest), whirl))
    csv = write_csv(ctx, "spatial_planes.csv", ["arm", "plane", "frequency_hz", "a0_m_s2",
                                                "max_multiplier"], chart_rows)
    tcsv = write_csv(ctx, "spatial_table.csv", [
        "arm", "section", "mass_per_length_kg_m", "f1_in_plane_hz", "f1_out_of_plane_hz",
        "ratio", "lowest_critical_a0_in_plane_m_s2", "lowest_critical_a0_out_of_plane_m_s2",
        "whirl"], rows)
    ratio = rows[0][5]
    files = save(ctx, fig, "spatial_planes")
    cap = (f"Floquet charts (largest multiplier of the linearised model, per plane; "
           f"<code>fcrm.whirl.plane_charts</code>) over the axial excitation frequency and "
           f"amplitude, about twice each arm's first in-plane frequency, payload "
           f"{PAYLOAD:g} kg. Top: the paper's strip; its out-of-plane first frequency is "
           f"{fmt(ratio, 3)} times the in-plane one, so its out-of-plane tongue 2 f_v lies far "
           f"outside the frame: axial ripple that excites the strip's bending excites it in "
           f"its own plane only, and the strip stays planar. Bottom: a square tube of the same "
           f"material, length and mass per length ({rows[1][1]}): both planes have the same "
           f"tongue at 2 f1 (its first frequency is {fmt(rows[1][3] / rows[0][3], 3)} times the "
           f"strip's), so a parametric response can take either plane, and where the two "
           f"frequencies are only nearly equal, the planar response can whirl (next figure).")
    table = TableItem(
        "spatial_table", PLANNED[1][1],
        "The two arms of the charts: mass per length, the first frequency of each bending "
        "plane, the lowest critical axial amplitude of each plane's tongue in the chart's "
        "range (Floquet, refined), and whether the nonlinear model in both planes can show "
        "whirling.",
        ("arm", "section", "mass per length [kg/m]", "f1 in-plane [Hz]",
         "f1 out-of-plane [Hz]", "ratio", "lowest a0_crit in-plane [m/s²]",
         "lowest a0_crit out-of-plane [m/s²]", "whirl"), tuple(cells), tcsv)
    return [FigureItem("spatial_planes", PLANNED[0][1], cap, files + (csv,)), table]


def _whirl(ctx: Context) -> list:
    from fcrm.plots.style import new_figure
    from fcrm.whirl import one_to_one, whirl_boundary_multiple_scales

    cfg = ctx.config.with_overrides(NEAR_SQUARE)
    eq = one_to_one(cfg)
    f_w, f_v = (float(w) / (2 * np.pi) for w in eq.omega_rad_s)
    f = np.linspace(1.98 * f_w, 2.02 * f_w, ctx.n(81, 41))
    a = np.linspace(20.0, 400.0, ctx.n(77, 21))
    res = whirl_boundary_multiple_scales(cfg, f, a)
    f_probe = 40.2
    onset = eq.onset_a0(f_probe, 400.0)
    fig, ax = new_figure(width=7.5, height=4.6)
    res.plot(ax)
    if onset is not None:
        ax.plot([f_probe], [onset], "r*", ms=11, label=f"onset at {f_probe:g} Hz")
        ax.legend(fontsize=8, loc="lower right")
    ax.set_title("nearly square tube: whirling of the in-plane response (multiple scales)",
                 fontsize=9)
    files = save(ctx, fig, "spatial_whirl")
    rows = [[fj, ai, res.max_multiplier[i, j], res.planar_tip_amplitude_mm[i, j]]
            for i, ai in enumerate(a) for j, fj in enumerate(f)]
    csv = write_csv(ctx, "spatial_whirl.csv", ["frequency_hz", "a0_m_s2",
                                               "out_of_plane_max_multiplier",
                                               "planar_tip_amplitude_mm"], rows)
    tip = None
    if onset is not None:
        amp = max(eq.planar_amplitudes(f_probe, onset, 0), key=abs)
        tip = 1e3 * abs(amp * eq.tip_shape[0])
    cap = (f"A {NEAR_SQUARE['beam.width'] * 1e3:g} x {NEAR_SQUARE['beam.height'] * 1e3:g} x "
           f"{NEAR_SQUARE['beam.wall'] * 1e3:g} mm aluminium tube, "
           f"L = {NEAR_SQUARE['beam.length']:g} m, {NEAR_SQUARE['payload.mass']:g} kg payload, "
           f"ζ = {NEAR_SQUARE['damping.ratio']:g}: first frequencies {fmt(f_w, 4)} Hz "
           f"in-plane and {fmt(f_v, 4)} Hz out-of-plane ({fmt(100 * (1 - f_v / f_w), 2)} % "
           f"apart). Colour: the largest out-of-plane Floquet multiplier of the in-plane "
           f"(stiffer plane's) parametric response from the modulation equations of the "
           f"one-to-one resonance (<code>fcrm.whirl.whirl_boundary_multiple_scales</code>; "
           f"blank: no in-plane response); white: the whirling boundary |μ| = 1. Above it the "
           f"planar response is unstable to out-of-plane motion"
           + (f"; at {f_probe:g} Hz the onset is a0 = {fmt(onset, 4)} m/s², where the tip "
              f"amplitude is {fmt(tip, 3)} mm" if onset is not None else "")
           + ". The motion then passes to the softer plane, whose planar response stays "
           "stable. A square tube (equal frequencies) cannot whirl under axial excitation, "
           "and the paper's strip stays planar. <code>fcrm whirl</code> gives the Floquet "
           "chart of the integrated orbits, <code>fcrm envelope --set model.planes=2</code> "
           "whether a drive's ripple makes an arm whirl anywhere in its speed range.")
    return [FigureItem("spatial_whirl", PLANNED[2][1], cap, files + (csv,))]


def build(ctx: Context) -> list:
    ctx.log(f"  {PLANNED[0][1]} ...")
    items = guarded(ctx, PLANNED[0][0], PLANNED[0][1], _arms)
    if len(items) == 1:  # failed: the table with it
        items.append(type(items[0])(PLANNED[1][0], PLANNED[1][1], items[0].reason,
                                    failed=True))
    ctx.log(f"  {PLANNED[2][1]} ...")
    return items + guarded(ctx, PLANNED[2][0], PLANNED[2][1], _whirl)
