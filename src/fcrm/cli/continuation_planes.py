"""`fcrm continue` with model.planes = 2: the branches of the model in both planes.

Harmonic balance and shooting take the 2N-coordinate model (`fcrm.whirl.build_spatial_rom`)
unchanged: the trivial branch's branch points are those of both planes' tongues, the branches
from them are planar (in the plane, or out of it), and each point's Floquet multipliers are
the 2N model's, so a planar branch's stability includes its out-of-plane (whirl)
instability; the in-plane branch point where it whirls is a branch point of that branch.
Each point gets both tip amplitudes: w(L) (the planar key ``tip_amplitude_mm``) and v(L)."""

from __future__ import annotations

import dataclasses

import numpy as np

from fcrm.cli.common import require

STABILITY_NOTE = ("stable: Floquet stability in the model in both planes (out-of-plane "
                  "perturbations included, so a planar branch's whirl instability shows)")


def spatial_model(cfg, parameter: str):
    """(the model to continue, the 2N-coordinate model, a note or None): the 2N model where
    its out-of-plane motion is valid (`fcrm.whirl.check_out_of_plane`), else (a strip: its
    condensed twist is not far above the bending) the in-plane plane's model, whose branches
    are the 2N model's in-plane ones, with no out-of-plane stability."""
    from fcrm.errors import FcrmInputError
    from fcrm.whirl import build_spatial_rom, check_out_of_plane
    from fcrm.whirl.planes import plane_rom

    require(cfg.model.kinematics == "cubic", "model.kinematics: the model in both planes is "
            "the cubic one (model.planes = 2 needs model.kinematics = 'cubic')")
    require(parameter != "payload.mass", "--parameter: payload.mass rebuilds the planar model; "
            "with model.planes = 2 continue in an excitation parameter")
    rom3 = build_spatial_rom(cfg, cfg.model.modes)
    try:
        check_out_of_plane(rom3)
    except FcrmInputError as e:
        return plane_rom(rom3, "in_plane"), rom3, (
            "in-plane branches only, stability against in-plane perturbations only: "
            + str(e).split(": ", 1)[1].split(";")[0])
    return rom3, rom3, None


def out_of_plane_amplitudes(rom3, res, method, cfg) -> list[np.ndarray]:
    """Per branch (K,) half peak-to-peak v(L) [mm] over the response period: the branch's
    own solutions (harmonic coefficients or initial states) through the same periodic system
    with the out-of-plane tip shape as its output (zero for a one-plane model)."""
    from fcrm.continuation.analysis import make_problem, make_system

    if rom3.meta.get("planes") != 2:
        return [np.zeros(len(b)) for b in res.branches]

    v_rom = dataclasses.replace(rom3, tip_shape=np.asarray(rom3.meta["out_of_plane_tip_shape"],
                                                           float))
    out = []
    for b in res.branches:
        if b.kind == "trivial" or not len(b):
            out.append(np.zeros(len(b)))
            continue
        sys = make_system(make_problem(v_rom, b.parameter_name, config=cfg), method, 1.0)
        out.append(np.array([sys.tip_amplitude_mm(sys.pack(c), float(lam))
                             for c, lam in zip(b.coefficients, b.parameter, strict=True)]))
    return out


def branch_plane(w: np.ndarray, v: np.ndarray) -> str | None:
    """"in_plane" (v = 0 along the branch), "out_of_plane" (w = 0), "both" or None (rest)."""
    top = max(float(np.max(w, initial=0.0)), float(np.max(v, initial=0.0)))
    if top == 0.0:
        return None
    if np.max(v, initial=0.0) <= 1e-9 * top:
        return "in_plane"
    if np.max(w, initial=0.0) <= 1e-9 * top:
        return "out_of_plane"
    return "both"


def planes_json(d: dict, rom3, res, v_amp: list[np.ndarray], note: str | None) -> dict:
    """Add to the planar JSON: per branch ``out_of_plane_tip_amplitude_mm`` (K,),
    ``tip_amplitude_by_plane_mm`` (2, K) and ``plane``; in meta ``planes``, ``plane`` and
    ``natural_frequencies_by_plane_hz``, ``stability`` (what ``stable`` means)."""
    from fcrm.whirl.planes import PLANES

    for bd, b, v in zip(d["branches"], res.branches, v_amp, strict=True):
        bd["out_of_plane_tip_amplitude_mm"] = v
        bd["tip_amplitude_by_plane_mm"] = [b.tip_amplitude_mm, v]
        bd["plane"] = branch_plane(b.tip_amplitude_mm, v)
    half = rom3.modes // 2
    fn = rom3.natural_frequencies_hz
    d["meta"].update({"planes": 2, "plane": list(PLANES),
                      "natural_frequencies_by_plane_hz": [fn[:half].tolist(),
                                                          fn[half:].tolist()],
                      "stability": STABILITY_NOTE if note is None else note})
    return d


def with_planes_xarray(ds, res, v_amp: list[np.ndarray]):
    """The netCDF Dataset with ``tip_amplitude_by_plane_mm`` over (point, plane)."""
    from fcrm.whirl.planes import PLANES

    if not res.branches:
        return ds
    w = np.concatenate([b.tip_amplitude_mm for b in res.branches])
    v = np.concatenate(v_amp)
    return ds.assign(tip_amplitude_by_plane_mm=(("point", "plane"), np.column_stack([w, v]),
                                                {"units": "mm"})).assign_coords(
        plane=("plane", list(PLANES)))


def draw_out_of_plane(ax, res, v_amp: list[np.ndarray]) -> None:
    """Add each branch's out-of-plane amplitude v (thin, dotted) where it is not zero."""
    for b, v in zip(res.branches, v_amp, strict=True):
        if len(b) and np.max(v) > 0.0:
            ax.plot(b.parameter, v, ":", lw=1.2, label=f"v (out-of-plane), {b.kind}")
    ax.legend(loc="best", fontsize=8)
