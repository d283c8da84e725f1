"""Shapers designed against a measured PSD, checked by the test's own Klipper estimator.

The estimator and Klipper's picking are written out here from their published description
(Klipper's shaper_calibrate.py: the PSD summed over axes / (f + 0.1), bins < 5 Hz left out,
remaining vibrations above PSD max / 20 pessimised over damping 0.075 / 0.1 / 0.15; smoothing at
5000 mm/s^2 and scv 5 mm/s), with the pulse trains typed from their published definitions
(ZV, MZV closed forms; EI, 2-hump and 3-hump EI fits of Singhose et al. as Klipper's
shaper_defs.py gives them), not imported from fcrm. They are checked against the figures Klipper
itself printed for the two shared printer PSDs (../shared/real/SOURCES.md), then used to check
that fcrm's recommendation meets the target against Klipper's pick: remaining vibrations at most
Klipper's + max(0.5 percentage points, 10 %), smoothing at most 1.1 x Klipper's, and, on a
two-mode spectrum, strictly better on one of them without being worse on the other ("worse" in
remaining vibrations: by more than 0.05 percentage points, the difference Klipper's own fit
treats as none when it accepts R < 1.1 R_best + 0.0005).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

REAL = Path(__file__).resolve().parents[2] / "shared" / "real" / "klipper" / (
    "rootiest-zippy-klipper_config")
FILES = {"x": "resonances_x_20220317_143228.csv", "y": "resonances_y_20220317_143943.csv"}
TEST_Z = (0.075, 0.1, 0.15)
MIN_F = {"zv": 21.0, "mzv": 23.0, "ei": 29.0, "2hump_ei": 39.0, "3hump_ei": 48.0}

# Klipper's calibrate_shaper.py on the shared files (SOURCES.md): type -> (Hz, %, mm)
PUBLISHED = {
    "x": {"zv": (64.8, 17.5, 0.043), "mzv": (56.6, 2.7, 0.064), "ei": (72.0, 2.5, 0.064),
          "2hump_ei": (79.4, 0.0, 0.090), "3hump_ei": (100.4, 0.0, 0.090),
          "recommended": "3hump_ei"},
    "y": {"zv": (48.0, 18.1, 0.073), "mzv": (41.6, 1.9, 0.118), "ei": (50.0, 0.9, 0.132),
          "2hump_ei": (60.0, 0.0, 0.157), "3hump_ei": (75.6, 0.0, 0.158),
          "recommended": "2hump_ei"},
}
SINGLE = {"x": [("zv", 58.3, 0.1761, 0.0519), ("mzv", 56.6, 0.0270, 0.0636),
                ("ei", 72.0, 0.0254, 0.0636)],
          "y": [("zv", 42.9, 0.1885, 0.0886), ("mzv", 41.6, 0.0188, 0.1177)]}

# Singhose, Seering & Singer (1997) fits at 5 % vibration (Klipper's shaper_defs.py):
# per pulse, coefficients of 1, z, z^2, z^3 of the time [1/f] and of the amplitude
H2T = [(0, 0, 0, 0), (0.49890, 0.16270, -0.54262, 6.16180), (0.99748, 0.18382, -1.58270, 8.17120),
       (1.49920, -0.09297, -0.28338, 1.85710)]
H2A = [(0.16054, 0.76699, 2.26560, -1.22750), (0.33911, 0.45081, -2.58080, 1.73650),
       (0.34089, -0.61533, -0.68765, 0.42261), (0.15997, -0.60246, 1.00280, -0.93145)]
H3T = [(0, 0, 0, 0), (0.49974, 0.23834, 0.44559, 12.4720), (0.99849, 0.29808, -2.36460, 23.3990),
       (1.49870, 0.10306, -2.01390, 17.0320), (1.99960, -0.28231, 0.61536, 5.40450)]
H3A = [(0.11275, 0.76632, 3.29160, -1.44380), (0.23698, 0.61164, -2.57850, 4.85220),
       (0.30008, -0.19062, -2.14560, 0.13744), (0.23775, -0.73297, 0.46885, -2.08650),
       (0.11244, -0.45439, 0.96382, -1.46000)]


def pulses(kind: str, f: float, z: float = 0.1) -> tuple[np.ndarray, np.ndarray]:
    """(t [s], a) of one of Klipper's shapers, from the published definitions."""
    df = math.sqrt(1 - z * z)
    td = 1 / (f * df)
    if kind == "zv":
        k = math.exp(-z * math.pi / df)
        return np.array([0, td / 2]), np.array([1, k])
    if kind == "mzv":
        k = math.exp(-0.75 * z * math.pi / df)
        a1 = 1 - 1 / math.sqrt(2)
        return np.array([0, 0.375 * td, 0.75 * td]), np.array([a1, (math.sqrt(2) - 1) * k,
                                                               a1 * k * k])
    if kind == "ei":
        v = 0.05
        a1 = 0.24968 + 0.24961 * v + (0.80008 + 1.23328 * v) * z + (0.49599 + 3.17316 * v) * z**2
        a3 = 0.25149 + 0.21474 * v + (-0.83249 + 1.41498 * v) * z + (0.85181 - 4.90094 * v) * z**2
        t2 = (0.4999 + (0.46159 + 8.57843 * v) * v * z + (4.26169 - 108.644 * v) * v * z**2
              + (1.75601 + 336.989 * v) * v * z**3)
        return np.array([0, t2 * td, td]), np.array([a1, 1 - a1 - a3, a3])
    tt, aa = (H2T, H2A) if kind == "2hump_ei" else (H3T, H3A)

    def poly(c):
        return c[0] + c[1] * z + c[2] * z**2 + c[3] * z**3

    return np.array([poly(c) for c in tt]) / f, np.array([poly(c) for c in aa])


def scored_psd(f, psd_xyz):
    """Klipper's normalisation: / (f + 0.1), bins below 5 Hz out, up to 200 Hz."""
    f = np.asarray(f, float)
    p = np.asarray(psd_xyz, float) / (f + 0.1)
    p[f < 5] = 0.0
    keep = f <= 200
    return f[keep], p[keep]


def remaining(t, a, f, p):
    """Remaining vibrations, the largest over the test damping ratios (Klipper's estimator)."""
    a = np.asarray(a, float) / np.sum(a)
    t = np.asarray(t, float)
    thr = p.max() / 20
    out = 0.0
    for z in TEST_Z:
        w = 2 * np.pi * f[:, None]
        amp = a * np.exp(-z * w * (t[-1] - t))
        c = amp * np.exp(1j * w * math.sqrt(1 - z * z) * t)
        v = np.abs(c.sum(axis=1))
        out = max(out, np.maximum(v * p - thr, 0).sum() / np.maximum(p - thr, 0).sum())
    return out


def smoothing(t, a, accel=5000.0, scv=5.0):
    a = np.asarray(a, float) / np.sum(a)
    t = np.asarray(t, float)
    ts = np.sum(a * t)
    late = t >= ts
    o90 = math.sqrt(2) * np.sum(a[late] * (scv + accel / 2 * (t[late] - ts)) * (t[late] - ts))
    return max(o90, np.sum(a * accel / 2 * (t - ts) ** 2))


def score(r, s):
    return s * (r**1.5 + 0.2 * r + 0.01)


def pick(f, p):
    """Klipper's choice: per type the least-remaining design frequency (0.2 Hz steps from the
    type's minimum to 150 Hz, scanned downwards), the least score within 1.1 x + 0.0005 of it;
    across types find_best_shaper's rule, then a same-type design dominating the pick."""
    best = None
    fits = {}
    for kind in MIN_F:
        grid = np.arange(MIN_F[kind], 150, 0.2)[::-1]
        rows = []
        for g in grid:
            t, a = pulses(kind, g)
            r, s = remaining(t, a, f, p), smoothing(t, a)
            rows.append((g, r, s, score(r, s)))
        ib = 0
        for i in range(len(rows)):
            if rows[i][1] < rows[ib][1]:
                ib = i
        sel = ib
        for i in reversed(range(len(rows))):
            if rows[i][1] < rows[ib][1] * 1.1 + 5e-4 and rows[i][3] < rows[sel][3]:
                sel = i
        fit = (kind,) + rows[sel]
        if best is None or fit[4] * 1.2 < best[4] or (fit[4] * 1.05 < best[4]
                                                      and fit[3] * 1.1 < best[3]):
            best = fit
        for i in reversed(range(len(rows))):
            if rows[i][1] < best[2] and rows[i][2] < best[3]:
                best = fit = (kind,) + rows[i]
        fits[kind] = fit
    return best, fits


def real_psd(axis):
    path = REAL / FILES[axis]
    if not path.is_file():
        pytest.skip(f"../shared/real absent: {path} not found (the shared real records)")
    d = np.loadtxt(path, delimiter=",", skiprows=1)
    return path, d


@pytest.fixture(scope="module")
def klipper_real():
    out = {}
    for ax in FILES:
        path, d = real_psd(ax)
        f, p = scored_psd(d[:, 0], d[:, 4])
        out[ax] = (path, f, p, pick(f, p))
    return out


@pytest.mark.parametrize("axis", ["x", "y"])
def test_the_tests_estimator_reproduces_klippers_published_figures(axis, klipper_real):
    _, f, p, (best, fits) = klipper_real[axis]
    for kind, fd, r_pub, s_pub in SINGLE[axis]:
        t, a = pulses(kind, fd)
        assert remaining(t, a, f, p) == pytest.approx(r_pub, abs=6e-5)
        assert smoothing(t, a) == pytest.approx(s_pub, abs=6e-5)
    for kind, (fd, r_pct, s_mm) in ((k, v) for k, v in PUBLISHED[axis].items()
                                    if k != "recommended"):
        _, g, r, s, _ = fits[kind]
        assert g == pytest.approx(fd, abs=0.01)
        assert 100 * r == pytest.approx(r_pct, abs=0.05 + 1e-9)
        assert s == pytest.approx(s_mm, abs=5e-4 + 1e-9)
    assert best[0] == PUBLISHED[axis]["recommended"]


@pytest.mark.parametrize("axis", ["x", "y"])
def test_fcrm_reimplementation_of_klipper_agrees(axis, klipper_real):
    from fcrm.measure import read_record
    from fcrm.shaping import klipper_pick, klipper_psd

    path, f, p, (best, fits) = klipper_real[axis]
    for low in ("exp", "step"):
        ff, pp = klipper_psd(read_record(path), low_frequency=low)
        kp = klipper_pick(ff, pp)
        assert kp.recommended.shaper.type == best[0]
        assert kp.recommended.shaper.frequencies_hz[0] == pytest.approx(best[1], abs=1e-9)
        for c in kp.candidates:
            k = fits[c.shaper.type]
            assert c.shaper.frequencies_hz[0] == pytest.approx(k[1], abs=1e-9)
            assert c.remaining_vibrations == pytest.approx(k[2], abs=1e-9)
            assert c.smoothing_mm == pytest.approx(k[3], rel=1e-9)


def meets_target(fcrm_rs, klipper_rs):
    (rf, sf), (rk, sk) = fcrm_rs, klipper_rs
    return rf <= rk + max(0.005, 0.1 * rk) + 1e-12 and sf <= 1.1 * sk * (1 + 1e-12)


def scored_by_test(shaper, f, p):
    return remaining(shaper.t_s, shaper.a, f, p), smoothing(shaper.t_s, shaper.a)


@pytest.mark.parametrize("axis", ["x", "y"])
def test_recommendation_meets_the_target_on_the_real_files(axis, klipper_real):
    from fcrm.measure import read_record
    from fcrm.shaping import design_for_spectrum, klipper_psd

    path, f, p, (best, _) = klipper_real[axis]
    d = design_for_spectrum(*klipper_psd(read_record(path)))
    mine = scored_by_test(d.recommended.shaper, f, p)
    assert meets_target(mine, (best[2], best[3]))
    # fcrm's own choice rule: not worse than Klipper's pick on either figure (remaining
    # vibrations: beyond the 0.05 percentage points Klipper's fit treats as none)
    assert mine[0] <= best[2] + 5e-4 + 1e-9 and mine[1] <= best[3] * (1 + 1e-9)
    std = d.standard[1].shaper
    assert std.is_standard and meets_target(scored_by_test(std, f, p), (best[2], best[3]))


# ---- an independent generator of measured PSDs ----------------------------------------------
BINS = np.arange(0.0, 200.0, 3200.0 / 2048.0)  # Klipper's bins at 3.2 kHz, 0.64 s segments


def base_psd(modes, floor=0.0, seed=0):
    """psd_xyz of a frame under a broadband base excitation: sum of |H|^2 of each mode (f0 [Hz],
    damping, weight) in acceleration, times a gently falling excitation, plus a noise floor with
    2-dof chi-square scatter (Welch with few segments)."""
    rng = np.random.default_rng(seed)
    f = BINS
    p = np.zeros_like(f)
    for f0, z, wgt in modes:
        r = f / f0
        p += wgt * r**4 / ((1 - r**2) ** 2 + (2 * z * r) ** 2)
    p *= 1e4 / (1 + (f / 150.0) ** 2)
    p += floor * p.max() * (1 + 0.5 * rng.standard_normal(f.size) ** 2)
    return f, p


SYNTHETIC = {
    "heavy damped mode": [(45.0, 0.25, 1.0)],
    "two modes 30 % apart": [(48.0, 0.07, 1.0), (62.4, 0.06, 0.8)],
    "weak second mode": [(40.0, 0.08, 1.0), (95.0, 0.05, 0.15)],
    "noise floor": [(55.0, 0.1, 1.0)],
}


@pytest.fixture(scope="module")
def synthetic():
    from fcrm.shaping import design_for_spectrum

    out = {}
    for name, modes in SYNTHETIC.items():
        f, raw = base_psd(modes, floor=0.02 if name == "noise floor" else 0.0, seed=len(name))
        f, p = scored_psd(f, raw)
        d = design_for_spectrum(f, p)
        out[name] = (f, p, raw, d, pick(f, p)[0])
    return out


@pytest.mark.parametrize("name", list(SYNTHETIC))
def test_recommendation_meets_the_target_on_synthetic_spectra(name, synthetic):
    f, p, _, d, best = synthetic[name]
    mine = scored_by_test(d.recommended.shaper, f, p)
    assert meets_target(mine, (best[2], best[3])), (d.recommended.shaper.label(), mine, best)
    # the estimator fcrm reports for its pick is the test's, to 1e-9
    assert d.recommended.remaining_vibrations == pytest.approx(mine[0], abs=1e-9)
    assert d.klipper.recommended.shaper.type == best[0]


def test_two_modes_strictly_better_than_klipper(synthetic):
    f, p, _, d, best = synthetic["two modes 30 % apart"]
    rf, sf = scored_by_test(d.recommended.shaper, f, p)
    rk, sk = best[2], best[3]
    assert rf <= rk + 5e-4 + 1e-12 and sf <= sk * (1 + 1e-12)  # worse on neither
    assert rf < rk - 1e-4 or sf < sk * (1 - 1e-3)  # strictly better on one
    assert d.wins == "fcrm"


def test_cli_prints_both_picks_and_writes_the_y_axis(tmp_path, synthetic, capsys):
    from fcrm.cli import main

    f, p, raw, d, best = synthetic["two modes 30 % apart"]
    path = tmp_path / "resonances_y_20240101_000000.csv"
    rows = np.column_stack([f, 0.1 * raw[:f.size], 0.85 * raw[:f.size], 0.05 * raw[:f.size],
                            raw[:f.size]])
    np.savetxt(path, rows, delimiter=",", fmt="%.6e", header="freq,psd_x,psd_y,psd_z,psd_xyz",
               comments="")
    with pytest.raises(SystemExit) as exc:
        main(["shaper", "--record", str(path), "--json"])
    assert exc.value.code == 0
    out = json.loads(capsys.readouterr().out)
    k = out["klipper"]["recommended"]
    assert k["type"] == best[0] and k["frequency_hz"] == pytest.approx(best[1], abs=0.051)
    assert set(k) >= {"type", "frequency_hz", "remaining_vibrations", "smoothing_mm",
                      "max_accel_mm_s2"}
    assert all("klipper_remaining_vibrations" in c for c in out["candidates"])
    assert out["axis_name"] == "y"
    cfg = out["klipper_config"] or out["klipper_config_standard"]
    assert "shaper_type_y:" in cfg and "shaper_freq_y:" in cfg
    rec = out["recommended"]["pulses"]
    rf = remaining(rec["t_s"], rec["a"], *scored_psd(f, raw))
    assert meets_target((rf, smoothing(rec["t_s"], rec["a"])), (best[2], best[3]))
    with pytest.raises(SystemExit) as exc:
        main(["shaper", "--record", str(path), "--axis-name", "w"])
    assert exc.value.code == 2 and "--axis-name" in capsys.readouterr().err
