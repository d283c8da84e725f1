"""Compiled monodromy kernels: fixed-step Taylor series of the linear second-order system.

In coordinates where the mass matrix is the identity the linearised model is

    r'' + D r' + Kt r - e(t) Gt r = 0,   e(t) = s * sum_m amp_m cos(omega_m t + phase_m),

with s a per-lane scale (the a0 of a chart column). Over one step [t0, t0 + h] the fundamental
matrix is expanded as r(t0 + u h) = sum_k Q_k u^k (coefficients scaled by h^k), so

    (k+2)(k+1) Q_{k+2} = -h (k+1) D Q_{k+1} + h^2 (-Kt Q_k + sum_j E_j Gt Q_{k-j}),

where E_j are the scaled Taylor coefficients of e(t0 + u h). The recursion is exact for the
linear system; only the truncation at `order` and round-off remain. Lanes (columns of a0 for one
excitation period) share the step size and the excitation phase, so the innermost loops run over
(column, lane) pairs contiguously and vectorise.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import njit, prange

_FM = {"contract"}  # FMA contraction only: keeps IEEE NaN/inf semantics for divergence checks


@njit(cache=True, fastmath=_FM)
def _unit(kt, dt, gt, kdiag, ddiag, period, nsteps, order, jmax,
          hfreq, hamp, hphase, scales, out):
    """Monodromy (L, 2N, 2N) of one excitation period for L lane scales, written into out."""
    n = kt.shape[0]
    nl = scales.shape[0]
    w_ = 2 * n * nl
    h = period / nsteps
    q = np.zeros((order + 1, n, w_))
    psi = np.zeros((order + 1, n, w_))
    ecoef = np.zeros((jmax + 1, w_))
    ebase = np.zeros(jmax + 1)
    lane_scale = np.empty(w_)
    for w in range(w_):
        lane_scale[w] = scales[w % nl]
    kd = np.empty(n)
    dd = np.empty(n)
    for i in range(n):
        kd[i] = kt[i, i]
        dd[i] = dt[i, i]
    for i in range(n):
        for l in range(nl):
            q[0, i, i * nl + l] = 1.0
            q[1, i, (i + n) * nl + l] = h
    nh = hfreq.shape[0]
    for step in range(nsteps):
        t0 = step * h
        for j in range(jmax + 1):
            ebase[j] = 0.0
        for m in range(nh):
            th = hfreq[m] * t0 + hphase[m]
            c = math.cos(th)
            s = math.sin(th)
            x = hfreq[m] * h
            fac = hamp[m]
            for j in range(jmax + 1):
                r = j & 3
                v = c if r == 0 else (-s if r == 1 else (-c if r == 2 else s))
                ebase[j] += fac * v
                fac *= x / (j + 1)
        for j in range(jmax + 1):
            for w in range(w_):
                ecoef[j, w] = ebase[j] * lane_scale[w]
        for k in range(order - 1):
            # psi_k = Gt q_k
            for i in range(n):
                for w in range(w_):
                    psi[k, i, w] = 0.0
                for m in range(n):
                    g = gt[i, m]
                    if g != 0.0:
                        for w in range(w_):
                            psi[k, i, w] += g * q[k, m, w]
            c1 = -h / (k + 2)
            c2 = h * h / ((k + 2) * (k + 1))
            jm = min(k, jmax)
            for i in range(n):
                dst = q[k + 2, i]
                if kdiag:
                    a = -kd[i]
                    for w in range(w_):
                        dst[w] = a * q[k, i, w]
                else:
                    for w in range(w_):
                        dst[w] = 0.0
                    for m in range(n):
                        a = -kt[i, m]
                        for w in range(w_):
                            dst[w] += a * q[k, m, w]
                for j in range(jm + 1):
                    for w in range(w_):
                        dst[w] += ecoef[j, w] * psi[k - j, i, w]
                for w in range(w_):
                    dst[w] *= c2
                if ddiag:
                    a = c1 * dd[i]
                    for w in range(w_):
                        dst[w] += a * q[k + 1, i, w]
                else:
                    for m in range(n):
                        a = c1 * dt[i, m]
                        for w in range(w_):
                            dst[w] += a * q[k + 1, m, w]
        # r(t0 + h) = sum_k Q_k ; h r'(t0 + h) = sum_k k Q_k
        for i in range(n):
            for w in range(w_):
                q[0, i, w] += q[1, i, w]
        for k in range(2, order + 1):
            for i in range(n):
                for w in range(w_):
                    q[0, i, w] += q[k, i, w]
                    q[1, i, w] += k * q[k, i, w]
    for l in range(nl):
        for i in range(n):
            for c in range(2 * n):
                out[l, i, c] = q[0, i, c * nl + l]
                out[l, n + i, c] = q[1, i, c * nl + l] / h


@njit(cache=True)
def _max_abs_eig(mono):
    m = mono.shape[0]
    for i in range(m):
        for j in range(m):
            if not np.isfinite(mono[i, j]):
                return np.inf  # overflowed within one period: unbounded
    ev = np.linalg.eigvals(mono.astype(np.complex128))
    best = 0.0
    for v in ev:
        a = abs(v)
        if a > best:
            best = a
    return best


@njit(cache=True, parallel=True)
def batch_max_multiplier(kt, dt, gt, kdiag, ddiag, periods, nsteps, jmax, hfreq, hamp, hphase,
                         scales, unit_row, unit_lane0, lanes, order, keep, mono_out):
    """Largest |Floquet multiplier| for every (row, lane): rows share a period and harmonics.

    scales: (P, LP) with LP a multiple of `lanes`; units (row, first lane) are processed in the
    given order (callers sort them by cost). keep: also write monodromies to mono_out.
    """
    n = kt.shape[0]
    res = np.empty(scales.shape)
    for u in prange(unit_row.shape[0]):
        r = unit_row[u]
        l0 = unit_lane0[u]
        out = np.empty((lanes, 2 * n, 2 * n))
        _unit(kt, dt, gt, kdiag, ddiag, periods[r], nsteps[r], order, jmax[r],
              hfreq[r], hamp[r], hphase[r], scales[r, l0:l0 + lanes], out)
        for l in range(lanes):
            res[r, l0 + l] = _max_abs_eig(out[l])
            if keep:
                mono_out[r, l0 + l] = out[l]
    return res


def set_chunksize(n: int) -> int:
    """Dynamic scheduling granularity of the prange loops (returns the previous value)."""
    return numba.set_parallel_chunksize(n)
