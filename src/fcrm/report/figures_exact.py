"""Cubic against geometrically exact kinematics (Fig. 13): the steady principal parametric
response of mode 1 at exact tuning, against the axial amplitude relative to the threshold."""

from __future__ import annotations

import numpy as np

from fcrm.report._common import Context, FigureItem, fmt, guarded, save, write_csv

PLANNED = [("fig13", "Cubic versus geometrically exact kinematics at large deflection")]
REQUIRES = ("fcrm.exact", "fcrm.simulate", "fcrm.perturbation")

PAYLOAD = 0.05  # [kg]
MODES = 2


def _fig13(ctx: Context) -> FigureItem:
    from fcrm.exact import build_exact_model
    from fcrm.perturbation import critical_a0
    from fcrm.simulate import steady_state

    cfg = ctx.cfg(PAYLOAD).with_overrides({"model.modes": MODES})
    rom = ctx.rom(PAYLOAD, modes=MODES)
    exact = build_exact_model(cfg)
    ac = critical_a0(rom, 1)
    f = 2.0 * rom.natural_frequencies_hz[0]
    ratios = np.array([1.05, 1.1, 1.2, 1.35, 1.5] if not ctx.quick else [1.1, 1.5])
    cubic, ex = [], []
    for r in ratios:
        c = steady_state(rom, f, r * ac)
        cubic.append(c.tip_amplitude_mm if c.bounded and c.tip_amplitude_mm else np.nan)
        # a moderate initial rotation field (as in validation/exact_compare.py)
        q0 = np.zeros(MODES)
        q0[0] = 0.1
        # Newton shooting, the method of steady_state for the exact model (rtol as before)
        e = steady_state(exact, f, r * ac, q0=q0, method="shooting", settle_periods=400,
                         rtol=1e-10)
        ex.append(e.tip_amplitude_mm if e.bounded and e.residual < 1e-6 else np.nan)
    cubic, ex = np.array(cubic), np.array(ex)
    dev = cubic / ex - 1.0
    L_mm = 1e3 * cfg.beam.length
    from fcrm.plots.style import new_figure

    fig, ax = new_figure(width=6.4, height=4.0)
    ax.plot(ratios, cubic, "o-", label="cubic kinematics (the paper's model, corrected)")
    ax.plot(ratios, ex, "s-", label="geometrically exact kinematics")
    ax.axhline(0.2 * L_mm, color="0.5", lw=0.8, ls=":")
    ax.text(ratios[0], 0.2 * L_mm, " 0.2 L", va="bottom", fontsize=8, color="0.4")
    ax.set(xlabel="axial base acceleration amplitude a0 / a0* [-]",
           ylabel="steady tip amplitude [mm]")
    ax.set_title(f"Mode 1 at Ω = 2ω₁ ({f:.3f} Hz), {MODES} modes, m_t = {PAYLOAD:g} kg, ζ = "
                 f"{rom.damping_ratios[0]:.3g}, a0* = {ac:.3g} m/s²", fontsize=9)
    ax.legend(fontsize=8)
    files = save(ctx, fig, "fig13_exact_vs_cubic")
    big = [f"{fmt(r)}× ({fmt(100 * d, 2)} %)" for r, d in zip(ratios, dev, strict=True)
           if abs(d) > 0.01]
    cap = (f"<b>Paper:</b> a cubic (third-order) model, assumed valid for 'medium and small "
           f"deformation'. <b>fcrm:</b> just above threshold mode 1 saturates only at large "
           f"deflection: the exact model (rotation-angle Galerkin, exact positions; validated "
           f"against a corotational FE to 0.1 %, docs/exact.md) gives "
           f"{', '.join(fmt(v) for v in ex)} mm = {', '.join(fmt(v / L_mm, 2) for v in ex)} L "
           f"at a0/a0* = {', '.join(fmt(r) for r in ratios)}, and the cubic model "
           f"{', '.join(fmt(v) for v in cubic)} mm. They differ by more than 1 % at "
           f"{', '.join(big) if big else 'no point'}: the cubic truncation misses part of the "
           f"hardening and overestimates the amplitude. Use <code>model.kinematics = "
           f"\"exact\"</code> above ~0.2 L.")
    csv = write_csv(ctx, "fig13_exact_vs_cubic.csv",
                    ["a0_over_a0crit", "a0_m_s2", "cubic_tip_mm", "exact_tip_mm", "deviation"],
                    [[r, r * ac, c, e, d] for r, c, e, d in zip(ratios, cubic, ex, dev,
                                                                strict=True)])
    return FigureItem("fig13", PLANNED[0][1], cap, files + (csv,))


def build(ctx: Context) -> list:
    ctx.log(f"  {PLANNED[0][1]} ...")
    return guarded(ctx, "fig13", PLANNED[0][1], _fig13)
