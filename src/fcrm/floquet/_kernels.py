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

Two paths use the recursion: per lane (batch_max_multiplier), and per Omega row for the
coefficients of the propagator as a polynomial in s (batch_poly_coefficients, then
batch_poly_max_multiplier: Horner per lane, products of sub-interval propagators, the lanes'
eigenvalues together). Eigenvalue kernels: fcrm.floquet._eig.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import njit, prange

from fcrm.floquet._eig import batch_radius, spectral_radius

_FM = {"contract"}  # FMA contraction only: keeps IEEE NaN/inf semantics for divergence checks
__all__ = ["batch_max_multiplier", "batch_poly_coefficients", "batch_poly_max_multiplier",
           "batch_radius", "set_chunksize", "spectral_radius"]


@njit(cache=True, fastmath=_FM)
def _excitation_series(hfreq, hamp, hphase, t, h, jmax, ebase):
    """Scaled Taylor coefficients ebase[j] = h^j e^(j)(t) / j! of the unit-scale excitation
    e(t) = sum_m hamp_m cos(hfreq_m t + hphase_m), j <= jmax (the rest of ebase is zeroed)."""
    for j in range(ebase.shape[0]):
        ebase[j] = 0.0
    for m in range(hfreq.shape[0]):
        th = hfreq[m] * t + hphase[m]
        c = math.cos(th)
        s = math.sin(th)
        x = hfreq[m] * h
        fac = hamp[m]
        for j in range(jmax + 1):
            r = j & 3
            v = c if r == 0 else (-s if r == 1 else (-c if r == 2 else s))
            ebase[j] += fac * v
            fac *= x / (j + 1)


# Steps of the recursion shared by the per-lane and the amplitude-polynomial kernels (inlined:
# each kernel's loop nest stays one compiled body).


@njit(cache=True, fastmath=_FM, inline="always")
def _pump(gt, qk, pk, i):
    """pk = (Gt qk)_i, two columns of Gt per pass (register reuse of pk)."""
    n = gt.shape[0]
    g0 = gt[i, 0]
    q0 = qk[0]
    for w in range(pk.shape[0]):
        pk[w] = g0 * q0[w]
    for m in range(1, n - 1, 2):
        g0 = gt[i, m]
        g1 = gt[i, m + 1]
        q0 = qk[m]
        q1 = qk[m + 1]
        for w in range(pk.shape[0]):
            pk[w] += g0 * q0[w] + g1 * q1[w]
    if n % 2 == 0 and n > 1:
        g0 = gt[i, n - 1]
        q0 = qk[n - 1]
        for w in range(pk.shape[0]):
            pk[w] += g0 * q0[w]


@njit(cache=True, fastmath=_FM, inline="always")
def _coupling_terms(psi, k, i, jm, ebase, c2, dst, shift):
    """dst[w + shift] += c2 sum_{1 <= j <= jm} ebase[j] psi[k - j, i, w], four terms per pass
    (missing terms weigh 0; ebase holds at least jm + 4 entries)."""
    for j in range(1, jm + 1, 4):
        e0 = c2 * ebase[j]
        e1 = c2 * ebase[j + 1] if j + 1 <= jm else 0.0
        e2 = c2 * ebase[j + 2] if j + 2 <= jm else 0.0
        e3 = c2 * ebase[j + 3] if j + 3 <= jm else 0.0
        p0 = psi[k - j, i]
        p1 = psi[max(k - j - 1, 0), i]
        p2 = psi[max(k - j - 2, 0), i]
        p3 = psi[max(k - j - 3, 0), i]
        for w in range(psi.shape[2]):
            dst[w + shift] += e0 * p0[w] + e1 * p1[w] + e2 * p2[w] + e3 * p3[w]


@njit(cache=True, fastmath=_FM, inline="always")
def _coupling(psi, k, i, jm, ebase, c2, acc, shift):
    """acc[w + shift] = c2 sum_{j <= jm} ebase[j] psi[k - j, i, w]."""
    e0 = c2 * ebase[0]
    p0 = psi[k, i]
    for w in range(psi.shape[2]):
        acc[w + shift] = e0 * p0[w]
    _coupling_terms(psi, k, i, jm, ebase, c2, acc, shift)


@njit(cache=True, fastmath=_FM, inline="always")
def _taylor_sum(q, order):
    """End of a step: Q_0 = r(t0 + h) = sum_k Q_k, Q_1 = h r'(t0 + h) = sum_k k Q_k."""
    r0 = q[0]
    r1 = q[1]
    for i in range(q.shape[1]):
        for w in range(q.shape[2]):
            r0[i, w] += r1[i, w]
    for k in range(2, order + 1):
        fk = float(k)
        for i in range(q.shape[1]):
            qki = q[k, i]
            a0 = r0[i]
            a1 = r1[i]
            for w in range(q.shape[2]):
                a0[w] += qki[w]
                a1[w] += fk * qki[w]


@njit(cache=True, fastmath=_FM, inline="always")
def _unpack(q, h, stride, out):
    """out[m] = [[r], [r']] of column block m: state column c of Q_0 / Q_1 at c * stride + m."""
    n = q.shape[1]
    for m in range(out.shape[0]):
        for i in range(n):
            for c in range(2 * n):
                out[m, i, c] = q[0, i, c * stride + m]
                out[m, n + i, c] = q[1, i, c * stride + m] / h

@njit(cache=True, fastmath=_FM)
def _unit(kt, dt, gt, kdiag, ddiag, period, nsteps, order, jmax,
          hfreq, hamp, hphase, scales, out):
    """Monodromy (L, 2N, 2N) of one excitation period for L lane scales, written into out."""
    n = kt.shape[0]
    nl = scales.shape[0]
    w_ = 2 * n * nl
    h = period / nsteps
    q = np.zeros((order + 1, n, w_))
    psi = np.zeros((order - 1, n, w_))
    ebase = np.zeros(jmax + 4)
    acc = np.empty(w_)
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
    for step in range(nsteps):
        _excitation_series(hfreq, hamp, hphase, step * h, h, jmax, ebase)
        for k in range(order - 1):
            # psi_k = s Gt q_k: the lane scale once here, so that the coupling's excitation
            # coefficients are scalars
            for i in range(n):
                pk = psi[k, i]
                if n == 1:  # one loop instead of two
                    g = gt[0, 0]
                    q0 = q[k, 0]
                    for w in range(w_):
                        pk[w] = (g * lane_scale[w]) * q0[w]
                else:
                    _pump(gt, q[k], pk, i)
                    for w in range(w_):
                        pk[w] *= lane_scale[w]
            c1 = -h / (k + 2)
            c2 = h * h / ((k + 2) * (k + 1))
            jm = min(k, jmax)
            e0 = c2 * ebase[0]
            for i in range(n):
                p0 = psi[k, i]
                if kdiag and ddiag:
                    # straight into Q_{k+2}: one pass less than through acc
                    dst = q[k + 2, i]
                    a = -kd[i] * c2
                    b = c1 * dd[i]
                    qa = q[k, i]
                    qb = q[k + 1, i]
                    for w in range(w_):
                        dst[w] = a * qa[w] + b * qb[w] + e0 * p0[w]
                    _coupling_terms(psi, k, i, jm, ebase, c2, dst, 0)
                else:
                    _coupling(psi, k, i, jm, ebase, c2, acc, 0)
                    dst = q[k + 2, i]
                    for w in range(w_):
                        dst[w] = acc[w]
                    for m in range(n):
                        a = -kt[i, m] * c2
                        b = c1 * dt[i, m]
                        for w in range(w_):
                            dst[w] += a * q[k, m, w] + b * q[k + 1, m, w]
        _taylor_sum(q, order)
    _unpack(q, h, nl, out)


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
        work = np.empty((2 * n, 2 * n))
        _unit(kt, dt, gt, kdiag, ddiag, periods[r], nsteps[r], order, jmax[r],
              hfreq[r], hamp[r], hphase[r], scales[r, l0:l0 + lanes], out)
        for l in range(lanes):
            res[r, l0 + l] = spectral_radius(out[l], work)
            if keep:
                mono_out[r, l0 + l] = out[l]
    return res


def set_chunksize(n: int) -> int:
    """Dynamic scheduling granularity of the prange loops (returns the previous value)."""
    return numba.set_parallel_chunksize(n)


# ---------------------------------------------------------------------------------------------
# Amplitude-polynomial propagators: within one Omega row every a0 lane sees the same excitation
# shape, so the propagator over a sub-interval is an entire function of the scale s,
# Phi_c(s) = sum_m s^m P_c,m. The coefficients are computed once per row by the same Taylor
# recursion (the coupling term raises the power m by one instead of multiplying by s); each lane
# then costs a Horner evaluation per sub-interval, a small matrix product and the eigenvalues.


@njit(cache=True, fastmath=_FM)
def _poly_interval(kt, dt, gt, kdiag, ddiag, t0, h, nsteps, order, jmax, hfreq, hamp, hphase,
                   npow, out):
    """Coefficients out (npow, 2N, 2N) of the propagator over [t0, t0 + nsteps h] in powers of
    the amplitude scale, truncated after npow terms (the caller checks the tail)."""
    n = kt.shape[0]
    w_ = 2 * n * npow
    q = np.zeros((order + 1, n, w_))
    psi = np.zeros((order - 1, n, w_))
    ebase = np.zeros(jmax + 4)
    acc = np.empty(w_ + 1)
    kd = np.empty(n)
    dd = np.empty(n)
    for i in range(n):
        kd[i] = kt[i, i]
        dd[i] = dt[i, i]
        q[0, i, i * npow] = 1.0
        q[1, i, (i + n) * npow] = h
    for step in range(nsteps):
        _excitation_series(hfreq, hamp, hphase, t0 + step * h, h, jmax, ebase)
        for k in range(order - 1):
            for i in range(n):
                _pump(gt, q[k], psi[k, i], i)
            c1 = -h / (k + 2)
            c2 = h * h / ((k + 2) * (k + 1))
            jm = min(k, jmax)
            for i in range(n):
                # the coupling raises the power by one (shift 1): power 0 receives nothing,
                # the top power falls off (tail-checked)
                _coupling(psi, k, i, jm, ebase, c2, acc, 1)
                for cc in range(2 * n):
                    acc[cc * npow] = 0.0
                # Q_{k+2} written here, not through a helper (that made this kernel 25 % slower)
                dst = q[k + 2, i]
                if kdiag and ddiag:
                    a = -kd[i] * c2
                    b = c1 * dd[i]
                    qa = q[k, i]
                    qb = q[k + 1, i]
                    for w in range(w_):
                        dst[w] = a * qa[w] + b * qb[w] + acc[w]
                else:
                    for w in range(w_):
                        dst[w] = acc[w]
                    for m in range(n):
                        a = -kt[i, m] * c2
                        b = c1 * dt[i, m]
                        qa = q[k, m]
                        qb = q[k + 1, m]
                        for w in range(w_):
                            dst[w] += a * qa[w] + b * qb[w]
        _taylor_sum(q, order)
    _unpack(q, h, npow, out[:npow])  # powers npow.. stay zero


@njit(cache=True, parallel=True)
def batch_poly_coefficients(kt, dt, gt, kdiag, ddiag, t0, h, nsteps, jmax, hfreq, hamp, hphase,
                            order, npmax, npow, units):
    """Propagator coefficients (I, npmax, 2N, 2N) of I sub-intervals (start t0, step h, nsteps
    steps, excitation rows hfreq/hamp/hphase, npow[i] powers; the rest are zero), processed
    in the order `units`."""
    n = kt.shape[0]
    out = np.zeros((t0.shape[0], npmax, 2 * n, 2 * n))
    for u in prange(units.shape[0]):
        i = units[u]
        _poly_interval(kt, dt, gt, kdiag, ddiag, t0[i], h[i], nsteps[i], order, jmax[i],
                       hfreq[i], hamp[i], hphase[i], npow[i], out[i])
    return out


@njit(cache=True, fastmath=_FM)
def _poly_unit(coef, first, count, mirror, degree, scales, r, l0, lanes, sv, keep, mono_out,
               res):
    """One (row, lane block) of batch_poly_max_multiplier."""
    m2 = coef.shape[2]
    sp = scales[r, l0:l0 + lanes]
    sn = -sp
    tot = np.empty((m2, m2, lanes))
    phi = np.empty((m2, m2, lanes))
    nxt = np.empty((m2, m2, lanes))
    mono = np.empty((m2, m2))
    work = np.empty((m2, m2))
    hh = np.empty((m2, m2, lanes))
    rad = np.empty(lanes)
    failed = np.empty(lanes, np.bool_)
    finite = np.empty(lanes, np.bool_)
    chk = np.empty(lanes)
    nc = count[r] * (2 if mirror[r] else 1)
    for c in range(nc):
        # mirrored rows: the second half period is the first one at the opposite amplitude
        ii = first[r] + c % count[r]
        s = sn if c >= count[r] else sp
        dg = degree[ii]
        dst = tot if c == 0 else phi
        # Horner, independent chains across the row's entries (a chain per entry is
        # latency-bound)
        for a in range(m2):
            da = dst[a]
            ca = coef[ii, :, a]
            for b in range(m2):
                top = ca[dg, b]
                db = da[b]
                for l in range(lanes):
                    db[l] = top
            for m in range(dg - 1, -1, -1):
                cm = ca[m]
                for b in range(m2):
                    pm = cm[b]
                    db = da[b]
                    for l in range(lanes):
                        db[l] = db[l] * s[l] + pm
        if c > 0:
            for a in range(m2):
                na = nxt[a]
                pa = phi[a]
                for b in range(m2):
                    nb = na[b]
                    for l in range(lanes):
                        nb[l] = 0.0
                for k in range(m2):
                    pak = pa[k]
                    tk = tot[k]
                    for b in range(m2):
                        nb = na[b]
                        tb = tk[b]
                        for l in range(lanes):
                            nb[l] += pak[l] * tb[l]
            tot, nxt = nxt, tot
    # eigenvalues of all lanes at once, in coordinates (omega r, r') that balance the
    # monodromy; lanes that do not deflate (exact splits, e.g. a0 = 0) and non-finite
    # lanes (overflow within one period: unbounded) go through the scalar routine
    # (lane loops innermost so they vectorise; x - x is NaN exactly for non-finite x)
    for l in range(lanes):
        chk[l] = 0.0
    for a in range(m2):
        for b in range(m2):
            rab = sv[a] / sv[b]
            src = tot[a, b]
            dst = hh[a, b]
            for l in range(lanes):
                dst[l] = rab * src[l]
            for l in range(lanes):
                chk[l] += src[l] - src[l]
    for l in range(lanes):
        finite[l] = chk[l] == 0.0
        if not finite[l]:
            for a in range(m2):
                for b in range(m2):
                    hh[a, b, l] = 1.0 if a == b else 0.0
    batch_radius(hh, rad, failed, 30)
    for l in range(lanes):
        if keep or failed[l]:
            for a in range(m2):
                for b in range(m2):
                    mono[a, b] = tot[a, b, l]
        if not finite[l]:
            res[r, l0 + l] = np.inf
        elif failed[l]:
            res[r, l0 + l] = spectral_radius(mono, work)
        else:
            res[r, l0 + l] = rad[l]
        if keep:
            mono_out[r, l0 + l] = mono


@njit(cache=True, parallel=True)
def batch_poly_max_multiplier(coef, first, count, mirror, degree, scales, unit_row, unit_lane0,
                              lanes, sv, keep, mono_out):
    """Largest |multiplier| for every (row, lane): row r's monodromy is the product of the
    sub-interval propagators first[r] .. first[r] + count[r] - 1, each evaluated at the lane's
    scale by Horner's rule up to degree[interval]; where mirror[r], followed by the same
    propagators at the opposite scale (excitation odd under a half-period shift: the intervals
    cover half the period). sv: coordinate scales (omega, 1) for the eigenvalue problem."""
    res = np.empty(scales.shape)
    for u in prange(unit_row.shape[0]):
        _poly_unit(coef, first, count, mirror, degree, scales, unit_row[u], unit_lane0[u], lanes,
                   sv, keep, mono_out, res)
    return res
