"""Free-decay (tap test, hand release) identification: SSI-cov poles with a stabilisation
diagram (ssi), refined by a least-squares fit of a sum of damped sinusoids with shared poles
to every channel at once, on the real samples only (bridged gap samples and clipped ones are
left out, the fit works on their actual times). Variable projection: the amplitudes are
solved linearly inside the fit, the poles (Re s < 0 enforced by bounds) are the nonlinear
parameters; standard deviations from the fit's covariance, inflated for correlated
residuals."""

from __future__ import annotations

import numpy as np

from fcrm.measure._stats import correlation_inflation
from fcrm.measure.ssi import MAX_ZETA, Band, band_plan, merge_modes, ssi_band

MAX_FIT_SAMPLES = 30_000  # longer decays are fitted on a random subset of good samples
EARLY_S = 0.05  # a misfit confined to this first part of a decay [s] is left out
SIGNIFICANCE = 10.0  # a mode's amplitude must exceed this many of its SDs on some channel


def pole_to_modal(s: complex, cov: np.ndarray) -> tuple[float, float, float, float]:
    """Undamped frequency [Hz] and damping ratio of a pole s = -zeta w + i w sqrt(1 - zeta^2),
    with SDs propagated (first order) from the covariance of (Re s, Im s)."""
    w = abs(s)
    zeta = -s.real / w
    gw = np.array([s.real, s.imag]) / w
    gz = np.array([-1 / w + s.real**2 / w**3, s.real * s.imag / w**3])
    return (w / (2 * np.pi), float(np.sqrt(max(gw @ cov @ gw, 0.0))) / (2 * np.pi),
            float(zeta), float(np.sqrt(max(gz @ cov @ gz, 0.0))))


def _basis(sr: np.ndarray, si: np.ndarray, t: np.ndarray):
    arg = np.outer(t, sr)
    # below exp(-50) a mode has died out: exact zeros (subnormal numbers slow numpy ~100 x)
    e = np.where(arg > -50.0, np.exp(np.maximum(arg, -50.0)), 0.0)
    c, s = np.cos(np.outer(t, si)), np.sin(np.outer(t, si))
    phi = np.hstack([e * c, e * s, np.ones((t.size, 1))])
    return phi, e, c, s


def fit_decay(t: np.ndarray, y: np.ndarray, poles: np.ndarray) -> dict:
    """Least-squares fit of y_c(t) = sum_k exp(sigma_k t) (a_ck cos w_k t + b_ck sin w_k t)
    + d_c to samples y (m, channels) at times t [s] (m,), poles shared by the channels.

    Returns poles s [1/s], their 2 x 2 covariances of (Re s, Im s) [1/s^2], amplitude per mode
    and channel (k, l) with its SD, the linear coefficients and the residual rms per channel.
    """
    k = poles.size
    scale = np.abs(poles)
    p0 = np.concatenate([poles.real / scale, poles.imag / scale])
    lo = np.concatenate([-MAX_ZETA * 1.5 * np.ones(k), 0.5 * poles.imag / scale])
    hi = np.concatenate([-1e-7 * np.ones(k), 1.5 * poles.imag / scale])
    p0 = np.clip(p0, lo + 1e-9, hi - 1e-9)

    def evaluate(p, with_jac=True):
        phi, e, c, s = _basis(p[:k] * scale, p[k:] * scale, t)
        gram = phi.T @ phi
        d = np.sqrt(np.maximum(np.diag(gram), 1e-300))
        ginv = np.linalg.pinv(gram / np.outer(d, d)) / np.outer(d, d)
        coef = ginv @ (phi.T @ y)
        r = y - phi @ coef
        if not with_jac:
            return r, None, phi, coef
        a, b = coef[:k], coef[k:2 * k]  # (k, l)
        te = (t[:, None] * e)[:, :, None]
        d_sr = te * (c[:, :, None] * a[None] + s[:, :, None] * b[None])  # (m, k, l)
        d_si = te * (-s[:, :, None] * a[None] + c[:, :, None] * b[None])
        dd = np.concatenate([d_sr * scale[None, :, None], d_si * scale[None, :, None]], axis=1)
        flat = dd.reshape(t.size, -1)
        flat = flat - phi @ (ginv @ (phi.T @ flat))  # projected off the linear part
        return r, -flat.reshape(t.size, 2 * k, -1).transpose(0, 2, 1).reshape(-1, 2 * k), \
            phi, coef

    with np.errstate(over="ignore", under="ignore", invalid="ignore"):
        x, jmat = _levenberg_marquardt(evaluate, p0, lo, hi)
    sr, si = x[:k] * scale, x[k:] * scale
    r, _, phi, coef = evaluate(x, with_jac=False)
    m, l = y.shape
    dof = max(m * l - 2 * k - phi.shape[1] * l, 1)
    s2 = float(np.sum(r**2)) / dof
    infl = max(correlation_inflation(r[:, j]) for j in range(l))
    cov = s2 * np.linalg.pinv(jmat.T @ jmat) * infl
    covs = np.empty((k, 2, 2))
    for i in range(k):
        idx = [i, k + i]
        covs[i] = cov[np.ix_(idx, idx)] * np.outer(scale[[i, i]], scale[[i, i]])
    # amplitude SDs: the linear parameters' covariance per channel
    s2c = np.sum(r**2, axis=0) / max(m - phi.shape[1], 1) * infl
    inv_diag = np.diag(np.linalg.pinv(phi.T @ phi))
    amp = np.hypot(coef[:k], coef[k:2 * k])
    amp_sd = np.sqrt(0.5 * (inv_diag[:k] + inv_diag[k:2 * k]))[:, None] * np.sqrt(s2c)[None]
    return {"poles": sr + 1j * si, "covs": covs, "amplitude": amp, "amplitude_sd": amp_sd,
            "coef": coef, "residual_rms": np.sqrt(np.mean(r**2, axis=0))}


def _levenberg_marquardt(evaluate, p0: np.ndarray, lo: np.ndarray, hi: np.ndarray,
                         max_iter: int = 60) -> tuple[np.ndarray, np.ndarray]:
    """Minimise |r(p)|^2 within bounds lo <= p <= hi (steps clipped to them), with the
    Gauss-Newton normal equations damped by Marquardt's diagonal; returns p and J there."""
    p = p0.copy()
    r, j, *_ = evaluate(p)
    cost = float(np.sum(r**2))
    lam = 1e-3
    for _ in range(max_iter):
        h, g = j.T @ j, j.T @ r.ravel()
        dh = np.maximum(np.diag(h), 1e-300)
        improved = False
        for _ in range(12):
            try:
                step = -np.linalg.solve(h + lam * np.diag(dh), g)
            except np.linalg.LinAlgError:
                lam *= 10
                continue
            q = np.clip(p + step, lo, hi)
            rq, jq, *_ = evaluate(q)
            cq = float(np.sum(rq**2))
            if np.isfinite(cq) and cq <= cost:
                improved = cost - cq > 1e-12 * cost and np.max(np.abs(q - p)) > 1e-12
                p, r, j, cost = q, rq, jq, cq
                lam = max(lam / 3, 1e-9)
                break
            lam *= 4
        if not improved:
            break
    return p, j


def decay_end(x: np.ndarray, rate_hz: float, noise_rms: float) -> int:
    """Index where the decay's moving rms (0.2 s windows) has fallen to 2x the noise rms
    (or the end of x): later samples carry no information on the modes."""
    w = max(16, int(0.2 * rate_hz))
    n = x.size // w
    if n < 2 or noise_rms <= 0:
        return x.size
    rms = np.sqrt(np.mean(x[:n * w].reshape(n, w) ** 2, axis=1))
    below = np.flatnonzero(rms < 2.0 * noise_rms)
    return int(x.size if below.size == 0 else max(2, below[0]) * w)


def identify_decay(y: np.ndarray, good: np.ndarray, rate_hz: float, start: int,
                   f_range: tuple[float, float], noise_rms: float, principal: np.ndarray,
                   bad_len_s: np.ndarray | None = None) -> tuple[list[dict], dict]:
    """Modes of a free decay y[:, start:] (channels, samples; mean / trend removed).

    Returns one dict per significant mode in f_range [Hz] (frequency_hz, frequency_sd_hz,
    damping_ratio, damping_sd, amplitude [units of y]), ascending in frequency, and the
    details (the fitted decay of the principal direction, the stabilisation bands).
    `bad_len_s`: per sample the length [s] of the bad run it is in (ssi.bad_run_lengths),
    for the poles' seeds; the least-squares fit uses the good samples only.
    """
    end = start + decay_end(principal[start:], rate_hz, noise_rms)
    seg, gseg = y[:, start:end], good[start:end]
    bands = band_plan(f_range[0], f_range[1], rate_hz)
    if f_range[1] < 0.45 * rate_hz:  # modes above the band, fitted (not reported): no bias
        bands.append(Band(f_range[1], 0.48 * rate_hz, 1, rate_hz))
    bl = gseg if bad_len_s is None else bad_len_s[start:end]
    results = [r for b in bands if (r := ssi_band(seg, bl, b, decay=True)) is not None]
    seeds = merge_modes(results)
    details = {"bands": results, "end": end, "seeds": seeds}
    if not seeds:
        return [], details
    w = np.array([2 * np.pi * m["frequency_hz"] for m in seeds])
    z = np.array([m["damping_ratio"] for m in seeds])
    poles = w * (-z + 1j * np.sqrt(1 - z**2))
    cut = 0
    for _ in range(3):
        idx = cut + np.flatnonzero(gseg[cut:])
        if idx.size > MAX_FIT_SAMPLES:  # a random subset: a regular stride would alias modes
            idx = np.sort(np.random.default_rng(0).choice(idx, MAX_FIT_SAMPLES, replace=False))
        fit = fit_decay(idx / rate_hz, seg[:, idx].T, poles)
        # modes above the band (or missed) live a few ms after a tap: where the misfit of the
        # principal direction exceeds the noise (5 ms windows, 2x noise rms) only early on,
        # leave that start out and refit
        model = _principal_model(fit, principal[start:end], gseg, rate_hz)
        r = np.where(gseg, principal[start:end] - model, 0.0)
        w = max(8, int(0.005 * rate_hz))
        n = r.size // w
        rr = np.sqrt(np.mean(r[:n * w].reshape(n, w) ** 2, axis=1))
        bad = np.flatnonzero(rr > 2.0 * noise_rms)
        if bad.size == 0 or (bad[-1] + 1) * w > min(0.25 * r.size, EARLY_S * rate_hz) \
                or (bad[-1] + 1) * w <= cut:
            break
        cut = (bad[-1] + 1) * w
        poles = fit["poles"]
    details["model"] = model
    details["fit_start"] = start + cut
    out = []
    for i in np.argsort(np.abs(fit["poles"])):
        f, fsd, zeta, zsd = pole_to_modal(fit["poles"][i], fit["covs"][i])
        snr = fit["amplitude"][i] / np.maximum(fit["amplitude_sd"][i], 1e-300)
        seed = seeds[i]
        # significant, physical, resolved (SDs below 2 % and below zeta) and where its
        # stabilised seed was (a pole that wandered off it fits something else)
        if not (np.max(snr) > SIGNIFICANCE and 0 < zeta <= MAX_ZETA
                and f_range[0] <= f <= f_range[1] and np.isfinite(fsd + zsd)
                and fsd < 0.02 * f and zsd < zeta
                and abs(f / seed["frequency_hz"] - 1) < 0.02
                and 1 / 3 < zeta / seed["damping_ratio"] < 3):
            continue
        # the SDs: the fit's (noise) and the seed's spread over the stable model orders
        # (model error: what the fit leaves out, as modes above the band)
        out.append({"frequency_hz": f,
                    "frequency_sd_hz": float(np.hypot(fsd, seed["frequency_spread_hz"])),
                    "damping_ratio": zeta,
                    "damping_sd": float(np.hypot(zsd, seed["damping_spread"])),
                    "amplitude": float(np.max(fit["amplitude"][i])),
                    "shape": fit["coef"][i] + 1j * fit["coef"][i + fit["poles"].size]})
    return out, details


def _principal_model(fit: dict, x: np.ndarray, good: np.ndarray, rate_hz: float
                     ) -> np.ndarray:
    """The fitted decay (its poles) along the principal direction x, for plots and the
    misfit check."""
    tt = np.arange(x.size) / rate_hz
    phi, *_ = _basis(fit["poles"].real, fit["poles"].imag, tt)
    coef = np.linalg.lstsq(phi[good], x[good], rcond=None)[0]
    return phi @ coef
