"""`fcrm rom` with model.planes = 2: the reduced-order model of each bending plane.

The model in both planes (`fcrm.whirl.build_spatial_rom`) has block-diagonal linear matrices,
so each plane has its own frequencies, parametric gains g_p and backbone coefficients kappa_p:
the in-plane plane is the planar model, the out-of-plane one the planar model with EI_out
(`fcrm.whirl.planes.plane_rom`); what needs the arm's config (the dimensionless form, the
quadrature check) takes the arm turned by 90 degrees (`fcrm.whirl.planes.turned_section`).
The planes couple only through the cubic terms."""

from __future__ import annotations

from fcrm.config import Config

TENSORS = ("mass", "damping", "stiffness", "parametric", "forcing", "cubic", "inertia",
           "tip_shape")

COUPLING_NOTE = ("the two planes do not couple linearly; they couple through the cubic "
                 "curvature and inertia terms only, which each plane's g and kappa leave out: "
                 "near Omega = 2 f_k with nearly equal in- and out-of-plane frequencies the "
                 "planar response can lose its plane and whirl (the one-to-one resonance: "
                 "fcrm whirl --method multiple-scales; fcrm whirl for the Floquet boundary)")


def plane_models(cfg: Config) -> tuple[list, list[Config]]:
    """Each plane's N-mode model (in-plane, out-of-plane) and the config it belongs to (the
    arm itself, the arm turned by 90 degrees)."""
    from fcrm.whirl import build_spatial_rom
    from fcrm.whirl.planes import PLANES, plane_rom, turned_section

    rom3 = build_spatial_rom(cfg, cfg.model.modes)
    return [plane_rom(rom3, p) for p in PLANES], [cfg, turned_section(cfg)]


def rom_planes(cfg: Config, dimensionless: bool) -> dict:
    """The JSON of `fcrm rom` with model.planes = 2: every planar key with the in-plane
    values, and ``plane``, ``modes_by_plane``, ``natural_frequencies_by_plane_hz``,
    ``time_scale_by_plane_s``, ``quadrature_relative_change_by_plane``, ``tensors_by_plane``
    (in the order of ``plane``) and ``nonlinear_coupling`` (what couples the planes)."""
    from fcrm.rom import dimensionless_form, mode_summary, quadrature_convergence
    from fcrm.whirl.planes import PLANES

    roms, cfgs = plane_models(cfg)
    summaries = [mode_summary(r) for r in roms]
    quad = [quadrature_convergence(c, cfg.model.modes) for c in cfgs]
    shown = [dimensionless_form(r, c) if dimensionless else r
             for r, c in zip(roms, cfgs, strict=True)]
    tensors = [{k: getattr(s, k).tolist() for k in TENSORS} for s in shown]
    return {
        "formulation": roms[0].formulation, "payload_kg": cfg.payload.mass,
        "time_scale_s": roms[0].time_scale, "units": "dimensionless" if dimensionless else "SI",
        "modes": summaries[0], "quadrature_relative_change": quad[0], "tensors": tensors[0],
        "planes": 2, "plane": list(PLANES), "modes_by_plane": summaries,
        "natural_frequencies_by_plane_hz": [r.natural_frequencies_hz.tolist() for r in roms],
        "time_scale_by_plane_s": [c.beam.time_scale for c in cfgs],
        "quadrature_relative_change_by_plane": quad, "tensors_by_plane": tensors,
        "nonlinear_coupling": COUPLING_NOTE}


def print_planes(d: dict) -> None:
    """The text table of both planes (one row per plane and mode) and the coupling note."""
    import typer
    from rich.console import Console
    from rich.table import Table

    t = Table(title=f"{d['formulation']} ROM in both planes, m_t = {d['payload_kg']:g} kg, "
                    f"{len(d['modes'])} modes per plane")
    for col in ("plane", "mode", "f [Hz]", "zeta", "parametric gain g_p", "backbone kappa_p",
                "character"):
        t.add_column(col, justify="right", no_wrap=col == "plane")
    for pl, summary in zip(d["plane"], d["modes_by_plane"], strict=True):
        for s in summary:
            t.add_row(pl.replace("_", "-"), str(s["index"]), f"{s['frequency_hz']:.4f}",
                      f"{s['damping_ratio']:.4g}", f"{s['parametric_gain']:.5g}",
                      f"{s['backbone_coefficient']:.5g}", s["character"])
    Console().print(t)
    typer.echo(f"note: {d['nonlinear_coupling']}")
