"""Gravity (issue 21): frequencies and tongues of hanging / standing / horizontal arms
against payload, the buckling payload, and the sag-driven primary resonance at Omega = omega1
that the paper's (gravity-free) model cannot show."""

from __future__ import annotations

import numpy as np

from fcrm.report._common import Context, FigureItem, fmt, guarded, pct, save, write_csv

PLANNED = [("grav1", "Gravity: first frequency and buckling against payload"),
           ("grav2", "Gravity: the principal tongue of mode 1 about the equilibrium"),
           ("grav3", "Gravity: the sag-driven primary resonance at Ω = ω1")]
REQUIRES = ("fcrm.gravity", "fcrm.floquet", "fcrm.simulate")

ORIENTATIONS = ("none", "hanging", "standing", "horizontal")
PAYLOAD = 0.05  # [kg]


def _cfg(ctx: Context, orientation: str, payload: float):
    return ctx.cfg(payload).with_overrides({"gravity.orientation": orientation})


def _grav1(ctx: Context) -> FigureItem:
    from fcrm.gravity import buckling, modes_about_equilibrium
    from fcrm.plots.style import new_figure

    crit = buckling(_cfg(ctx, "standing", 0.0)).critical_payload_kg
    masses = np.linspace(0.0, 0.98 * crit, ctx.n(12, 3))
    from fcrm.perturbation import critical_a0
    from fcrm.rom import build_rom

    rows, curves, thresholds = [], {}, {}
    for o in ORIENTATIONS:
        # the horizontal arm sags up to 0.55 L here: the exact model (corotational FE 1e-5)
        method = "exact" if o == "horizontal" else "fem"
        gm = [modes_about_equilibrium(_cfg(ctx, o, m), method, count=1, modes=4)
              for m in masses]
        f = np.array([g.frequencies_hz[0] for g in gm])
        if o == "horizontal":
            sag_max = max(abs(g.static_tip_m) for g in gm) / ctx.config.beam.length
            cubic_last = modes_about_equilibrium(_cfg(ctx, o, masses[-1]), "galerkin", count=1,
                                                 modes=4).frequencies_hz[0]
            cubic_dev = abs(cubic_last / f[-1] - 1)
        # principal tongue of mode 1 about the equilibrium: centre 2 f1, threshold a0*
        # (cubic ROM: shown while the sag stays below 0.2 L, its range of validity)
        roms = [build_rom(_cfg(ctx, o, m), modes=3) for m in masses]
        a = np.array([critical_a0(r, 1) if abs(r.meta.get("static_tip_m", 0.0))
                      <= 0.2 * r.length else np.nan for r in roms])
        curves[o], thresholds[o] = f, a
        rows += [[o, m, v, 2 * v, x] for m, v, x in zip(masses, f, a, strict=True)]
    fig, axes = new_figure(1, 2, width=9.6, height=4.0)
    ax, ax2 = axes[0]
    for o in ORIENTATIONS:
        style = "o-" if o != "none" else "k:"
        ax.plot(masses, curves[o] / curves["none"] - 1 if o != "none" else 0 * masses,
                style, ms=3, label=o)
        ax2.plot(masses, thresholds[o], style, ms=3, label=o)
    for a_ in (ax, ax2):
        a_.axvline(crit, color="tab:red", lw=0.8, ls="--")
        a_.set_xlabel("payload mass [kg]")
    ax.text(crit, 0.0, " standing arm\n buckles", color="tab:red", fontsize=8, ha="right")
    ax.set_ylabel("f1 / f1 (no gravity) - 1 [-]")
    ax.set_title("First frequency about the static equilibrium", fontsize=9)
    ax2.set_yscale("log")
    ax2.set_ylabel("threshold a0* of the 2 f1 tongue [m/s²]")
    ax2.set_title("Principal tongue of mode 1 (multiple scales)", fontsize=9)
    ax.legend(fontsize=8)
    files = save(ctx, fig, "grav1_frequency_payload")
    m05 = [modes_about_equilibrium(_cfg(ctx, o, PAYLOAD), "fem" if o != "horizontal"
                                   else "exact", count=1, modes=4).frequencies_hz[0]
           for o in ORIENTATIONS]
    b = ctx.config.beam
    euler = np.pi**2 * b.bending_stiffness / (4 * b.length**2) / 9.80665
    cap = (f"<b>Paper:</b> no gravity. <b>fcrm:</b> gravity is a constant base acceleration; "
           f"the axial part prestresses the arm (N(x) = (ρA(L − x) + m_t) g, FE geometric "
           f"stiffness; the Galerkin model agrees with it to 1e-4 or better, "
           f"tests/test_gravity.py), the lateral part sags it. With "
           f"m_t = {PAYLOAD:g} kg: f1 = {fmt(m05[0], 5)} Hz without gravity, hanging "
           f"{pct(m05[1] / m05[0] - 1)}, standing {pct(m05[2] / m05[0] - 1)}, horizontal "
           f"(about the sag) {pct(m05[3] / m05[0] - 1)}. The standing arm buckles at a payload "
           f"of {fmt(crit, 4)} kg (FE; Euler's tip-load column π²EI/(4L²)g⁻¹ alone would give "
           f"{fmt(euler, 4)} kg; "
           f"self-weight takes the rest); <code>fcrm modes</code> reports the margin and a "
           f"heavier payload is refused with one error line. Right: the threshold of the "
           f"principal tongue (centre 2 f1) about the equilibrium; near the critical payload "
           f"the standing arm's threshold falls to {fmt(thresholds['standing'][-1], 3)} m/s² "
           f"(hanging {fmt(thresholds['hanging'][-1], 3)} m/s²) at "
           f"{fmt(masses[-1], 3)} kg. The horizontal arm's frequency is that of the "
           f"geometrically exact model about its sag (up to {fmt(sag_max, 2)} L at the "
           f"largest payload; the cubic model is {fmt(100 * cubic_dev, 2)} % off there), its "
           f"threshold is drawn while the sag stays below 0.2 L.")
    csv = write_csv(ctx, "grav1_frequency_payload.csv",
                    ["orientation", "payload_kg", "f1_hz", "tongue_centre_hz",
                     "threshold_a0_m_s2"], rows)
    return FigureItem("grav1", PLANNED[0][1], cap, files + (csv,))


def _grav2(ctx: Context) -> FigureItem:
    from fcrm.floquet import stability_chart
    from fcrm.gravity import sag_model
    from fcrm.plots.style import new_figure

    f = np.linspace(7.6, 9.2, ctx.n(97, 33))
    a = np.linspace(0.0, 30.0, ctx.n(31, 11))
    fig, ax = new_figure(width=6.4, height=4.0)
    rows, centres, width = [], {}, {}
    a_ref = 15.0  # [m/s^2]: moderate ripple, about 1.7 times the threshold
    for o in ORIENTATIONS:
        sm = sag_model(_cfg(ctx, o, PAYLOAD), modes=3)
        ch = stability_chart(sm.linear_rom(), f, a)
        two_f1 = 2 * sm.natural_frequencies_hz[0]
        ax.plot(f, ch.critical_a0, "-", label=f"{o} (2 f1 = {two_f1:.3f} Hz)")
        centres[o] = 2 * sm.natural_frequencies_hz[0]
        inside = f[np.nan_to_num(ch.critical_a0, nan=np.inf) <= a_ref]
        width[o] = float(inside.max() - inside.min()) if inside.size else 0.0
        rows += [[o, fi, c] for fi, c in zip(f, ch.critical_a0, strict=True)]
    ax.set_xlabel("axial ripple frequency [Hz]")
    ax.set_ylabel("critical a0 [m/s²]")
    ax.set_title(f"Principal tongue of mode 1 about the equilibrium, m_t = {PAYLOAD:g} kg "
                 "(Floquet)", fontsize=9)
    ax.legend(fontsize=8)
    files = save(ctx, fig, "grav2_tongues")
    shift = abs(centres["hanging"] - centres["none"])
    # the claim is made only when the numbers support it: shift beyond the half-width
    verdict = (": a tongue computed without gravity is in the wrong place"
               if shift > 0.5 * width["none"] else "")
    cap = (f"<b>Paper:</b> the tongue of the gravity-free arm, centred at 2 f1 = "
           f"{fmt(centres['none'], 5)} Hz. <b>fcrm:</b> Floquet charts of the equilibrium's "
           f"variational equation: the tongue moves to {fmt(centres['hanging'], 5)} Hz "
           f"(hanging) and {fmt(centres['standing'], 5)} Hz (standing), a shift of "
           f"{fmt(abs(centres['hanging'] - centres['none']), 3)} Hz, against a tongue width "
           f"(on this grid) of {fmt(width['none'], 3)} Hz at a0 = {a_ref:g} m/s²"
           f"{verdict}. "
           f"The horizontal arm's tongue hardly moves ({fmt(centres['horizontal'], 5)} "
           f"Hz).")
    csv = write_csv(ctx, "grav2_tongues.csv", ["orientation", "frequency_hz", "critical_a0"],
                    rows)
    return FigureItem("grav2", PLANNED[1][1], cap, files + (csv,))


def _grav3(ctx: Context) -> FigureItem:
    from fcrm.gravity import linear_periodic_response, sag_model, steady_about_equilibrium
    from fcrm.plots.style import new_figure

    hor = _cfg(ctx, "horizontal", PAYLOAD).with_overrides({"model.modes": 3})
    none = hor.with_overrides({"gravity.orientation": "none"})
    sm = sag_model(hor)
    rom = sm.rom
    f1 = float(sm.natural_frequencies_hz[0])
    amps = np.linspace(0.05, 1.0, ctx.n(8, 3))
    hb = np.array([1e3 * linear_periodic_response(sm, f1, x).tip_amplitude_m for x in amps])
    from fcrm.rom import build_rom

    rom0 = build_rom(none)
    sim, rest = [], []
    for x in amps:
        s = steady_about_equilibrium(rom, hor, f1, x)
        sim.append(s.tip_amplitude_mm if s.bounded else np.nan)
        s0 = steady_about_equilibrium(rom0, none, f1, x, initial_tip_m=0.0)
        rest.append(s0.tip_amplitude_mm if s0.bounded else np.nan)
    sim, rest = np.array(sim), np.array(rest)
    fig, ax = new_figure(width=6.4, height=4.0)
    ax.plot(amps, hb, "-", label="linear periodic (harmonic balance) about the sag")
    ax.plot(amps, sim, "o", label="nonlinear simulation from the equilibrium, horizontal arm")
    ax.plot(amps, rest, "s", label="same excitation without gravity")
    ax.set_xlabel("axial ripple amplitude a0 [m/s²]")
    ax.set_ylabel("steady tip amplitude about the equilibrium [mm]")
    ax.set_title(f"Ω = ω1 = 2π·{f1:.4f} Hz, m_t = {PAYLOAD:g} kg, static tip "
                 f"{1e3 * sm.static_tip_m:.2f} mm", fontsize=9)
    ax.legend(fontsize=8)
    files = save(ctx, fig, "grav3_sag_resonance")
    dev = float(np.nanmax(np.abs(sim / hb - 1)))
    cap = (f"<b>Paper:</b> the axial ripple enters only parametrically; at Ω = ω1 (far from "
           f"2ω1) it does nothing to the straight arm (squares: exactly zero). <b>fcrm:</b> "
           f"about the sag (static tip {fmt(1e3 * sm.static_tip_m, 3)} mm, "
           f"{fmt(100 * abs(sm.static_tip_m) / hor.beam.length, 2)} % of L) the ripple pushes "
           f"the arm directly (force a0 G q0): a primary resonance, "
           f"{fmt(hb[-1] / amps[-1], 3)} mm per m/s² of ripple, that the paper's model cannot "
           f"produce. Simulation and harmonic balance agree to {fmt(100 * dev, 2)} % (the "
           f"tests ask 1 %).")
    csv = write_csv(ctx, "grav3_sag_resonance.csv",
                    ["a0_m_s2", "hb_tip_mm", "simulated_tip_mm", "no_gravity_tip_mm"],
                    [[x, h, s, r] for x, h, s, r in zip(amps, hb, sim, rest, strict=True)])
    return FigureItem("grav3", PLANNED[2][1], cap, files + (csv,))


def build(ctx: Context) -> list:
    out = []
    for (key, title), fn in zip(PLANNED, (_grav1, _grav2, _grav3), strict=True):
        ctx.log(f"  {title} ...")
        out += guarded(ctx, key, title, fn)
    return out
