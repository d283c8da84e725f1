"""Compiled eigenvalue kernels for Floquet multipliers: only the spectral radius is needed.

Scalar path (one matrix): EISPACK-style balancing, stabilised elementary Hessenberg reduction
and Francis double-shift QR with deflation. Lane path (a block of matrices at once, lanes
innermost so the updates vectorise): Householder Hessenberg reduction and Francis sweeps in
which every lane keeps its own active window. Both signal non-convergence (never seen on
monodromies) instead of guessing: the callers recompute those matrices with LAPACK.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

_FM = {"contract"}  # FMA contraction only: keeps IEEE NaN/inf semantics


@njit(cache=True)
def _balance(a, n):
    """Diagonal similarity scaling by powers of 2 (EISPACK balanc): row/column norms equal."""
    done = False
    while not done:
        done = True
        for i in range(n):
            c = 0.0
            r = 0.0
            for j in range(n):
                if j != i:
                    c += abs(a[j, i])
                    r += abs(a[i, j])
            if c != 0.0 and r != 0.0:
                g = r / 2.0
                f = 1.0
                s = c + r
                while c < g:
                    f *= 2.0
                    c *= 4.0
                g = r * 2.0
                while c > g:
                    f /= 2.0
                    c /= 4.0
                if (c + r) / f < 0.95 * s:
                    done = False
                    g = 1.0 / f
                    for j in range(n):
                        a[i, j] *= g
                    for j in range(n):
                        a[j, i] *= f


@njit(cache=True)
def _hessenberg(a, n):
    """Upper Hessenberg form by stabilised elementary similarity transforms (EISPACK elmhes)."""
    for m in range(1, n - 1):
        x = 0.0
        piv = m
        for j in range(m, n):
            if abs(a[j, m - 1]) > abs(x):
                x = a[j, m - 1]
                piv = j
        if piv != m:
            for j in range(m - 1, n):
                a[piv, j], a[m, j] = a[m, j], a[piv, j]
            for j in range(n):
                a[j, piv], a[j, m] = a[j, m], a[j, piv]
        if x != 0.0:
            for i in range(m + 1, n):
                y = a[i, m - 1]
                if y != 0.0:
                    y /= x
                    a[i, m - 1] = 0.0
                    for j in range(m, n):
                        a[i, j] -= y * a[m, j]
                    for j in range(n):
                        a[j, m] += y * a[j, i]


@njit(cache=True)
def _hqr_radius(a, n):
    """Largest eigenvalue modulus of the upper Hessenberg a (destroyed): Francis double-shift
    QR with deflation (EISPACK hqr). Returns -1.0 if it fails to converge."""
    anorm = 0.0
    for i in range(n):
        for j in range(max(i - 1, 0), n):
            anorm += abs(a[i, j])
    best = 0.0
    nn = n - 1
    t = 0.0
    while nn >= 0:
        its = 0
        while True:
            l = 0
            for ll in range(nn, 0, -1):
                s = abs(a[ll - 1, ll - 1]) + abs(a[ll, ll])
                if s == 0.0:
                    s = anorm
                if abs(a[ll, ll - 1]) + s == s:
                    a[ll, ll - 1] = 0.0
                    l = ll
                    break
            x = a[nn, nn]
            if l == nn:
                best = max(best, abs(x + t))
                nn -= 1
                break
            y = a[nn - 1, nn - 1]
            w = a[nn, nn - 1] * a[nn - 1, nn]
            if l == nn - 1:
                p = 0.5 * (y - x)
                q = p * p + w
                z = math.sqrt(abs(q))
                x += t
                if q >= 0.0:
                    z = p + (z if p >= 0.0 else -z)
                    r1 = x + z
                    r2 = x - w / z if z != 0.0 else r1
                    best = max(best, abs(r1), abs(r2))
                else:
                    best = max(best, math.sqrt((x + p) ** 2 + z * z))
                nn -= 2
                break
            if its == 60:
                return -1.0
            if its == 10 or its == 20 or its == 40:
                # exceptional shift
                t += x
                for i in range(nn + 1):
                    a[i, i] -= x
                s = abs(a[nn, nn - 1]) + abs(a[nn - 1, nn - 2])
                x = 0.75 * s
                y = x
                w = -0.4375 * s * s
            its += 1
            m = nn - 2
            while True:
                z = a[m, m]
                r = x - z
                s = y - z
                p = (r * s - w) / a[m + 1, m] + a[m, m + 1]
                q = a[m + 1, m + 1] - z - r - s
                r = a[m + 2, m + 1]
                s = abs(p) + abs(q) + abs(r)
                p /= s
                q /= s
                r /= s
                if m == l:
                    break
                u = abs(a[m, m - 1]) * (abs(q) + abs(r))
                v = abs(p) * (abs(a[m - 1, m - 1]) + abs(z) + abs(a[m + 1, m + 1]))
                if u + v == v:
                    break
                m -= 1
            for i in range(m + 2, nn + 1):
                a[i, i - 2] = 0.0
                if i != m + 2:
                    a[i, i - 3] = 0.0
            for k in range(m, nn):
                if k != m:
                    p = a[k, k - 1]
                    q = a[k + 1, k - 1]
                    r = 0.0
                    if k != nn - 1:
                        r = a[k + 2, k - 1]
                    x = abs(p) + abs(q) + abs(r)
                    if x != 0.0:
                        p /= x
                        q /= x
                        r /= x
                s = math.sqrt(p * p + q * q + r * r)
                if p < 0.0:
                    s = -s
                if s != 0.0:
                    if k == m:
                        if l != m:
                            a[k, k - 1] = -a[k, k - 1]
                    else:
                        a[k, k - 1] = -s * x
                    p += s
                    x = p / s
                    y = q / s
                    z = r / s
                    q /= p
                    r /= p
                    mmin = nn if nn < k + 3 else k + 3
                    if k != nn - 1:
                        for j in range(k, nn + 1):
                            p = a[k, j] + q * a[k + 1, j] + r * a[k + 2, j]
                            a[k + 2, j] -= p * z
                            a[k + 1, j] -= p * y
                            a[k, j] -= p * x
                        for i in range(l, mmin + 1):
                            p = x * a[i, k] + y * a[i, k + 1] + z * a[i, k + 2]
                            a[i, k + 2] -= p * r
                            a[i, k + 1] -= p * q
                            a[i, k] -= p
                    else:
                        for j in range(k, nn + 1):
                            p = a[k, j] + q * a[k + 1, j]
                            a[k + 1, j] -= p * y
                            a[k, j] -= p * x
                        for i in range(l, mmin + 1):
                            p = x * a[i, k] + y * a[i, k + 1]
                            a[i, k + 1] -= p * q
                            a[i, k] -= p
            if l >= nn - 1:
                break
    return best


@njit(cache=True)
def spectral_radius(mono, work):
    """max |eigenvalue| of the real square matrix mono; work: scratch of the same shape.
    inf if mono holds a non-finite entry (overflow within one period: unbounded), -1.0 if the
    QR iteration does not converge."""
    n = mono.shape[0]
    for i in range(n):
        for j in range(n):
            v = mono[i, j]
            if not np.isfinite(v):
                return np.inf
            work[i, j] = v
    if n == 1:
        return abs(work[0, 0])
    _balance(work, n)
    _hessenberg(work, n)
    # -1.0 if the QR iteration did not converge (never seen): the caller recomputes the point
    # with LAPACK (kept out of the kernels: its numba binding costs seconds of compilation)
    return _hqr_radius(work, n)


_EPS = 2.220446049250313e-16


@njit(cache=True, fastmath=_FM)
def _hessenberg_lanes(h, v, sv, tau, beta):
    """Householder reduction of every lane h[:, :, l] to upper Hessenberg form."""
    m2 = h.shape[0]
    nl = h.shape[2]
    for col in range(m2 - 2):
        for l in range(nl):
            sig = 0.0
            for i in range(col + 2, m2):
                sig += h[i, col, l] * h[i, col, l]
            alpha = h[col + 1, col, l]
            nrm = math.sqrt(alpha * alpha + sig)
            b = -nrm if alpha >= 0.0 else nrm
            if sig == 0.0:
                tau[l] = 0.0
                beta[l] = alpha
                d = 0.0
            else:
                tau[l] = (b - alpha) / b
                beta[l] = b
                d = 1.0 / (alpha - b)
            v[col + 1, l] = 1.0
            for i in range(col + 2, m2):
                v[i, l] = h[i, col, l] * d
        for j in range(col, m2):
            for l in range(nl):
                sv[j, l] = 0.0
            for i in range(col + 1, m2):
                for l in range(nl):
                    sv[j, l] += v[i, l] * h[i, j, l]
            for i in range(col + 1, m2):
                for l in range(nl):
                    h[i, j, l] -= tau[l] * v[i, l] * sv[j, l]
        for i in range(m2):
            for l in range(nl):
                sv[i, l] = 0.0
            for j in range(col + 1, m2):
                for l in range(nl):
                    sv[i, l] += h[i, j, l] * v[j, l]
            for j in range(col + 1, m2):
                for l in range(nl):
                    h[i, j, l] -= tau[l] * sv[i, l] * v[j, l]
        for l in range(nl):
            h[col + 1, col, l] = beta[l]
            for i in range(col + 2, m2):
                h[i, col, l] = 0.0


@njit(cache=True)
def _eig2_radius(a, b, c, d):
    """Largest eigenvalue modulus of [[a, b], [c, d]]."""
    pm = 0.5 * (a - d)
    disc = pm * pm + b * c
    mid = 0.5 * (a + d)
    if disc >= 0.0:
        sq = math.sqrt(disc)
        return max(abs(mid + sq), abs(mid - sq))
    return math.sqrt(mid * mid - disc)


@njit(cache=True, fastmath=_FM, error_model="numpy")
def batch_radius(h, res, failed, max_its):
    """Spectral radius of L real (M, M) matrices h[:, :, l] (destroyed), vectorised across
    lanes l: Householder Hessenberg reduction, then Francis double-shift sweeps in which every
    lane keeps its own active window [0, nn_l] (reflectors beyond it are the identity) and
    deflates its own 1x1 / 2x2 blocks. failed[l]: no deflation within max_its sweeps (the
    caller recomputes that lane)."""
    m2 = h.shape[0]
    nl = h.shape[2]
    v = np.empty((m2, nl))
    sv = np.empty((m2, nl))
    tau = np.empty(nl)
    beta = np.empty(nl)
    _hessenberg_lanes(h, v, sv, tau, beta)
    nnl = np.empty(nl, np.int64)
    its = np.zeros(nl, np.int64)
    # per-lane scratch as rows of one array, and numpy's error model (no zero-division
    # branches; every division is guarded by a select): the reflector loop vectorises
    wk = np.empty((16, nl))
    pw, qw, rw, onw, k3w, scw = wk[0], wk[1], wk[2], wk[3], wk[4], wk[5]
    xx, yy, zz, qq, rr, sw, okw = wk[6], wk[7], wk[8], wk[9], wk[10], wk[11], wk[12]
    pp, q0, r0 = wk[13], wk[14], wk[15]
    pr = np.empty(nl)
    for l in range(nl):
        res[l] = 0.0
        failed[l] = False
        nnl[l] = m2 - 1
    while True:
        nmax = -1
        for l in range(nl):
            while nnl[l] >= 0:
                nn = nnl[l]
                if nn == 0:
                    res[l] = max(res[l], abs(h[0, 0, l]))
                    nnl[l] = -1
                    break
                sub = abs(h[nn, nn - 1, l])
                if sub == 0.0 or sub <= _EPS * (abs(h[nn - 1, nn - 1, l]) + abs(h[nn, nn, l])):
                    res[l] = max(res[l], abs(h[nn, nn, l]))
                    nnl[l] = nn - 1
                    its[l] = 0
                    continue
                if nn == 1:
                    res[l] = max(res[l], _eig2_radius(h[0, 0, l], h[0, 1, l], h[1, 0, l],
                                                      h[1, 1, l]))
                    nnl[l] = -1
                    break
                sub = abs(h[nn - 1, nn - 2, l])
                if sub == 0.0 or sub <= _EPS * (abs(h[nn - 2, nn - 2, l])
                                                + abs(h[nn - 1, nn - 1, l])):
                    res[l] = max(res[l], _eig2_radius(h[nn - 1, nn - 1, l], h[nn - 1, nn, l],
                                                      h[nn, nn - 1, l], h[nn, nn, l]))
                    nnl[l] = nn - 2
                    its[l] = 0
                    continue
                break
            if nnl[l] >= 0 and its[l] >= max_its:
                failed[l] = True
                nnl[l] = -1
            nmax = max(nmax, nnl[l])
        if nmax < 0:
            break
        # first column of (H - s1)(H - s2) e1 from each lane's trailing 2x2 (exceptional
        # shifts after 10 and 20 sweeps without deflation)
        for l in range(nl):
            nn = nnl[l]
            pp[l] = 0.0
            q0[l] = 0.0
            r0[l] = 0.0
            if nn < 2:
                continue
            its[l] += 1
            if its[l] == 11 or its[l] == 21:
                s = abs(h[nn, nn - 1, l]) + abs(h[nn - 1, nn - 2, l])
                e = 0.75 * s + h[nn, nn, l]
                tr = 2.0 * e
                det = e * e + 0.4375 * s * s
            else:
                x = h[nn, nn, l]
                y = h[nn - 1, nn - 1, l]
                tr = x + y
                det = x * y - h[nn, nn - 1, l] * h[nn - 1, nn, l]
            h00 = h[0, 0, l]
            h10 = h[1, 0, l]
            p = h00 * (h00 - tr) + h[0, 1, l] * h10 + det
            q = h10 * (h00 + h[1, 1, l] - tr)
            r = h10 * h[2, 1, l] if nn >= 2 else 0.0
            sc = abs(p) + abs(q) + abs(r)
            if sc != 0.0:
                inv = 1.0 / sc
                pp[l] = p * inv
                q0[l] = q * inv
                r0[l] = r * inv
        for k in range(nmax):
            three = k != nmax - 1
            # Householder reflector of every lane, branch-free (vectorises across lanes); the
            # identity for lanes whose window ends before k. Gather, compute, scatter.
            if k != 0:
                src0 = h[k, k - 1]
                src1 = h[k + 1, k - 1]
                src2 = h[k + 2 if three else k + 1, k - 1]
            else:
                src0 = pp
                src1 = q0
                src2 = r0
            for l in range(nl):
                pw[l] = src0[l]
                qw[l] = src1[l]
                rw[l] = src2[l]
            for l in range(nl):
                onw[l] = 1.0 if k <= nnl[l] - 1 else 0.0
                k3w[l] = 1.0 if (three and k != nnl[l] - 1) else 0.0
            for l in range(nl):
                p = pw[l]
                q = qw[l]
                r = rw[l] if k3w[l] != 0.0 else 0.0
                sc = abs(p) + abs(q) + abs(r)
                ok = onw[l] != 0.0 and sc != 0.0
                inv = 1.0 / (sc if ok else 1.0)
                inv = inv if ok else 0.0
                p *= inv
                q *= inv
                r *= inv
                s = math.copysign(math.sqrt(p * p + q * q + r * r), p)
                ok = s != 0.0
                scw[l] = sc
                sw[l] = s
                okw[l] = 1.0 if ok else 0.0
                p += s
                # one division for 1/s and 1/p: after the scaling by sc, 1/3 <= |s| <= 1
                # and p + s has the sign of s, so s p neither overflows nor cancels
                t = 1.0 / (s * p if ok else 1.0)
                t = t if ok else 0.0
                inv = p * t
                xx[l] = p * inv
                yy[l] = q * inv
                zz[l] = r * inv
                inv = s * t
                qq[l] = q * inv
                rr[l] = r * inv
            if k != 0:
                d0 = h[k, k - 1]
                d1 = h[k + 1, k - 1]
                for l in range(nl):
                    ok = okw[l] != 0.0
                    d0[l] = -sw[l] * scw[l] if ok else d0[l]
                    d1[l] = 0.0 if ok else d1[l]
                if three:
                    d2 = h[k + 2, k - 1]
                    for l in range(nl):
                        d2[l] = 0.0 if (okw[l] != 0.0 and k3w[l] != 0.0) else d2[l]
            mmin = nmax if nmax < k + 3 else k + 3
            # reflector applied to rows k.. and columns k..: loops with few distinct arrays
            # each, so that LLVM's runtime alias checks stay within its limit and the lane
            # loops vectorise (one fused loop over 8 arrays ran scalar)
            hk0 = h[k]
            hk1 = h[k + 1]
            if three:
                hk2 = h[k + 2]
                for j in range(k, nmax + 1):
                    a0 = hk0[j]
                    a1 = hk1[j]
                    a2 = hk2[j]
                    for l in range(nl):
                        pr[l] = a0[l] + qq[l] * a1[l] + rr[l] * a2[l]
                    for l in range(nl):
                        a2[l] -= pr[l] * zz[l]
                    for l in range(nl):
                        a1[l] -= pr[l] * yy[l]
                    for l in range(nl):
                        a0[l] -= pr[l] * xx[l]
                for i in range(0, mmin + 1):
                    hi = h[i]
                    a0 = hi[k]
                    a1 = hi[k + 1]
                    a2 = hi[k + 2]
                    for l in range(nl):
                        pr[l] = xx[l] * a0[l] + yy[l] * a1[l] + zz[l] * a2[l]
                    for l in range(nl):
                        a2[l] -= pr[l] * rr[l]
                    for l in range(nl):
                        a1[l] -= pr[l] * qq[l]
                    for l in range(nl):
                        a0[l] -= pr[l]
            else:  # (duplicates: 2-row reflector = the loops above less a2; few arrays: vectorised)
                for j in range(k, nmax + 1):
                    a0 = hk0[j]
                    a1 = hk1[j]
                    for l in range(nl):
                        pr[l] = a0[l] + qq[l] * a1[l]
                    for l in range(nl):
                        a1[l] -= pr[l] * yy[l]
                    for l in range(nl):
                        a0[l] -= pr[l] * xx[l]
                for i in range(0, mmin + 1):
                    hi = h[i]
                    a0 = hi[k]
                    a1 = hi[k + 1]
                    for l in range(nl):
                        pr[l] = xx[l] * a0[l] + yy[l] * a1[l]
                    for l in range(nl):
                        a1[l] -= pr[l] * qq[l]
                    for l in range(nl):
                        a0[l] -= pr[l]
    return res
