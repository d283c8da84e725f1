"""Model orders of the joint channel model (fcrm.measure._psdjoint): modes added one at a time
where a channel's misfit is largest, the order chosen by the criterion of fcrm.measure.
_psdorder (residual variance floored by its model error, effective bins from the residuals'
correlation within each channel), each mode kept only where it is physical, stable across
orders and visible in some channel, and two modes reported together only where they are
resolved.

Visibility per channel: the tests of fcrm.measure._psdorder (data and model VISIBLE_DB above
the model with the mode's term removed within its half-power band, PEAK_DB at a data peak,
SUB_BIN_DB at a local maximum for a peak narrower than a bin) in the channel where the mode
stands out most; a sub-bin line's frequency comes from that channel's three bins.

Resolution. Two modes whose half-power bands overlap are both reported only where each is
a peak or a shoulder of some channel: within a bin of its frequency the channel's log PSD
(3-bin average) is concave and most concave there (a local minimum of its second difference
below zero). A pair that fails is a degenerate description of one hump (a broad pair of
terms can fit a single asymmetric peak a little better): the less visible mode is dropped.

Status: not used by identify_psd_record yet (see fcrm.measure._psdjoint).
"""

from __future__ import annotations

import numpy as np

from fcrm.measure._psdjoint import JointModel, fit_joint
from fcrm.measure._psdline import line_offset_background
from fcrm.measure._psdorder import (
    MAIN_LOBE_BINS,
    MAX_MODES,
    PATIENCE,
    PEAK_DB,
    SUB_BIN_DB,
    VISIBLE_DB,
    _flanks_inside,
    criterion,
    local_max,
)
from fcrm.measure._stats import correlation_inflation

CANDIDATES = 3  # misfit peaks (over all channels) tried as the next mode
DEBUG = False


def inflation(fun: np.ndarray, m: int) -> float:
    """The residuals' variance inflation, averaged over the m channels (each channel's
    residuals are a contiguous block of fun)."""
    return float(np.mean([correlation_inflation(r) for r in fun.reshape(m, -1)]))


def _candidates(fb: np.ndarray, resid: np.ndarray, span: tuple[float, float],
                taken: np.ndarray, df: float) -> list[float]:
    """Frequencies of the largest positive misfit peaks (3-bin average, any channel; resid is
    bins x channels) in span, not within 2 bins of a mode already in the model or of each
    other."""
    cand = []
    for r in resid.T:
        sm = np.convolve(r, np.ones(3) / 3, mode="same")
        for i in range(fb.size):
            lo, hi = sm[i - 1] if i else -np.inf, sm[i + 1] if i + 1 < fb.size else -np.inf
            if sm[i] > 0 and sm[i] >= lo and sm[i] >= hi and span[0] <= fb[i] <= span[1]:
                cand.append((float(sm[i]), float(fb[i])))
    out: list[float] = []
    for _, f in sorted(cand, reverse=True):
        if np.all(np.abs(taken - f) >= 2 * df) and all(abs(f - g) >= 2 * df for g in out):
            out.append(f)
        if len(out) == CANDIDATES:
            break
    return out


def _add_mode(model: JointModel, x: np.ndarray, k: int, f0: float, pb: np.ndarray
              ) -> np.ndarray:
    """x of k modes -> k + 1 modes, the new one at f0 [Hz] with zeta 0.1 and in each channel
    the amplitude that raises the model to the data there (at least by 5 %)."""
    z0 = 0.1
    fk, zk, d, c = model.unpack(x, k)
    mod = model.psd(x, k)
    i = int(np.argmin(np.abs(model.fb - f0)))
    L = 0.5 * np.log((f0**2 + model.df**2) / model.fref**2)
    B = np.exp(x[0] + x[1] * L + x[2] * L**2)
    excess = np.maximum(pb[i] - mod[i], 0.05 * pb[i])
    cn = 2 * z0 * np.sqrt(excess / B) * np.where(d < 0, -1.0, 1.0)
    return model.pack(x, np.append(fk, f0), np.append(zk, z0), d, np.vstack([c, cn]))


def _modes(sol, model: JointModel, k: int) -> list[dict]:
    """Frequency, damping ratio and their SDs (covariance scaled by the residual variance and
    the residuals' correlation) of the k modes of a fit."""
    fk, zk, _, c = model.unpack(sol.x, k)
    n, p = sol.fun.size, sol.x.size
    s2 = 2 * sol.cost / max(n - p, 1)
    cov = s2 * np.linalg.pinv(sol.jac.T @ sol.jac) * inflation(sol.fun, model.m)
    nb = model.n_back()
    out = []
    for q in range(k):
        i = nb + 2 * q
        out.append({"frequency_hz": float(fk[q]),
                    "frequency_sd_hz": float(fk[q] * np.sqrt(max(cov[i, i], 0.0))),
                    "damping_ratio": float(zk[q]),
                    "damping_sd": float(zk[q] * np.sqrt(max(cov[i + 1, i + 1], 0.0))),
                    "amplitude": c[q].tolist()})
    return out


def fit_orders(fb: np.ndarray, pb: np.ndarray, df: float, kernel: np.ndarray,
               span: tuple[float, float], max_modes: int = MAX_MODES) -> list[dict]:
    """Joint fits of 0 .. max_modes modes (in span [Hz]) to the channels pb (bins x channels)
    on bins fb, each order's best of CANDIDATES starts grown from the previous order; the
    search stops when the criterion has not improved for PATIENCE orders."""
    nb, m = pb.shape
    low = slice(0, max(3, nb // 5))
    ref = int(np.argmax(np.median(pb[low], axis=0)))
    model = JointModel(fb, df, kernel, m, ref)
    lp = np.log(pb)
    L = 0.5 * np.log((fb**2 + df**2) / model.fref**2)
    b = np.linalg.lstsq(np.column_stack([np.ones_like(L), L, L**2]), lp[:, ref], rcond=None)[0]
    noise = [[np.log(np.percentile(pb[:, j], 5)) - 2.0, 0.0] for j in range(m)]
    d0 = np.sqrt(np.median(pb[low] / pb[low, ref:ref + 1], axis=0))
    th = np.concatenate([b, np.ravel(noise), np.delete(d0, ref)])
    orders = [{"k": 0, "sol": fit_joint(model, lp, th, 0, span), "modes": []}]
    n = lp.size
    for k in range(max_modes):
        prev = orders[-1]["sol"]
        if prev is None or model.n_back() + (2 + m) * (k + 1) > n // 2:
            break
        n_eff = n / inflation(prev.fun, m)
        crit = [criterion(o["sol"], n, n_eff) for o in orders]
        if int(np.argmin(crit)) <= k - PATIENCE:
            break
        taken = np.array([q["frequency_hz"] for q in orders[-1]["modes"]])
        best = None
        for f0 in _candidates(fb, -prev.fun.reshape(m, nb).T, span, taken, df):
            s = fit_joint(model, lp, _add_mode(model, prev.x, k, f0, pb), k + 1, span)
            if s is not None and (best is None or s.cost < best.cost):
                best = s
        if best is None or best.cost >= prev.cost:
            break
        orders.append({"k": k + 1, "sol": best, "modes": _modes(best, model, k + 1)})
    for o in orders:
        o["model"] = model
    return orders


def visibility_db(o: dict, q: int, lp: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per channel, how far [dB] the data and the model of order o both stand above the model
    with mode q's term removed at best within the mode's half-power band (at least +-1 bin),
    and the model without the mode (bins x channels)."""
    model, k, x = o["model"], o["k"], o["sol"].x
    fk, zk, d, c = model.unpack(x, k)
    c0 = c.copy()
    c0[q] = 0.0
    without = model.psd(model.pack(x, fk, zk, d, c0), k)
    full = model.psd(x, k)
    band = np.abs(model.fb - fk[q]) <= max(zk[q] * fk[q], model.df)
    if not band.any():
        return np.full(model.m, -np.inf), without
    lo = np.minimum(np.log(full[band]), lp[band]) - np.log(np.maximum(without[band], 1e-300))
    return 10 / np.log(10) * np.max(lo, axis=0), without


def resolved(fb: np.ndarray, lp: np.ndarray, f: float, df: float) -> bool:
    """A peak or shoulder of some channel within a bin of f [Hz] (module docstring)."""
    for col in lp.T:
        sm = np.convolve(col, np.ones(3) / 3, mode="same")
        d2 = np.full(sm.size, np.inf)
        d2[2:-2] = sm[3:-1] - 2 * sm[2:-2] + sm[1:-3]  # the averages' own edges left out
        for i in np.flatnonzero(np.abs(fb - f) <= df + 1e-9):
            if 0 < i < sm.size - 1 and d2[i] < 0 and d2[i] <= d2[i - 1] and d2[i] <= d2[i + 1]:
                return True
    return False


def select(orders: list[dict], span: tuple[float, float], df: float, lp: np.ndarray
           ) -> tuple[int, list[dict]]:
    """The order with the least criterion and of its modes those that are physical, stable
    (recur within a bin or 3 % in a neighbouring order), visible in some channel and resolved
    (module docstring); SDs as in fcrm.measure._psdorder.select."""
    fitted = [o for o in orders if o["sol"] is not None]
    n, m = lp.size, lp.shape[1]
    n_eff = n / inflation(fitted[-1]["sol"].fun, m)
    for o in fitted:
        o["bic"] = criterion(o["sol"], n, n_eff)
    ks = min(range(len(fitted)), key=lambda i: fitted[i]["bic"])
    chosen = fitted[ks]
    nbrs = [fitted[i] for i in (ks - 1, ks + 1) if 0 <= i < len(fitted)]
    fb = chosen["model"].fb
    out = []
    chosen["without"] = []
    for q, mo in enumerate(chosen["modes"]):
        f, z = mo["frequency_hz"], mo["damping_ratio"]
        sub_bin = 2 * z * f < df
        vis_c, without = visibility_db(chosen, q, lp)
        j = int(np.argmax(vis_c))  # the channel where the mode stands out most
        vis, col = float(vis_c[j]), lp[:, j]
        if not _flanks_inside(mo, span, df):
            if not (sub_bin and span[0] < f < span[1] and local_max(fb, col, f)):
                continue
        tol = max(df, 0.03 * f)
        fs, zs = [f], [z]
        for o in nbrs:
            match = [x for x in o["modes"] if abs(x["frequency_hz"] - f) < tol]
            if match:
                x = min(match, key=lambda x: abs(x["frequency_hz"] - f))
                fs.append(x["frequency_hz"])
                zs.append(x["damping_ratio"])
        if sub_bin:
            ok_vis = vis >= SUB_BIN_DB and local_max(fb, col, f)
        else:
            peak = [any(local_max(fb, lp[:, i], f + s * df) for s in (-1, 0, 1))
                    for i in range(m)]
            ok_vis = vis >= VISIBLE_DB or any(p and v >= PEAK_DB for p, v in zip(
                peak, vis_c, strict=True))
        if DEBUG:
            print(f"  mode {f:.2f} z {z:.3f} stable {len(fs) > 1} visible {vis:.1f} dB "
                  f"in channel {j}")
        if len(fs) < 2 or not ok_vis:
            continue
        if sub_bin:  # the line's frequency from its kernel-shaped peak in that channel
            i = int(np.argmin(np.abs(fb - f)))
            jb = int(round(fb[i] / df))  # bin jb is at jb df, printed rounded to 0.1 Hz
            dl = None if not 0 < i < fb.size - 1 else line_offset_background(
                np.exp(col[i - 1:i + 2]), jb)
            if dl is not None:
                fs.append(f)
                f = float((jb + dl) * df)
        z_sd = float(np.hypot(mo["damping_sd"], 0.5 * (max(zs) - min(zs))))
        if 2 * z * f < MAIN_LOBE_BINS * df:  # the kernel's width, not the mode's
            z_sd = max(z_sd, z)
        out.append(dict(mo, frequency_hz=f, frequency_sd_hz=float(np.hypot(
            mo["frequency_sd_hz"], 0.5 * (max(fs) - min(fs)))), damping_sd=z_sd,
            sub_bin=bool(sub_bin), visibility_db=vis, channel=j, without=without))
    out = _resolve(sorted(out, key=lambda x: x["frequency_hz"]), fb, lp, df)
    chosen["without"] = [x.pop("without").sum(axis=1) for x in out]
    return chosen["k"], out


def _resolve(modes: list[dict], fb: np.ndarray, lp: np.ndarray, df: float) -> list[dict]:
    """Drop the less visible of two modes whose half-power bands overlap where either is not
    resolved (module docstring), until no such pair is left."""
    while True:
        bad = None
        for a, b in zip(modes, modes[1:], strict=False):
            wa = a["damping_ratio"] * a["frequency_hz"]
            wb = b["damping_ratio"] * b["frequency_hz"]
            if b["frequency_hz"] - a["frequency_hz"] < wa + wb and not (
                    resolved(fb, lp, a["frequency_hz"], df)
                    and resolved(fb, lp, b["frequency_hz"], df)):
                bad = min((a, b), key=lambda x: x["visibility_db"])
                break
        if bad is None:
            return modes
        modes = [x for x in modes if x is not bad]
