"""Output-only identification (chirp or ambient excitation): peaks of the full-record
periodogram, each fitted by a least-squares modal PSD model on a log scale.

Near mode k the measured (absolute) acceleration spectrum is the excitation's smooth spectrum
times the transmissibility, which is a real slowly varying background plus the mode's term:

    P(f) = |alpha + beta x + rho (1 + gamma x) H_k(f)|^2 + nu,   x = f / f_k - 1,
    H_k(f) = 1 / (1 - r^2 + 2 i zeta_k r),         r = f / f_k,

with nu the noise floor and gamma the excitation spectrum's slope across the peak. Fitting
log P - log P_model over the full-record periodogram (bin 1 / duration, not a Welch bin)
gives f_k and zeta_k; their SDs come from the fit covariance scaled by the residual variance
and by the residuals' correlation (_stats).
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import least_squares
from scipy.signal import find_peaks

from fcrm.measure._stats import correlation_inflation


def _smooth_relative(f: np.ndarray, p: np.ndarray, rel: float, min_half: int = 1
                     ) -> np.ndarray:
    """Moving average of p over a window of relative width rel (at least 2 min_half + 1
    bins)."""
    df = f[1] - f[0]
    c = np.concatenate([[0.0], np.cumsum(p)])
    half = np.maximum(min_half, np.round(0.5 * rel * f / df)).astype(int)
    i = np.arange(f.size)
    lo, hi = np.maximum(0, i - half), np.minimum(f.size, i + half + 1)
    return (c[hi] - c[lo]) / (hi - lo)


def find_modal_peaks(f: np.ndarray, p: np.ndarray, f_range: tuple[float, float],
                     prominence_db: float = 6.0, min_half: int = 1
                     ) -> list[tuple[float, float]]:
    """Peaks of the periodogram smoothed over 1 % bands (about a mode's half-power width;
    at least 2 min_half + 1 bins): (frequency [Hz], half-power-width damping estimate) per
    peak in f_range, ascending."""
    ps = _smooth_relative(f, p, 0.01, min_half)
    band = (f >= f_range[0]) & (f <= f_range[1])
    lg = 10 * np.log10(np.maximum(ps, 1e-300))
    lg[~band] = lg[band].min() if band.any() else 0.0
    idx, _ = find_peaks(lg, prominence=prominence_db)
    cliffs = excitation_edges(f, ps)
    out = []
    for i in idx:
        # the end of the excitation band, not a resonance: within 3 % or 1.5 Hz (a chirp's
        # Fresnel zone is sqrt(sweep rate) wide, 1 Hz at Klipper's 1 Hz/s)
        if any(abs(f[i] - c) < max(0.03 * c, 1.5) for c in cliffs):
            continue
        # the unsmoothed periodogram's maximum within the smoothing window
        h = max(1, int(round(0.005 * f[i] / (f[1] - f[0]))))
        lo, hi = max(0, i - h), min(f.size, i + h + 1)
        j = lo + int(np.argmax(p[lo:hi]))
        half = 0.5 * ps[i]
        a = i
        while a > 0 and ps[a] > half:
            a -= 1
        b = i
        while b < f.size - 1 and ps[b] > half:
            b += 1
        zeta0 = float(np.clip((f[b] - f[a]) / (2 * f[i]), 0.002, 0.2))
        out.append((float(f[j]), zeta0))
    return out


CLIFF_DB = 20.0  # a drop this deep within 2 % of frequency: no resonance falls that fast


def excitation_edges(f: np.ndarray, ps: np.ndarray) -> list[float]:
    """Frequencies [Hz] where the smoothed PSD ps falls (or rises) by more than CLIFF_DB
    within 2 % of frequency: the ends of a band-limited excitation such as a chirp. A modal
    peak smoothed over 1 % falls ~6-12 dB over 2 % for zeta >= 0.002."""
    lg = 10 * np.log10(np.maximum(ps, 1e-300))
    j = np.searchsorted(f, 1.02 * f)
    ok = j < f.size
    i = np.flatnonzero(ok & (f > 0))
    drop = lg[i] - lg[j[i]]
    hits = i[np.abs(drop) > CLIFF_DB]
    if hits.size == 0:
        return []
    # one frequency per run of hits
    runs = np.split(hits, np.flatnonzero(np.diff(hits) > 1) + 1)
    return [float(f[r[len(r) // 2]]) for r in runs]


def _parts(theta: np.ndarray, f: np.ndarray):
    fk, u, alpha, beta, rho, gamma, lognu = theta
    zeta = np.exp(u)  # zeta = exp(u) > 0 without bounds (Levenberg-Marquardt)
    r = f / fk
    x = r - 1.0
    h = 1.0 / (1.0 - r**2 + 2j * zeta * r)
    a = alpha + beta * x + rho * (1.0 + gamma * x) * h
    return fk, zeta, alpha, beta, rho, gamma, np.exp(lognu), r, x, h, a


def _model(theta: np.ndarray, f: np.ndarray, scale: float) -> np.ndarray:
    a, nu = _parts(theta, f)[10], np.exp(theta[6])
    return (np.abs(a) ** 2 + nu) * scale


def _jac(theta: np.ndarray, f: np.ndarray) -> np.ndarray:
    """d log P_model / d theta, analytic."""
    fk, zeta, alpha, beta, rho, gamma, nu, r, x, h, a = _parts(theta, f)
    m = np.abs(a) ** 2 + nu
    g = 1.0 + gamma * x
    dh_dr = h**2 * (2 * r - 2j * zeta)
    da = [(beta + rho * gamma * h + rho * g * dh_dr) * (-r / fk),  # fk
          rho * g * (-2j * r * h**2) * zeta,  # u = log zeta
          np.ones_like(h), x.astype(complex), g * h, rho * x * h]
    cols = [2 * np.real(np.conj(a) * d) / m for d in da]
    cols.append(nu / m)
    return np.column_stack(cols)


def fit_peak(f: np.ndarray, p: np.ndarray, f0: float, zeta0: float, lo: float, hi: float,
             start: dict | None = None) -> dict | None:
    """Fit the modal PSD model to p on [lo, hi] [Hz] around a peak near f0 [Hz].

    Returns frequency_hz, frequency_sd_hz, damping_ratio, damping_sd and the fitted band and
    model, or None when the fit does not converge to a mode inside the band. `start`: a
    previous fit (another band) to start from as well as the two generic starts.
    """
    sel = (f >= lo) & (f <= hi) & (p > 0)
    fb, pb = f[sel], p[sel]
    if fb.size < 12:
        return None
    scale = float(np.median(pb))
    lp = np.log(pb / scale)
    pk = float(np.max(pb) / scale)
    edge = float(np.sqrt(np.median(np.sort(pb / scale)[: max(3, fb.size // 5)])))
    best = None
    starts = [np.array([f0, np.log(zeta0), sign * edge, 0.0, 2 * zeta0 * np.sqrt(pk), 0.0,
                        np.log(1e-3 * edge**2 + 1e-12)]) for sign in (1.0, -1.0)]
    if start is not None:
        th = start["theta"].copy()
        k = np.sqrt(start["scale"] / scale)  # amplitudes are relative to sqrt(median PSD)
        th[2:6] *= [k, k, k, 1.0]
        th[6] += 2 * np.log(k)
        starts = [th] + starts
    for theta0 in starts:
        with np.errstate(all="ignore"):
            sol = least_squares(lambda th: np.log(_model(th, fb, 1.0)) - lp, theta0,
                                jac=lambda th: _jac(th, fb), method="lm", x_scale="jac",
                                xtol=1e-10, ftol=1e-10, max_nfev=400)
        if np.isfinite(sol.cost) and (best is None or sol.cost < best.cost):
            best = sol
        if sol.status == 0 and start is None:
            break  # no convergence from the first generic start: no resonance here
    if best is None or best.status <= 0:
        return None
    th = best.x
    m = fb.size - th.size
    s2 = 2 * best.cost / m
    # pinv: the noise-floor term has no gradient where the signal dominates the band
    infl = correlation_inflation(best.fun)
    cov = s2 * np.linalg.pinv(best.jac.T @ best.jac) * infl
    fk, zeta = th[0], float(np.exp(th[1]))
    fsd = float(np.sqrt(max(cov[0, 0], 0.0)))
    zsd = zeta * float(np.sqrt(max(cov[1, 1], 0.0)))
    margin = 3 * zeta * fk
    if not (lo + margin < fk < hi - margin) or not np.isfinite(fsd + zsd) or zeta > 0.3:
        return None
    return {"frequency_hz": float(fk), "frequency_sd_hz": fsd, "damping_ratio": zeta,
            "damping_sd": zsd, "band_hz": (float(lo), float(hi)),
            "residual_rms": float(np.sqrt(s2)), "inflation": infl, "theta": th, "scale": scale}


MAX_INFLATION = 10.0
MIN_WIDTH_BINS = 3.0  # half-power width in bins: narrower peaks are lines or unresolved
BANDS = (6.0, 10.0, 15.0)  # fit half-widths in units of zeta f (~ half-power half-widths)


def identify_spectrum(f: np.ndarray, p: np.ndarray, f_range: tuple[float, float],
                      prominence_db: float = 6.0) -> list[dict]:
    """Modes of a high-resolution PSD p [(m/s^2)^2/Hz] on bins f [Hz]: peak picking, then a
    local modal PSD fit per peak over +-6, 10 and 15 zeta f (at most to the neighbours).

    The +-10 fit is reported; half the spread of the three fits is added (in quadrature) to
    its SDs as the model error the excitation's own spectral ripple causes (a chirp's Fresnel
    ripple near its start frequency distorts a narrow peak by several per cent).
    """
    peaks = find_modal_peaks(f, p, f_range, prominence_db)
    out = []
    df = f[1] - f[0]
    for i, (f0, z0) in enumerate(peaks):
        fits: list[dict | None] = []
        for k in (BANDS[1], BANDS[0], BANDS[2]):  # the +-10 fit seeds the other two
            w = max(k * z0 * f0, 15 * df)
            lo, hi = f0 - w, f0 + w
            if i > 0:
                lo = max(lo, 0.5 * (f0 + peaks[i - 1][0]))
            if i + 1 < len(peaks):
                hi = min(hi, 0.5 * (f0 + peaks[i + 1][0]))
            fits.append(fit_peak(f, p, f0, z0, max(lo, f[1]), hi, start=fits[0] if fits
                                 else None))
            if fits[0] is None:
                break  # no mode in the +-10 band: not a resonance
        res = fits[0]
        if res is None:
            continue
        ok = [r for r in fits if r is not None]
        for key, sd in (("frequency_hz", "frequency_sd_hz"), ("damping_ratio", "damping_sd")):
            vals = [r[key] for r in ok]
            res[sd] = float(np.hypot(res[sd], 0.5 * (max(vals) - min(vals))))
        # a resolved mode: damping known to better than +-50 %, frequency to 1 %, a
        # half-power width of at least 3 bins (narrower: a line, e.g. a fan, or unresolved),
        # and a model that describes the peak (misfit correlated over > MAX_INFLATION bins:
        # not a resonance, e.g. the end of a chirp's band)
        if res["damping_sd"] < 0.5 * res["damping_ratio"] and res["inflation"] < MAX_INFLATION \
                and res["frequency_sd_hz"] < 0.01 * res["frequency_hz"] \
                and 2 * res["damping_ratio"] * res["frequency_hz"] >= MIN_WIDTH_BINS * df:
            out.append(res)
    return out


def model_psd(res: dict, f: np.ndarray) -> np.ndarray:
    """The fitted modal PSD model of one peak on f [Hz] [(m/s^2)^2/Hz]."""
    return _model(res["theta"], f, res["scale"])
