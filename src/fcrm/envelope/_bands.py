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

from fcrm.envelope._margin import max_multipliers
from fcrm.envelope._result import UNSTABLE
from fcrm.envelope._roots import _illinois, _log_mu
from fcrm.envelope._spectrum import axial_specs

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


def bands_for(rom, config, speeds, mu, payload, cands, names, refine: bool) -> list[dict]:
    """Forbidden speed bands of one payload: runs of grid speeds with max multiplier > 1,
    interior edges refined by regula falsi in v (rtol 1e-7), each labelled (dicts)."""
    unstable = mu > UNSTABLE
    out = []
    if not unstable.any():
        return out
    edges = np.flatnonzero(np.diff(np.concatenate([[0], unstable.astype(int), [0]])))
    runs = list(zip(edges[::2], edges[1::2] - 1, strict=True))
    lead = config.drive.screw_lead
    # refine each interior edge between a stable and an unstable grid speed
    pairs = []
    for i0, i1 in runs:
        if i0 > 0:
            pairs.append((i0 - 1, i0))
        if i1 < speeds.size - 1:
            pairs.append((i1 + 1, i1))
    edge_v = {}
    if refine and pairs:
        ia = np.array([p[0] for p in pairs])
        ib = np.array([p[1] for p in pairs])

        def fun(v, idx):
            per, sp = axial_specs(config, v)
            return _log_mu(max_multipliers(rom, per, sp))

        root = _illinois(fun, speeds[ia], speeds[ib], _log_mu(mu[ia]), _log_mu(mu[ib]),
                         rtol=1e-7)
        edge_v = {p: r for p, r in zip(pairs, root, strict=True)}
    for i0, i1 in runs:
        lo = edge_v.get((i0 - 1, i0), speeds[i0] if i0 == 0 else 0.5 * (speeds[i0 - 1]
                                                                           + speeds[i0]))
        hi = edge_v.get((i1 + 1, i1), speeds[i1] if i1 == speeds.size - 1
                        else 0.5 * (speeds[i1] + speeds[i1 + 1]))
        step = float(np.max(np.diff(speeds[max(i0 - 1, 0):i1 + 2]), initial=0.0))
        lab = label_band(float(lo), float(hi), step, cands)
        band = {"payload_kg": float(payload), "speed_min_m_s": float(lo),
                "speed_max_m_s": float(hi), "mode": lab["mode"], "harmonic": lab["harmonic"],
                "kind": lab["kind"], "order": lab["order"], "tone": lab["tone"],
                "label": describe(lab, names),
                "resonance_hz": lab["resonance_hz"],
                "speed_resonance_m_s": lab["speed_resonance_m_s"],
                "excitation_multiple": lab["multiple"],
                "rotation_hz_min": float(lo) / lead, "rotation_hz_max": float(hi) / lead,
                "max_multiplier": float(np.max(mu[i0:i1 + 1])),
                "open_low": bool(i0 == 0), "open_high": bool(i1 == speeds.size - 1)}
        out.append(band)
    return out

