"""Compiled right-hand side of the reduced-order model and of the base excitation.

Equations (see fcrm.rom_types):

    M(q) q'' = -(C q' + K q - Rx''(t) G q + Ry''(t) f + K3[q,q,q] + E[q,q',q'])

The state is y = [q, q'] (2N). Every function here writes into caller-provided arrays and
allocates nothing, so the integrators can call them millions of times. The hot one,
`state_derivative`, is inlined into the integrator kernels at numba level (inline="always";
the kernels are compiled with _nrt=False): as a separate function, passing the model tuple
(13 array structs) cost as much as the arithmetic, and inside reference-counted code every
use of the tuple cost an atomic incref / decref pair. Its sums (`_assemble`, shared with
`accel_into` and the general path) and its LDL^T solve (`_solve_ldl`) are inlined into it at
numba level too: as plain compiled calls they cost 30-70 % per call at N = 3, inlined they
run as fast as the one flat function they replace (bench/simulate.py --quick, issue 17).

Note on numba's cache: a cached caller keeps the machine code of what it inlined or called
when it was compiled, and numba checks only the caller's own file; after changing this file,
delete the __pycache__/*.nbi / *.nbc files of the modules that use it (fcrm/__pycache__/
runge_kutta.* included: its kernels inline state_derivative, bound to them below).

The model travels through numba as the tuple built by `model_tuple`, ``mdl = (M0, C, K, G, f,
K3, E, tip, Em, Ev, K3c, sym, dims)`` (Em, Ev, K3c: the tensors folded over symmetric index
sets; sym, dims: dummy arrays whose ndim carries static flags); the base excitation as
``exc = (harm, seg, rip, mv)`` (layout: fcrm.excitation.kernel).
"""

from __future__ import annotations

import itertools
import math

import numba
import numpy as np
from numba import types
from numba.extending import overload

from fcrm import runge_kutta as _rk

# the base excitation is fcrm.excitation's; re-exported for existing callers
from fcrm.excitation.kernel import (  # noqa: F401
    TWO_PI,
    base_acceleration,
    harmonic_acceleration,
    move_acceleration,
    move_state,
)


@numba.njit(cache=True, _nrt=False, inline="always")
def _assemble(y: np.ndarray, ax: float, ay: float, mdl: tuple, mw: np.ndarray,
              full: bool) -> None:
    """M(q) into mw[:, :N] (its upper triangle; all of it if full) and -(C q' + (K - ax G) q
    + ay f + K3[q,q,q] + E[q,q',q']) into mw[:, N], summed over the coefficients folded by
    model_tuple, each term accumulated in a register with the monomials formed on the fly."""
    M0, C, K, G, f, _, _, _, Em, Ev, K3c, _, dims = mdl
    n = dims.ndim
    for m in range(n):
        s = ay * f[m]
        for l in range(n):
            s += C[m, l] * y[n + l] + (K[m, l] - ax * G[m, l]) * y[l]
        p = 0
        c = 0
        for i in range(n):
            qi = y[i]
            vi = y[n + i]
            for j in range(i, n):
                # E[q, q', q']: pair (i, j) of the velocities, contracted with q
                t = 0.0
                for r in range(n):
                    t += Ev[m, p, r] * y[r]
                s += vi * y[n + j] * t
                p += 1
                qij = qi * y[j]
                for k in range(j, n):
                    s += K3c[m, c] * (qij * y[k])
                    c += 1
        mw[m, n] = -s
        for l in range(0 if full else m, n):
            a = M0[m, l]
            p = 0
            for i in range(n):
                qi = y[i]
                for j in range(i, n):
                    a += Em[m, l, p] * (qi * y[j])
                    p += 1
            mw[m, l] = a


@numba.njit(cache=True, _nrt=False)
def _accel_general(y: np.ndarray, ax: float, ay: float, mdl: tuple, out: np.ndarray,
                   off: int, mw: np.ndarray) -> bool:
    """accel_into for a model whose M(q) is not symmetric: Gaussian elimination with partial
    pivoting. Out of line (rarely used; keeps the inlined fast path small)."""
    _assemble(y, ax, ay, mdl, mw, True)
    n = mw.shape[0]
    for c in range(n):
        p = c
        big = abs(mw[c, c])
        for r in range(c + 1, n):
            if abs(mw[r, c]) > big:
                big = abs(mw[r, c])
                p = r
        if not (big > 0.0) or not math.isfinite(big):
            return False
        if p != c:
            for k in range(c, n + 1):
                tmp = mw[c, k]
                mw[c, k] = mw[p, k]
                mw[p, k] = tmp
        piv = mw[c, c]
        for r in range(c + 1, n):
            fac = mw[r, c] / piv
            if fac != 0.0:
                for k in range(c, n + 1):
                    mw[r, k] -= fac * mw[c, k]
    for r in range(n - 1, -1, -1):
        s = mw[r, n]
        for k in range(r + 1, n):
            s -= mw[r, k] * out[off + k]
        out[off + r] = s / mw[r, r]
        if not math.isfinite(out[off + r]):
            return False
    return True


@numba.njit(cache=True, _nrt=False)
def accel_into(y: np.ndarray, ax: float, ay: float, mdl: tuple, out: np.ndarray, off: int,
               mw: np.ndarray) -> bool:
    """q'' of the state y = [q, q'] into out[off:off+N] for base accelerations ax, ay
    [m/s^2]; mw is an (N, N+1) workspace. No slicing, no allocation. (state_derivative's
    equations and solve: LDL^T for a symmetric M(q), pivoted elimination otherwise.) False
    if M(q) is singular or the result is not finite."""
    if mdl[11].ndim != 1:
        return _accel_general(y, ax, ay, mdl, out, off, mw)
    _assemble(y, ax, ay, mdl, mw, False)
    return _solve_ldl(mw, out, off, mdl[12].ndim)


@numba.njit(cache=True, _nrt=False, inline="always")
def _solve_ldl(mw: np.ndarray, out: np.ndarray, off: int, n: int) -> bool:
    """Solve M x = b (N = n) in place (upper triangle of mw, b in mw[:, N]) by M = U^T D U
    into out[off:off+N]: mw[k, i] (k < i) <- U_ki, mw[i, i] <- d_i, mw[i, N] <- (U^-T b)_i;
    False on a zero or non-finite pivot or result."""
    for i in range(n):
        d = mw[i, i]
        for k in range(i):
            d -= mw[k, i] * mw[k, i] * mw[k, k]
        if d == 0.0 or not math.isfinite(d):
            return False
        mw[i, i] = d
        inv = 1.0 / d
        for j in range(i + 1, n):
            s = mw[i, j]
            for k in range(i):
                s -= mw[k, i] * mw[k, j] * mw[k, k]
            mw[i, j] = s * inv
        b = mw[i, n]
        for k in range(i):
            b -= mw[k, i] * mw[k, n]
        mw[i, n] = b
    for i in range(n - 1, -1, -1):
        x = mw[i, n] / mw[i, i]
        for j in range(i + 1, n):
            x -= mw[i, j] * out[off + j]
        if not math.isfinite(x):
            return False
        out[off + i] = x
    return True


@numba.njit(cache=True, _nrt=False, inline="always")
def state_derivative(t: float, y: np.ndarray, mdl: tuple, exc: tuple, dy: np.ndarray,
                     mw: np.ndarray) -> bool:
    """dy/dt of y = [q, q'] at time t [s] into dy (2N); False on singular / non-finite.

    The hot path, inlined into the integrators (and `_assemble`, `_solve_ldl` into it):
    the base acceleration, then the equations summed over the coefficients folded by
    model_tuple (N^2 (N+1)/2 + N^2 (N+1) (N+2)/6 terms instead of 2 N^4); N is static
    (mdl[12].ndim), so the loops unroll. A symmetric M(q) (every model from
    fcrm.rom; mdl[11].ndim == 1) is solved in place by M = U^T D U (U unit upper); M(q) is
    the kinetic-energy matrix, positive definite inside the model's range, where LDL^T
    needs no pivoting. A non-symmetric M(q) goes to pivoted elimination (out of line).
    """
    harm, seg, rip, mv = exc
    # fcrm.excitation.kernel.harmonic_acceleration written out flat on purpose: called here
    # (inlined or not) it cost 5-20 % per call at N = 3 (bench/simulate.py --quick, issue 17)
    ax = 0.0
    ay = 0.0
    for r in range(harm.shape[0]):
        val = harm[r, 1] * math.cos(harm[r, 2] * t + harm[r, 3])
        if harm[r, 0] == 0.0:
            ax += val
        else:
            ay += val
    if mv[0] != 0.0:
        bx, by = move_acceleration(t, seg, rip, mv)
        ax += bx
        ay += by
    n = mdl[12].ndim
    for i in range(n):
        dy[i] = y[n + i]
    if mdl[11].ndim != 1:
        return _accel_general(y, ax, ay, mdl, dy, n, mw)
    _assemble(y, ax, ay, mdl, mw, False)
    return _solve_ldl(mw, dy, n, n)


@numba.njit(cache=True)
def tip_value(y: np.ndarray, tip: np.ndarray) -> float:
    """Tip deflection [m] of the state y = [q, q']."""
    return _rk.weighted_sum(tip, y)


# --- the cubic model's binding to fcrm.runge_kutta's kernels (resolved by the tuple's type) ---

def _cubic(mdl) -> bool:
    # model_tuple's 13 arrays (the exact model's tuple has 8)
    return isinstance(mdl, types.BaseTuple) and len(mdl) == 13


@overload(_rk.rhs, inline="always")
def _bind_rhs(t: float, y: np.ndarray, mdl: tuple, exc: tuple, dy: np.ndarray,
              mw: np.ndarray):  # state_derivative's very signature (numba compares them)
    if _cubic(mdl):
        return state_derivative.py_func


@overload(_rk.state_size, inline="always")
def _bind_size(mdl, y):
    if _cubic(mdl):
        n2 = 2 * mdl.types[12].ndim  # static: the kernels' small loops unroll
        return lambda mdl, y: n2


@overload(_rk.stop_value, inline="always")
def _bind_stop(mdl, y):
    if _cubic(mdl):
        # tip_shape: a run stops on the tip deflection
        return lambda mdl, y: _rk.weighted_sum(mdl[7], y)


def model_tuple(rom) -> tuple:
    """The numba model tuple (M0, C, K, G, f, K3, E, tip, Em, Ev, K3c, sym, dims) of a
    ReducedOrderModel.

    Em (N, N, P), Ev (N, P, N), K3c (N, T): the inertia and cubic tensors folded over the
    P = N (N+1)/2 index pairs i <= j and T = N (N+1) (N+2)/6 triples i <= j <= k (sums over
    the orderings, so no symmetry is assumed):
    M(q)_ml = M0_ml + sum_p Em[m, l, p] q_i q_j, E[q,q',q']_m = sum_p,r Ev[m, p, r] q_r
    q'_i q'_j, K3[q,q,q]_m = sum_c K3c[m, c] q_i q_j q_k. sym, dims: dummy arrays whose
    ndim is static information: sym.ndim = 1 if M(q) is symmetric for every q (then it is
    factorized by LDL^T), else 2; dims.ndim = N.
    """
    M0, C, K, G, f, K3, E, tip = (np.ascontiguousarray(a, dtype=np.float64) for a in (
        rom.mass, rom.damping, rom.stiffness, rom.parametric, rom.forcing, rom.cubic,
        rom.inertia, rom.tip_shape))
    n = M0.shape[0]
    pairs = [(i, j) for i in range(n) for j in range(i, n)]
    triples = [(i, j, k) for i in range(n) for j in range(i, n) for k in range(j, n)]
    Em = np.zeros((n, n, len(pairs)))
    Ev = np.zeros((n, len(pairs), n))
    for p, (i, j) in enumerate(pairs):
        for a, b in {(i, j), (j, i)}:
            Em[:, :, p] += E[:, a, b, :]
            Ev[:, p, :] += E[:, :, a, b]
    K3c = np.zeros((n, len(triples)))
    for c, (i, j, k) in enumerate(triples):
        for a, b, d in set(itertools.permutations((i, j, k))):
            K3c[:, c] += K3[:, a, b, d]
    scale = max(np.max(np.abs(M0)), np.max(np.abs(Em), initial=0.0), 1e-300)
    sym = (np.max(np.abs(M0 - M0.T)) <= 1e-13 * scale
           and np.max(np.abs(Em - Em.transpose(1, 0, 2)), initial=0.0) <= 1e-13 * scale)
    # static flags carried by the number of dimensions of two dummy arrays (part of the type,
    # so numba compiles one straight-line variant per N; tuples of ints would do the same
    # but numba's parfor lowering rejects them): sym.ndim = 1 for a symmetric M(q) (LDL^T),
    # 2 otherwise (pivoted elimination); dims.ndim = N lets the small loops unroll
    sym_flag = np.zeros(1) if sym else np.zeros((1, 1))
    return (M0, C, K, G, f, K3, E, tip, Em, Ev, K3c, sym_flag, np.zeros((1,) * n))


def make_python_rhs(rom, exc_eval):
    """Reference pure-numpy right-hand side f(t, y) for scipy (exc_eval(t) -> (ax, ay))."""
    n = rom.modes

    def fun(t, y):
        ax, ay = exc_eval(t)
        return np.concatenate([y[n:], rom.acceleration(y[:n], y[n:], ax, ay)])

    return fun
