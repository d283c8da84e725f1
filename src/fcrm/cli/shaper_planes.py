"""`fcrm shaper --set model.planes=2`: shapers for both bending planes from the model.

Each plane is the planar model of its bending (the out-of-plane one is the arm turned by 90
degrees, `fcrm.whirl.turned_section`): one shaper per axis, each tuned to its plane, and one
shaper for both (every mode of both planes that matters), which a diagonal move needs to keep
its path straight (`fcrm diagonal` compares the two on a move).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import typer

from fcrm.cli.common import require


def both_plane_sets(cfg, payloads) -> tuple[list, list, list]:
    """ModeSets (in-plane, out-of-plane, both) per payload of the range (or the config's)."""
    from fcrm.shaping import merge_mode_sets, model_modes
    from fcrm.whirl import turned_section

    masses = [None] if payloads is None else list(np.linspace(payloads[0], payloads[1],
                                                             int(payloads[2])))
    turned = turned_section(cfg)
    ins = [model_modes(cfg, m) for m in masses]
    outs = [model_modes(turned, m) for m in masses]
    both = [merge_mode_sets([a, b], [1.0, 1.0]) for a, b in zip(ins, outs, strict=True)]
    return ins, outs, both


def run(cfg, payloads, kinds, tol: float, scv: float, ms: float, fixed, axis_name,
        others: dict[str, Any], json_: bool, emit_json, print_design) -> None:
    """Design per plane and for both, then print or emit JSON (the planar keys in-plane)."""
    from fcrm.shaping import design_shapers, klipper_config
    from fcrm.whirl import PLANES

    for flag, value in others.items():
        require(value is None, f"{flag}: not with model.planes = 2 (the model in both planes "
                               "designs from the model's modes only)")
    if payloads is not None:
        m1, m2, nm = payloads
        require(0 <= m1 < m2 and float(nm).is_integer() and 2 <= nm <= 200,
                f"--payloads: needs 0 <= M1 < M2 kg and an integer NM of 2 to 200 (got "
                f"{m1:g} {m2:g} {nm:g})")
    ins, outs, both = both_plane_sets(cfg, payloads)
    designs = {p: design_shapers(s, kinds, tol, scv, ms, fixed=fixed)
               for p, s in zip(PLANES, (ins, outs), strict=True)}
    common = design_shapers(both, kinds, tol, scv, ms, fixed=fixed)
    ax_in = axis_name or "x"
    ax_out = {"x": "y", "y": "x", "z": "x"}[ax_in]
    out = designs["in_plane"].to_dict()
    out.update(axis_name=ax_in, planes=2, plane=list(PLANES),
               klipper_config=klipper_config(designs["in_plane"].recommended.shaper, ax_in),
               by_plane={p: d.to_dict() for p, d in designs.items()},
               axis_name_by_plane=[ax_in, ax_out],
               klipper_config_by_plane=[
                   klipper_config(designs["in_plane"].recommended.shaper, ax_in),
                   klipper_config(designs["out_of_plane"].recommended.shaper, ax_out)],
               both_planes=common.to_dict(), klipper=None, spectrum=None, source="model",
               record=None, axial_load=None, forbidden_speeds=None,
               natural_frequencies_by_plane_hz=[ins[-1].frequencies_hz.tolist(),
                                                outs[-1].frequencies_hz.tolist()])
    if json_:
        emit_json(out)
        return
    for p, ax in zip(PLANES, (ax_in, ax_out), strict=True):
        typer.echo(f"== {p.replace('_', '-')} bending (axis {ax})")
        print_design(designs[p], {"klipper_config": klipper_config(
            designs[p].recommended.shaper, ax)})
    c = common.recommended.shaper
    typer.echo(f"== one shaper for both planes (a diagonal move keeps its path straight): "
               f"{c.label()}, {1e3 * c.duration_s:.1f} ms")
