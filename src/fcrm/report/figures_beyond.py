"""Beyond the paper: the Floquet chart of the N-mode model (combination tongues, multiple-scales
boundaries overlaid), brute-force sweeps and numerical continuation over the multiple-scales
frequency response, a point-to-point move with servo ripple, and the operating envelope.

Each figure needs its own analysis module; one that does not import is reported as missing
(the others are still drawn)."""

from __future__ import annotations

import importlib

import numpy as np

from fcrm.plots.branches import draw_branch, panel, validity_line
from fcrm.report._common import (
    Context,
    FigureItem,
    MissingItem,
    fmt,
    guarded,
    save,
    write_csv,
)

PLANNED = [("fig09", "Floquet stability chart with combination tongues"),
           ("fig10", "Brute-force sweeps and continuation over the multiple-scales response"),
           ("fig11", "Tip deflection during a point-to-point move with servo ripple"),
           ("fig12", "Operating envelope over traverse speed and payload")]
REQUIRES = ("fcrm.perturbation",)

PAYLOAD = 0.05  # [kg] the middle payload of the paper, used for the checks
REL_A0 = 1.5  # sweeps and continuation at 1.5 a0*, as Figs. 4-5
DISTANCE = 0.4  # [m] point-to-point move (Fig. 11)


def _absent(*mods: str) -> str | None:
    for m in mods:
        try:
            importlib.import_module(m)
        except ImportError as exc:
            return f"Module {m} is not available ({type(exc).__name__}: {exc})."
    return None


def _list(vals, digits=3) -> str:
    return ", ".join(fmt(v, digits) for v in vals)


# --- Fig. 9: Floquet chart -------------------------------------------------------------------

def _tip_a0(rom, f_center: float, rel: float, n: int) -> float:
    """Lowest Floquet-unstable a0 [m/s^2] near f_center [Hz] (+-rel), refined per frequency."""
    from fcrm.floquet import stability_chart

    f = np.linspace(f_center * (1 - rel), f_center * (1 + rel), n)
    a = np.linspace(0.0, 400.0, 21)  # bracket only: critical_a0 is refined to 1e-5
    crit = stability_chart(rom, f, a).critical_a0
    return float(np.nanmin(crit)) if np.any(np.isfinite(crit)) else float("nan")


def _fig9(ctx: Context) -> FigureItem:
    from matplotlib.collections import QuadMesh

    from fcrm.floquet import stability_chart
    from fcrm.perturbation import critical_a0, transition_curve
    from fcrm.plots.style import new_figure

    rom = ctx.rom(PAYLOAD)
    fn = rom.natural_frequencies_hz
    f = np.geomspace(2.4, 80.0, ctx.n(300, 160))  # log axis: tongues at 2f_p/k and f_i + f_j
    a = np.linspace(0.0, 200.0, ctx.n(80, 40))
    ch = stability_chart(rom, f, a)
    fig, ax = new_figure(width=8.5, height=4.8)
    # the library's chart figure (log10 max|mu|, |mu| = 1 contour, critical a0, region labels,
    # multiple-scales tongue boundaries of the modes with 2 f_p in range: 1 and 2 here) ...
    ch.plot(ax=ax, rom=rom)
    # ... with the report's colour scale (|log10 mu| <= 1 so that the tongues' edges read),
    # log frequency axis and captions
    with np.errstate(divide="ignore"):
        z = np.log10(np.clip(np.nan_to_num(ch.max_multiplier, posinf=1e300), 1e-300, None))
    lim = float(min(max(np.nanmax(np.abs(z)), 1e-6), 1.0))
    mesh = next(c for c in ax.collections if isinstance(c, QuadMesh))
    mesh.set_clim(-lim, lim)
    mesh.set_rasterized(True)  # keeps the SVG small
    mesh.colorbar.set_label("log10 max |Floquet multiplier| per period")
    for t in ax.texts:
        t.set_fontweight("bold")
    rows = [["floquet", fi, ai, ch.max_multiplier[i, j], ""] for i, fi in enumerate(f)
            for j, ai in enumerate(a)]
    ms = {}
    aa = np.linspace(0.0, a[-1], 200)
    for p in (1, 2):
        tc = transition_curve(rom, p, aa)
        rows += [[f"multiple_scales_mode{p}", lo, x, np.nan, up] for x, lo, up in
                 zip(tc.a0_m_s2, tc.frequency_lower_hz, tc.frequency_upper_hz, strict=True)]
        ms[p] = critical_a0(rom, p)
    ax.set_xscale("log")
    ax.minorticks_off()
    ax.set_xlim(f[0], f[-1])
    ax.set_ylim(a[0], a[-1])
    ticks = [3, 4, 5, 7, 10, 15, 20, 30, 40, 50, 70]
    ax.set_xticks(ticks, [str(t) for t in ticks])
    ax.set_xlabel("axial excitation frequency Ω/2π [Hz] (log scale)")
    ax.set_ylabel("axial base acceleration amplitude a0 [m/s²]")
    ax.set_title(f"Trivial state of the {rom.modes}-mode model, m_t = {PAYLOAD:g} kg "
                 "(black: |μ| = 1; red: unstable)", fontsize=9)
    ax.legend(fontsize=8, loc="upper right")
    files = save(ctx, fig, "fig09_floquet_chart")
    csv = write_csv(ctx, "fig09_floquet_chart.csv",
                    ["series", "frequency_hz", "a0_m_s2", "max_multiplier",
                     "frequency_upper_hz"], rows)
    fl = {p: _tip_a0(rom, 2 * fn[p - 1], 0.02, ctx.n(31, 15)) for p in (1, 2)}
    # tongue widths at the top of the chart: Floquet (grid-resolved) against multiple scales
    j = a.size - 1
    near = (f > 0.6 * 2 * fn[0]) & (f < 1.4 * 2 * fn[0])
    uns = f[near & (ch.max_multiplier[:, j] > 1.0)]
    w_fl = float(uns.max() - uns.min()) if uns.size > 1 else float("nan")
    w_ms = float(transition_curve(rom, 1, [a[j]]).width_hz(a[j]))
    df = float(np.max(np.diff(f[near]))) if near.sum() > 1 else float("nan")
    comb = [r for r in ch.regions if r.kind.startswith("combination")]
    labels = sorted({r.label for r in ch.regions})
    cap = (f"<b>Paper:</b> only the principal resonances of single modes (Eq. 43). <b>fcrm:</b> "
           f"Floquet multipliers of the linearised {rom.modes}-mode model (compiled Taylor "
           f"monodromy) over {f.size} × {a.size} points. The tongue tips lie at a0 = "
           f"{fmt(fl[1], 4)} m/s² near 2f1 and {fmt(fl[2], 4)} m/s² near 2f2, against the "
           f"multiple-scales thresholds {fmt(ms[1], 4)} and {fmt(ms[2], 4)} m/s² "
           f"({fl[1] / ms[1] - 1:+.2%}, {fl[2] / ms[2] - 1:+.2%}). At a0 = {fmt(a[j])} m/s² "
           f"the 2f1 tongue is {fmt(w_fl)} Hz wide by Floquet (grid step {fmt(df, 2)} Hz) and "
           f"{fmt(w_ms)} Hz by first-order multiple scales (green). "
           f"Unstable regions found: {', '.join(labels)}"
           + (f"; the combination tongue{'s' if len(comb) > 1 else ''} "
              f"{', '.join(r.label for r in comb)} (first unstable grid a0 "
              f"{_list([r.a0_min_m_s2 for r in comb])} m/s²) and the higher-order tongues are "
              f"missed by the single-mode analysis of the paper." if comb else
              "; no combination tongue below this a0 range."))
    return FigureItem("fig09", "Floquet stability chart with combination tongues", cap,
                      files + (csv,))


# --- Fig. 10: sweeps and continuation ---------------------------------------------------------

def _fig10(ctx: Context) -> list:
    from fcrm.perturbation import (
        critical_a0,
        default_frequency_range,
        frequency_response,
        mode_coefficients,
    )
    from fcrm.plots.style import COLORS, new_figure
    from fcrm.simulate import frequency_sweep

    why_cont = _absent("fcrm.continuation")
    rom = ctx.rom(PAYLOAD)
    L = rom.length
    fig, axes = new_figure(1, 2, width=12.0, height=4.3)
    rows, facts = [], {}
    for k, mode in enumerate((1, 2)):
        ax = axes[0][k]
        c = mode_coefficients(rom, mode)
        a0 = REL_A0 * critical_a0(rom, mode)
        lo, hi = default_frequency_range(c, a0)
        # window: the tongue, widened on the side the response bends to (weak nonlinearity
        # bends little: the default window of +-3 tongue half-widths would waste sweep points)
        e0, e1 = sorted(b[0] for b in frequency_response(rom, mode, a0, [lo, hi]).bifurcations)
        w = e1 - e0
        lo, hi = ((max(lo, e0 - w), min(hi, e1 + 1.5 * w)) if c.lam > 0
                  else (max(lo, e0 - 4 * w), min(hi, e1 + w)))
        ms = frequency_response(rom, mode, a0, np.linspace(lo, hi, 301))
        for b in ms.branches:
            draw_branch(ax, b.frequency_hz, b.tip_amplitude_mm, b.stable, "0.3",
                        "multiple scales" if b.name == "upper" else None, lw=1.1)
            rows += [[mode, "multiple_scales", b.name, f, amp, bool(s)] for f, amp, s in
                     zip(b.frequency_hz, b.tip_amplitude_mm, b.stable, strict=True)]
        top = 1e3 * L
        if why_cont is None:
            from fcrm.continuation import trace_parametric_resonance

            res = trace_parametric_resonance(rom, mode, a0, (lo, hi), max_tip_mm=0.5 * top,
                                             n_scan=ctx.n(101, 41))
            first = True
            for b in res.branches:
                if b.kind == "trivial" or len(b) == 0:
                    continue
                draw_branch(ax, b.parameter, b.tip_amplitude_mm, b.stable, COLORS[0],
                            "continuation (harmonic balance)" if first else None, lw=1.8)
                first = False
                rows += [[mode, "continuation", b.kind, f, amp, bool(s)] for f, amp, s in
                         zip(b.parameter, b.tip_amplitude_mm, b.stable, strict=True)]
            bps = [s.parameter for s in res.special_points if s.type == "branch_point"]
        else:
            bps = []
        fz = np.linspace(lo, hi, ctx.n(41, 17))
        sw = frequency_sweep(rom, fz, a0, direction="both", mode=mode)
        for d, mk, col in (("up", "^", COLORS[1]), ("down", "v", COLORS[2])):
            amp = sw.branch(d)
            # a point still growing (or beating) at the period budget is not a steady state:
            # drawn apart and written with stable = 0, never as a converged amplitude
            conv = sw.converged[sw.directions.index(d), 0]
            ok = np.isfinite(amp) & conv
            ax.plot(fz[ok], amp[ok], mk, ms=4.5, color=col, mfc="none",
                    label=f"simulation, sweep {d}")
            late = np.isfinite(amp) & ~conv
            if np.any(late):
                ax.plot(fz[late], amp[late], mk, ms=4.5, color="0.6",
                        label=f"sweep {d}: not converged (last amplitude)")
            if np.any(~np.isfinite(amp)):
                bad = ~np.isfinite(amp)
                ax.plot(fz[bad], np.full(int(bad.sum()), 0.98 * top), "x", color=col, ms=5,
                        label=f"sweep {d}: unbounded (tip > L)")
            rows += [[mode, f"sweep_{d}", "", f, a, bool(c)]
                     for f, a, c in zip(fz, amp, conv, strict=True)]
        tip_edges = sorted(b[0] for b in ms.bifurcations)
        facts[mode] = {"a0": a0, "bp": bps, "ms_edges": tip_edges, "sweep": sw,
                       "unbounded": int(np.sum(~np.isfinite(sw.tip_amplitude_mm))),
                       "late": int(np.sum(np.isfinite(sw.tip_amplitude_mm) & ~sw.converged))}
        ymax = max(float(np.nanmax(np.where(np.isfinite(sw.tip_amplitude_mm),
                                            sw.tip_amplitude_mm, 0))), 1e-3)
        ax.set_ylim(0, min(1.1 * ymax, top))
        ax.set_xlim(lo, hi)
        validity_line(ax, L)
        ax.set_xlabel("excitation frequency Ω/2π [Hz]")
        ax.set_ylabel("tip amplitude [mm]")
        panel(ax, "ab"[k], f"mode {mode}, m_t = {PAYLOAD:g} kg, a0 = {REL_A0:g} a0* = "
              f"{fmt(a0)} m/s²")
        ax.legend(fontsize=7, loc="best")
    files = save(ctx, fig, "fig10_sweep_continuation")
    csv = write_csv(ctx, "fig10_sweep_continuation.csv",
                    ["mode", "method", "branch", "frequency_hz", "tip_amplitude_mm", "stable"],
                    rows)
    parts = []
    for mode, fa in facts.items():
        s = f"mode {mode}: the trivial state loses stability at {_list(fa['ms_edges'], 5)} Hz " \
            f"(multiple scales)"
        if fa["bp"]:
            s += f" and {_list(fa['bp'], 5)} Hz (continuation branch points)"
        if fa["unbounded"]:
            s += f"; {fa['unbounded']} sweep point(s) ran away (tip > L)"
        if fa["late"]:
            s += (f"; {fa['late']} sweep point(s) not converged within the period budget "
                  f"(grey: last amplitude, stable = 0 in the CSV)")
        parts.append(s)
    cap = (f"<b>Paper:</b> relies on first-order multiple scales alone. <b>fcrm:</b> three "
           f"independent methods on the same {rom.modes}-mode model at a0 = {REL_A0:g} a0*: "
           f"multiple scales (grey), continuation of periodic solutions with Floquet stability "
           f"(blue) and brute-force time integration along slow up / down sweeps (markers, "
           f"steady amplitude per frequency, state carried over). " + "; ".join(parts) + ". "
           "Mode 1's response exceeds 0.2 L at once (weak hardening), where the three methods "
           "part: the single-mode first-order result is only qualitative there.")
    items: list = [FigureItem("fig10", "Sweeps and continuation over the multiple-scales "
                              "response", cap, files + (csv,))]
    if why_cont is not None:
        items.append(MissingItem("fig10_continuation", "Continuation branch of Fig. 10",
                                 why_cont + " Fig. 10 shows the sweeps and multiple scales only."))
    return items


# --- Fig. 11: point-to-point move -------------------------------------------------------------

def _fig11(ctx: Context) -> FigureItem:
    from fcrm.plots.style import COLORS, new_figure
    from fcrm.simulate import point_to_point, simulate
    from fcrm.simulate.base_motion import drive_ripple, with_ripple

    cfg = ctx.cfg(PAYLOAD)
    rom = ctx.rom(PAYLOAD)
    rip, lead = drive_ripple(cfg)
    f1 = float(rom.natural_frequencies_hz[0])
    v_res = f1 * lead  # run-out at the motor rotation frequency hits mode 1
    speeds = (v_res, 2.5 * v_res)
    fig, axes = new_figure(2, 1, width=9.0, height=5.6, sharex=True)
    rows, facts = [], []
    settle = 1.5
    for i, v in enumerate(speeds):
        mv = with_ripple(point_to_point(DISTANCE, v, 1.0, profile="s-curve", screw_lead_m=lead,
                                        direction="axial"), rip)
        dur = mv.move.duration_s
        r = simulate(rom, dur + settle, motion=mv, initial_tip_m=0.0,
                     dt_s=ctx.n(1, 2) * 1e-3)
        w = r.tip_deflection_mm
        axes[0][0].plot(r.t, 1e3 * r.base_speed_m_s, color=COLORS[i],
                        label=f"v_max = {1e3 * v:.1f} mm/s")
        axes[1][0].plot(r.t, w, color=COLORS[i], lw=0.8)
        # last fifth of the constant-speed phase: as close to steady as the move allows
        t_end = float(mv.move.segments[-2, 0])
        cruise = (r.t > t_end - 0.2 * dur) & (r.t < t_end)
        after = r.t > dur
        facts.append({"v": v, "peak": float(np.max(np.abs(w))) if w.size else np.nan,
                      "cruise": float(0.5 * (w[cruise].max() - w[cruise].min()))
                      if cruise.any() else np.nan,
                      "residual": float(np.max(np.abs(w[after]))) if after.any() else np.nan,
                      "bounded": r.bounded, "duration": dur})
        rows += [[v, t, x, s, a] for t, x, s, a in
                 zip(r.t[::5], w[::5], r.base_speed_m_s[::5],
                     r.base_lateral_acceleration_m_s2[::5], strict=True)]
    axes[0][0].set_ylabel("base speed [mm/s]")
    axes[0][0].legend(fontsize=8)
    axes[1][0].set_ylabel("tip deflection [mm]")
    axes[1][0].set_xlabel("time t [s]")
    panel(axes[0][0], "a", f"S-curve move of {DISTANCE:g} m along the arm, lead "
          f"{1e3 * lead:g} mm/rev")
    panel(axes[1][0], "b", f"tip deflection, m_t = {PAYLOAD:g} kg, drive ripple from the config")
    files = save(ctx, fig, "fig11_move_ripple")
    csv = write_csv(ctx, "fig11_move_ripple.csv",
                    ["max_speed_m_s", "time_s", "tip_deflection_mm", "base_speed_m_s",
                     "base_lateral_acceleration_m_s2"], rows)
    env_txt = ""
    if _absent("fcrm.envelope") is None:
        from fcrm.envelope import operating_envelope

        env = operating_envelope(cfg, np.array(speeds), [PAYLOAD])
        env_txt = (f" The operating envelope's steady forced response at these speeds is "
                   f"{_list(env.tip_amplitude_mm[:, 0])} mm (cross-check of the cruise "
                   f"amplitude).")
    fa, fb = facts
    tau = 1.0 / (float(rom.damping_ratios[0]) * float(rom.natural_frequencies[0]))
    cap = (f"<b>Paper:</b> motivates the study by the large overall motion of the base but "
           f"does not simulate a move. <b>fcrm:</b> time integration of the nonlinear "
           f"{rom.modes}-mode model through a rest-to-rest move with the drive's ripple "
           f"(speed ripple of the screw along the arm, lateral run-out at the rotation "
           f"frequency). At v_max = {1e3 * fa['v']:.1f} mm/s the rotation frequency v/lead "
           f"equals f1 = {f1:.3f} Hz: the tip vibrates with {fmt(fa['cruise'])} mm at the end "
           f"of the cruise, still growing (time constant 1/(ζ1 ω1) = {fmt(tau)} s against a "
           f"{fmt(fa['duration'])} s move; peak {fmt(fa['peak'])} mm, {fmt(fa['residual'])} mm "
           f"residual in the "
           f"{settle:g} s after the stop). At {1e3 * fb['v']:.1f} mm/s: {fmt(fb['cruise'])} mm "
           f"cruise, peak {fmt(fb['peak'])} mm.{env_txt} "
           f"{'Both runs bounded.' if fa['bounded'] and fb['bounded'] else 'A run diverged.'}")
    return FigureItem("fig11", "Tip deflection during a point-to-point move with servo ripple",
                      cap, files + (csv,))


# --- Fig. 12: operating envelope --------------------------------------------------------------

def _fig12(ctx: Context) -> FigureItem:
    from fcrm.envelope import operating_envelope

    speeds = np.linspace(0.02, 0.3, ctx.n(57, 15))
    payloads = np.linspace(0.0, 0.1, ctx.n(5, 3))
    env = operating_envelope(ctx.config, speeds, payloads)
    fig = env.plot(panel="all", title="Operating envelope of the paper's arm, default drive").figure
    files = save(ctx, fig, "fig12_envelope")
    rows = [[v, m, env.max_multiplier[i, j], env.margin[i, j], env.tip_amplitude_mm[i, j]]
            for i, v in enumerate(speeds) for j, m in enumerate(payloads)]
    csv = write_csv(ctx, "fig12_envelope.csv", ["speed_m_s", "payload_kg", "max_multiplier",
                                                "margin", "tip_amplitude_mm"], rows)
    marg = np.min(np.where(np.isfinite(env.margin), env.margin, np.inf), axis=0)
    tip = np.where(np.isfinite(env.tip_amplitude_mm), env.tip_amplitude_mm, np.nan)
    jmax = np.nanargmax(tip, axis=0)
    cap = (f"<b>Paper:</b> concludes that payload makes the arm less stable, without a "
           f"criterion for operation. <b>fcrm:</b> Floquet stability of the arm under the "
           f"drive's whole axial ripple spectrum and its forced response to the lateral "
           f"run-out, over {speeds.size} speeds × {payloads.size} payloads. "
           f"{len(env.forbidden_bands)} forbidden speed band(s); the smallest ripple margin "
           f"(factor on all axial ripple amplitudes before instability) is "
           f"{_list(marg)} for m_t = {', '.join(f'{m:g}' for m in payloads)} kg, so the "
           f"parametric ripple of this drive is "
           f"{'harmless' if np.all(marg > 1) else 'destabilising at some speeds'}; the lateral "
           f"run-out gives the largest tip amplitude, {_list(np.nanmax(tip, axis=0))} mm, at "
           f"{_list(speeds[jmax])} m/s, where the run-out frequency v/lead meets f1 (v = f1 × "
           f"lead = {_list(env.natural_frequencies_hz[:, 0] * ctx.config.drive.screw_lead)} "
           f"m/s).")
    return FigureItem("fig12", "Operating envelope over traverse speed and payload", cap,
                      files + (csv,))


def build(ctx: Context) -> list:
    items: list = []
    for key, title in PLANNED:
        mods = {"fig09": ("fcrm.floquet",), "fig10": ("fcrm.simulate",),
                "fig11": ("fcrm.simulate",), "fig12": ("fcrm.envelope",)}[key]
        why = _absent(*mods)
        if why is not None:
            items.append(MissingItem(key, title, why + " This figure is drawn once the module "
                                     "lands."))
            continue
        ctx.log(f"  {title} ...")
        fn = {"fig09": _fig9, "fig10": _fig10, "fig11": _fig11, "fig12": _fig12}[key]
        items += guarded(ctx, key, title, fn)
    return items
