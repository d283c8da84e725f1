"""Figs. 4-8: principal parametric resonance of modes 1 and 2 by first-order multiple scales
(fcrm.perturbation), corrected model beside the paper's printed coefficients (ju2017).

The paper draws Figs. 4-5 at a0 = 1.5 m/s^2, which lies below every first-order threshold of
the corrected model: there the trivial state is the only steady state. The corrected figures
are drawn at the same a0 *relative to each threshold* (REL_A0 x a0*(m_t)), and every caption
says so with the thresholds computed at run time.
"""

from __future__ import annotations

import numpy as np

from fcrm.plots.branches import draw_branch, panel, style_legend, validity_line
from fcrm.report._common import (
    CONSISTENT,
    JU2017,
    Context,
    FigureItem,
    NoteItem,
    TableItem,
    fmt,
    save,
    write_csv,
)

PLANNED = [("table_thresholds", "Thresholds of the principal parametric resonances"),
           ("fig04", "Fig. 4: parametric resonance of mode 1"),
           ("fig05", "Fig. 5: parametric resonance of mode 2"),
           ("fig06", "Fig. 6: parametric resonance at three excitation levels"),
           ("fig07", "Fig. 7: instability boundary of mode 1"),
           ("fig08", "Fig. 8: instability boundary of mode 2")]
REQUIRES = ("fcrm.perturbation",)

REL_A0 = 1.5  # Figs. 4-5 drawn at a0 = REL_A0 x a0*(m_t)
FIG6_REL = (1.2, 1.5, 2.0)  # Fig. 6: three excitation levels relative to a0*
FIG6_PAYLOAD = 0.05  # [kg]
ER_DETUNING = 0.5  # excitation responses at Omega/2 - omega_p = +-0.5 zeta omega_p
PAPER_XI = 0.1  # the paper's dimensionless damping (Sect. 4)


def _payloads() -> list[float]:
    from fcrm.paper import PAYLOADS_KG

    return list(PAYLOADS_KG)


def _paper_a0() -> float:
    from fcrm.paper import FIGURE_A0_M_S2

    return float(FIGURE_A0_M_S2)


def _list(vals, digits=3) -> str:
    return ", ".join(fmt(v, digits) for v in vals)


def _mono(vals, increasing: bool) -> bool:
    pairs = list(zip(vals, vals[1:], strict=False))
    return all((b > a) if increasing else (b < a) for a, b in pairs)


def _yes(ok: bool) -> str:
    return "agree" if ok else "disagree"


# --- thresholds -----------------------------------------------------------------------------

def _thresholds(ctx: Context) -> dict:
    from fcrm.perturbation import critical_a0

    return {(mt, form, p): critical_a0(ctx.rom(mt, form), p)
            for mt in _payloads() for form in (CONSISTENT, JU2017) for p in (1, 2)}


def _paper_damping_thresholds(ctx: Context, eps: float) -> list[float]:
    """Mode-1 thresholds [m/s^2] of the paper's formulation with its xi = 0.1 at epsilon."""
    from fcrm.perturbation import critical_a0
    from fcrm.rom import build_rom

    out = []
    for mt in _payloads():
        cfg = ctx.config.with_overrides({"payload.mass": mt, "model.formulation": JU2017,
                                         "damping.dimensionless": PAPER_XI,
                                         "model.epsilon": eps})
        out.append(critical_a0(build_rom(cfg, modes=3), 1))
    return out


def _threshold_items(ctx: Context, th: dict) -> list:
    a0p = _paper_a0()
    pl = _payloads()
    rows, data = [], []
    for p in (1, 2):
        for mt in pl:
            c, j = th[(mt, CONSISTENT, p)], th[(mt, JU2017, p)]
            rows.append((str(p), f"{mt:g}", fmt(c, 3), fmt(j, 3), fmt(a0p / c, 3),
                         "yes" if a0p < min(c, j) else "no"))
            data.append([p, mt, c, j, a0p / c, a0p < c])
    csv = write_csv(ctx, "table_thresholds.csv",
                    ["mode", "payload_kg", "a0_crit_consistent_m_s2", "a0_crit_ju2017_m_s2",
                     "paper_a0_over_a0_crit", "paper_a0_below"], data)
    allbelow = all(d[5] for d in data)
    cons = {p: [th[(mt, CONSISTENT, p)] for mt in pl] for p in (1, 2)}
    eps1, eps01 = _paper_damping_thresholds(ctx, 1.0), _paper_damping_thresholds(ctx, 0.1)
    zeta = ctx.rom(pl[0]).damping_ratios[0]
    cap = (f"a0* = 4 ζ_p ω_p² M0_pp / G_pp (first order, at Ω = 2ω_p, ζ = {fmt(zeta, 2)}), "
           f"from <code>fcrm.perturbation.critical_a0</code>. The paper's a0 = {fmt(a0p)} m/s² "
           f"is {'below every' if allbelow else 'not below every'} threshold, in both "
           f"formulations. With the paper's own damping ξ = {PAPER_XI:g} (ε-scaled) the mode-1 "
           f"thresholds of its formulation are {_list(eps1)} m/s² for ε = 1 and "
           f"{_list(eps01)} m/s² for ε = 0.1: they scale with ε, which the paper never gives "
           f"(erratum 9).")
    table = TableItem("table_thresholds", "Thresholds a0* of the principal parametric "
                      "resonances [m/s²]", cap,
                      ("mode", "m_t [kg]", "a0* consistent", "a0* ju2017 (paper's coeff.)",
                       "paper's a0 / a0*", "paper's a0 below both"), tuple(rows), csv)
    note = NoteItem(
        "note_threshold", "The paper's excitation gives no parametric resonance",
        f"At the paper's a0 = {fmt(a0p)} m/s² (Figs. 4-5) the corrected model (ζ = "
        f"{fmt(zeta, 2)}) is {'below every' if allbelow else 'not below every'} first-order "
        f"threshold: mode 1 needs {_list(cons[1], 4)} m/s² and mode 2 {_list(cons[2], 4)} m/s² for "
        f"m_t = {', '.join(f'{m:g}' for m in pl)} kg, so the trivial state is the only steady "
        f"state and the paper's curves at that a0 do not exist. Figs. 4-5 below are drawn at "
        f"a0 = {REL_A0:g} × a0*(m_t) and Fig. 6 at {', '.join(f'{r:g}' for r in FIG6_REL)} × "
        f"a0*, i.e. at the paper's excitation <i>relative to the threshold</i>; the paper's "
        f"printed coefficients (ju2017) are shown beside the corrected ones.")
    return [note, table]


# --- Figs. 4 and 5 ---------------------------------------------------------------------------

def _frc_panel(ax, ctx: Context, mode: int, form: str, th: dict, rows: list, tag: str) -> dict:
    """Frequency responses of `mode` for the three payloads at REL_A0 x a0*; returns info."""
    from fcrm.perturbation import default_frequency_range, frequency_response, mode_coefficients
    from fcrm.plots.style import COLORS

    info = {"amp0": [], "kappa": [], "character": [], "ymax": 0.0}
    for i, mt in enumerate(_payloads()):
        rom = ctx.rom(mt, form)
        c = mode_coefficients(rom, mode)
        a0 = REL_A0 * th[(mt, form, mode)]
        lo, hi = default_frequency_range(c, a0)
        res = frequency_response(rom, mode, a0, np.linspace(lo, hi, ctx.n(401, 161)))
        f2 = 2 * c.frequency_hz
        for b in res.branches:
            draw_branch(ax, b.frequency_hz, b.tip_amplitude_mm, b.stable, COLORS[i],
                        f"m_t = {mt:g} kg (2f_p = {f2:.3f} Hz)" if b.name == "upper" else None,
                        shift=f2)
            rows += [[tag, form, mt, a0, b.name, f, f - f2, amp, bool(s)] for f, amp, s in
                     zip(b.frequency_hz, b.tip_amplitude_mm, b.stable, strict=True)]
            if b.kind == "nontrivial":
                info["ymax"] = max(info["ymax"], float(np.max(b.tip_amplitude_mm)))
        ax.plot(res.backbone_frequency_hz - f2, res.backbone_tip_amplitude_mm, color=COLORS[i],
                ls="-.", lw=0.9)
        rows += [[tag, form, mt, a0, "backbone", f, f - f2, amp, True] for f, amp in
                 zip(res.backbone_frequency_hz, res.backbone_tip_amplitude_mm, strict=True)]
        for j in res.jumps:
            arrow = ax.annotate("", xy=(j["frequency_hz"] - f2, j["to_mm"]),
                                xytext=(j["frequency_hz"] - f2, j["from_mm"]),
                                arrowprops={"arrowstyle": "->", "color": COLORS[i], "lw": 0.9})
            arrow.set_in_layout(False)  # may reach above the axes' top
        from fcrm.perturbation import steady_amplitude

        info["amp0"].append(steady_amplitude(rom, mode, f2, a0))
        info["kappa"].append(c.kappa)
        info["character"].append(c.character)
        info["xlim"] = (lo - f2, hi - f2)
    L = ctx.rom(0.0).length
    ax.set_xlabel("detuning Ω/2π − 2f_p [Hz]")
    ax.set_ylabel("tip amplitude [mm]")
    _zoom(ax, [r for r in rows if r[0] == tag and r[4] not in ("trivial", "backbone")],
          6, 7, 1e3 * L)
    validity_line(ax, L)
    return info


def _zoom(ax, rows: list, ix: int, iy: int, ycap: float) -> None:
    """Limits that show the nontrivial branches up to min(their top, ycap) [mm], with margins
    of 35 % of their width on both sides (the tongues are narrow against the default window)."""
    if not rows:
        return
    x = np.array([r[ix] for r in rows], float)
    y = np.array([r[iy] for r in rows], float)
    top = min(1.08 * float(np.nanmax(y)), ycap)
    sel = x[y <= top]
    if sel.size < 2:
        return
    lo, hi = float(sel.min()), float(sel.max())
    pad = 0.35 * (hi - lo) if hi > lo else 1.0
    ax.set_xlim(lo - pad, hi + pad)
    ax.set_ylim(0, top)


def _er_panel(ax, ctx: Context, mode: int, rows: list) -> dict:
    """Excitation responses at detuning 2 mu on the side of the nonlinearity (subcritical)."""
    from fcrm.perturbation import excitation_response, mode_coefficients
    from fcrm.plots.style import COLORS

    info = {"saddle": [], "bif": [], "ymax": 0.0}
    for i, mt in enumerate(_payloads()):
        rom = ctx.rom(mt)
        c = mode_coefficients(rom, mode)
        side = 1.0 if c.lam > 0 else -1.0
        fz = float(c.hz_of_nu(side * ER_DETUNING * c.mu))
        res = excitation_response(rom, mode, fz)
        res = excitation_response(rom, mode, fz, np.linspace(0.0, 3.0 * res.bifurcation_a0_m_s2,
                                                             ctx.n(301, 121)))
        for b in res.branches:
            draw_branch(ax, b.a0_m_s2, b.tip_amplitude_mm, b.stable, COLORS[i],
                        f"m_t = {mt:g} kg" if b.name == "upper" else None)
            rows += [["b", CONSISTENT, mt, fz, b.name, a, amp, bool(s)] for a, amp, s in
                     zip(b.a0_m_s2, b.tip_amplitude_mm, b.stable, strict=True)]
            if b.kind == "nontrivial":
                info["ymax"] = max(info["ymax"], float(np.max(b.tip_amplitude_mm)))
        if res.saddle_node is not None:
            ax.plot([res.saddle_node[0]], [res.saddle_node[1]], "o", mfc="white",
                    color=COLORS[i], ms=5)
        info["saddle"].append(np.nan if res.saddle_node is None else res.saddle_node[0])
        info["bif"].append(res.bifurcation_a0_m_s2)
        info["side"] = side
    L = ctx.rom(0.0).length
    ax.set_xlabel("axial base acceleration amplitude a0 [m/s²]")
    ax.set_ylabel("tip amplitude [mm]")
    ax.set_ylim(0, min(1.08 * info["ymax"], 1e3 * L) if info["ymax"] > 0 else 1.0)
    validity_line(ax, L)
    return info


def _widths(ctx: Context, mode: int, th: dict) -> tuple[float, list[float]]:
    """Tongue widths [Hz] of the three payloads at one common a0 (above every threshold)."""
    from fcrm.perturbation import transition_curve

    a0 = REL_A0 * max(th[(mt, CONSISTENT, mode)] for mt in _payloads())
    return a0, [float(transition_curve(ctx.rom(mt), mode).width_hz(a0)) for mt in _payloads()]


def _resonance_figure(ctx: Context, mode: int, th: dict) -> FigureItem:
    from fcrm.plots.style import new_figure

    key = f"fig0{3 + mode}"
    fig, axes = new_figure(1, 3, width=13.5, height=4.0)
    ax = axes[0]
    rows_f, rows_e = [], []
    cons = _frc_panel(ax[0], ctx, mode, CONSISTENT, th, rows_f, "a")
    panel(ax[0], "a", f"corrected, a0 = {REL_A0:g} a0*")
    style_legend(ax[0], loc="best")
    er = _er_panel(ax[1], ctx, mode, rows_e)
    side = "+" if er["side"] > 0 else "−"
    panel(ax[1], "b", f"corrected, Ω/2 − ω_p = {side}{ER_DETUNING:g}ζω_p")
    style_legend(ax[1], loc="best")
    ju = _frc_panel(ax[2], ctx, mode, JU2017, th, rows_f, "c")
    panel(ax[2], "c", f"paper's coefficients, a0 = {REL_A0:g} a0*")
    style_legend(ax[2], loc="best")
    fig.suptitle(f"Mode {mode}: principal parametric resonance (first-order multiple scales)",
                 fontsize=10)
    stem = f"{key}_parametric_mode{mode}"
    files = save(ctx, fig, stem)
    csv = write_csv(ctx, stem + ".csv",
                    ["panel", "formulation", "payload_kg", "a0_m_s2", "branch", "frequency_hz",
                     "detuning_hz", "tip_amplitude_mm", "stable"], rows_f)
    csv2 = write_csv(ctx, stem + "_excitation.csv",
                     ["panel", "formulation", "payload_kg", "frequency_hz", "branch", "a0_m_s2",
                      "tip_amplitude_mm", "stable"], rows_e)
    pl = _payloads()
    a0p = _paper_a0()
    thr = [th[(mt, CONSISTENT, mode)] for mt in pl]
    a_common, widths = _widths(ctx, mode, th)
    hard = mode == 1
    kap = cons["kappa"]
    stronger = _mono([abs(k) for k in kap], True)
    right_char = all(ch == ("hardening" if hard else "softening") for ch in cons["character"])
    wider = _mono(widths, True)
    sn_down = _mono(er["saddle"], False)
    L = ctx.rom(0.0).length
    frac = [a / (1e3 * L) for a in cons["amp0"]]
    ju_char = ", ".join(f"{c} ({m:g} kg)" for c, m in zip(ju["character"], pl, strict=True))
    cap = (f"<b>Paper:</b> at a0 = {fmt(a0p)} m/s² mode {mode} shows a "
           f"{'hardening' if hard else 'softening'} response that bends more, and a resonance "
           f"zone that widens, with payload; the saddle-node excitation falls with payload "
           f"({'N1 > N2 > N3' if hard else 'N4 > N5 > N6'}). "
           f"<b>fcrm:</b> at a0 = {fmt(a0p)} m/s² there is no response (thresholds "
           f"{_list(thr)} m/s²), so (a) is drawn at a0 = {REL_A0:g} × a0*(m_t). Mode {mode} is "
           f"{'/'.join(sorted(set(cons['character'])))} with κ_{mode} = {_list(kap)} "
           f"({'stronger' if stronger else 'not monotonically stronger'} with payload: "
           f"{_yes(right_char and stronger)}). At a common a0 = {fmt(a_common)} m/s² the "
           f"unstable zone is {_list(widths)} Hz wide ({_yes(wider)}). (b) at detuning "
           f"{side}{ER_DETUNING:g}ζω_p the response is subcritical and its saddle node "
           f"(circles) lies at "
           f"a0 = {_list(er['saddle'])} m/s², i.e. at a0* ({_yes(sn_down)}). At exact tuning "
           f"the stable "
           f"amplitude in (a) is {_list(cons['amp0'])} mm = {_list(frac, 2)} L"
           f"{' — beyond the cubic model’s 0.2 L, so the upper parts show the trend only' if max(frac) > 0.2 else ''}. "  # noqa: E501
           f"(c) the paper's printed coefficients at {REL_A0:g} × their own thresholds "
           f"({_list([th[(mt, JU2017, mode)] for mt in pl])} m/s²): {ju_char}"
           f"{' — mode 1 turns softening with payload (erratum 4)' if hard and 'softening' in ju['character'] else ''}. "  # noqa: E501
           f"Detuning axis in Hz: the paper's σ ∈ [−1, 1] cannot be converted without ε "
           f"(erratum 9).")
    return FigureItem(key, f"Fig. {3 + mode}: principal parametric resonance of mode {mode}",
                      cap, files + (csv, csv2), f"Fig. {3 + mode}")


# --- Fig. 6 ----------------------------------------------------------------------------------

def _fig6(ctx: Context, th: dict) -> FigureItem:
    from fcrm.perturbation import (
        default_frequency_range,
        frequency_response,
        mode_coefficients,
        steady_amplitude,
        transition_curve,
    )
    from fcrm.plots.style import COLORS, new_figure

    mt = FIG6_PAYLOAD
    rom = ctx.rom(mt)
    fig, axes = new_figure(1, 2, width=10.5, height=4.0)
    rows = []
    facts = {}
    for k, mode in enumerate((1, 2)):
        ax = axes[0][k]
        c = mode_coefficients(rom, mode)
        f2 = 2 * c.frequency_hz
        a0s = [r * th[(mt, CONSISTENT, mode)] for r in FIG6_REL]
        lo, hi = default_frequency_range(c, a0s[-1])
        grid = np.linspace(lo, hi, ctx.n(401, 161))
        bbs, ymax, amps = [], 0.0, []
        for i, (rel, a0) in enumerate(zip(FIG6_REL, a0s, strict=True)):
            res = frequency_response(rom, mode, a0, grid)
            for b in res.branches:
                draw_branch(ax, b.frequency_hz, b.tip_amplitude_mm, b.stable, COLORS[i],
                            f"a0 = {rel:g} a0* = {fmt(a0)} m/s²" if b.name == "upper" else None,
                            shift=f2)
                rows += [[mode, a0, b.name, f, f - f2, amp, bool(s)] for f, amp, s in
                         zip(b.frequency_hz, b.tip_amplitude_mm, b.stable, strict=True)]
                if b.kind == "nontrivial":
                    ymax = max(ymax, float(np.max(b.tip_amplitude_mm)))
            ax.plot(res.backbone_frequency_hz - f2, res.backbone_tip_amplitude_mm,
                    color=COLORS[i], ls="-.", lw=0.9)
            bbs.append((res.backbone_tip_amplitude_mm, res.backbone_frequency_hz))
            amps.append(steady_amplitude(rom, mode, f2, a0))
        # does the spine move with a0? compare the backbones on their common amplitude range
        amax = min(float(b[0].max()) for b in bbs)
        s = np.linspace(0.0, amax, 50)
        ref = np.interp(s, *bbs[0])
        facts[mode] = {
            "spine_shift_hz": max(float(np.max(np.abs(np.interp(s, *b) - ref))) for b in bbs),
            "widths": [float(transition_curve(rom, mode).width_hz(a)) for a in a0s],
            "amps": amps, "a0s": a0s}
        L = rom.length
        _zoom(ax, [r for r in rows if r[0] == mode and r[2] not in ("trivial", "backbone")],
              4, 5, 1e3 * L)
        ax.set_xlabel("detuning Ω/2π − 2f_p [Hz]")
        ax.set_ylabel("tip amplitude [mm]")
        validity_line(ax, L)
        panel(ax, "ab"[k], f"mode {mode}, m_t = {mt:g} kg, 2f_{mode} = {f2:.3f} Hz")
        style_legend(ax, loc="best")
    stem = "fig06_parametric_levels"
    files = save(ctx, fig, stem)
    f1, f2_ = facts[1], facts[2]
    # the spine is unchanged if it moves by less than 1 % of the narrowest tongue (the residue
    # is the linear interpolation between backbone samples)
    rel = max(f["spine_shift_hz"] / min(f["widths"]) for f in facts.values())
    ok = all(_mono(f["widths"], True) and _mono(f["amps"], True) for f in facts.values()) \
        and rel < 0.01
    cap = (f"<b>Paper:</b> the spine line does not change with the base excitation, while the "
           f"response amplitude and the resonance zone grow with it. <b>fcrm</b> (m_t = "
           f"{mt:g} kg, a0 = {', '.join(f'{r:g}' for r in FIG6_REL)} × a0*, the paper's levels "
           f"being below threshold): the backbones coincide to "
           f"{fmt(max(f1['spine_shift_hz'], f2_['spine_shift_hz']), 2)} Hz ({fmt(100 * rel, 2)} % "
           f"of the narrowest tongue); the unstable zone is "
           f"{_list(f1['widths'])} Hz wide for mode 1 and {_list(f2_['widths'])} Hz for mode 2; "
           f"the amplitude at exact tuning is {_list(f1['amps'])} mm (mode 1) and "
           f"{_list(f2_['amps'])} mm (mode 2). {_yes(ok).capitalize()}.")
    csv = write_csv(ctx, stem + ".csv", ["mode", "a0_m_s2", "branch", "frequency_hz",
                                         "detuning_hz", "tip_amplitude_mm", "stable"], rows)
    return FigureItem("fig06", "Fig. 6: parametric resonance at three excitation levels", cap,
                      files + (csv,), "Fig. 6")


# --- Figs. 7 and 8 ---------------------------------------------------------------------------

def _boundary_figure(ctx: Context, mode: int, th: dict) -> FigureItem:
    from fcrm.perturbation import mode_coefficients, transition_curve
    from fcrm.plots.style import COLORS, new_figure

    pl = _payloads()
    amax = 3.0 * max(th[(mt, f, mode)] for mt in pl for f in (CONSISTENT, JU2017))
    base = np.linspace(0.0, amax, ctx.n(241, 81))
    fig, ax = new_figure(width=7.0, height=4.6)
    rows = []
    w_ref = {}
    a_ref = REL_A0 * max(th[(mt, CONSISTENT, mode)] for mt in pl)
    for form, ls, lw in ((CONSISTENT, "-", 1.6), (JU2017, ":", 1.3)):
        for i, mt in enumerate(pl):
            rom = ctx.rom(mt, form)
            c = mode_coefficients(rom, mode)
            f2 = 2 * c.frequency_hz
            a = np.unique(np.concatenate([base, [th[(mt, form, mode)]]]))
            tc = transition_curve(rom, mode, a)
            pts = tc.curve_points()
            ax.plot([q["frequency_hz"] - f2 for q in pts], [q["a0_m_s2"] for q in pts],
                    color=COLORS[i], ls=ls, lw=lw,
                    label=f"m_t = {mt:g} kg, {'corrected' if form == CONSISTENT else 'ju2017'}")
            rows += [[form, mt, f2, a0, lo, up] for a0, lo, up in
                     zip(tc.a0_m_s2, tc.frequency_lower_hz, tc.frequency_upper_hz, strict=True)]
            w_ref[(form, mt)] = float(tc.width_hz(a_ref))
    a0p = _paper_a0()
    ax.axhline(a0p, color="k", lw=0.8, ls="-.")
    ax.annotate(f"paper's a0 = {a0p:g} m/s²", (0.01, a0p), xycoords=("axes fraction", "data"),
                va="bottom", fontsize=7)
    ax.set_ylim(0, amax)
    ax.set_xlabel("detuning Ω/2π − 2f_p [Hz]")
    ax.set_ylabel("axial base acceleration amplitude a0 [m/s²]")
    ax.set_title(f"Mode {mode}: trivial state unstable inside the tongues\n"
                 "solid: corrected, dotted: paper's coefficients (ju2017)", fontsize=9)
    ax.legend(fontsize=7, loc="upper right")
    key = f"fig0{mode + 6}"
    stem = f"{key}_boundary_mode{mode}"
    files = save(ctx, fig, stem)
    thr = [th[(mt, CONSISTENT, mode)] for mt in pl]
    thj = [th[(mt, JU2017, mode)] for mt in pl]
    wid = [w_ref[(CONSISTENT, mt)] for mt in pl]
    ok = _mono(thr, False) and _mono(wid, True)
    cap = (f"<b>Paper:</b> for a given detuning the a0 that destabilises mode {mode} falls with "
           f"payload, and at a given a0 the unstable zone widens with payload. <b>fcrm:</b> the "
           f"tongue tips (thresholds) lie at a0* = {_list(thr)} m/s² (corrected) and "
           f"{_list(thj)} m/s² (paper's coefficients) for m_t = "
           f"{', '.join(f'{m:g}' for m in pl)} kg; at a0 = {fmt(a_ref)} m/s² the corrected "
           f"zones are {_list(wid)} Hz wide. The trends {_yes(ok)}; the levels do not: the "
           f"paper's a0 = {a0p:g} m/s² (dash-dot line) lies below every tongue, and the paper's "
           f"own coefficients put the loaded thresholds "
           f"{_list([j / c - 1 for j, c in zip(thj[1:], thr[1:], strict=True)], 2)} "
           f"(relative) above the corrected ones (erratum 2).")
    csv = write_csv(ctx, stem + ".csv", ["formulation", "payload_kg", "two_f_p_hz", "a0_m_s2",
                                         "frequency_lower_hz", "frequency_upper_hz"], rows)
    return FigureItem(key, f"Fig. {mode + 6}: instability boundary of mode {mode} in (Ω, a0)",
                      cap, files + (csv,), f"Fig. {mode + 6}")


def build(ctx: Context) -> list:
    th = _thresholds(ctx)
    return (_threshold_items(ctx, th) + [_resonance_figure(ctx, 1, th),
                                         _resonance_figure(ctx, 2, th), _fig6(ctx, th),
                                         _boundary_figure(ctx, 1, th),
                                         _boundary_figure(ctx, 2, th)])
