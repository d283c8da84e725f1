"""The modal model of a Klipper resonance PSD fitted to the channels jointly.

The channel sum psd_xyz loses the separation of modes that move the tool head in different
directions: two modes close in frequency seen in different channels merge into one broad hump
in the sum. Each channel j sees one component of the acceleration vector of fcrm.measure.
_psdmodel in the sensor's (possibly turned) axes,

    S_j(f) = B(f) (d_j + sum_k c_jk g_k(f))^2 + nu_j(f),

with the poles (f_k, zeta_k) and the excitation B shared by the channels and real
amplitudes d_j, c_jk per channel (the sensor's rotation and cross-axis leakage, a real linear
mixing, are absorbed in them). The scale of B is fixed by d = 1 in the reference channel (the
one with the most power below the band's first fifth). Each channel's noise floor nu_j is
log-linear in f. Channels that carry only noise (their PSD within NOISE_DB of their own floor
everywhere, or more than WEAK_DB below the strongest channel's peak) are left out.
The fit minimises the log residuals of all channels (a Welch bin's relative error is the same
at every level), the model smeared by the Welch window's kernel as in _psdmodel.

Status: not used by identify_psd_record yet. On the shared real X record the joint fit's order
search explains the x channel's 58 Hz peak and the z channel's 69 Hz peak by one pole at
62-63 Hz (zeta 0.15-0.19, the x amplitude negative, i.e. interfering with the direct term),
and a start from two poles at 58 and 69 Hz drifts to degenerate terms (fits not converged in
MAX_NFEV); on the real Y record with B_CURVATURE = 0.05 the search stops at no mode.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import least_squares

from fcrm.measure._psdmodel import SUB, SmearedModel

N_SHARED = 3  # b0, b1, b2 of log B
WEAK_DB = 25.0  # a channel whose peak is this far below the strongest channel's is left out
NOISE_DB = 6.0  # ... or whose PSD never rises this far above its own floor (5th percentile)
B_CURVATURE = np.inf  # bound of log B's curvature in log f (0.05: B cannot form a hump itself)
FTOL = 1e-8
MAX_NFEV = 100


def signal_columns(p: np.ndarray) -> list[int]:
    """Indices of the channels (columns of p, bins x channels) that carry signal (module
    docstring); the levels are 3-bin averages."""
    sm = np.array([np.convolve(c, np.ones(3) / 3, mode="same") for c in p.T])
    lg = 10 * np.log10(np.maximum(sm, 1e-300))
    top = lg[:, 1:-1].max(axis=1)
    floor = np.percentile(lg[:, 1:-1], 5, axis=1)
    ok = [j for j in range(p.shape[1])
          if top[j] >= top.max() - WEAK_DB and top[j] - floor[j] >= NOISE_DB]
    return ok or [int(np.argmax(top))]


class JointModel(SmearedModel):
    """S_j(f) of the module docstring for the channels (columns) of the data on bins fb."""

    def __init__(self, fb: np.ndarray, df: float, kernel: np.ndarray, m: int, ref: int) -> None:
        super().__init__(fb, df, kernel)
        self.m, self.ref = m, ref

    def n_back(self) -> int:
        return N_SHARED + 2 * self.m

    def unpack(self, th: np.ndarray, k: int):
        nb, m = self.n_back(), self.m
        fk = np.exp(th[nb:nb + 2 * k:2])
        zk = np.exp(th[nb + 1:nb + 2 * k:2]) / fk
        d = np.insert(th[nb + 2 * k:nb + 2 * k + m - 1], self.ref, 1.0)
        c = th[nb + 2 * k + m - 1:].reshape(k, m)
        return fk, zk, d, c

    def pack(self, th: np.ndarray, fk: np.ndarray, zk: np.ndarray, d: np.ndarray,
             c: np.ndarray) -> np.ndarray:
        modes = np.column_stack([np.log(fk), np.log(zk * fk)]).ravel()
        return np.concatenate([th[:self.n_back()], modes, np.delete(d, self.ref),
                               np.asarray(c, float).ravel()])

    def fine(self, th: np.ndarray, k: int, jac: bool = False):
        """Model on the fine grid (fine points x channels) and (jac) its derivatives
        (fine points x channels x parameters)."""
        fk, zk, d, c = self.unpack(th, k)
        L, u, m = self.L, self.u, self.m
        B = np.exp(th[0] + th[1] * L + th[2] * L**2)
        n0 = th[N_SHARED:N_SHARED + 2 * m:2]
        n1 = th[N_SHARED + 1:N_SHARED + 2 * m:2]
        nu = np.exp(n0[None, :] + u[:, None] * n1[None, :])
        r = self.f[None, :] / fk[:, None]
        D = 1.0 - r**2 + 2j * zk[:, None] * r
        g = r**2 / D  # (k, fine)
        v = d[None, :] + g.T @ c  # (fine, m)
        s = np.abs(v) ** 2
        mod = B[:, None] * s + nu
        if not jac:
            return mod
        nf = self.f.size
        P = th.size
        J = np.zeros((nf, m, P))
        Bs = B[:, None] * s
        J[:, :, 0], J[:, :, 1], J[:, :, 2] = Bs, Bs * L[:, None], Bs * L[:, None] ** 2
        for j in range(m):
            J[:, j, N_SHARED + 2 * j] = nu[:, j]
            J[:, j, N_SHARED + 2 * j + 1] = nu[:, j] * u
        nb = self.n_back()
        cv = np.conj(v)  # (fine, m)
        dg_dlf = -2 * r**2 * (1 + 1j * zk[:, None] * r) / D**2
        dg_dlz = -2j * zk[:, None] * r**3 / D**2
        for q in range(k):  # d/dlog f at fixed zeta f = d/dlog f - d/dlog zeta
            w = cv * c[q][None, :]
            J[:, :, nb + 2 * q] = 2 * B[:, None] * np.real(w * (dg_dlf[q] - dg_dlz[q])[:, None])
            J[:, :, nb + 2 * q + 1] = 2 * B[:, None] * np.real(w * dg_dlz[q][:, None])
        i = nb + 2 * k
        for j in range(m):
            if j == self.ref:
                continue
            J[:, j, i] = 2 * B * np.real(cv[:, j])
            i += 1
        for q in range(k):
            for j in range(m):
                J[:, j, i] = 2 * B * np.real(cv[:, j] * g[q])
                i += 1
        return mod, J

    def psd(self, th: np.ndarray, k: int) -> np.ndarray:
        """The smeared model at the bins (bins x channels) [(m/s^2)^2/Hz]."""
        return self.smear(self.fine(th, k))


def bounds(model: JointModel, size: int, k: int, f_range: tuple[float, float]):
    """Bounds of the parameters: modes in f_range [Hz], half-power half-width zeta f from one
    fine-grid step to 0.6 f_range[1]."""
    nb = model.n_back()
    lo = np.full(size, -np.inf)
    hi = np.full(size, np.inf)
    lo[2], hi[2] = -B_CURVATURE, B_CURVATURE
    lo[nb:nb + 2 * k:2] = np.log(f_range[0])
    hi[nb:nb + 2 * k:2] = np.log(f_range[1])
    lo[nb + 1:nb + 2 * k:2] = np.log(model.df / SUB)
    hi[nb + 1:nb + 2 * k:2] = np.log(0.6 * f_range[1])
    return lo, hi


def fit_joint(model: JointModel, lp: np.ndarray, th0: np.ndarray, k: int,
              f_range: tuple[float, float]):
    """Least squares of log(model) - lp (bins x channels; residuals channel by channel) from
    th0 with k modes; the scipy result (fun, jac channel-major), or None when it fails."""
    lo, hi = bounds(model, th0.size, k, f_range)
    x0 = np.clip(th0, lo + 1e-9, hi - 1e-9)

    def res(th):
        p = model.psd(th, k)
        return (np.log(np.maximum(p, 1e-300)) - lp).T.ravel()

    def jac(th):
        mod, dm = model.fine(th, k, jac=True)
        J = model.smear(dm) / np.maximum(model.smear(mod), 1e-300)[:, :, None]
        return J.transpose(1, 0, 2).reshape(-1, th.size)

    with np.errstate(all="ignore"):
        try:
            sol = least_squares(res, x0, jac=jac, bounds=(lo, hi), method="trf",
                                x_scale="jac", xtol=FTOL, ftol=FTOL, max_nfev=MAX_NFEV)
        except (ValueError, np.linalg.LinAlgError):
            return None
    return sol if np.isfinite(sol.cost) else None
