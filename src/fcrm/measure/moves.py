"""Identification from the record of a single move (accelerate, cruise, decelerate): the
commanded acceleration a(t) = sum_j g_j H(t - t_j) is piecewise constant, and after each
switch t_j every mode rings freely from that instant, with an amplitude proportional to the
jump g_j (the response to a step is the same at every switch).

Model, per channel c (principal components of the record):

    y_c(t) = d_c + e_c a(t) + sum_k Re[R_ck sum_j g_j H(t - t_j) exp(s_k (t - t_j))]
             + sum_k Re[F_ck exp(s_k t)],

the last term the ringing already under way at the record's start. d, e, R, F are linear
(least squares); the poles s_k, the switch times t_j and the jumps g_j (g_1 = 1) are fitted
by variable projection (Levenberg-Marquardt), seeded by ESPRIT on the windows between
switches, by the switches detected as the largest jumps of the signal smoothed over one
period of its dominant ringing (late by a fraction of a period: first a common delay, then
each switch, is scanned on a grid) and by free level steps per segment. Band by band
(ssi.band_plan) the model is filtered and decimated exactly as the record is, so no sample
near a switch is left out; a band whose seeds show no significant response is skipped.
Orders 1 to MAX_MODES are fitted and the one of least BIC among those whose every mode is
significant (amplitudes >= SIGNIFICANCE x their SD, frequency SD < 5 %, damping SD < 50 %,
0 < zeta <= 0.3) is kept. SDs come from the fit's covariance (inflated for correlated
residuals)."""

from __future__ import annotations

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view
from scipy.optimize import least_squares
from scipy.signal import firwin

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


def _input_basis(poles: np.ndarray, t: np.ndarray, switch_s: np.ndarray, gain: np.ndarray
                 ) -> np.ndarray:
    """Columns (full rate): offset, the commanded acceleration a(t) = sum_j g_j H(t - t_j),
    per mode its response Re, Im of sum_j g_j H(t - t_j) exp(s tau_j), and per mode its free
    ringing from the record's start (cos, sin)."""
    cols = [np.ones(t.size), np.zeros(t.size)]
    u = np.zeros((t.size, poles.size), complex)
    for tj, gj in zip(switch_s, gain, strict=True):
        on = t >= tj
        cols[1] = cols[1] + gj * on
        tau = np.where(on, t - tj, 0.0)[:, None]
        arg = np.maximum(poles.real[None, :] * tau, -50.0)
        u += np.where(on[:, None], gj * np.exp(arg + 1j * poles.imag[None, :] * tau), 0.0)
    arg = np.maximum(np.outer(t, poles.real), -50.0)
    free = np.exp(arg + 1j * np.outer(t, poles.imag))
    return np.column_stack(cols + [u.real, u.imag, free.real, free.imag])


def _decimated_basis(poles, tf, q, n, switch_s, gain):
    """The basis filtered and decimated as ssi.decimate does the record, exactly: away from
    the switches (beyond the filter's half-length) a damped exponential exp(s t) comes out
    as H(s) exp(s t), H the filter's response; near them the filter sum is evaluated."""
    rate = 1.0 / (tf[1] - tf[0])
    if q == 1:
        return _input_basis(poles, tf, switch_s, gain)
    half = FIR_HALF * q
    taps = firwin(2 * half + 1, 0.8 / q, window=("kaiser", 5.0))
    m = np.arange(-half, half + 1)
    resp = taps @ np.exp(-np.outer(m / rate, poles))  # H(s_k)
    td = np.arange(n) * q / rate
    phi = _input_basis(poles, td, switch_s, gain)
    k = poles.size
    for a, b in ((2, 2 + k), (2 + 2 * k, 2 + 3 * k)):  # (Re, Im) pairs of exp columns
        z = (phi[:, a:b] + 1j * phi[:, b:b + k]) * resp
        phi[:, a:b], phi[:, b:b + k] = z.real, z.imag
    near = np.zeros(n, bool)
    for tj in switch_s:
        i0 = int(np.floor((tj * rate - half) / q)) - 1
        near[max(i0, 0):max(0, i0 + 2 * FIR_HALF + 4)] = True
    idx = np.flatnonzero(near)
    if idx.size:
        tt = ((idx[:, None] * q - m[None, :]) / rate).ravel()
        sub = _input_basis(poles, tt, switch_s, gain).reshape(idx.size, m.size, -1)
        phi[idx] = np.einsum("imc,m->ic", sub, taps)
    return phi


def _project(tf, y, w, q, poles, switch_s, gain):
    """Residuals (samples, channels), basis and linear coefficients of the move model."""
    phi = _decimated_basis(poles, tf, q, y.shape[1], switch_s, gain)[w]
    coef = _solve(phi, y[:, w].T)
    return y[:, w].T - phi @ coef, phi, coef


def _scan_switches(tf, y, w, q, poles, switch_s, gain, span, step, passes=2):
    """Each switch time moved in turn to the best of a grid (step [s], within +-span [s],
    keeping the order): the least-squares cost is not smooth enough in the switch times for
    the local fit to find its minimum from a detection a fraction of a period off."""
    def cost(sw):
        return float(np.sum(_project(tf, y, w, q, poles, sw, gain)[0] ** 2))

    shifts = np.arange(-span, span + 0.5 * step, step)
    costs = [cost(switch_s + d) for d in shifts]  # a common delay of the detection first
    sw = switch_s + shifts[int(np.argmin(costs))]
    span = 3 * step
    for _ in range(passes):
        for j in range(sw.size):
            lo = max(sw[j] - span, sw[j - 1] + step if j else tf[0])
            hi = min(sw[j] + span, sw[j + 1] - step if j + 1 < sw.size else tf[-1])
            best, arg = np.inf, sw[j]
            for c in np.arange(lo, hi + 0.5 * step, step):
                sw[j] = c
                r = cost(sw)
                if r < best:
                    best, arg = r, c
            sw[j] = arg
    return sw


def _wald(r, phi, coef, k, infl=None):
    """Each mode's significance: max over channels of sqrt(a^T cov(a)^-1 a), a its
    coefficients (the response to the switches and the free ringing)."""
    m, c = r.shape
    s2 = float(np.sum(r**2)) / max(m * c - phi.shape[1] * c, 1)
    if infl is None:
        infl = max(correlation_inflation(r[:, i]) for i in range(c))
    lin = np.linalg.pinv(phi.T @ phi) * s2 * infl
    out = []
    for i in range(k):
        cols = _mode_columns(k, i)
        sub = np.linalg.pinv(lin[np.ix_(cols, cols)])
        out.append(np.sqrt(max(float(coef[cols, ch] @ sub @ coef[cols, ch])
                               for ch in range(c))))
    return out


def _mode_columns(k: int, i: int) -> list[int]:
    return [2 + i, 2 + k + i, 2 + 2 * k + i, 2 + 3 * k + i]


def _fit(tf, y, w, q, switch0, gain0, poles0, f_min, t_span):
    """Variable-projection fit of the poles, the switch times and the jumps of the commanded
    acceleration (the first one's size fixed to 1) to y (channels, decimated samples; the
    basis built at the full rate tf and decimated alike); returns a dict."""
    k, nsw = poles0.size, switch0.size
    scale = np.maximum(np.abs(poles0), 1e-9)
    rate = 1.0 / (tf[1] - tf[0]) / q
    p0 = np.concatenate([poles0.real / scale, poles0.imag / scale, np.zeros(nsw), gain0[1:]])
    lo = np.concatenate([-0.6 * np.ones(k), 2 * np.pi * f_min / scale * 0.5,
                         -t_span * np.ones(nsw), -np.inf * np.ones(nsw - 1)])
    hi = np.concatenate([-1e-6 * np.ones(k), 0.5 * np.pi * rate / scale,
                         t_span * np.ones(nsw), np.inf * np.ones(nsw - 1)])
    p0 = np.clip(p0, np.where(np.isfinite(lo), lo + 1e-9, lo), np.where(np.isfinite(hi),
                                                                        hi - 1e-9, hi))

    def project(p):
        s = p[:k] * scale + 1j * p[k:2 * k] * scale
        sw = switch0 + p[2 * k:2 * k + nsw]
        g = np.concatenate([[1.0], p[2 * k + nsw:]])
        return _project(tf, y, w, q, s, sw, g) + (s, sw, g)

    def resid(p):
        return project(p)[0].ravel()

    sol = least_squares(resid, p0, bounds=(lo, hi), x_scale="jac", method="trf", max_nfev=200)
    r, phi, coef, s, sw, g = project(sol.x)
    m, c = r.shape
    npar = sol.x.size + phi.shape[1] * c
    dof = max(m * c - npar, 1)
    s2 = float(np.sum(r**2)) / dof
    infl = max(correlation_inflation(r[:, i]) for i in range(c))
    cov = s2 * infl * np.linalg.pinv(sol.jac.T @ sol.jac)
    lin = np.linalg.pinv(phi.T @ phi) * s2 * infl
    modes = []
    for i in range(k):
        idx = [i, k + i]
        cv = cov[np.ix_(idx, idx)] * np.outer(scale[[i, i]], scale[[i, i]])
        f, fsd, z, zsd = pole_to_modal(s[i], cv)
        cols = _mode_columns(k, i)
        sub = np.linalg.pinv(lin[np.ix_(cols, cols)])
        wald = max(float(coef[cols, ch] @ sub @ coef[cols, ch]) for ch in range(c))
        modes.append({"frequency_hz": f, "frequency_sd_hz": fsd, "damping_ratio": z,
                      "damping_sd": zsd, "significance": float(np.sqrt(wald))})
    n_eff = m * c
    bic = n_eff * np.log(max(float(np.sum(r**2)), 1e-300) / n_eff) + npar * np.log(n_eff)
    return {"modes": modes, "bic": float(bic), "poles": s, "coef": coef, "switch_s": sw,
            "jumps": g}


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


def _jump_seeds(t, y, w, sw, rate_hz, poles):
    """Jumps of the commanded acceleration at each switch, relative to the first: the level
    steps of a fit with free levels per segment (principal component)."""
    phi = _basis(poles, t, _starts(sw, rate_hz))[w]
    coef = _solve(phi, y[0, w])
    k = poles.size
    e = np.array([coef[1 + 2 * k + j * (2 * k + 1)] for j in range(sw.size)])
    return e / e[0] if abs(e[0]) > 0 else np.ones(sw.size)


def identify_move(y: np.ndarray, good: np.ndarray, rate_hz: float,
                  f_range: tuple[float, float], switches: np.ndarray
                  ) -> tuple[list[dict], dict]:
    """Modes of a move record y (channels, samples at rate_hz; trend removed), good-sample
    mask `good`, switch samples `switches`, in f_range [Hz]: one dict per mode (frequency_hz,
    frequency_sd_hz, damping_ratio, damping_sd, significance), ascending, and details
    (switch times [s] and jumps of the commanded acceleration, relative, per band)."""
    found: list[dict] = []
    n_full = y.shape[-1]
    tf = np.arange(n_full) / rate_hz
    sw_s = switches / rate_hz
    bands = []
    for band in band_plan(f_range[0], f_range[1], rate_hz):
        yd, gd = decimate(y, good, band.q)
        n = yd.shape[-1]
        t = np.arange(n) / band.rate_hz
        sw0 = np.round(sw_s * band.rate_hz).astype(int)
        guard = FIR_HALF + 1 if band.q > 1 else 1
        rows = int(np.clip(round(0.5 * band.rate_hz / band.lo_hz), 2 * MAX_MODES + 2,
                           max(2 * MAX_MODES + 2, n // 8)))
        if gd.sum() < 4 * rows:
            continue
        wseg, seg = _mask(gd, sw0, guard)
        best = None
        for k in range(1, MAX_MODES + 1):
            p0 = _esprit(yd, seg, band.rate_hz, k, rows)
            if p0.size == 0:
                continue
            try:
                g0 = _jump_seeds(t, yd, wseg, sw0, band.rate_hz, p0)
                if best is None and max(_wald(*_project(tf, yd, gd, band.q, p0, sw_s, g0),
                                              p0.size)) < SIGNIFICANCE:
                    # screening at the seeds: no significant response in this band
                    if k >= 2:
                        break
                    continue
                step = 1 / (16 * band.hi_hz)
                fit = _fit(tf, yd, gd, band.q, sw_s, g0, p0, band.lo_hz, 1e-9)
                sw1 = _scan_switches(tf, yd, gd, band.q, fit["poles"], sw_s, fit["jumps"],
                                     0.5 / band.lo_hz, step)
                fit = _fit(tf, yd, gd, band.q, sw1, fit["jumps"], fit["poles"], band.lo_hz,
                           2 * step)
            except (np.linalg.LinAlgError, ValueError):
                continue
            if _valid(fit) and (best is None or fit["bic"] < best["bic"]):
                best = fit
            elif best is not None or k >= 2:
                break  # no better order beyond, or no significant mode in this band
        if best is None:
            continue
        bands.append({"band_hz": (band.lo_hz, band.hi_hz), "switch_s": best["switch_s"],
                      "jumps": best["jumps"]})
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
    return out, {"bands": [], "move_bands": bands, "switch_samples": switches}
