"""Figs. 2-3 (mode shapes, analytic and FE), Table 1 (frequencies) and the per-mode summary."""

from __future__ import annotations

import numpy as np

from fcrm.report._common import (
    CONSISTENT,
    JU2017,
    Context,
    FigureItem,
    TableItem,
    fmt,
    pct,
    save,
    write_csv,
)

PLANNED = [("fig02", "Fig. 2: mode shapes with terminal load (analytic)"),
           ("fig03", "Fig. 3: mode shapes with terminal load (finite elements)"),
           ("table1", "Table 1: natural frequencies, analytic / FE / paper"),
           ("table_modes", "Per-mode summary: gain, backbone coefficient, character")]
REQUIRES = ("fcrm.modal", "fcrm.fem", "fcrm.rom", "fcrm.paper")


def _shape_scale(res) -> float:
    """Mass-normalised shapes times sqrt(rho A L): dimensionless, comparable across payloads."""
    return float(np.sqrt(res.mass_per_length * res.length))


def _fig2(ctx: Context, payloads, modal) -> FigureItem:
    from fcrm.plots.modes import plot_mode_shapes

    labels = [f"m_t = {mt:g} kg" for mt in payloads]
    fig = plot_mode_shapes(modal, labels, modes=3)
    files = save(ctx, fig, "fig02_mode_shapes")
    x = np.linspace(0.0, modal[0].length, 201)
    rows = []
    for mt, res in zip(payloads, modal, strict=True):
        s = _shape_scale(res)
        for k in range(1, 4):
            for xi, v in zip(x, res.mode_shape(k, x) * s, strict=True):
                rows.append([mt, k, xi * 1e3, v])
    tip1 = [float(r.mode_shape(1, np.array([r.length]))[0]) * _shape_scale(r) for r in modal]
    node2 = [float(r.nodes_m(2)[0]) * 1e3 for r in modal]
    node3 = [float(r.nodes_m(3)[-1]) * 1e3 for r in modal]
    dec = all(a > b for a, b in zip(tip1, tip1[1:], strict=False))
    out2 = all(a < b for a, b in zip(node2, node2[1:], strict=False))
    out3 = all(a < b for a, b in zip(node3, node3[1:], strict=False))
    agree = "agree" if dec and out2 and out3 else "do not fully agree"
    cap = (f"<b>Paper:</b> with growing payload the first mode's amplitude drops and the last "
           f"node of modes 2 and 3 moves away from the clamp. <b>fcrm</b> (analytic modes with "
           f"the tip-mass boundary conditions, unit modal mass, scaled by √(ρAL)): tip value of "
           f"mode 1 {', '.join(fmt(v) for v in tip1)} for m_t = "
           f"{', '.join(f'{m:g}' for m in payloads)} kg; node of mode 2 at "
           f"{', '.join(fmt(v, 4) for v in node2)} mm; last node of mode 3 at "
           f"{', '.join(fmt(v, 4) for v in node3)} mm. The trends {agree} with the paper. "
           f"Dots: nodes.")
    csv = write_csv(ctx, "fig02_mode_shapes.csv",
                    ["payload_kg", "mode", "x_mm", "phi_sqrt_rhoAL"], rows)
    return FigureItem("fig02", "Fig. 2: first three mode shapes, analytic", cap,
                      files + (csv,), "Fig. 2")


def _fig3(ctx: Context, payloads, modal, fem) -> FigureItem:
    from fcrm.plots.style import COLORS, new_figure

    fig, axes = new_figure(1, 3, width=10.2, height=3.2)
    axes = axes[0]
    rows = []
    worst = 0.0
    for k in range(1, 4):
        ax = axes[k - 1]
        for i, (mt, res, fm) in enumerate(zip(payloads, modal, fem, strict=True)):
            s = _shape_scale(res)
            xs = np.asarray(fm.x)
            w = fm.shape(xs, k) * s
            phi = res.mode_shape(k, xs) * s
            w = w * np.sign(w[-1] * phi[-1])  # same sign convention (tip > 0)
            worst = max(worst, float(np.max(np.abs(w - phi)) / np.max(np.abs(phi))))
            ax.plot(xs * 1e3, phi, color=COLORS[i], lw=0.9, alpha=0.6)
            ax.plot(xs * 1e3, w, "o", ms=2.5, color=COLORS[i],
                    label=f"FE, m_t = {mt:g} kg" if k == 1 else None)
            rows += [[mt, k, x * 1e3, a, b] for x, a, b in zip(xs, w, phi, strict=True)]
        ax.set_xlabel("x [mm]")
        ax.set_title(f"mode {k}")
    axes[0].set_ylabel("phi sqrt(rho A L) [-]")
    axes[0].legend(fontsize=8)
    fig.suptitle("FE (markers, 40 Hermite elements) over analytic (thin lines)", fontsize=9)
    files = save(ctx, fig, "fig03_mode_shapes_fem")
    df = max(float(np.max(np.abs(f.frequencies_hz[:3] / m.frequencies_hz[:3] - 1)))
             for f, m in zip(fem, modal, strict=True))
    cap = (f"<b>Paper:</b> the ANSYS mode shapes follow the same trends as the analytic ones, "
           f"which verifies the shape functions. <b>fcrm</b>: an independent Hermite-cubic FE "
           f"model (40 elements) gives shapes within {fmt(100 * worst, 2)} % (of the peak) and "
           f"frequencies within {fmt(100 * df, 2)} % of the analytic modes for all three "
           f"payloads. Agree.")
    csv = write_csv(ctx, "fig03_mode_shapes_fem.csv",
                    ["payload_kg", "mode", "x_mm", "fem", "analytic"], rows)
    return FigureItem("fig03", "Fig. 3: first three mode shapes, finite elements", cap,
                      files + (csv,), "Fig. 3")


def _table1(ctx: Context) -> TableItem:
    from fcrm.paper import table1_comparison

    rows_in = table1_comparison(ctx.config)
    rows, data = [], []
    for r in rows_in:
        for k in range(3):
            rows.append((f"{r.payload_kg:g}", str(k + 1), fmt(r.analytic_hz[k], 5),
                         fmt(r.fem_hz[k], 5), fmt(r.paper_hz[k], 5), pct(r.deviation[k]),
                         f"{r.identified_payload_kg:.4f}" if k == 0 else ""))
            data.append([r.payload_kg, k + 1, r.analytic_hz[k], r.fem_hz[k], r.paper_hz[k],
                         r.deviation[k], r.identified_payload_kg, r.identified_residuals[k]])
    csv = write_csv(ctx, "table1_frequencies.csv",
                    ["payload_kg", "mode", "analytic_hz", "fem_hz", "paper_hz",
                     "analytic_over_paper_minus_1", "identified_payload_kg",
                     "identified_residual"], data)
    bare = max(abs(d) for d in rows_in[0].deviation)
    loaded = [r for r in rows_in if r.payload_kg > 0]
    worst = max(abs(r.deviation[0]) for r in loaded)
    ratio = [r.identified_payload_kg / r.payload_kg for r in loaded]
    cap = (f"<b>Paper:</b> ANSYS frequencies of the first three modes for the three payloads. "
           f"<b>fcrm</b>: the bare arm agrees to {fmt(100 * bare, 2)} %; with the stated "
           f"payloads the paper's first frequency is up to {fmt(100 * worst, 3)} % lower than an "
           f"Euler-Bernoulli arm allows (analytic and FE agree with each other). Fitting the "
           f"payload to the paper's rows (<code>fcrm identify</code>) gives "
           f"{', '.join(f'{r.identified_payload_kg:.4f} kg' for r in loaded)}, i.e. "
           f"{', '.join(fmt(x, 3) for x in ratio)} times the stated one. Agree for m_t = 0, "
           f"disagree for the loaded rows (erratum 11).")
    return TableItem("table1", "Table 1: natural frequencies [Hz]", cap,
                     ("m_t [kg]", "mode", "analytic [Hz]", "FE 40 el. [Hz]", "paper [Hz]",
                      "analytic/paper − 1", "fitted m_t [kg]"), tuple(rows), csv, "Table 1")


def _table_modes(ctx: Context, payloads) -> TableItem:
    from fcrm.rom import mode_summary

    rows, data = [], []
    for mt in payloads:
        for form in (CONSISTENT, JU2017):
            for s in mode_summary(ctx.rom(mt, form))[:2]:
                rows.append((f"{mt:g}", form, str(s["index"]), fmt(s["frequency_hz"], 4),
                             fmt(s["parametric_gain"], 4), fmt(s["backbone_coefficient"], 3),
                             s["character"]))
                data.append([mt, form, s["index"], s["frequency_hz"], s["parametric_gain"],
                             s["backbone_coefficient"], s["character"], s["damping_ratio"]])
    csv = write_csv(ctx, "table_mode_summary.csv",
                    ["payload_kg", "formulation", "mode", "frequency_hz", "parametric_gain",
                     "backbone_coefficient", "character", "damping_ratio"], data)
    by = {(d[0], d[1], d[2]): d for d in data}
    loaded = [mt for mt in payloads if mt > 0]
    ju_soft = [mt for mt in loaded if by[(mt, JU2017, 1)][6] == "softening"]
    cons_hard = all(by[(mt, CONSISTENT, 1)][6] == "hardening" for mt in payloads)
    cons_soft2 = all(by[(mt, CONSISTENT, 2)][6] == "softening" for mt in payloads)
    k1 = [by[(mt, CONSISTENT, 1)][5] for mt in payloads]
    cap = (f"<b>Paper:</b> mode 1 is hardening and mode 2 softening, both more so with payload. "
           f"<b>fcrm</b> (single-mode reduction, ω_NL = ω_p(1 + κ_p (w_tip/L)²)): consistent "
           f"model: mode 1 {'hardening' if cons_hard else 'NOT always hardening'} "
           f"(κ_1 = {', '.join(fmt(v, 3) for v in k1)}), mode 2 "
           f"{'softening' if cons_soft2 else 'NOT always softening'}; agree. The paper's printed "
           f"coefficients (ju2017) make mode 1 softening for m_t = "
           f"{', '.join(f'{m:g}' for m in ju_soft) or 'none'} kg"
           f"{', against the paper’s own statement (erratum 4)' if ju_soft else ''}.")
    return TableItem("table_modes", "Per-mode summary of the paper's arm (ζ = "
                     f"{fmt(by[(payloads[0], CONSISTENT, 1)][7], 2)})", cap,
                     ("m_t [kg]", "formulation", "mode", "f [Hz]", "gain g_p [-]", "κ_p [-]",
                      "character"), tuple(rows), csv)


def build(ctx: Context) -> list:
    from fcrm.fem import fem_modes
    from fcrm.modal import modal_analysis
    from fcrm.paper import PAYLOADS_KG

    payloads = list(PAYLOADS_KG)
    modal = [modal_analysis(ctx.cfg(mt), 3) for mt in payloads]
    fem = [fem_modes(ctx.cfg(mt), elements=40, modes=3) for mt in payloads]
    return [_fig2(ctx, payloads, modal), _fig3(ctx, payloads, modal, fem), _table1(ctx),
            _table_modes(ctx, payloads)]
