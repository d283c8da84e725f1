"""Model orders of the PSD modal model: the excitation band, modes added one at a time where
the misfit is largest, the order chosen by an information criterion on correlated residuals,
each mode kept only where it is physical and stable across orders."""

from __future__ import annotations

import numpy as np
from scipy.signal import find_peaks

from fcrm.measure._psdmodel import N_BACK, SmearedModel, fit
from fcrm.measure._stats import correlation_inflation

CLIFF_DB = 6.0  # the sweep's end: the PSD beyond stays this far below the band's top
MAX_ZETA = 0.3
MAX_MODES = 6
CANDIDATES = 2  # residual peaks tried as the next mode
DEBUG = False
SIGNIFICANT = 10.0  # BIC rise without a mode: 'very strong' evidence for it (Kass-Raftery)


def excitation_top(f: np.ndarray, p: np.ndarray) -> float | None:
    """The end of the excitation band [Hz]: the first bin i where the median level of the 7
    bins up to i exceeds the highest level from i + 3 bins on by CLIFF_DB (a chirp's end,
    smeared over the kernel's +-2 bins), None when the PSD has no such cliff. A resonance
    peak, however narrow, has its own flanks on both sides: the median before it is not above
    what follows it."""
    lg = 10 * np.log10(np.maximum(p, 1e-300))
    for i in range(7, f.size - 4):
        if np.median(lg[i - 6:i + 1]) - np.max(lg[i + 3:]) >= CLIFF_DB:
            return float(f[i])
    return None


def excitation_bottom(f: np.ndarray, p: np.ndarray) -> float | None:
    """The start of the excitation band [Hz]: the first bin i (from 3, up to 15 % of the top
    bin: a sweep starts at a small fraction of its end) where the PSD rises by CLIFF_DB from
    2 bins below to 2 bins above and stays within 3 dB of that level for 6 bins (a step,
    smeared by the kernel; a resonance's flank falls again). None when there is no step."""
    lg = 10 * np.log10(np.maximum(p, 1e-300))
    for i in range(3, f.size - 8):
        if f[i + 2] > 0.15 * f[-1]:
            break
        if lg[i + 2] - lg[i - 2] >= CLIFF_DB and np.min(lg[i + 2:i + 8]) >= lg[i + 2] - 3.0:
            return float(f[i])
    return None


def _candidates(fb: np.ndarray, resid: np.ndarray, span: tuple[float, float],
                taken: np.ndarray, df: float) -> list[float]:
    """Frequencies of the largest positive misfit peaks (3-bin average) in span, not within
    2 bins of a mode already in the model."""
    sm = np.convolve(resid, np.ones(3) / 3, mode="same")
    idx, _ = find_peaks(np.concatenate([[-np.inf], sm, [-np.inf]]))
    idx = idx - 1
    ok = [i for i in idx if span[0] <= fb[i] <= span[1] and sm[i] > 0
          and not np.any(np.abs(taken - fb[i]) < 2 * df)]
    ok.sort(key=lambda i: -sm[i])
    return [float(fb[i]) for i in ok[:CANDIDATES]]


def _add_mode(th: np.ndarray, k: int, f0: float, h: float) -> np.ndarray:
    """th of k modes -> k + 1 modes, the new one at f0 with zeta 0.1 and a peak gain e^h."""
    z0 = 0.1
    a = 2 * z0 * np.sqrt(max(np.expm1(max(h, 0.05)), 1e-3))
    amps = list(th[N_BACK + 2 * k:])
    new = [0.9 * a, 0.4 * a] if k == 0 else [0.9 * a, 0.4 * a, 0.2 * a]
    return np.concatenate([th[:N_BACK + 2 * k], [np.log(f0), np.log(z0)], amps, new])


def _modes(sol, model: SmearedModel, k: int, n: int) -> list[dict]:
    """Frequency, damping ratio and their SDs (covariance scaled by the residual variance and
    the residuals' correlation) of the k modes of a fit."""
    fk, zk, c = model.unpack(sol.x, k)
    p = sol.x.size
    s2 = 2 * sol.cost / max(n - p, 1)
    infl = correlation_inflation(sol.fun)
    cov = s2 * np.linalg.pinv(sol.jac.T @ sol.jac) * infl
    out = []
    for q in range(k):
        i = N_BACK + 2 * q
        out.append({"frequency_hz": float(fk[q]),
                    "frequency_sd_hz": float(fk[q] * np.sqrt(max(cov[i, i], 0.0))),
                    "damping_ratio": float(zk[q]),
                    "damping_sd": float(zk[q] * np.sqrt(max(cov[i + 1, i + 1], 0.0))),
                    "amplitude": c[q].tolist()})
    return out


def fit_orders(fb: np.ndarray, pb: np.ndarray, df: float, kernel: np.ndarray,
               span: tuple[float, float], max_modes: int = MAX_MODES) -> list[dict]:
    """Fits of 0 .. max_modes modes (modes in span [Hz]) to the PSD pb on bins fb, each
    order's best of CANDIDATES starts grown from the previous order."""
    model = SmearedModel(fb, df, kernel)
    lp = np.log(pb)
    L = 0.5 * np.log((fb**2 + df**2) / model.fref**2)
    A = np.column_stack([np.ones_like(L), L, L**2])
    b = np.linalg.lstsq(A, lp, rcond=None)[0]
    th = np.concatenate([b, [np.log(np.percentile(pb, 5)) - 2.0, 0.0]])
    sol = fit(model, lp, th, 0, span)
    orders = [{"k": 0, "sol": sol, "modes": []}]
    n = fb.size
    for k in range(max_modes):
        prev = orders[-1]["sol"]
        if prev is None or N_BACK + 5 * (k + 1) > n // 2:
            break
        taken = np.array([m["frequency_hz"] for m in orders[-1]["modes"]])
        best = None
        for f0 in _candidates(fb, -prev.fun, span, taken, df):
            h = float(-np.interp(f0, fb, prev.fun))
            s = fit(model, lp, _add_mode(prev.x, k, f0, h), k + 1, span)
            if s is not None and (best is None or s.cost < best.cost):
                best = s
        if best is None or best.cost >= prev.cost:
            break
        orders.append({"k": k + 1, "sol": best, "modes": _modes(best, model, k + 1, n)})
        if len(orders) >= 4 and all(orders[-j]["sol"].cost > 0.9 * orders[-j - 1]["sol"].cost
                                    for j in (1, 2)):
            break  # two orders in a row that explain little more: the rest is misfit
    for o in orders:
        o["model"] = model
    return orders


def physical(m: dict, span: tuple[float, float], df: float) -> bool:
    """A mode, not a background shape: damping ratio in (0, MAX_ZETA], a half-power width of
    a bin at least (narrower, a Welch PSD shows only the window's kernel: a line such as a
    fan or a harmonic of the sweep's start looks the same), the half-power band inside span
    [Hz] (both flanks seen), its frequency known to 5 %."""
    f, z = m["frequency_hz"], m["damping_ratio"]
    w = max(z * f, 1.5 * df)
    return bool(0 < z <= MAX_ZETA and span[0] + w <= f <= span[1] - w and 2 * z * f >= df
                and m["frequency_sd_hz"] < 0.05 * f)


def _bic(sol, n: int, n_eff: float) -> float:
    return float(n_eff * np.log(2 * sol.cost / n) + sol.x.size * np.log(n_eff))


def _without(o: dict, q: int, lp: np.ndarray, span: tuple[float, float]):
    """Refit of order o without its mode q, from o's solution."""
    model, k = o["model"], o["k"]
    fk, zk, c = model.unpack(o["sol"].x, k)
    keep = [m for m in range(k) if m != q]
    th = model.pack(o["sol"].x, fk[keep], zk[keep], c[keep])
    return fit(model, lp, th, k - 1, span)


def select(orders: list[dict], span: tuple[float, float], df: float, lp: np.ndarray
           ) -> tuple[int, list[dict]]:
    """The order with the least BIC on n / inflation effective bins (the largest order's
    residual correlation); of its modes those that are physical, recur within a bin or 3 % in
    the next order (stable) and are each significant (the order refitted without the mode has
    a BIC higher by SIGNIFICANT); SDs widened by half the spread over the neighbouring
    orders."""
    fitted = [o for o in orders if o["sol"] is not None]
    n = lp.size
    n_eff = n / correlation_inflation(fitted[-1]["sol"].fun)
    for o in fitted:
        o["bic"] = _bic(o["sol"], n, n_eff)
    ks = min(range(len(fitted)), key=lambda i: fitted[i]["bic"])
    chosen = fitted[ks]
    prev = fitted[ks - 1] if ks > 0 else None
    nxt = fitted[ks + 1] if ks + 1 < len(fitted) else None
    out = []
    for q, m in enumerate(chosen["modes"]):
        if not physical(m, span, df):
            continue
        tol = max(df, 0.03 * m["frequency_hz"])
        fs, zs = [m["frequency_hz"]], [m["damping_ratio"]]
        for o in (prev, nxt):
            match = [] if o is None else [
                x for x in o["modes"] if abs(x["frequency_hz"] - m["frequency_hz"]) < tol]
            if match:
                x = min(match, key=lambda x: abs(x["frequency_hz"] - m["frequency_hz"]))
                fs.append(x["frequency_hz"])
                zs.append(x["damping_ratio"])
        stable = len(fs) > 1  # found at two consecutive orders at least
        if not stable:
            continue
        alt = _without(chosen, q, lp, span)
        if alt is not None:
            dbic = _bic(alt, n, n_eff) - chosen["bic"]
            if DEBUG:
                print("  mode", round(m["frequency_hz"], 2), round(m["damping_ratio"], 3),
                      f"dBIC {dbic:.1f}")
            if dbic < SIGNIFICANT:
                continue
        out.append(dict(m, frequency_sd_hz=float(np.hypot(m["frequency_sd_hz"],
                                                          0.5 * (max(fs) - min(fs)))),
                        damping_sd=float(np.hypot(m["damping_sd"],
                                                  0.5 * (max(zs) - min(zs))))))
    return chosen["k"], sorted(out, key=lambda m: m["frequency_hz"])
