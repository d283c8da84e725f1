"""Model orders of the PSD modal model: the excitation band, modes added one at a time where
the misfit is largest, the order chosen by an information criterion on correlated residuals
with a model-error floor, each mode kept only where it is physical, stable across orders,
and visible in the data.

The model-error floor. The criterion's residual variance is s^2 + MODEL_ERROR^2 (log PSD): a
fit is not rewarded for explaining the data below the accuracy the model can have. A Welch
bin of a sweep averages only the segments during which the sweep passed within the window's
kernel: at Klipper's 1 Hz/s and 0.32 s segment step (0.64 s segments, half overlap) the
kernel's weights over the segments give K_eff = (sum w)^2 / sum w^2 = 10 segments, so any
part of the response that is not phase-locked to the sweep (sensor and fan noise, ringing
carried across segments, the drive's non-linear response) has a relative SD of
1 / sqrt(K_eff) = 0.32 of its share of the power. MODEL_ERROR = 0.05 is that for a share of
about a sixth (a judgement, not a measurement: the order chosen does depend on it, 0.1
drops real modes of the shared printer records).

Visibility. A reported mode must be seen: within its half-power band (at least +-1 bin) the data
and the model both stand VISIBLE_DB above the model with that mode's term removed (the other
terms fixed), or PEAK_DB where the data has a local maximum within a bin of it. A peak narrower
than a bin shows the window's kernel only (3-5 bins wide): it is kept when it stands SUB_BIN_DB
above the model without it and the data has a local maximum at its bin (during a sweep every
resonance in the band is excited, so such a peak inside the band is a lightly damped mode); its
frequency is known to a fraction of a bin, its damping is not (damping_sd >= damping_ratio). The
same holds for any peak narrower than the kernel's main lobe (2 sqrt(1 + (beta / pi)^2) = 4.3
bins for Kaiser beta 6): its
width is the kernel's more than the mode's."""

from __future__ import annotations

import numpy as np
from scipy.signal import find_peaks

from fcrm.measure._psdline import line_offset_background
from fcrm.measure._psdmodel import N_BACK, SmearedModel, fit
from fcrm.measure._stats import correlation_inflation

CLIFF_DB = 6.0  # the sweep's end: the PSD beyond stays this far below the band's top
MAX_ZETA = 0.3
MAX_MODES = 6
CANDIDATES = 2  # residual peaks tried as the next mode
DEBUG = False
MODEL_ERROR = 0.05  # log-PSD model-error floor (module docstring)
VISIBLE_DB = 3.0  # a resolved mode: its half-power band is twice the power without it
SUB_BIN_DB = 6.0  # a peak narrower than a bin: four times the power without it
PEAK_DB = 1.5  # a resolved mode at a local maximum of the data: half the power above
PATIENCE = 3  # orders without a better criterion before the search stops
MAIN_LOBE_BINS = 2 * np.sqrt(1 + (6.0 / np.pi) ** 2)  # Kaiser beta 6, null to null


def excitation_top(f: np.ndarray, p: np.ndarray) -> float | None:
    """The end of the excitation band [Hz]: the first bin i of the last run of bins where the
    second-lowest level of the 7 bins up to i exceeds the highest level from i + 3 bins on
    by CLIFF_DB (a chirp's end, smeared over the kernel's +-2 bins), None when the PSD has no
    such cliff. Everything above a sweep's end is low; a sharp resonance's falling flank can
    meet the test, but the sweep's own end above it comes later."""
    lg = 10 * np.log10(np.maximum(p, 1e-300))
    ok = [bool(np.sort(lg[i - 6:i + 1])[1] - np.max(lg[i + 3:]) >= CLIFF_DB)
          for i in range(7, f.size - 4)]
    if not any(ok):
        return None
    j = len(ok) - 1 - ok[::-1].index(True)
    while j > 0 and ok[j - 1]:
        j -= 1
    return float(f[j + 7])


def excitation_bottom(f: np.ndarray, p: np.ndarray) -> float | None:
    """The start of the excitation band [Hz]: the first bin i (from 3, up to 15 % of the top
    bin: a sweep starts at a small fraction of its end) where the PSD rises by CLIFF_DB from
    2 bins below to 2 bins above, stays within 3 dB of that level for 6 bins and rises over
    the next 4 bins by less than half as much (a step, smeared by the kernel; a resonance's
    flank steepens towards its peak or falls again). None when there is no step."""
    lg = 10 * np.log10(np.maximum(p, 1e-300))
    for i in range(3, f.size - 8):
        if f[i + 2] > 0.15 * f[-1]:
            break
        rise = lg[i + 2] - lg[i - 2]
        if (rise >= CLIFF_DB and np.min(lg[i + 2:i + 8]) >= lg[i + 2] - 3.0
                and lg[i + 6] - lg[i + 2] < 0.5 * rise):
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
    return np.concatenate([th[:N_BACK + 2 * k], [np.log(f0), np.log(z0 * f0)], amps, new])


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


def criterion(sol, n: int, n_eff: float) -> float:
    """BIC on n_eff effective bins with the residual variance floored by MODEL_ERROR."""
    return float(n_eff * np.log(2 * sol.cost / n + MODEL_ERROR**2) + sol.x.size * np.log(n_eff))


def fit_orders(fb: np.ndarray, pb: np.ndarray, df: float, kernel: np.ndarray,
               span: tuple[float, float], max_modes: int = MAX_MODES) -> list[dict]:
    """Fits of 0 .. max_modes modes (modes in span [Hz]) to the PSD pb on bins fb, each
    order's best of CANDIDATES starts grown from the previous order; the search stops when
    the criterion (on the latest order's residual correlation) has not improved for PATIENCE
    orders."""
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
        n_eff = n / correlation_inflation(prev.fun)  # as select does
        crit = [criterion(o["sol"], n, n_eff) for o in orders]
        if int(np.argmin(crit)) <= k - PATIENCE:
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
    for o in orders:
        o["model"] = model
    return orders


def _flanks_inside(m: dict, span: tuple[float, float], df: float) -> bool:
    """Damping ratio in (0, MAX_ZETA], both flanks of the half-power band (at least a bin
    each side) inside span [Hz], the frequency known to 5 %."""
    f, z = m["frequency_hz"], m["damping_ratio"]
    w = max(z * f, df)
    return bool(0 < z <= MAX_ZETA and span[0] + w <= f <= span[1] - w
                and m["frequency_sd_hz"] < 0.05 * f)


def visibility_db(o: dict, q: int, lp: np.ndarray) -> tuple[float, np.ndarray]:
    """How far [dB] the data and the model of order o both stand above the model with mode
    q's term removed (the rest fixed) at best within the mode's half-power band (at least
    +-1 bin), and the model without the mode (bins)."""
    model, k = o["model"], o["k"]
    x = o["sol"].x
    fk, zk, c = model.unpack(x, k)
    c0 = c.copy()
    c0[q] = 0.0
    th = model.pack(x, fk, zk, c0)
    without = model.psd(th, k)
    full = model.psd(x, k)
    w = max(zk[q] * fk[q], model.df)
    band = np.abs(model.fb - fk[q]) <= w
    if not band.any():
        return -np.inf, without
    lo = np.minimum(np.log(full[band]), lp[band]) - np.log(np.maximum(without[band], 1e-300))
    return float(10 / np.log(10) * np.max(lo)), without


def local_max(fb: np.ndarray, lp: np.ndarray, f: float) -> bool:
    """The data bin nearest f [Hz] is an interior local maximum of lp."""
    i = int(np.argmin(np.abs(fb - f)))
    return bool(0 < i < fb.size - 1 and lp[i] >= lp[i - 1] and lp[i] >= lp[i + 1])


def select(orders: list[dict], span: tuple[float, float], df: float, lp: np.ndarray
           ) -> tuple[int, list[dict]]:
    """The order with the least criterion on n / inflation effective bins (the largest
    order's residual correlation); of its modes those that are physical (flanks inside the
    band), stable (recur within a bin or 3 % in a neighbouring order) and visible (module
    docstring; a refit without the mode, tried before, was less reliable: it converges to
    other minima); SDs widened by half the spread over the neighbouring orders, the damping's
    to at least the damping ratio where the peak is narrower than the kernel's main lobe."""
    fitted = [o for o in orders if o["sol"] is not None]
    n = lp.size
    n_eff = n / correlation_inflation(fitted[-1]["sol"].fun)
    for o in fitted:
        o["bic"] = criterion(o["sol"], n, n_eff)
    ks = min(range(len(fitted)), key=lambda i: fitted[i]["bic"])
    chosen = fitted[ks]
    prev = fitted[ks - 1] if ks > 0 else None
    nxt = fitted[ks + 1] if ks + 1 < len(fitted) else None
    fb = chosen["model"].fb
    out = []
    chosen["without"] = []
    for q, m in enumerate(chosen["modes"]):
        f, z = m["frequency_hz"], m["damping_ratio"]
        sub_bin = 2 * z * f < df
        if not _flanks_inside(m, span, df):
            if not (sub_bin and span[0] < f < span[1] and local_max(fb, lp, f)):
                continue
        tol = max(df, 0.03 * f)
        fs, zs = [f], [z]
        for o in (prev, nxt):
            match = [] if o is None else [
                x for x in o["modes"] if abs(x["frequency_hz"] - f) < tol]
            if match:
                x = min(match, key=lambda x: abs(x["frequency_hz"] - f))
                fs.append(x["frequency_hz"])
                zs.append(x["damping_ratio"])
        vis, without = visibility_db(chosen, q, lp)
        need = SUB_BIN_DB if sub_bin else VISIBLE_DB
        peak = any(local_max(fb, lp, f + j * df) for j in (-1, 0, 1))
        ok_vis = (vis >= need and (not sub_bin or local_max(fb, lp, f))) or (
            not sub_bin and peak and vis >= PEAK_DB)
        if DEBUG:
            print(f"  mode {f:.2f} z {z:.3f} stable {len(fs) > 1} visible {vis:.1f} dB")
        if len(fs) < 2 or not ok_vis:  # stable: found at two consecutive orders at least
            continue
        chosen["without"].append(without)
        if sub_bin:  # the line's frequency from its kernel-shaped peak in the data
            i = int(np.argmin(np.abs(fb - f)))
            j = int(round(fb[i] / df))  # bin j is at j df, printed rounded to 0.1 Hz
            d = None if not 0 < i < fb.size - 1 else line_offset_background(
                np.exp(lp[i - 1:i + 2]), j)
            if d is not None:
                fs.append(f)
                f = float((j + d) * df)
        z_sd = float(np.hypot(m["damping_sd"], 0.5 * (max(zs) - min(zs))))
        if 2 * z * f < MAIN_LOBE_BINS * df:  # the kernel's width, not the mode's
            z_sd = max(z_sd, z)
        out.append(dict(m, frequency_hz=f, frequency_sd_hz=float(np.hypot(m["frequency_sd_hz"],
                                                          0.5 * (max(fs) - min(fs)))),
                        damping_sd=z_sd, sub_bin=bool(sub_bin), visibility_db=vis))
    return chosen["k"], sorted(out, key=lambda m: m["frequency_hz"])
