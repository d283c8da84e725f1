"""Benchmark: a 3-mode frequency-response branch through two folds by harmonic-balance
continuation, against the brute-force sweep (fcrm.simulate.frequency_sweep, up and down) that
resolves the same curve. Prints both times, their ratio, and the agreement on the stable
parts. Run: .venv/bin/python bench/continuation.py [--nf 121]

Case: paper arm, payload 0.05 kg, 3 modes, lateral base acceleration 25 m/s^2 near f_2
(mode 2 is strongly softening, so its response folds over at ~7 mm tip deflection).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from fcrm.config import load_config
from fcrm.continuation import HarmonicBalance, continue_branch
from fcrm.rom import build_rom
from fcrm.simulate import frequency_sweep


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--nf", type=int, default=121, help="sweep frequencies per direction")
    ap.add_argument("--harmonics", type=int, default=5)
    args = ap.parse_args()
    rom = build_rom(load_config(None, {"payload.mass": 0.05}), modes=3)
    f2 = float(rom.natural_frequencies_hz[1])
    rng, amp = (0.95 * f2, 1.02 * f2), 25.0
    # warm up numba caches / first-call costs for both methods
    continue_branch(rom, HarmonicBalance(2), "excitation.lateral_frequency", (f2, 1.001 * f2),
                    amplitude_m_s2=1.0)
    frequency_sweep(rom, [f2, 1.001 * f2], 0.0, lateral_amplitude_m_s2=1.0, mode=2)

    t0 = time.perf_counter()
    b = continue_branch(rom, HarmonicBalance(args.harmonics), "excitation.lateral_frequency",
                        rng, amplitude_m_s2=amp)
    t_hb = time.perf_counter() - t0
    freqs = np.linspace(*rng, args.nf)
    t0 = time.perf_counter()
    sw = frequency_sweep(rom, freqs, 0.0, direction="both", lateral_amplitude_m_s2=amp, mode=2)
    t_sw = time.perf_counter() - t0

    folds = [p for p in b.special_points if p.type == "fold"]
    print(f"case: 3 modes, m_t = 0.05 kg, lateral {amp} m/s^2, {rng[0]:.3f}..{rng[1]:.3f} Hz")
    print(f"continuation (HB H={args.harmonics}): {len(b)} points, {len(folds)} folds "
          + ", ".join(f"{p.parameter:.4f} Hz / {p.tip_amplitude_mm:.3f} mm" for p in folds)
          + f", {t_hb:.2f} s (includes Hill stability at every point)")
    print(f"brute-force sweep (rk4, up+down, {args.nf} frequencies each): {t_sw:.2f} s")
    print(f"ratio sweep / continuation: {t_sw / t_hb:.1f}")
    # agreement on the stable parts: each swept amplitude vs the nearest stable HB solution
    errs = []
    for d in ("up", "down"):
        a = sw.branch(d)
        for f, a_s in zip(freqs, a, strict=True):
            if not np.isfinite(a_s):
                continue
            cand = [np.interp(f, *seg) for seg in _stable_segments(b)
                    if seg[0][0] <= f <= seg[0][-1]]
            if cand:
                errs.append(min(abs(c - a_s) for c in cand) / max(a_s, 1e-9))
    errs = np.array(errs)
    print(f"stable branches vs sweep: median rel. diff {np.median(errs):.2e}, 95th pct "
          f"{np.percentile(errs, 95):.2e}, max {errs.max():.2e} over {errs.size} points")
    print(f"sweep jump frequencies: up {_jump(freqs, sw.branch('up')):.4f} Hz, down "
          f"{_jump(freqs, sw.branch('down')):.4f} Hz")


def _stable_segments(b):
    """Stable runs of the branch as (sorted frequencies, amplitudes)."""
    segs, cur = [], []
    for p, a, s in zip(b.parameter, b.tip_amplitude_mm, b.stable, strict=True):
        if s:
            cur.append((p, a))
        elif cur:
            segs.append(cur)
            cur = []
    if cur:
        segs.append(cur)
    out = []
    for seg in segs:
        if len(seg) > 1:
            seg = sorted(seg)
            out.append((np.array([s[0] for s in seg]), np.array([s[1] for s in seg])))
    return out


def _jump(freqs, amps):
    i = int(np.argmax(np.abs(np.diff(amps))))
    return 0.5 * (freqs[i] + freqs[i + 1])


if __name__ == "__main__":
    main()
