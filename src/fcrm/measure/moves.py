"""Identification from the record of a single move (accelerate, cruise, decelerate): the
measured acceleration is the commanded one, piecewise constant between a few switch times,
passed through the modes; after each switch every mode rings freely from that instant.

Model, per channel c (principal components of the record):

    y_c(t) = d_c + sum_j H(t - t_j) [e_cj + sum_k exp(sigma_k tau) (a_cjk cos w_k tau
             + b_cjk sin w_k tau)],    tau = t - t_j,

t_0 = the record's start (ringing already under way) and t_1, t_2, ... the switches: the
largest jumps of the signal smoothed over one period of its dominant ringing, each refined to
the sample where the fit is best. The levels and amplitudes are linear (least squares); the
poles s_k = sigma_k + i w_k, shared by every switch and channel, are refined by variable
projection (Levenberg-Marquardt), seeded by ESPRIT on the windows that lie between two
switches. Band by band (ssi.band_plan: each band decimated to about 5 x its top frequency,
the decimation filter's transient after each switch left out), model orders 1 to MAX_MODES
are fitted and the one of least BIC among those whose every mode is significant (amplitudes
>= SIGNIFICANCE x their SD, frequency SD < 5 %, damping SD < 50 %, 0 < zeta <= 0.3) is kept.
SDs come from the fit's covariance (inflated for correlated residuals)."""

from __future__ import annotations

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view
from scipy.optimize import least_squares

from fcrm.measure._stats import correlation_inflation
from fcrm.measure.decay import pole_to_modal
from fcrm.measure.spectra import periodogram
from fcrm.measure.ssi import FIR_HALF, MAX_ZETA, band_plan, decimate

MAX_SWITCHES = 8
MAX_MODES = 4
SIGNIFICANCE = 10.0
JUMP_FRACTION = 0.3  # a switch's jump is at least this fraction of the largest one
QUIET_TAIL = 0.3  # a move record ends quieter than this fraction of the move's rms


def _moving_average(x: np.ndarray, w: int) -> np.ndarray:
    c = np.concatenate([[0.0], np.cumsum(x)])
    return (c[w:] - c[:-w]) / w


def detect_switches(x: np.ndarray, good: np.ndarray, rate_hz: float,
                    band_hz: tuple[float, float]) -> tuple[np.ndarray, int]:
    """Switch samples of a move record x (principal component, trend removed) and the
    smoothing width used [samples]; no switch when x does not look like one move (more than
    MAX_SWITCHES jumps, or no quieter end after the last one)."""
    n = x.size
    xg = np.where(good, x, 0.0)
    f, p = periodogram(np.diff(xg), rate_hz)
    inb = (f >= band_hz[0]) & (f <= min(band_hz[1], rate_hz / 8))
    if not inb.any():
        return np.zeros(0, int), 1
    f_ring = float(f[inb][np.argmax(p[inb])])
    w = int(np.clip(round(rate_hz / f_ring), 2, n // 8))
    sm = _moving_average(xg, w)
    d = np.abs(sm[w:] - sm[:-w])  # jump over one width, centred at i + w
    if d.size < 3:
        return np.zeros(0, int), w
    noise = np.std(np.diff(xg)) / np.sqrt(2)
    thr = max(JUMP_FRACTION * d.max(), 10 * noise * np.sqrt(2.0 / w))
    peaks = []
    for i in np.argsort(d)[::-1]:
        if d[i] < thr:
            break
        if all(abs(i - j) >= w for j in peaks):
            peaks.append(int(i))
        if len(peaks) > MAX_SWITCHES:
            return np.zeros(0, int), w
    sw = np.sort(np.array(peaks, int) + w)
    if sw.size == 0:
        return sw, w
    move = x[sw[0]:min(n, sw[-1] + w)]
    tail = x[min(n - w, sw[-1] + 6 * w):]
    rms = float(np.sqrt(np.mean(move**2))) if move.size else 0.0
    if tail.size < w or np.sqrt(np.mean(tail**2)) > QUIET_TAIL * rms:
        return np.zeros(0, int), w
    return sw, w


def _basis(poles: np.ndarray, t: np.ndarray, starts: np.ndarray) -> np.ndarray:
    cols = [np.ones(t.size)]
    for j, t0 in enumerate(starts):
        tau = t - t0
        on = tau >= 0
        if j > 0:
            cols.append(on.astype(float))
        tt = np.where(on, tau, 0.0)
        for s in poles:
            e = np.where(on, np.exp(np.maximum(s.real * tt, -50.0)), 0.0)
            cols += [e * np.cos(s.imag * tt), e * np.sin(s.imag * tt)]
    return np.column_stack(cols)


def _esprit(y: np.ndarray, seg: np.ndarray, rate_hz: float, k: int, rows: int) -> np.ndarray:
    """K complex poles (Im > 0) [1/s] from the windows of `rows` samples lying inside one
    segment (seg: segment id per sample, -1 outside every segment)."""
    win = sliding_window_view(seg, rows)
    ok = (win[:, 0] >= 0) & (win[:, 0] == win[:, -1])
    if ok.sum() < 2:
        return np.zeros(0, complex)
    m = np.concatenate([sliding_window_view(ch, rows)[ok] for ch in y]).T
    u = np.linalg.svd(m, full_matrices=False)[0][:, :2 * k + 1]
    z = np.linalg.eigvals(np.linalg.lstsq(u[:-1], u[1:], rcond=None)[0])
    z = z[(z.imag > 1e-9) & (np.abs(z) > 1e-6)]
    s = np.log(z) * rate_hz
    return s[np.argsort(np.abs(s))][:k]


def _solve(phi: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """Least squares by the column-scaled normal equations (small, well-posed systems)."""
    gram = phi.T @ phi
    d = np.sqrt(np.maximum(np.diag(gram), 1e-300))
    return (np.linalg.pinv(gram / np.outer(d, d), rcond=1e-12) / np.outer(d, d)) @ (phi.T @ rhs)


def _rss(t, y, w, starts, poles) -> float:
    phi = _basis(poles, t, starts)[w]
    r = y[:, w].T - phi @ _solve(phi, y[:, w].T)
    return float(np.sum(r**2))


def _fit(t, y, w, starts, poles0, f_min):
    """Variable-projection fit of the poles; returns a dict or None."""
    k = poles0.size
    scale = np.maximum(np.abs(poles0), 1e-9)
    p0 = np.concatenate([poles0.real / scale, poles0.imag / scale])
    lo = np.concatenate([-0.6 * np.ones(k), 2 * np.pi * f_min / scale * 0.5])
    hi = np.concatenate([-1e-6 * np.ones(k), 0.5 * np.pi * (1 / (t[1] - t[0])) / scale])
    p0 = np.clip(p0, lo + 1e-9, hi - 1e-9)

    def project(p):
        s = p[:k] * scale + 1j * p[k:] * scale
        phi = _basis(s, t, starts)[w]
        coef = _solve(phi, y[:, w].T)
        return (y[:, w].T - phi @ coef), phi, coef, s

    def resid(p):
        return project(p)[0].ravel()

    sol = least_squares(resid, p0, bounds=(lo, hi), x_scale="jac", method="trf", max_nfev=100)
    r, phi, coef, s = project(sol.x)
    m, c = r.shape
    npar = 2 * k + phi.shape[1] * c
    dof = max(m * c - npar, 1)
    s2 = float(np.sum(r**2)) / dof
    infl = max(correlation_inflation(r[:, i]) for i in range(c))
    jac = sol.jac
    cov = s2 * infl * np.linalg.pinv(jac.T @ jac)
    lin = np.linalg.pinv(phi.T @ phi) * s2 * infl
    modes = []
    nsw = len(starts)
    for i in range(k):
        idx = [i, k + i]
        cv = cov[np.ix_(idx, idx)] * np.outer(scale[[i, i]], scale[[i, i]])
        f, fsd, z, zsd = pole_to_modal(s[i], cv)
        # the mode's columns: after each start, cos and sin
        cols = [(1 + 2 * i + dd) if j == 0 else (1 + 2 * k + (j - 1) * (2 * k + 1) + 1 + 2 * i
                                                   + dd) for j in range(nsw) for dd in (0, 1)]
        sub = lin[np.ix_(cols, cols)]
        wald = 0.0
        for ch in range(c):
            a = coef[cols, ch]
            wald = max(wald, float(a @ np.linalg.pinv(sub) @ a))
        modes.append({"frequency_hz": f, "frequency_sd_hz": fsd, "damping_ratio": z,
                      "damping_sd": zsd, "significance": float(np.sqrt(wald))})
    n_eff = m * c
    bic = n_eff * np.log(max(float(np.sum(r**2)), 1e-300) / n_eff) + npar * np.log(n_eff)
    return {"modes": modes, "bic": float(bic), "poles": s, "coef": coef}


def _valid(fit) -> bool:
    return all(0 < m["damping_ratio"] <= MAX_ZETA and m["significance"] >= SIGNIFICANCE
               and m["frequency_sd_hz"] < 0.05 * m["frequency_hz"]
               and m["damping_sd"] < 0.5 * m["damping_ratio"] for m in fit["modes"])


def _mask(gd: np.ndarray, sw: np.ndarray, guard: int) -> tuple[np.ndarray, np.ndarray]:
    """Samples fitted (good, clear of each switch's filter transient) and their segment."""
    w = gd.copy()
    for s in sw:
        w[max(0, s - guard):s + guard] = False
    seg = np.searchsorted(sw, np.arange(gd.size), side="right")
    return w, np.where(w, seg, -1)


def _starts(sw: np.ndarray, rate_hz: float) -> np.ndarray:
    return np.concatenate([[0.0], sw / rate_hz])


def identify_move(y: np.ndarray, good: np.ndarray, rate_hz: float,
                  f_range: tuple[float, float], switches: np.ndarray
                  ) -> tuple[list[dict], dict]:
    """Modes of a move record y (channels, samples at rate_hz; trend removed), good-sample
    mask `good`, switch samples `switches`, in f_range [Hz]: one dict per mode (frequency_hz,
    frequency_sd_hz, damping_ratio, damping_sd), ascending, and details (bands, model).
    Not yet used by identify_modes: on a 1.1 s two-mode record (24 / 31 Hz, zeta 0.12 /
    0.18) the second mode's amplitude is only 3-4 SDs, so it is not reported."""
    found: list[dict] = []
    for band in band_plan(f_range[0], f_range[1], rate_hz):
        yd, gd = decimate(y, good, band.q)
        n = yd.shape[-1]
        t = np.arange(n) / band.rate_hz
        sw0 = np.round(switches / band.q).astype(int)
        guard = FIR_HALF + 1 if band.q > 1 else 1
        rows = int(np.clip(round(0.5 * band.rate_hz / band.lo_hz), 2 * MAX_MODES + 2,
                           max(2 * MAX_MODES + 2, n // 8)))
        if gd.sum() < 4 * rows:
            continue
        best = None
        for k in range(1, MAX_MODES + 1):
            sw = sw0.copy()
            w, seg = _mask(gd, sw, guard)
            p0 = _esprit(yd, seg, band.rate_hz, k, rows)
            if p0.size == 0:
                continue
            try:
                fit = _fit(t, yd, w, _starts(sw, band.rate_hz), p0, band.lo_hz)
            except (np.linalg.LinAlgError, ValueError):
                continue
            fit["switch_s"] = sw / band.rate_hz
            if _valid(fit) and (best is None or fit["bic"] < best["bic"]):
                best = fit
        if best is None:
            continue
        for m in best["modes"]:
            if band.lo_hz <= m["frequency_hz"] < band.hi_hz:
                found.append(m | {"source": "move", "band_hz": (band.lo_hz, band.hi_hz)})
    found.sort(key=lambda m: m["frequency_hz"])
    out: list[dict] = []
    for m in found:
        if out and m["frequency_hz"] / out[-1]["frequency_hz"] - 1 < 0.03:
            if m["significance"] > out[-1]["significance"]:
                out[-1] = m
            continue
        out.append(m)
    return out, {"bands": [], "switch_samples": switches}
