"""The ripple-margin requirement: the envelope's margin (fcrm.envelope.ripple_margin) of a
design over the payload x traverse-speed range, with the binding point refined.

Evaluation points per payload: the spec's speed grid and every speed in the range where a
tongue's centre lies (the parametric resonance conditions of the linearised arm: harmonic
multiple m of the ripple's fundamental f0 = v / (D lead) at m f0 = 2 f_p / n, (f_p + f_q) / n,
|f_q - f_p| / n, n = 1..4, and the two-harmonic tones (m_i +- m_j) f0 = 2 f_p, f_p + f_q),
solved for v with that payload's natural frequencies f_p. The largest multipliers at the
required margin k times the ripple are computed for all of them in one batched call
(`fcrm.envelope.max_multipliers`), and the margin itself (`fcrm.envelope.ripple_margin`,
batched) at the points nearest instability. `refine=True` then refines the binding point in
the continuous payload range (the same tongue followed between the neighbouring payloads)
and speed (bounded scalar minimisation between the neighbouring evaluation speeds).
"""

from __future__ import annotations

import itertools
import math
from typing import Any

import numpy as np

from fcrm.config import Config

MARGIN_CAP = 1e3   # fcrm.envelope's margin cap: margins above it are inf
FAST_CAP = 8.0     # the optimiser's loop: margins above FAST_CAP x the limit count as inf
MAX_ORDER = 4      # tongue orders n of the single-harmonic conditions
# the screen: every point's largest multiplier at k x the ripple, one batched Floquet call
# per payload; the exact margin (fcrm.envelope.ripple_margin: ladder and regula falsi) only
# at the MAX_CANDIDATES points nearest instability over all payloads together (refine: and
# at every payload's nearest point)
MAX_CANDIDATES = 3


def ripple_rom(cfg: Config) -> Any:
    """The linearised arm the envelope uses: about the static equilibrium under gravity
    (fcrm.gravity.sag_model) when gravity acts, else fcrm.rom.build_rom."""
    if cfg.gravity.active:
        from fcrm.gravity.sag import sag_model

        return sag_model(cfg).linear_rom()
    from fcrm.rom import build_rom

    return build_rom(cfg)


def tongue_speeds(cfg: Config, freqs_hz: np.ndarray, lo: float, hi: float
                  ) -> list[tuple[float, tuple]]:
    """Speeds v [m/s] in [lo, hi] where a parametric tongue's centre lies, each with its
    condition (kind, order, modes, multiple)."""
    from fcrm.envelope import harmonic_multiples

    den, mult = harmonic_multiples(cfg)
    axial = [int(mult[i]) for i, h in enumerate(cfg.drive.harmonics) if h.direction == "axial"]
    f = np.asarray(freqs_hz, float)
    conds = [(("principal", (p,)), 2 * f[p]) for p in range(f.size)]
    for p, q in itertools.combinations(range(f.size), 2):
        conds += [(("combination", (p, q)), f[p] + f[q]), (("difference", (p, q)),
                                                            abs(f[q] - f[p]))]
    tones = [(m, 1) for m in sorted(set(axial))]
    two = {mi + mj for mi, mj in itertools.combinations(axial, 2)}
    two |= {abs(mi - mj) for mi, mj in itertools.combinations(axial, 2) if mi != mj}
    lead = cfg.drive.screw_lead
    out = []
    for (kind, modes), fr in conds:
        for m, _ in tones:
            for n in range(1, MAX_ORDER + 1):
                out.append((lead * den * fr / (n * m), (kind, n, modes, m)))
        if kind != "difference":
            for m in sorted(two):
                out.append((lead * den * fr / m, (kind, 2, modes, -m)))
    return [(v, c) for v, c in out if lo <= v <= hi and v > 0]


def _condition_speed(cfg: Config, freqs_hz: np.ndarray, cond: tuple) -> float:
    """The speed [m/s] of one condition (from `tongue_speeds`) for other frequencies."""
    from fcrm.envelope import harmonic_multiples

    den, _ = harmonic_multiples(cfg)
    kind, n, modes, m = cond
    f = np.asarray(freqs_hz, float)
    fr = {"principal": lambda: 2 * f[modes[0]], "combination": lambda: f[modes[0]] + f[modes[1]],
          "difference": lambda: abs(f[modes[1]] - f[modes[0]])}[kind]()
    return cfg.drive.screw_lead * den * fr / (n * abs(m)) if m > 0 else \
        cfg.drive.screw_lead * den * fr / abs(m)


def _scaled_specs(cfg: Config, speeds: np.ndarray, k: float) -> tuple[np.ndarray, list]:
    from fcrm.envelope._spectrum import axial_specs

    per, specs = axial_specs(cfg, speeds)
    scaled = []
    for sp in specs:
        sp = np.array(sp, float)
        sp[:, 1] *= k
        scaled.append(sp)
    return per, scaled


def _screen(cfg: Config, rom: Any, speeds: np.ndarray, k: float) -> dict[str, Any]:
    """Every point's largest multiplier [-] at k x the ripple (one batched call)."""
    from fcrm.envelope import max_multipliers

    per, scaled = _scaled_specs(cfg, speeds, k)
    mu = max_multipliers(rom, per, scaled)
    return {"per": per, "specs": scaled, "mu": np.where(np.isfinite(mu), mu, 1e300)}


def _one(cfg: Config, rom: Any, v: float, k: float, cap: float) -> float:
    """The margin [-] at one speed v [m/s]: fcrm.envelope's (`ripple_margin`: first crossing
    of multiplier 1 on a ladder of scales, refined by regula falsi) with the ladder based at
    k (the ripple given scaled by k, the margin found multiplied by k); above cap: 2 cap."""
    from fcrm.envelope import ripple_margin

    per, scaled = _scaled_specs(cfg, np.array([v]), k)
    return float(min(k * ripple_margin(rom, per, scaled, cap=cap / k)[0], 2 * cap))


def ripple_margin_value(cfg: Config, payloads_kg: tuple[float, ...],
                        speeds_m_s: tuple[float, ...], k: float, refine: bool = False,
                        extra: tuple[tuple[float, float], ...] = (),
                        cache: Any = None) -> dict[str, Any]:
    """Least ripple margin [-] of a design over the payload x speed range.

    Parameters
    ----------
    cfg : Config
        The design's arm and drive ([drive] ripple harmonics).
    payloads_kg, speeds_m_s : tuple of float
        The grids [kg], [m/s]; the range is from their least to their largest value.
    k : float
        The required margin [-] (the multipliers are screened at k x the ripple).
    refine : bool
        Refine the binding point in the continuous payload and speed ranges (and report
        margins up to the envelope's cap 1e3; without: up to min(1e3, 8 k), the optimiser's
        loop, where a larger margin is far from binding).
    extra : tuple of (payload [kg], speed [m/s])
        Further points (binding points found by an earlier refinement).
    cache : fcrm.design.fast.RomCache, optional
        The design's models per payload (built here when not given).

    Returns
    -------
    dict
        ``margin`` [-] (inf above the cap), ``payload_kg``, ``speed_m_s`` of the
        binding point (None when no point has a finite margin).

    Examples
    --------
    >>> import fcrm
    >>> from fcrm.design.ripple import ripple_margin_value
    >>> cfg = fcrm.load_config(overrides={"model.modes": 1, "drive.harmonics": [
    ...     {"order": 1, "direction": "axial", "acceleration": 5.0}]})
    >>> out = ripple_margin_value(cfg, (0.0, 0.1), (0.02, 0.5), 2.0)
    >>> print(f"{out['margin']:.2f} at {out['payload_kg']} kg")
    1.05 at 0.1 kg
    """
    cap = MARGIN_CAP if refine else min(MARGIN_CAP, FAST_CAP * k)
    vlo, vhi = min(speeds_m_s), max(speeds_m_s)
    plo, phi = min(payloads_kg), max(payloads_kg)
    pays = sorted({*payloads_kg, *(p for p, _ in extra)})
    vextra = [v for _, v in extra]
    best = {"margin": math.inf, "payload_kg": None, "speed_m_s": None, "cond": None}
    if cache is None:
        from fcrm.design.fast import RomCache

        cache = RomCache(cfg)
    screens = []
    for p in pays:
        cp, rom = cache.config(p), cache.ripple_rom(p)
        cent = tongue_speeds(cp, rom.natural_frequencies_hz, vlo, vhi)
        v = np.array([*speeds_m_s, *vextra, *(c[0] for c in cent)], float)
        conds = [None] * (len(speeds_m_s) + len(vextra)) + [c[1] for c in cent]
        screens.append((p, cp, rom, v, conds, _screen(cp, rom, v, k)))
    cand = sorted(((float(mu), a, i) for a, sc in enumerate(screens)
                   for i, mu in enumerate(sc[-1]["mu"])), key=lambda c: -c[0])[:MAX_CANDIDATES]
    if refine:  # and the point nearest instability of every payload
        cand += [(0.0, a, int(np.argmax(sc[-1]["mu"]))) for a, sc in enumerate(screens)]
    for a in sorted({c[1] for c in cand}):
        from fcrm.envelope import ripple_margin

        p, cp, rom, v, conds, lad = screens[a]
        idx = np.array(sorted({c[2] for c in cand if c[1] == a}), int)
        mar = k * ripple_margin(rom, lad["per"][idx], [lad["specs"][i] for i in idx],
                                lad["mu"][idx], cap=cap / k)
        j = int(np.argmin(mar))
        if mar[j] < best["margin"]:
            best = {"margin": float(mar[j]), "payload_kg": float(p),
                    "speed_m_s": float(v[idx[j]]), "cond": conds[idx[j]], "_v": v}
    if refine and best["payload_kg"] is not None:
        best = _refine(cache, best, pays, (plo, phi), (vlo, vhi), k)
    return {k_: best[k_] for k_ in ("margin", "payload_kg", "speed_m_s")}


def _refine(cache: Any, best: dict, pays: list[float], prange: tuple[float, float],
            vrange: tuple[float, float], k: float) -> dict:
    """The binding point refined: payload between its grid neighbours (the binding tongue's
    centre followed, or the binding grid speed kept), then speed between its neighbours."""
    from scipy.optimize import minimize_scalar

    p0, v0, cond = best["payload_kg"], best["speed_m_s"], best["cond"]
    # the searches look for margins below the coarse one: larger ones need not be resolved
    cap = min(MARGIN_CAP, FAST_CAP * max(k, best["margin"]))

    def arm(p):
        return cache.config(p), cache.ripple_rom(p)

    def speed_at(p):
        if cond is None:
            return v0
        cp, rom = arm(p)
        return float(np.clip(_condition_speed(cp, rom.natural_frequencies_hz, cond), *vrange))

    i = pays.index(p0)
    a, b = pays[max(i - 1, 0)], pays[min(i + 1, len(pays) - 1)]
    pbest, mbest = p0, best["margin"]
    if b > a:
        res = minimize_scalar(lambda p: _one(*arm(p), speed_at(p), k, cap),
                              bounds=(a, b),
                              method="bounded",
                              options={"xatol": 1e-4 * (prange[1] - prange[0]), "maxiter": 14})
        if res.fun < mbest:
            pbest, mbest = float(res.x), float(res.fun)
    vb = speed_at(pbest)
    vs = np.unique(np.concatenate([best["_v"], [vb]]))
    j = int(np.searchsorted(vs, vb))
    lo, hi = vs[max(j - 1, 0)], vs[min(j + 1, vs.size - 1)]
    lo, hi = max(lo, vb - 0.05 * vb, vrange[0]), min(hi, vb + 0.05 * vb, vrange[1])
    vbest = vb
    if hi > lo:
        cp, rom = arm(pbest)
        res = minimize_scalar(lambda v: _one(cp, rom, v, k, cap), bounds=(lo, hi),
                              method="bounded",
                              options={"xatol": 1e-6 * vb, "maxiter": 14})
        if res.fun < mbest:
            vbest, mbest = float(res.x), float(res.fun)
    return {**best, "margin": mbest, "payload_kg": pbest, "speed_m_s": vbest}
