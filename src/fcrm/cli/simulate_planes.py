"""`fcrm simulate` with model.planes = 2: the model in both planes, a lateral base acceleration
in any direction of the y-z plane (`fcrm.whirl.planes.directed_lateral`), both tip
deflections w (in-plane, along z) and v (out-of-plane, along y) with a `plane` dimension."""

from __future__ import annotations

import math

import numpy as np

from fcrm.cli.common import require

PLANE_KEYS = ("in_plane", "out_of_plane")


def spatial_model(cfg, direction_deg: float, lateral_given: bool, shaper: str | None):
    """The 2N-coordinate model whose lateral channel points at direction_deg [deg]."""
    from fcrm.whirl import build_spatial_rom, check_out_of_plane
    from fcrm.whirl.planes import directed_lateral

    require(math.isfinite(direction_deg),
            f"--direction-deg: must be finite (got {direction_deg})")
    require(cfg.model.kinematics == "cubic",
            "model.kinematics: the model in both planes is the cubic one (model.planes = 2 "
            "needs model.kinematics = 'cubic')")
    require(direction_deg == 0.0 or lateral_given,
            "--direction-deg: turns a lateral base acceleration; give --move-direction lateral "
            "with --move, or excitation.lateral_amplitude")
    angle = math.radians(direction_deg)
    rom3 = directed_lateral(build_spatial_rom(cfg, cfg.model.modes), angle)
    if math.sin(angle) != 0.0:
        check_out_of_plane(rom3)
        require(shaper != "recommended", "--shaper: 'recommended' is chosen for the in-plane "
                "modes only; give TYPE@F (one shaper shapes both planes)")
    return rom3


def output_step(rom3, excitation: dict, direction_deg: float) -> float:
    """Output / RK4 step [s] of the run in both planes: `fcrm.simulate`'s default for each
    plane's model, the smaller of the two; with the out-of-plane plane at rest (no sideways
    component) the in-plane one, i.e. the planar run's step and output times."""
    from fcrm.simulate.core import combined_motion, default_step
    from fcrm.whirl.planes import PLANES, plane_rom

    mot = combined_motion(excitation.get("axial"), excitation.get("lateral"),
                          excitation.get("motion"))
    moving_out = math.sin(math.radians(direction_deg)) != 0.0
    return min(default_step(plane_rom(rom3, pl), mot, 50)
               for pl in (PLANES if moving_out else PLANES[:1]))


def _tips(rom3, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    from fcrm.whirl import plane_split

    return plane_split(rom3, q)


def _steady_amplitudes(rom3, st, excitation: dict) -> list[float | None]:
    """Half peak-to-peak tip deflection [mm] of each plane over one response period from the
    steady state's final state (None where none was reached)."""
    from fcrm.simulate import simulate

    if st is None or not st.bounded or st.period_s is None or st.final_state is None:
        return [None, None]
    n = rom3.modes
    y = np.asarray(st.final_state, float)
    per = float(st.period_s)
    dt = per / 400.0
    res = simulate(rom3, per, q0=y[:n], qd0=y[n:], dt_s=dt, method="dop853",
                   **{k: excitation[k] for k in ("axial", "lateral") if k in excitation})
    if not res.bounded:
        return [None, None]
    return [0.5e3 * float(np.ptp(x)) for x in _tips(rom3, res.q)]


def planes_summary(rom3, res, excitation: dict, st, direction_deg: float) -> dict:
    """The JSON keys of both planes: ``plane`` (the names) and per-plane values in that order
    (tip deflections [mm], the residual after a move [mm], the steady amplitude [mm])."""
    from fcrm.shaping.verify import residual_from_history, residual_window

    w, v = _tips(rom3, res.q)
    n = rom3.modes // 2
    out = {"planes": 2, "direction_deg": direction_deg, "plane": list(PLANE_KEYS),
           "natural_frequencies_by_plane_hz": [rom3.natural_frequencies_hz[:n].tolist(),
                                               rom3.natural_frequencies_hz[n:].tolist()],
           "max_tip_by_plane_mm": [1e3 * float(np.max(np.abs(x))) if x.size else None
                                   for x in (w, v)],
           "final_tip_by_plane_mm": [1e3 * float(x[-1]) if x.size else None for x in (w, v)]}
    motion = excitation.get("motion")
    if motion is not None:
        res_mm = []
        for x, f1 in ((w, rom3.natural_frequencies_hz[0]), (v, rom3.natural_frequencies_hz[n])):
            win = residual_window(motion, float(f1))
            res_mm.append(residual_from_history(res.t, x, win) if res.bounded else None)
        out["residual_tip_by_plane_mm"] = res_mm
    elif st is not None:
        out["steady_tip_amplitude_by_plane_mm"] = _steady_amplitudes(rom3, st, excitation)
    return out


def planes_text(both: dict, move: bool) -> str:
    """The text line of both planes."""
    def mm(x):
        return "-" if x is None else f"{x:.4g}"

    mx = both["max_tip_by_plane_mm"]
    line = (f"both planes (lateral at {both['direction_deg']:g} deg): max |w_tip| = "
            f"{mm(mx[0])} mm, max |v_tip| = {mm(mx[1])} mm")
    if move:
        r = both["residual_tip_by_plane_mm"]
        line += f"; residual w = {mm(r[0])} mm, v = {mm(r[1])} mm"
    elif "steady_tip_amplitude_by_plane_mm" in both:
        a = both["steady_tip_amplitude_by_plane_mm"]
        line += f"; steady amplitude w = {mm(a[0])} mm, v = {mm(a[1])} mm"
    return line


def with_plane_history(ds, rom3, res):
    """The history Dataset with ``tip_deflection_by_plane_mm`` over (time_s, plane)."""
    w, v = _tips(rom3, res.q)
    return ds.assign(tip_deflection_by_plane_mm=(
        ("time_s", "plane"), 1e3 * np.column_stack([w, v]), {"units": "mm"})).assign_coords(
        plane=("plane", list(PLANE_KEYS)))


def draw_out_of_plane(ax, rom3, res) -> None:
    """Add the out-of-plane tip deflection v [mm] to the tip panel (dashed)."""
    _, v = _tips(rom3, res.q)
    lines = ax.get_lines()
    if lines:
        lines[0].set_label("w (in-plane)")
    ax.plot(res.t, 1e3 * v, "--", lw=1.0, label="v (out-of-plane)")
    ax.set_ylabel("tip deflection [mm]")
    ax.legend(loc="upper right", fontsize=8)


def label_directed_base(ax, direction_deg: float) -> None:
    """Name the base panel's lateral acceleration by its direction in the y-z plane."""
    for line in ax.get_lines():
        if str(line.get_label()).startswith("lateral"):
            line.set_label(f"lateral, {direction_deg:g} deg from z towards y")
    ax.legend(loc="upper right", fontsize=8)
