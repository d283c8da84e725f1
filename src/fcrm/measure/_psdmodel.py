"""The modal model of a Klipper resonance PSD and its least-squares fit on log PSD.

What the sensor measures. Klipper's TEST_RESONANCES commands the carriage (the belt's end at
the stepper) through a chirp: its acceleration a_b(t), a square wave of amplitude
accel_per_hz x f swept in f. The tool head is base-driven through the belts and the frame;
with real (proportionally damped) modes k of natural frequency f_k and damping ratio zeta_k,
the absolute acceleration vector at the sensor is

    a(f) = a_b(f) [d + sum_k c_k g_k(f)],     g_k(f) = r^2 / (1 - r^2 + 2 i zeta_k r),

r = f / f_k: d is the direction of the commanded motion (the sensor's axes, turned or not) and
c_k (real 3-vectors) the modes' participation times their shapes at the sensor (the relative
acceleration of a base-driven mode; for one mode along d with c = d this is the acceleration
transmissibility (1 + 2 i zeta r) / (1 - r^2 + 2 i zeta r)). The excitation's PSD B(f) is
smooth inside the sweep (Klipper: ~f^2) and falls off a cliff above its end. The sum of the
three channels, psd_xyz, is the squared length of a(f): it does not depend on how the sensor
is turned, and cross-axis leakage (a small linear mixing) barely changes it. So the model of
the channel sum is

    S(f) = B(f) |d + sum_k c_k g_k(f)|^2 + nu(f),   log B quadratic in log f,
                                                     log nu linear in f (a non-white floor),

with the gauge fixed by the rotation invariance: d = (1, 0, 0), c_1 = (c, c', 0). Welch's
estimate is S seen through the Kaiser window's kernel |W|^2 (a fine grid of 1/_SUB bin,
convolved, sampled at the bins); the fit minimises the log residuals (a Welch PSD's relative
error is the same at every level). Each mode is parametrised by log f_k and log(zeta_k f_k),
its half-power half-width [Hz], bounded below by one fine-grid step (a narrower peak would be
sampled too coarsely; seen through the kernel it looks the same: such a peak's damping is
reported as unresolved, fcrm.measure._psdorder).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from scipy.optimize import least_squares

SUB = 4  # fine-grid points per bin
HALF = 6  # kernel half-width [bins]: its sidelobes beyond are below -90 dB
N_BACK = 5  # b0, b1, b2 (log B), n0, n1 (log nu)
FTOL = 1e-8  # least_squares' ftol and xtol (the mode list must not depend on them)
MAX_NFEV = 100  # the fits creep along a flat valley beyond: frequencies move < 0.1 SD


@lru_cache(maxsize=4)
def kaiser_kernel(beta: float = 6.0, segment: int = 2048) -> np.ndarray:
    """|W(d)|^2 of a Kaiser window on d = -HALF .. HALF bins (step 1/SUB), unit sum. In bin
    units it barely depends on the segment length."""
    w = np.kaiser(segment, beta)
    d = np.arange(-HALF * SUB, HALF * SUB + 1) / SUB
    k = np.abs(np.exp(-2j * np.pi * np.outer(d, np.arange(segment)) / segment) @ w) ** 2
    k = k / k.sum()
    k.flags.writeable = False
    return k


class SmearedModel:
    """S(f) of the module docstring on bins fb [Hz] (spacing df), smeared by the kernel."""

    def __init__(self, fb: np.ndarray, df: float, kernel: np.ndarray) -> None:
        self.fb, self.df = fb, df
        nf = (fb.size - 1) * SUB + 2 * HALF * SUB + 1
        fine = fb[0] - HALF * df + np.arange(nf) * df / SUB
        self.f = np.abs(fine)  # a one-sided PSD mirrors the bins below 0 Hz
        self.kernel = kernel
        self.fref = float(np.sqrt(max(fb[0], df) * fb[-1]))
        self.L = 0.5 * np.log((self.f**2 + df**2) / self.fref**2)
        self.u = (self.f - 0.5 * (fb[0] + fb[-1])) / max(fb[-1] - fb[0], df)

    @staticmethod
    def amp_index(k: int) -> list[tuple[int, int]]:
        """(mode, component) of the free amplitudes (the gauge: c_1 has no third component)."""
        return [(m, j) for m in range(k) for j in range(3) if not (m == 0 and j == 2)]

    def unpack(self, th: np.ndarray, k: int):
        fk = np.exp(th[N_BACK:N_BACK + 2 * k:2])
        zk = np.exp(th[N_BACK + 1:N_BACK + 2 * k:2]) / fk
        c = np.zeros((k, 3))
        for v, (m, j) in zip(th[N_BACK + 2 * k:], self.amp_index(k), strict=True):
            c[m, j] = v
        return fk, zk, c

    def pack(self, th: np.ndarray, fk: np.ndarray, zk: np.ndarray, c: np.ndarray) -> np.ndarray:
        """Parameters from the background part of th and modes fk [Hz], zk, c (k x 3); c is
        turned about d (which leaves S unchanged) so that c_1 has no third component."""
        c = np.array(c, float).reshape(-1, 3)
        if c.shape[0] and c[0, 2] != 0.0:
            a = np.arctan2(c[0, 2], c[0, 1])
            rot = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
            c[:, 1:] = c[:, 1:] @ rot
            c[0, 2] = 0.0
        modes = np.column_stack([np.log(fk), np.log(zk * fk)]).ravel()
        amps = [c[m, j] for m, j in self.amp_index(c.shape[0])]
        return np.concatenate([th[:N_BACK], modes, amps])

    def fine(self, th: np.ndarray, k: int, jac: bool = False):
        """Model on the fine grid and (jac) its derivatives (fine points x parameters)."""
        fk, zk, c = self.unpack(th, k)
        L, u = self.L, self.u
        B = np.exp(th[0] + th[1] * L + th[2] * L**2)
        nu = np.exp(th[3] + th[4] * u)
        r = self.f[None, :] / fk[:, None]
        D = 1.0 - r**2 + 2j * zk[:, None] * r
        g = r**2 / D
        v = np.zeros((3, self.f.size), complex)
        v[0] = 1.0
        v += c.T @ g
        s = np.sum(np.abs(v) ** 2, axis=0)
        m = B * s + nu
        if not jac:
            return m
        cols = [B * s, B * s * L, B * s * L**2, nu, nu * u]
        w = c @ np.conj(v)  # (k, fine): sum_j conj(v_j) c_kj
        dg_dlf = -2 * r**2 * (1 + 1j * zk[:, None] * r) / D**2
        dg_dlz = -2j * zk[:, None] * r**3 / D**2
        for q in range(k):  # d/dlog f at fixed zeta f = d/dlog f - d/dlog zeta
            cols.append(2 * B * np.real(w[q] * (dg_dlf[q] - dg_dlz[q])))
            cols.append(2 * B * np.real(w[q] * dg_dlz[q]))
        for q, j in self.amp_index(k):
            cols.append(2 * B * np.real(np.conj(v[j]) * g[q]))
        return m, np.column_stack(cols)

    def smear(self, m: np.ndarray) -> np.ndarray:
        """Fine-grid values m (fine points [x columns]) seen through the kernel at the bins.
        (einsum's own loops: BLAS threads cost more than these small products.)"""
        win = np.lib.stride_tricks.sliding_window_view(m, self.kernel.size, axis=0)[::SUB]
        return np.einsum("i...j,j->i...", win, self.kernel)

    def psd(self, th: np.ndarray, k: int) -> np.ndarray:
        """The smeared model at the bins [(m/s^2)^2/Hz]."""
        return self.smear(self.fine(th, k))


def fit(model: SmearedModel, lp: np.ndarray, th0: np.ndarray, k: int,
        f_range: tuple[float, float]):
    """Least squares of log(model) - lp from th0 with k modes in f_range [Hz] (half-power
    half-width zeta f from one fine-grid step to 0.6 f_range[1]); the scipy result, or None
    when it fails."""
    lo = np.full(th0.size, -np.inf)
    hi = np.full(th0.size, np.inf)
    lo[N_BACK:N_BACK + 2 * k:2] = np.log(f_range[0])
    hi[N_BACK:N_BACK + 2 * k:2] = np.log(f_range[1])
    lo[N_BACK + 1:N_BACK + 2 * k:2] = np.log(model.df / SUB)
    hi[N_BACK + 1:N_BACK + 2 * k:2] = np.log(0.6 * f_range[1])
    x0 = np.clip(th0, lo + 1e-9, hi - 1e-9)

    def res(th):
        p = model.psd(th, k)
        return np.log(np.maximum(p, 1e-300)) - lp

    def jac(th):
        m, dm = model.fine(th, k, jac=True)
        return model.smear(dm) / np.maximum(model.smear(m), 1e-300)[:, None]

    with np.errstate(all="ignore"):
        try:
            sol = least_squares(res, x0, jac=jac, bounds=(lo, hi), method="trf",
                                x_scale="jac", xtol=FTOL, ftol=FTOL, max_nfev=MAX_NFEV)
        except (ValueError, np.linalg.LinAlgError):
            return None
    return sol if np.isfinite(sol.cost) else None
