"""Sizing the arm: the lightest paper arm (its thickness free) that meets a first frequency, a
sag limit under horizontal gravity, the drive's ripple margin and the shaped move's residual,
and its mass / cycle-time front (`fcrm design`)."""

from __future__ import annotations

from dataclasses import replace

from fcrm.report._common import Context, FigureItem, TableItem, fmt, guarded, save, write_csv

PLANNED = [("design_front", "Sizing the arm: the mass / cycle-time front of the paper arm's "
                            "thickness"),
           ("design_table", "Sizing the arm: the designs of the front and their requirements")]
REQUIRES = ("fcrm.design", "pymoo")

LIMITS = {"min_frequency_hz": 4.0, "max_sag_mm": 5.0, "min_ripple_margin": 2.0,
          "max_residual_mm": 0.05}
MOVE = {"distance_m": 0.1, "max_accel_m_s2": 5.0}


def spec_tables(quick: bool) -> dict:
    """The report's design spec (the tables of a spec file)."""
    return {"arm": {"gravity.orientation": "horizontal"},
            "variables": {"beam.thickness": [0.001, 0.006]},
            "requirements": {**LIMITS, "payloads": [0.0, 0.1, 2 if quick else 6],
                             "speeds": [0.05, 1.0, 4 if quick else 20], "move": MOVE},
            "objectives": {"minimise": ["mass", "cycle_time"]}}


def _front(ctx: Context) -> list:
    from fcrm.design import optimise_design, parse_design_spec
    from fcrm.plots.style import new_figure

    spec = parse_design_spec(spec_tables(ctx.quick))
    spec = replace(spec, base=ctx.config.with_overrides(spec.arm))
    res = optimise_design(spec, pop=ctx.n(10, 4), gens=ctx.n(5, 2))
    fig, ax = new_figure(width=7.0, height=4.2)
    res.plot(ax)
    best = res.best
    ax.plot([best["objectives"]["mass_kg"]], [best["objectives"]["cycle_time_s"]], "r*",
            ms=12, label="lightest")
    ax.legend(fontsize=8)
    files = save(ctx, fig, "design_front")
    names = list(LIMITS)
    rows, cells = [], []
    for d in res.designs:
        h = d["variables"]["beam.thickness"]
        req = d["requirements"]
        act = [k for k, r in req.items() if r["active"]]
        rows.append([h, d["objectives"]["mass_kg"], d["objectives"]["cycle_time_s"],
                     *(req[k]["value"] for k in names), ";".join(act), d["verified"]])
        cells.append((fmt(1e3 * h, 4), fmt(d["objectives"]["mass_kg"]),
                      fmt(d["objectives"]["cycle_time_s"]),
                      *(fmt(req[k]["value"]) for k in names), ", ".join(act) or "none",
                      "yes" if d["verified"] else "no"))
    csv = write_csv(ctx, "design_front.csv", ["thickness_m", "mass_kg", "cycle_time_s",
                                              *names, "binding", "verified"], rows)
    limits = ", ".join(f"{k} {v:g}" for k, v in LIMITS.items())
    bh = best["variables"]["beam.thickness"]
    cap = (f"<code>fcrm design</code> on the paper arm mounted horizontally, its thickness "
           f"free in 1-6 mm (width, length, material fixed), payloads 0-0.1 kg, traverse "
           f"speeds 0.05-1 m/s, the move {MOVE['distance_m']:g} m at "
           f"{MOVE['max_accel_m_s2']:g} m/s² with fcrm's recommended shaper; requirements "
           f"{limits}. Objectives: arm mass and cycle time (the move plus the shaper's "
           f"duration: a stiffer arm takes a shorter shaper). The lightest arm meeting them: "
           f"{fmt(1e3 * bh, 4)} mm, {fmt(best['objectives']['mass_kg'])} kg, binding "
           f"{', '.join(k for k, r in best['requirements'].items() if r['active']) or 'none'}"
           f"; {len(res.designs)} designs on the front ({res.method}, {res.evaluations} "
           f"evaluations), each verified by the full analyses (modal analysis, FE sag, the "
           f"refined ripple margin, the move simulated on the cubic model).")
    fig_item = FigureItem("design_front", PLANNED[0][1], cap, files + (csv,))
    table = TableItem("design_table", PLANNED[1][1],
                      "Each design of the front: the requirements' values (the fast forms of "
                      "the optimiser's loop, the ripple margin refined) and which bind.",
                      ("thickness [mm]", "mass [kg]", "cycle [s]", "f1 [Hz]", "sag [mm]",
                       "ripple margin", "residual [mm]", "binding", "verified"),
                      tuple(cells), csv)
    return [fig_item, table]


def build(ctx: Context) -> list:
    ctx.log(f"  {PLANNED[0][1]} ...")
    return guarded(ctx, PLANNED[0][0], PLANNED[0][1], _front)
