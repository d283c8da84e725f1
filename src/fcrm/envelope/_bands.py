"""Forbidden speed bands and the parametric resonance that causes each.

A harmonic with integer multiple m of the fundamental f0 = v / (lead D) excites at m f0. The
candidate resonance conditions of the linearised arm (natural frequencies f_p [Hz]) are

  principal,   order n:  m f0 = 2 f_p / n            (one harmonic, n-th instability tongue)
  combination, order n:  m f0 = (f_p + f_q) / n      (one harmonic, summed type, p < q)
  difference,  order n:  m f0 = (f_q - f_p) / n      (one harmonic, difference type)
  principal / combination, order 2, two harmonics:   (m_i +- m_j) f0 = 2 f_p or f_p + f_q

(the two-harmonic tones are second order in the ripple: their tongue widths grow with
a_i a_j). Each condition gives the speed v* = lead D f_res / m at which it is met exactly; a
band is labelled with the lowest-order condition whose v* falls inside it (widened by one grid
step or 2 %), ties broken by the distance of v* from the band centre.
"""

from __future__ import annotations

import itertools

import numpy as np

_KIND_RANK = {"principal": 0, "combination": 1, "difference": 2}
MAX_ORDER = 4


def candidates(freqs_hz: np.ndarray, multiples: np.ndarray, axial: list[int], den: int,
               lead: float) -> list[dict]:
    """All resonance conditions (dict: kind, order, mode, harmonic, resonance_hz,
    speed_resonance_m_s, multiple) for axial harmonics `axial` (0-based config indices)."""
    out = []
    nmod = len(freqs_hz)
    conds = []  # (kind, modes, f_res single)
    for p in range(nmod):
        conds.append(("principal", [p + 1], 2 * freqs_hz[p]))
    for p, q in itertools.combinations(range(nmod), 2):
        conds.append(("combination", [p + 1, q + 1], freqs_hz[p] + freqs_hz[q]))
        conds.append(("difference", [p + 1, q + 1], abs(freqs_hz[q] - freqs_hz[p])))
    for i in axial:
        m = int(multiples[i])
        for kind, modes, f in conds:
            for n in range(1, MAX_ORDER + 1):
                out.append({"kind": kind, "order": n, "mode": modes, "harmonic": [i + 1],
                            "tone": "single", "multiple": m, "resonance_hz": float(f / n),
                            "speed_resonance_m_s": float(lead * den * f / (n * m))})
    for i, j in itertools.combinations(axial, 2):
        mi, mj = int(multiples[i]), int(multiples[j])
        tones = [(mi + mj, [i + 1, j + 1], "sum")]
        if mi != mj:
            tones.append((abs(mi - mj), [i + 1, -(j + 1)] if mi > mj else [j + 1, -(i + 1)],
                          "difference"))
        for m, harm, tone in tones:
            for kind, modes, f in conds:
                if kind == "difference":
                    continue
                out.append({"kind": kind, "order": 2, "mode": modes, "harmonic": harm,
                            "tone": tone, "multiple": m, "resonance_hz": float(f),
                            "speed_resonance_m_s": float(lead * den * f / m)})
    return out


def label_band(v_lo: float, v_hi: float, step: float, cands: list[dict]) -> dict:
    """The candidate condition that explains the band [v_lo, v_hi] [m/s] (or "unidentified")."""
    vc = 0.5 * (v_lo + v_hi)
    best, key = None, None
    for c in cands:
        vs = c["speed_resonance_m_s"]
        tol = max(step, 0.02 * vs)
        if not (v_lo - tol <= vs <= v_hi + tol):
            continue
        k = (c["order"], len(c["harmonic"]), _KIND_RANK[c["kind"]], abs(vs - vc))
        if key is None or k < key:
            best, key = c, k
    if best is None:
        return {"kind": "unidentified", "order": None, "mode": [], "harmonic": [], "tone": None,
                "multiple": None, "resonance_hz": None, "speed_resonance_m_s": None}
    return dict(best)


def describe(label: dict, harmonic_names: list[str]) -> str:
    """Human-readable resonance, e.g. "principal 2 f1 by mech x1 (axial)"."""
    if label["kind"] == "unidentified":
        return "unidentified"
    modes = label["mode"]
    if label["kind"] == "principal":
        cond = f"2 f{modes[0]}"
    elif label["kind"] == "combination":
        cond = f"f{modes[0]} + f{modes[1]}"
    else:
        cond = f"f{modes[1]} - f{modes[0]}"
    n = label["order"]
    if len(label["harmonic"]) == 1 and n > 1:
        cond = f"({cond}) / {n}"
    parts = []
    for h in label["harmonic"]:
        parts.append(("- " if h < 0 else "+ ") + harmonic_names[abs(h) - 1])
    hs = " ".join(parts).removeprefix("+ ")
    return f"{label['kind']} {cond} by {hs}"
