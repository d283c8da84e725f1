"""Vibration control (issue 20): shaped and unshaped moves of the paper's arm, and the
residual vibration against payload of a standard, a robust and a scheduled shaper."""

from __future__ import annotations

import numpy as np

from fcrm.report._common import Context, FigureItem, fmt, guarded, save, write_csv

PLANNED = [("shaping_moves", "Shaped and unshaped lateral moves of the arm"),
           ("shaping_payload", "Residual vibration against payload: standard, robust and "
                               "scheduled shapers")]
REQUIRES = ("fcrm.shaping", "fcrm.simulate")

PAYLOAD = 0.05  # [kg]
MOVE = (0.1, 0.5, 5.0)  # distance [m], speed [m/s], acceleration [m/s^2]


def _moves(ctx: Context) -> FigureItem:
    from fcrm.models import build_model
    from fcrm.plots.style import new_figure
    from fcrm.shaping import design_shapers, model_modes
    from fcrm.shaping.verify import linear_move_residual, simulate_move
    from fcrm.simulate import point_to_point

    cfg = ctx.cfg(PAYLOAD)
    rec = design_shapers([model_modes(cfg)]).recommended
    move = point_to_point(*MOVE, direction="lateral")
    kinds = ("cubic",) if ctx.quick else ("cubic", "exact")
    fig, ax = new_figure(width=7.0, height=4.2)
    rows, text = [], []
    for kin in kinds:
        model = build_model(cfg.with_overrides({"model.kinematics": kin}), modes=3)
        runs = {"unshaped": simulate_move(model, move, rtol=1e-8),
                rec.shaper.label(): simulate_move(model, move, rec.shaper, rtol=1e-8)}
        for name, r in runs.items():
            res = r["result"]
            ax.plot(res.t[::4], res.tip_deflection_mm[::4], lw=0.9,
                    ls="-" if kin == "cubic" else "--", label=f"{name}, {kin}")
            rows += [[kin, name, t, w] for t, w in zip(res.t[::4], res.tip_deflection_mm[::4],
                                                        strict=True)]
        u, s = runs["unshaped"]["residual_tip_mm"], runs[rec.shaper.label()]["residual_tip_mm"]
        text.append(f"{kin}: {fmt(u)} mm unshaped, {fmt(s)} mm shaped ({fmt(u / s)}× less)")
    lin = linear_move_residual(ctx.rom(PAYLOAD), move, rec.shaper)
    ax.set(xlabel="time [s]", ylabel="tip deflection [mm]")
    ax.set_title(f"Lateral move {MOVE[0]:g} m, {MOVE[1]:g} m/s, {MOVE[2]:g} m/s², "
                 f"m_t = {PAYLOAD:g} kg", fontsize=9)
    ax.legend(fontsize=8)
    files = save(ctx, fig, "shaping_moves")
    cap = (f"Trapezoidal rest-to-rest move across the arm (no servo ripple), from rest. The "
           f"recommended shaper ({rec.shaper.label()}, {fmt(1e3 * rec.shaper.duration_s)} ms "
           f"added to the move; <code>fcrm shaper</code>) keeps mode 1 — "
           f"{fmt(100 * rec.residual[0]['vibration'], 2)} % residual — and every other mode "
           f"with more than 1 % tip participation at V ≤ 5 %. Residual tip vibration (half "
           f"peak-to-peak over 5 mode-1 periods after the move ends): {'; '.join(text)}. "
           f"Linear prediction of the shaped residual: {fmt(lin)} mm (what is left is "
           f"modes 2 and 3, which the shaper does not target). The printer tools' numbers "
           f"for this shaper: smoothing {fmt(rec.smoothing_mm)} mm at 5000 mm/s², max_accel "
           f"{fmt(rec.max_accel_mm_s2)} mm/s² — the arm is ten times slower than a printer "
           f"frame, so their 0.12 mm smoothing limit cannot be met at any acceleration.")
    csv = write_csv(ctx, "shaping_moves.csv", ["kinematics", "run", "time_s", "tip_mm"], rows)
    return FigureItem("shaping_moves", PLANNED[0][1], cap, files + (csv,))


def _payload(ctx: Context) -> FigureItem:
    from fcrm.plots.style import new_figure
    from fcrm.shaping import design_shapers, model_modes

    base = ctx.config
    masses = np.linspace(0.0, 0.1, ctx.n(11, 5))
    sets = [model_modes(base, m) for m in masses]
    types = ("zv", "mzv", "zvd", "ei", "2hump_ei", "3hump_ei") + (() if ctx.quick else ("si",))
    design = design_shapers(sets, types)
    nominal = design_shapers([model_modes(base, PAYLOAD)], ("zv",)).recommended.shaper
    idx = np.flatnonzero(design.matters)
    fine = np.linspace(0.0, 0.1, ctx.n(41, 11))
    fsets = [model_modes(base, m) for m in fine]

    def worst(shaper):
        return np.array([max(float(shaper.vibration(s.frequencies_hz[k], s.damping[k]))
                             for k in idx) for s in fsets])

    curves = {f"standard: {nominal.label()} (tuned at {PAYLOAD:g} kg)": worst(nominal),
              f"robust: {design.robust.shaper.label()}": worst(design.robust.shaper)}
    sched = np.array([max(float(c.shaper.vibration(s.frequencies_hz[k], s.damping[k]))
                          for k in idx) for s, (_, c) in zip(sets, design.payload_schedule,
                                                             strict=True)])
    fig, ax = new_figure(width=7.0, height=4.2)
    floor = 1e-3  # [%]: zero vibration (round-off) is drawn on the axis floor
    for name, v in curves.items():
        ax.plot(fine, np.maximum(100 * v, floor), lw=1.2, label=name)
    ax.plot(masses, np.maximum(100 * sched, floor), "ko", ms=4,
            label="schedule (one shaper per payload)")
    ax.axhline(100 * design.tolerance, color="r", ls="--", lw=0.8, label="tolerance 5 %")
    ax.set_yscale("log")
    ax.set_ylim(0.5 * floor, 200)
    ax.set_xlabel("payload [kg]")
    ax.set_ylabel(f"worst V over modes {', '.join(str(k + 1) for k in idx)} [%]")
    ax.legend(fontsize=7)
    files = save(ctx, fig, "shaping_payload")
    rows = [[name, m, v] for name, vals in curves.items() for m, v in zip(fine, vals,
                                                                           strict=True)]
    rows += [["schedule", m, v] for m, v in zip(masses, sched, strict=True)]
    r = design.robust
    cap = (f"Mode 1 falls from {fmt(sets[0].frequencies_hz[0])} Hz (bare) to "
           f"{fmt(sets[-1].frequencies_hz[0])} Hz (0.1 kg). A ZV shaper tuned at {PAYLOAD:g} kg "
           f"leaves up to {fmt(100 * curves[next(iter(curves))].max())} % over the range. The "
           f"robust shaper ({r.shaper.label()}, {fmt(1e3 * r.shaper.duration_s)} ms) keeps "
           f"the worst residual at {fmt(100 * r.worst, 2)} % "
           f"({'meets' if r.meets else 'does not meet'} the 5 % tolerance over the whole range); "
           f"the schedule (a shaper per payload, for a machine that knows its payload) keeps "
           f"{fmt(100 * sched.max(), 2)} % with durations "
           f"{fmt(1e3 * min(c.shaper.duration_s for _, c in design.payload_schedule))}–"
           f"{fmt(1e3 * max(c.shaper.duration_s for _, c in design.payload_schedule))} ms. "
           f"Modes that matter (tip participation > 1 % somewhere in the range): "
           f"{', '.join(str(k + 1) for k in idx)}.")
    csv = write_csv(ctx, "shaping_payload.csv", ["shaper", "payload_kg", "vibration"], rows)
    return FigureItem("shaping_payload", PLANNED[1][1], cap, files + (csv,))


def build(ctx: Context) -> list:
    items = []
    for (key, title), fn in zip(PLANNED, (_moves, _payload), strict=True):
        ctx.log(f"  {title} ...")
        items += guarded(ctx, key, title, fn)
    return items
