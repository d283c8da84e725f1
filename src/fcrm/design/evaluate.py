"""The requirements' values of one design (the fast forms the optimiser uses) and their full
verification (FE sag and buckling, the modal analysis, the move simulated on the cubic model).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from fcrm.config import Config
from fcrm.design.fast import RomCache, modal_move_residual, mode_set
from fcrm.design.spec import REQUIREMENTS, DesignSpec

ACTIVE = 1e-3  # a requirement is active (binding) within this relative margin
SHARE_TOL = 1e-12  # a plane's share of a move below this: the move does not bend it
FEASIBLE = -1e-9  # a margin >= this counts as met (the optimiser's constraint tolerance)
SHAPER_TOLERANCE = 0.05  # residual vibration V of the recommended shaper (fcrm.shaping's)
# closed-form requirements: a design that misses one of them is infeasible whatever the
# others (lazy evaluation skips the costly ones then)
CLOSED_FORM = ("min_frequency_hz", "max_sag_mm", "min_buckling_factor",
               "min_stress_safety_factor")


def _heaviest(spec: DesignSpec, cfg: Config) -> Config:
    return cfg.with_overrides({"payload.mass": max(spec.payloads_kg)})


def first_frequency_hz(cfg: Config) -> float:
    """f1 [Hz] from the frequency equation with the tip mass and inertia (fcrm.modal)."""
    from fcrm.modal import beta_l_roots

    lam = float(beta_l_roots(1, cfg.mass_ratio, cfg.inertia_ratio)[0])
    return lam**2 / (2 * math.pi * cfg.beam.time_scale)


def lateral_sag_mm(cfg: Config) -> float:
    """|tip sag| [mm] under the lateral gravity: (q L^4 / 8 + P L^3 / 3) / EI."""
    b, g = cfg.beam, abs(cfg.gravity.lateral_m_s2)
    q, p = b.mass_per_length * g, cfg.payload.mass * g
    return 1e3 * (q * b.length**4 / 8 + p * b.length**3 / 3) / b.bending_stiffness


def move_of(spec: DesignSpec) -> Any:
    """The specified lateral rest-to-rest move (triangular unless max_speed_m_s is given)."""
    from fcrm.excitation import point_to_point

    d, a = spec.move["distance_m"], spec.move["max_accel_m_s2"]
    v = spec.move.get("max_speed_m_s", 1.01 * math.sqrt(d * a))
    return point_to_point(d, v, a, direction="lateral")


def move_time_s(spec: DesignSpec) -> float:
    """Duration [s] of the acceleration-limited move (2 sqrt(d / a), or d / v + v / a)."""
    d, a = spec.move["distance_m"], spec.move["max_accel_m_s2"]
    v = spec.move.get("max_speed_m_s", math.inf)
    return d / v + v / a if v * v < d * a else 2 * math.sqrt(d / a)


def _shaper(spec: DesignSpec, cache: RomCache, planes: tuple = ()):
    """fcrm's recommended standard shaper over the payload range's two ends. For an arm in
    both planes, `planes` holds each plane's (cache, share of the move): the one shaper
    suppresses the modes of both (a diagonal move keeps one acceleration profile)."""
    from fcrm.shaping import STANDARD_TYPES, candidate, choose, merge_mode_sets

    ends = sorted({min(spec.payloads_kg), max(spec.payloads_kg)})
    sets = [mode_set(cache.rom(p), p) for p in ends]
    if planes:
        live = [(c, share) for c, share in planes if share > SHARE_TOL]
        sets = [merge_mode_sets([mode_set(c.rom(p), p) for c, _ in live],
                                [share for _, share in live]) for p in ends]
    # design_shapers(sets, types=STANDARD_TYPES).recommended without its payload schedule
    matters = np.zeros(sets[0].modes, bool)
    for s in sets:
        matters |= s.mattering()
    return choose([candidate(t, sets, matters, SHAPER_TOLERANCE) for t in STANDARD_TYPES]
                  ).shaper


def _planes(spec: DesignSpec, cfg: Config) -> list[tuple[Config, float, DesignSpec]]:
    """Each bending plane of the design as (planar arm, share of the move, spec with the
    move scaled by that share): one entry for a planar arm; for model.planes = 2 also the
    out-of-plane bending as the arm turned by 90 degrees (the two planes do not couple in
    the linear model the requirements use)."""
    if cfg.model.planes != 2:
        return [(cfg, 1.0, spec)]
    import dataclasses

    from fcrm.whirl import turned_section

    th = math.radians(float(spec.move.get("direction_deg", 0.0)))
    out = []
    for arm, share in ((cfg, abs(math.cos(th))), (turned_section(cfg), abs(math.sin(th)))):
        scaled = {k: (v * share if k != "direction_deg" else v)
                  for k, v in spec.move.items()}
        out.append((arm, share, dataclasses.replace(spec, move=scaled)))
    return out


def requirement_values(spec: DesignSpec, cfg: Config, full: bool = False,
                       extra: tuple[tuple[float, float], ...] = (),
                       lazy: bool = False) -> dict[str, Any]:
    """Values of the spec's requirements for one design, its mass and cycle time.

    Parameters
    ----------
    spec : DesignSpec
        The problem.
    cfg : Config
        The design's arm.
    full : bool
        The full analyses (FE sag and buckling with 40 elements, the move simulated on the
        cubic model, the ripple margin's binding point refined in the continuous payload and
        speed ranges) instead of the fast forms.
    extra : tuple of (payload [kg], speed [m/s])
        Further points of the ripple margin (binding points of earlier refinements).
    lazy : bool
        Stop at the first stage that misses a requirement (the closed-form requirements,
        then the move's residual and settling time, then the ripple margin): the later,
        costlier requirements of an infeasible design are not computed (value None, and
        the cycle time None when the shaper was not designed). The computed values are the
        same as without.

    Returns
    -------
    dict
        ``values`` (requirement name to value), ``mass_kg`` [kg], ``cycle_time_s`` [s];
        ``ripple_at`` (payload [kg], speed [m/s] of the least ripple margin) with that
        requirement; ``skipped`` (the requirements not computed, lazy only).

    Examples
    --------
    >>> from fcrm.design import parse_design_spec
    >>> from fcrm.design.evaluate import requirement_values
    >>> spec = parse_design_spec({"variables": {"beam.thickness": [0.001, 0.01]},
    ...                           "requirements": {"min_frequency_hz": 8.0}})
    >>> out = requirement_values(spec, spec.config({"beam.thickness": 0.002}))
    >>> print(f"{out['values']['min_frequency_hz']:.3f} Hz, {out['mass_kg']:.4f} kg")
    7.086 Hz, 0.1096 kg
    """
    from fcrm.statics import buckling
    from fcrm.statics.stress import arm_stress

    planes = _planes(spec, cfg)
    heavy = _heaviest(spec, cfg)
    cache = RomCache(cfg)
    caches = [cache] + [RomCache(arm) for arm, _, _ in planes[1:]]
    req, out = spec.requirements, {}
    if "min_frequency_hz" in req:  # the weaker plane's
        if full:
            from fcrm.modal import modal_analysis

            out["min_frequency_hz"] = min(float(modal_analysis(
                _heaviest(spec, arm), 1).frequencies_hz[0]) for arm, _, _ in planes)
        else:
            out["min_frequency_hz"] = min(first_frequency_hz(_heaviest(spec, arm))
                                          for arm, _, _ in planes)
    if "max_sag_mm" in req:
        if full:
            from fcrm.gravity import fem_static_tip

            out["max_sag_mm"] = abs(1e3 * fem_static_tip(heavy))
        else:
            out["max_sag_mm"] = lateral_sag_mm(heavy)
    if "min_buckling_factor" in req:  # about the weaker axis
        out["min_buckling_factor"] = min(float(buckling(_heaviest(spec, arm)).load_factor)
                                         for arm, _, _ in planes)
    if "min_stress_safety_factor" in req:
        out["min_stress_safety_factor"] = arm_stress(
            heavy, spec.move["max_accel_m_s2"],
            direction_deg=spec.move.get("direction_deg", 0.0)).safety_factor
    skipped = [k for k in req if k not in CLOSED_FORM] if lazy and _misses(spec, out) else []
    shaper, shaped = None, "max_residual_mm" in req or "max_settling_time_s" in req
    if shaped and not skipped:
        two = len(planes) > 1
        shaper = _shaper(spec, cache, tuple((c, share) for c, (_, share, _) in
                                            zip(caches, planes, strict=True)) if two else ())
        moved = [(c, sp) for c, (_, share, sp) in zip(caches, planes, strict=True)
                 if share > SHARE_TOL]
        if "max_residual_mm" in req:
            out["max_residual_mm"] = max(_residual(sp, c, shaper, full) for c, sp in moved)
        if "max_settling_time_s" in req:
            from fcrm.design.settling import settling_time_s

            out["max_settling_time_s"] = max(settling_time_s(sp, c, shaper, full)
                                             for c, sp in moved)
        if lazy and "min_ripple_margin" in req and _misses(spec, out):
            skipped = ["min_ripple_margin"]
    ripple_at = None
    if "min_ripple_margin" in req and not skipped:
        from fcrm.design.ripple import ripple_margin_value

        rms = [ripple_margin_value(arm, spec.payloads_kg, spec.speeds_m_s,
                                   req["min_ripple_margin"], refine=full, extra=extra,
                                   cache=c)
               for (arm, _, _), c in zip(planes, caches, strict=True)]
        rm = min(rms, key=lambda r: math.inf if r["margin"] is None else r["margin"])
        out["min_ripple_margin"] = rm["margin"]
        ripple_at = (rm["payload_kg"], rm["speed_m_s"])
    for k in skipped:
        out[k] = None
    cycle = None
    if "distance_m" in spec.move and not (shaped and shaper is None):
        cycle = move_time_s(spec) + (0.0 if shaper is None else shaper.duration_s)
    return {"values": out, "mass_kg": cfg.beam.mass, "cycle_time_s": cycle,
            "shaper": None if shaper is None else shaper.type, "ripple_at": ripple_at,
            **({"skipped": skipped} if lazy else {})}


def _misses(spec: DesignSpec, values: dict[str, Any]) -> bool:
    """Whether a computed requirement is missed (a margin below FEASIBLE)."""
    return any(m < FEASIBLE for m in margins(spec, {k: v for k, v in values.items()
                                              if v is not None}).values())


def _residual(spec: DesignSpec, cache: RomCache, shaper: Any, full: bool) -> float:
    """Largest residual [mm] over the payload grid: the linear modal response of the arm
    linearised about its static equilibrium, in closed form (full: the cubic model
    simulated)."""
    from fcrm.shaping.verify import apply_shaper

    move = move_of(spec)
    segments = apply_shaper(move, shaper).move.segments
    worst = 0.0
    for p in spec.payloads_kg:
        if full:
            r = simulated_residual(cache.rom(p), cache.config(p), move, shaper)
            r = math.inf if r is None else r
        else:
            r = modal_move_residual(cache.ripple_rom(p), segments)
        worst = max(worst, r)
    return worst


def simulated_residual(rom: Any, cfg: Config, move: Any, shaper: Any) -> float | None:
    """Residual tip vibration [mm] of the (shaped) move simulated on the cubic model from rest
    at the static equilibrium under the mounting's gravity (fcrm.gravity's
    simulate_about_equilibrium; without gravity: from rest, straight), measured about the
    equilibrium as fcrm.shaping.verify.simulate_move does; None when unbounded."""
    from fcrm.shaping.verify import apply_shaper, residual_from_history, residual_window

    if not cfg.gravity.active:
        from fcrm.shaping.verify import simulate_move

        return simulate_move(rom, move, shaper)["residual_tip_mm"]
    from fcrm.gravity import simulate_about_equilibrium

    mot = apply_shaper(move, shaper)
    win = residual_window(mot, float(rom.natural_frequencies_hz[0]))
    dt = 1.0 / (40.0 * float(np.max(rom.natural_frequencies_hz)))
    res, _ = simulate_about_equilibrium(rom, cfg, win[1], motion=mot, method="dopri5",
                                        rtol=1e-9, dt_s=dt)
    return residual_from_history(res.t, res.tip_deflection_m, win) if res.bounded else None


def margins(spec: DesignSpec, values: dict[str, float]) -> dict[str, float]:
    """Relative margin of each requirement: value / limit - 1 (min), 1 - value / limit (max);
    >= 0 is met (None for a value not computed; requirements without a value left out)."""
    out = {}
    for name, lim in spec.requirements.items():
        if name not in values:
            continue
        v = values[name]
        if v is None:  # not computed (lazy evaluation)
            out[name] = None
            continue
        sense = REQUIREMENTS[name][0]
        if not np.isfinite(v):
            out[name] = math.inf if (sense == "min") == (v > 0) else -math.inf
        else:
            out[name] = v / lim - 1.0 if sense == "min" else 1.0 - v / lim
    return out


def report(spec: DesignSpec, values: dict[str, float]) -> dict[str, dict]:
    """The JSON form of every requirement: value, limit, margin, active."""
    m = margins(spec, values)
    return {name: {"value": values[name], "limit": lim, "margin": m[name],
                   "active": m[name] is not None and bool(abs(m[name]) <= ACTIVE)}
            for name, lim in spec.requirements.items()}
