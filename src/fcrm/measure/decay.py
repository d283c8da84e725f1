"""Free-decay (tap test) identification: ESPRIT poles, refined by a least-squares fit of a
sum of damped sinusoids to the decay; standard deviations from the fit's covariance."""

from __future__ import annotations

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view
from scipy.optimize import least_squares

from fcrm.measure._stats import correlation_inflation

MAX_ZETA = 0.3  # a pole more damped than this is not taken for an arm mode


def esprit_poles(x: np.ndarray, rate_hz: float, rows: int, max_order: int = 60) -> np.ndarray:
    """Continuous-time poles s [1/s] (Im s > 0) of the damped exponentials in x, by ESPRIT on
    the Hankel matrix with `rows` rows; the order is the number of singular values standing
    clear (x 4) of the noise floor (their median over the lower half)."""
    rows = int(min(rows, x.size // 3))
    h = sliding_window_view(x, rows)  # (K, rows): row-shifted copies of x
    # every column early on (short-lived high modes live there), every 4th later
    dense = min(h.shape[0], 4000)
    cols = np.concatenate([np.arange(dense), np.arange(dense, h.shape[0], 4)])
    hs = h[cols]
    gram = hs.T @ hs
    val, vec = np.linalg.eigh(gram)
    val, vec = val[::-1], vec[:, ::-1]
    sv = np.sqrt(np.maximum(val, 0.0))
    floor = np.median(sv[rows // 2:])
    order = int(min(max_order, rows - 2, max(2, np.sum(sv > 4.0 * floor))))
    u = vec[:, :order]
    phi = np.linalg.lstsq(u[:-1], u[1:], rcond=None)[0]
    z = np.linalg.eigvals(phi)
    z = z[(np.abs(z) > 1e-12)]
    s = np.log(z.astype(complex)) * rate_hz
    return s[s.imag > 0]


def _design(s_re: np.ndarray, s_im: np.ndarray, t: np.ndarray) -> np.ndarray:
    e = np.exp(np.outer(t, s_re))
    return np.hstack([e * np.cos(np.outer(t, s_im)), e * np.sin(np.outer(t, s_im))])


def fit_decay(x: np.ndarray, rate_hz: float, poles: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Least-squares fit of y(t) = sum_k exp(sigma_k t) (a_k cos w_k t + b_k sin w_k t).

    Returns (poles s_k [1/s], their 2 x 2 covariances of (Re s, Im s) [1/s^2], amplitudes
    |a + i b| [units of x], amplitude SDs, the fitted y [units of x]).
    """
    t = np.arange(x.size) / rate_hz
    k = poles.size
    scale = np.abs(poles)  # parameters O(1): Re s / |s|, Im s / |s|
    lin = np.linalg.lstsq(_design(poles.real, poles.imag, t), x, rcond=None)[0]
    p0 = np.concatenate([poles.real / scale, poles.imag / scale, lin])

    def model_parts(p):
        sr, si = p[:k] * scale, p[k:2 * k] * scale
        a, b = p[2 * k:3 * k], p[3 * k:]
        e = np.exp(np.outer(t, sr))
        c, s = np.cos(np.outer(t, si)), np.sin(np.outer(t, si))
        return sr, si, a, b, e, c, s

    def resid(p):
        _, _, a, b, e, c, s = model_parts(p)
        return (e * (a * c + b * s)).sum(axis=1) - x

    def jac(p):
        _, _, a, b, e, c, s = model_parts(p)
        tt = t[:, None]
        d_sr = tt * e * (a * c + b * s) * scale
        d_si = tt * e * (-a * s + b * c) * scale
        return np.hstack([d_sr, d_si, e * c, e * s])

    sol = least_squares(resid, p0, jac=jac, method="lm", xtol=1e-12, ftol=1e-12)
    m = x.size - sol.x.size
    s2 = 2 * sol.cost / max(m, 1)
    jj = sol.jac.T @ sol.jac
    cov = s2 * np.linalg.pinv(jj) * correlation_inflation(sol.fun)
    sr, si = sol.x[:k] * scale, sol.x[k:2 * k] * scale
    a, b = sol.x[2 * k:3 * k], sol.x[3 * k:]
    covs = np.empty((k, 2, 2))
    amp_sd = np.empty(k)
    for i in range(k):
        idx = [i, k + i]
        covs[i] = cov[np.ix_(idx, idx)] * np.outer(scale[[i, i]], scale[[i, i]])
        amp = np.hypot(a[i], b[i]) + 1e-300
        g = np.array([a[i], b[i]]) / amp
        ib = [2 * k + i, 3 * k + i]
        amp_sd[i] = float(np.sqrt(max(g @ cov[np.ix_(ib, ib)] @ g, 0.0)))
    return sr + 1j * si, covs, np.hypot(a, b), amp_sd, sol.fun + x


def pole_to_modal(s: complex, cov: np.ndarray) -> tuple[float, float, float, float]:
    """Undamped frequency [Hz] and damping ratio of a pole s = -zeta w + i w sqrt(1 - zeta^2),
    with SDs propagated (first order) from the covariance of (Re s, Im s)."""
    w = abs(s)
    zeta = -s.real / w
    # d|s| / d(re, im) = (re, im) / |s|; d zeta / d(re, im) = (-1/|s| + re^2/|s|^3, re im/|s|^3)
    gw = np.array([s.real, s.imag]) / w
    gz = np.array([-1 / w + s.real**2 / w**3, s.real * s.imag / w**3])
    return (w / (2 * np.pi), float(np.sqrt(max(gw @ cov @ gw, 0.0))) / (2 * np.pi),
            float(zeta), float(np.sqrt(max(gz @ cov @ gz, 0.0))))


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


def identify_decay(x: np.ndarray, rate_hz: float, start: int, f_range: tuple[float, float],
                   noise_rms: float) -> tuple[list[dict], np.ndarray, int]:
    """Modes of a free decay x[start:]: ESPRIT, least-squares refinement, significance.

    Returns one dict per significant mode in f_range [Hz] (frequency_hz, frequency_sd_hz,
    damping_ratio, damping_sd, amplitude [units of x]), ascending in frequency, the
    fitted decay (all poles) and the sample it starts at (after any misfit trimmed).
    """
    seg = x[start:]
    seg = seg[:decay_end(seg, rate_hz, noise_rms)]
    # rows spanning ~2 periods of 40 Hz: ESPRIT only seeds the least-squares fit, which
    # converges from these estimates for the low modes too (and eigh stays small)
    rows = int(np.clip(2.0 * rate_hz / max(f_range[0], 1e-3), 64, 256))
    w = max(8, int(0.005 * rate_hz))
    poles = esprit_poles(seg, rate_hz, rows)
    zeta = -poles.real / np.abs(poles)
    poles = poles[(zeta > 0) & (zeta < MAX_ZETA) & (poles.imag > 2 * np.pi * 0.2)
                  & (poles.imag < np.pi * rate_hz * 0.95)]
    if poles.size == 0:
        return [], np.zeros(0), start
    for _ in range(3):
        s, covs, amp, amp_sd, fitted = fit_decay(seg, rate_hz, poles)
        # high modes ESPRIT missed live a few ms after the tap: where the misfit exceeds the
        # noise (5 ms windows, 2x noise rms) only early on, drop that start and refit with
        # the poles still above the noise there
        r = seg - fitted
        n = r.size // w
        rr = np.sqrt(np.mean(r[:n * w].reshape(n, w) ** 2, axis=1))
        bad = np.flatnonzero(rr > 2.0 * noise_rms)
        if bad.size == 0 or (bad[-1] + 1) * w > 0.25 * seg.size:
            break
        cut = (bad[-1] + 1) * w
        seg, start = seg[cut:], start + cut
        alive = amp * np.exp(s.real * cut / rate_hz) > noise_rms
        if not alive.any():
            return [], np.zeros(0), start
        poles = s[alive]
    out = []
    for i in np.argsort(np.abs(s)):
        f, fsd, z, zsd = pole_to_modal(s[i], covs[i])
        # significant: amplitude well above its SD, a physical damping ratio, in range
        if not (amp[i] > 10 * amp_sd[i] and 0 < z < MAX_ZETA and f_range[0] <= f <= f_range[1]):
            continue
        out.append({"frequency_hz": f, "frequency_sd_hz": fsd, "damping_ratio": z,
                    "damping_sd": zsd, "amplitude": float(amp[i])})
    return out, fitted, start
