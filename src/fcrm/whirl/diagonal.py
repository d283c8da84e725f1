"""Input shaping of a diagonal move in the y-z plane: one shaper for both planes, or one per
axis (docs/spatial.md, "Diagonal moves").

A move of d along the angle a from z towards y moves the Z axis by d cos a and the Y axis by
d sin a with the same acceleration profile. Without an offset payload the two planes are
uncoupled in the linear model, so each plane's residual is the planar model's (the
out-of-plane one with EI_out) for its axis's share of the move:
- one shaper for both (the profile stays common, the tool path straight) must suppress both
  planes' modes;
- one shaper per axis (each tuned to its plane, as a printer firmware's per-axis shapers)
  shapes the two axes differently, so the path leaves the straight line by
  |sin a cos a| |s_y(t) - s_z(t)| (s: the shaped position along the move).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from fcrm.config import Config
from fcrm.errors import FcrmInputError
from fcrm.excitation import point_to_point
from fcrm.rom import build_rom
from fcrm.shaping import STANDARD_TYPES, ModeSet, Shaper, design_shapers, merge_mode_sets
from fcrm.shaping.modes import static_tip_shares
from fcrm.shaping.verify import apply_shaper, linear_move_residual, move_end_s
from fcrm.whirl.planes import plane_rom
from fcrm.whirl.rom3d import build_spatial_rom

PLANES = ("in_plane", "out_of_plane")
STRATEGIES = ("unshaped", "common", "per_axis")
PATH_SAMPLES = 4000  # samples of the shaped move for the path deviation


def _mode_set(rom, weight: np.ndarray, payload_kg: float) -> ModeSet:
    p = weight / weight.sum()
    return ModeSet(np.asarray(rom.natural_frequencies_hz, float),
                   np.asarray(rom.damping_ratios, float), p, np.zeros(rom.modes),
                   payload_kg, "model")


@dataclass(frozen=True, eq=False)
class DiagonalShaping:
    """Shapers of a diagonal move and what each strategy leaves (`diagonal_shapers`).

    Parameters
    ----------
    angle_deg : float
        The move's direction [deg] from the in-plane z axis towards y.
    shapers : dict
        "common" (both planes' modes) and "in_plane", "out_of_plane" (per axis): Shaper.
    residual_tip_mm : dict
        Per strategy ("unshaped", "common", "per_axis") the (in-plane, out-of-plane) residual
        tip vibration [mm] after the move (linear model, half peak-to-peak).
    cycle_time_s : dict
        Per strategy the time [s] until the (shaped) move comes to rest.
    path_deviation_mm : dict
        Per strategy the largest distance [mm] of the commanded tool path from the straight
        line (0 unshaped and with the common shaper).
    frequencies_hz : dict
        Per plane the natural frequencies [Hz] the shapers see.
    """

    angle_deg: float
    shapers: dict
    residual_tip_mm: dict
    cycle_time_s: dict
    path_deviation_mm: dict
    frequencies_hz: dict

    def to_dict(self) -> dict:
        """JSON-ready dict (shapers as type, impulse times [s] and amplitudes)."""
        return {"angle_deg": self.angle_deg,
                "shapers": {k: {"type": s.type, "t_s": s.t_s.tolist(), "a": s.a.tolist(),
                                "duration_s": float(s.t_s[-1])}
                            for k, s in self.shapers.items()},
                "residual_tip_mm": {k: dict(zip(PLANES, map(float, v), strict=True))
                                    for k, v in self.residual_tip_mm.items()},
                "cycle_time_s": dict(self.cycle_time_s),
                "path_deviation_mm": dict(self.path_deviation_mm),
                "frequencies_hz": {k: np.asarray(v).tolist()
                                   for k, v in self.frequencies_hz.items()}}

    def to_xarray(self) -> Any:
        """Residuals (strategy, plane) [mm], cycle time and path deviation (strategy)."""
        import xarray as xr

        r = np.array([self.residual_tip_mm[s] for s in STRATEGIES])
        return xr.Dataset(
            {"residual_tip": (("strategy", "plane"), r, {"units": "mm"}),
             "cycle_time": ("strategy", [self.cycle_time_s[s] for s in STRATEGIES],
                            {"units": "s"}),
             "path_deviation": ("strategy", [self.path_deviation_mm[s] for s in STRATEGIES],
                                {"units": "mm"})},
            coords={"strategy": list(STRATEGIES), "plane": list(PLANES)},
            attrs={"angle_deg": self.angle_deg})

    def plot(self, ax: Any = None) -> Any:
        """Residual of each plane per strategy (bars, log scale); returns the Axes."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots()
        x = np.arange(len(STRATEGIES))
        for j, plane in enumerate(PLANES):
            ax.bar(x + 0.4 * j - 0.2, [max(self.residual_tip_mm[s][j], 1e-9)
                                       for s in STRATEGIES], 0.4, label=plane)
        ax.set_xticks(x, [f"{s}\n{self.cycle_time_s[s]:.3f} s" for s in STRATEGIES])
        ax.set_yscale("log")
        ax.set_ylabel("residual tip vibration [mm]")
        ax.set_title(f"diagonal move at {self.angle_deg:g} deg")
        ax.legend()
        return ax


def _position(motion, t: np.ndarray) -> np.ndarray:
    return np.asarray(motion.evaluate(t)["position_m"], float)


def diagonal_shapers(config: Config, distance_m: float, max_accel_m_s2: float,
                     angle_deg: float = 45.0, max_speed_m_s: float | None = None,
                     types=STANDARD_TYPES, tolerance: float = 0.05,
                     modes: int | None = None) -> DiagonalShaping:
    """One shaper for both planes against one per axis, for a move along angle_deg.

    Parameters
    ----------
    config : Config
        An arm the model in both planes takes (`fcrm.whirl.build_spatial_rom`), e.g. a square
        or rectangular tube.
    distance_m : float
        Move length along the diagonal [m], > 0.
    max_accel_m_s2 : float
        Acceleration limit along the diagonal [m/s^2], > 0.
    angle_deg : float
        Direction [deg] from the in-plane z axis towards y, in [0, 90].
    max_speed_m_s : float, optional
        Speed limit [m/s] (default: a triangular move).
    types : sequence of str
        Shaper types to choose from (fcrm.shaping).
    tolerance : float
        Largest residual vibration V [-] of a mode that matters.
    modes : int, optional
        Modes per plane (default ``config.model.modes``).

    Returns
    -------
    DiagonalShaping

    Examples
    --------
    >>> from fcrm import load_config
    >>> from fcrm.whirl.diagonal import diagonal_shapers
    >>> cfg = load_config(overrides={"beam.section": "rect_tube", "beam.width": 0.03,
    ...     "beam.height": 0.02, "beam.wall": 0.0015, "beam.material": "aluminium_6061",
    ...     "beam.length": 0.5, "payload.mass": 0.1})
    >>> d = diagonal_shapers(cfg, 0.2, 5.0, 45.0)
    >>> d.path_deviation_mm["common"], d.path_deviation_mm["per_axis"] > 0
    (0.0, True)
    """
    a = float(angle_deg)
    if not (math.isfinite(a) and 0.0 <= a <= 90.0):
        raise FcrmInputError(f"angle_deg: must be in [0, 90] deg (got {angle_deg})")
    for name, v in (("distance_m", distance_m), ("max_accel_m_s2", max_accel_m_s2)):
        if not (math.isfinite(float(v)) and float(v) > 0):
            raise FcrmInputError(f"{name}: must be > 0 (got {v})")
    n = config.model.modes if modes is None else int(modes)
    rom3 = build_spatial_rom(config, n)
    roms = {"in_plane": build_rom(config, n), "out_of_plane": plane_rom(rom3, "out_of_plane")}
    share = {"in_plane": abs(math.cos(math.radians(a))),
             "out_of_plane": abs(math.sin(math.radians(a)))}
    m = float(config.payload.mass)
    raw = {p: static_tip_shares(r) * share[p] for p, r in roms.items()}
    total = sum(float(v.sum()) for v in raw.values())
    sets = {p: _mode_set(r, np.maximum(raw[p], 1e-300 * total) if share[p] else
                         np.full(r.modes, 1e-300), m) for p, r in roms.items()}
    # each plane weighted by its quasi-static tip deflection under its share of the move
    merged = merge_mode_sets([sets[p] for p in PLANES], [float(raw[p].sum()) for p in PLANES])
    common = design_shapers([merged], types=types, tolerance=tolerance).recommended.shaper
    own = {p: design_shapers([sets[p]], types=types, tolerance=tolerance).recommended.shaper
           for p in PLANES}
    v = max_speed_m_s if max_speed_m_s is not None else 1.01 * math.sqrt(distance_m *
                                                                         max_accel_m_s2)
    move = point_to_point(distance_m, v, max_accel_m_s2, direction="lateral")

    def residual(shaper_of: dict[str, Shaper | None]) -> tuple[float, float]:
        return tuple(share[p] * linear_move_residual(roms[p], move, shaper_of[p])
                     for p in PLANES)

    strategies: dict[str, dict[str, Shaper | None]] = {
        "unshaped": dict.fromkeys(PLANES), "common": dict.fromkeys(PLANES, common),
        "per_axis": own}
    res = {k: residual(s) for k, s in strategies.items()}
    cycle = {k: max(move_end_s(apply_shaper(move, s[p])) for p in PLANES)
             for k, s in strategies.items()}
    end = cycle["per_axis"]
    t = np.linspace(0.0, end, PATH_SAMPLES)
    s_in = _position(apply_shaper(move, own["in_plane"]), t)
    s_out = _position(apply_shaper(move, own["out_of_plane"]), t)
    dev = 1e3 * share["in_plane"] * share["out_of_plane"] * float(np.max(np.abs(s_out - s_in)))
    return DiagonalShaping(
        angle_deg=a, shapers={"common": common, **own}, residual_tip_mm=res,
        cycle_time_s=cycle, path_deviation_mm={"unshaped": 0.0, "common": 0.0, "per_axis": dev},
        frequencies_hz={p: sets[p].frequencies_hz for p in PLANES})
