"""Model preparation, step selection and batched evaluation on top of the compiled kernels."""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from fcrm.errors import FcrmInputError
from fcrm.floquet import _kernels
from fcrm.rom_types import ReducedOrderModel
from fcrm.statics import galerkin_linearisation, static_state

DEFAULT_ORDER = 32
# per-step truncation target of the Taylor series (relative); 1e-16 keeps the monodromy at the
# 1e-10 level over thousands of steps (verified against solve_ivp in the tests)
STEP_TOL = 1e-16


@dataclass(frozen=True)
class Prepared:
    """The linear part of a ROM in unit-mass coordinates r (q = V r)."""

    kt: np.ndarray
    dt: np.ndarray
    gt: np.ndarray
    kdiag: bool
    ddiag: bool
    v: np.ndarray
    vinv: np.ndarray
    omega_max: float  # rad/s, largest natural frequency
    g_norm: float
    d_norm: float
    omega: np.ndarray  # rad/s per coordinate: scales r to omega r, commensurate with r'
    g_scaled: float  # ||Gt diag(1/omega)||_2 [s^-2 per unit scale / (rad/s)]

    @property
    def n(self) -> int:
        return self.kt.shape[0]


_CACHE: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _is_diag(a: np.ndarray) -> bool:
    off = a - np.diag(np.diag(a))
    return bool(np.max(np.abs(off), initial=0.0) <= 1e-14 * max(np.max(np.abs(a)), 1e-300))


def prepare(rom: ReducedOrderModel) -> Prepared:
    """M0^-1-free form of the linearised model: r'' + D r' + Kt r - a(t) Gt r = 0 (cached)."""
    try:
        return _CACHE[rom]
    except (KeyError, TypeError):
        pass
    m0, k, c, g = rom.mass, rom.stiffness, rom.damping, rom.parametric
    static = static_state(rom)
    if static is not None:
        # built under gravity: the variational equation of its static equilibrium
        (ax, _), q0 = static
        m0, k = galerkin_linearisation(rom, q0, ax)
    for name, a in (("mass", m0), ("stiffness", k), ("damping", c), ("parametric", g)):
        if not np.all(np.isfinite(a)):
            raise FcrmInputError(f"rom.{name}: entries must be finite")
    sym = np.allclose(m0, m0.T, rtol=1e-12, atol=1e-14 * np.abs(m0).max())
    ksym = np.allclose(k, k.T, rtol=1e-10, atol=1e-12 * np.abs(k).max())
    if sym and ksym:
        # generalized eigenvectors: V^T M0 V = I, V^T K V diagonal (M0^-1 applied once here)
        _, v = scipy.linalg.eigh(0.5 * (k + k.T), 0.5 * (m0 + m0.T))
        vinv = v.T @ m0
        kt, dt, gt = v.T @ k @ v, v.T @ c @ v, v.T @ g @ v
    else:
        minv = np.linalg.inv(m0)
        v = np.eye(len(m0))
        vinv = v
        kt, dt, gt = minv @ k, minv @ c, minv @ g
    kdiag, ddiag = _is_diag(kt), _is_diag(dt)
    if kdiag:
        kt = np.diag(np.diag(kt))
    if ddiag:
        dt = np.diag(np.diag(dt))
    ev = np.linalg.eigvals(kt)
    if np.any(ev.real <= 0):
        raise FcrmInputError("rom.stiffness: M0^-1 K must be positive definite")
    om = np.sqrt(np.maximum(np.abs(np.diag(kt)), np.min(np.abs(ev))))
    p = Prepared(np.ascontiguousarray(kt), np.ascontiguousarray(dt), np.ascontiguousarray(gt),
                 kdiag, ddiag, v, vinv, float(np.sqrt(np.max(np.abs(ev)))),
                 float(np.linalg.norm(gt, 2)), float(np.linalg.norm(dt, 2)), om,
                 float(np.linalg.norm(gt / om[None, :], 2)))
    try:
        _CACHE[rom] = p
    except TypeError:
        pass
    return p


def step_reach(order: int, tol: float | None = None) -> float:
    """x = rho h at which the Taylor remainder x^(p+1)/(p+1)! equals tol (default STEP_TOL)."""
    tol = STEP_TOL if tol is None else tol
    return math.exp((math.log(tol) + math.lgamma(order + 2)) / (order + 1))


def rho_bound(p: Prepared, a_max: float, omega_exc_max: float) -> float:
    """Bound on the fastest rate of the linear system [rad/s]: stiffness + pumping + damping,
    plus the excitation frequency (the solution carries the sidebands omega + Omega)."""
    return math.sqrt(p.omega_max**2 + a_max * p.g_norm) + p.d_norm + omega_exc_max


def steps_for(p: Prepared, period: float, a_max: float, omega_exc_max: float, order: int,
              step_factor: float = 1.0, tol: float | None = None) -> tuple[int, int]:
    """(number of fixed steps over one period, excitation Taylor terms kept)."""
    ns = _rho_steps(p, period, a_max, omega_exc_max, order, step_factor, tol)
    return ns, excitation_terms(omega_exc_max * period / ns, order)


def _rho_steps(p: Prepared, period: float, a_max: float, omega_exc_max: float, order: int,
               step_factor: float = 1.0, tol: float | None = None) -> int:
    """Fixed steps over one period from rho_bound alone."""
    x = step_reach(order, tol) / step_factor
    return max(1, math.ceil(rho_bound(p, a_max, omega_exc_max) * period / x))


SIDEBAND_MARGIN = 2.0  # on Hill's first-order sideband ratio (it neglects the back-coupling)


def sideband_steps(p: Prepared, periods: np.ndarray, a_max: np.ndarray,
                   omega_exc_max: np.ndarray, order: int, step_factor: float = 1.0,
                   tol: float | np.ndarray | None = None, kmax: int = 16) -> np.ndarray:
    """Steps per period (one per row) that keep the Taylor remainder below tol when a strong
    pumping puts the response's weight on the sidebands w_j + k Omega, k >= 2, which
    rho_bound (k <= 1) does not count. Where they dominate, few steps per period and large
    a0, the rho_bound step alone gave 4e-11 (2-mode arm, 37 Hz, 300 m/s^2, 3 steps) and up
    to 2e-7 (1 mode, 31 Hz, 1000 m/s^2, 2 steps) instead of 1e-16.

    Remainder model, per step of length h: (rho h)^(p+1) / (p+1)! plus, for every mode j and
    k >= 1, W_jk (1 + (|D| + k Omega) / w_j) ((w_j + |D| + k Omega) h)^(p+1) / (p+1)! with
    W_jk = prod_{i <= k} min(1, SIDEBAND_MARGIN a |G| / (2 i Omega (2 w_j + i Omega))): Hill's
    ratio of neighbouring sideband amplitudes of a pumped oscillator (Mathieu: (w + i Omega)^2
    - w^2 against a |G| / 2), capped at 1 where the sideband series stops converging (slow,
    strong modulation: rho's sqrt(w^2 + a |G|) covers it), the factor for the velocity
    component (scaled by 1 / w_j). Every term scales as h^(p+1), so the count follows
    directly. Measured on 840 (N = 1..6, payload 0-0.2 kg, 1-80 Hz, 10-1000 m/s^2) points:
    the true remainder is at most 0.14 of the model's; steps +5 % over those points."""
    periods = np.asarray(periods, float)
    a_max, omega_exc_max = np.asarray(a_max, float), np.asarray(omega_exc_max, float)
    tol = np.broadcast_to(np.asarray(STEP_TOL if tol is None else tol, float), periods.shape)
    block = max(1, 2**20 // (p.n * kmax))  # rows per pass: temporaries of ~8 MiB
    if periods.size > block:
        return np.concatenate([sideband_steps(p, periods[i:i + block], a_max[i:i + block],
                                              omega_exc_max[i:i + block], order, step_factor,
                                              tol[i:i + block], kmax)
                               for i in range(0, periods.size, block)])
    lf = math.lgamma(order + 2)
    rho = np.sqrt(p.omega_max**2 + a_max * p.g_norm) + p.d_norm + omega_exc_max  # rho_bound
    log_e1 = (order + 1) * np.log(rho * periods * step_factor) - lf
    live = np.nonzero((a_max > 0) & (omega_exc_max > 0))[0]
    if live.size:
        om = omega_exc_max[live, None, None]
        w = p.omega[None, :, None]
        k = np.arange(1, kmax + 1, dtype=float)[None, None, :]
        lr = np.log(w + p.d_norm + k * om)
        with np.errstate(divide="ignore"):  # G = 0: no pumping, no sidebands (log 0 = -inf)
            lq = np.log(0.5 * SIDEBAND_MARGIN * p.g_norm * a_max[live])[:, None, None] \
                - np.log(k * om) - np.log(2 * w + k * om)
        lt = np.cumsum(np.minimum(0.0, lq), axis=2) + (order + 2) * lr - np.log(w) \
            + ((order + 1) * np.log(periods[live] * step_factor) - lf)[:, None, None]
        l0 = log_e1[live]
        top = np.maximum(l0, lt.max(axis=(1, 2)))
        log_e1[live] = top + np.log(np.exp(l0 - top)
                                    + np.exp(lt - top[:, None, None]).sum(axis=(1, 2)))
    ns = np.maximum(1, np.ceil(np.exp((log_e1 - np.log(tol)) / (order + 1)))).astype(np.int64)
    if live.size and kmax < 4096:
        # by k = kmax the terms must be below e^-20 of the largest and falling at least
        # 2-fold (the rest is then below 1e-8 of the sum: the count changes by a factor
        # < 1 + 1e-9), else take more sidebands
        last = lt[:, :, -1]
        more = live[np.any((last > top[:, None] - 20.0)
                           | (last > lt[:, :, -2] - math.log(2.0)), axis=1)]
        if more.size:
            ns[more] = sideband_steps(p, periods[more], a_max[more], omega_exc_max[more],
                                      order, step_factor, tol[more], 4 * kmax)
    return ns


def _with_sidebands(p: Prepared, nsteps: np.ndarray, jmax: np.ndarray, periods: np.ndarray,
                    amax: np.ndarray, wexc: np.ndarray, order: int, step_factor: float,
                    tol: float | np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(steps, excitation terms) per row: rho_bound's count raised to sideband_steps (the
    excitation terms recomputed where the count changed)."""
    ns = np.maximum(nsteps, sideband_steps(p, periods, amax, wexc, order, step_factor, tol))
    jm = np.array(jmax, np.int64, copy=True)
    r = np.nonzero(ns != nsteps)[0]
    jm[r] = excitation_terms_many(np.asarray(wexc, float)[r] * np.asarray(periods, float)[r]
                                  / ns[r].astype(int), order)
    return ns.astype(np.int64), jm


def excitation_terms(xe: float, order: int) -> int:
    """Excitation Taylor terms kept for a step of phase xe = Omega h: the rest is below 1e-18
    of its amplitude (the one step phase of `excitation_terms_many`)."""
    return int(excitation_terms_many(np.array([xe], float), order)[0])


def excitation_terms_many(xe: np.ndarray, order: int) -> np.ndarray:
    """Excitation terms kept for each step phase xe: the first j with xe^(j+1) / (j+1)! below
    1e-18 (products in the order j = 1, 2, ...), at most order - 2."""
    xe = np.asarray(xe, float)
    if order <= 2:
        return np.zeros(xe.shape, np.int64)
    terms = np.cumprod(xe[..., None] / np.arange(1, order - 1), axis=-1)
    small = terms < 1e-18
    return np.where(small.any(axis=-1), np.argmax(small, axis=-1), order - 2).astype(np.int64)


def static_balance(order: np.ndarray) -> np.ndarray:
    """Work units sorted by falling cost, re-dealt for a static parallel split: numba's prange
    hands each thread one contiguous block, so thread t gets every T-th unit of the sorted
    list (sorted order alone would give the first thread all the expensive units)."""
    import numba

    t = max(1, int(numba.get_num_threads()))
    return np.concatenate([order[i::t] for i in range(t)]).astype(np.int64)


def lane_width(n: int) -> int:
    """a0 lanes per work unit: enough to fill AVX-512 rows, small enough for L1/L2. N = 1 takes
    32 (rows of 64 as N = 2 at 16: the per-lane kernel 25 % faster, loop overheads shared)."""
    return 32 if n == 1 else (16 if n <= 4 else (4 if n <= 8 else 2))


def evaluate(p: Prepared, periods: np.ndarray, harmonics: list[np.ndarray], scales: np.ndarray,
             order: int = DEFAULT_ORDER, keep: bool = False, step_factor: float = 1.0,
             lanes: int | None = None, method: str = "auto"):
    """Largest multiplier (P, S) for rows of (period, harmonics (H, 3): omega, amp, phase) and
    lane scales (P, S); with keep also the monodromies in r-coordinates (P, S, 2N, 2N).

    method: "taylor" integrates every lane; "poly" computes each row's amplitude-polynomial
    propagators once and evaluates them per lane; "auto" takes "poly" for rows of at least
    POLY_MIN_LANES lanes."""
    periods = np.asarray(periods, float)
    scales = np.atleast_2d(np.asarray(scales, float))
    nrow, ns = scales.shape
    if method not in ("auto", "taylor", "poly"):
        raise FcrmInputError(f"method: unknown choice {method!r}")
    if method == "poly" or (method == "auto" and ns >= POLY_MIN_LANES):
        out = _evaluate_poly(p, periods, harmonics, scales, order, keep, step_factor)
        if out is not None:
            return out
        if method == "poly":
            raise FcrmInputError("a0_m_s2: amplitude too large for the polynomial propagators")
    lanes = lanes or lane_width(p.n)
    lanes = min(lanes, ns) if ns < lanes else lanes
    lp = -(-ns // lanes) * lanes
    sc = np.empty((nrow, lp))
    sc[:, :ns] = scales
    sc[:, ns:] = scales[:, -1:]
    hmax = max(len(h) for h in harmonics)
    hf, ha, hph = (np.zeros((nrow, hmax)) for _ in range(3))
    nsteps = np.empty(nrow, np.int64)
    jmax = np.empty(nrow, np.int64)
    amaxs, wexc = np.empty(nrow), np.empty(nrow)
    for r, h in enumerate(harmonics):
        h = np.asarray(h, float).reshape(-1, 3)
        hf[r, :len(h)], ha[r, :len(h)], hph[r, :len(h)] = h[:, 0], h[:, 1], h[:, 2]
        amaxs[r] = float(np.max(np.abs(sc[r]))) * float(np.sum(np.abs(h[:, 1])))
        wexc[r] = float(np.max(np.abs(h[:, 0])))
        nsteps[r], jmax[r] = steps_for(p, periods[r], amaxs[r], wexc[r], order, step_factor)
    nsteps, jmax = _with_sidebands(p, nsteps, jmax, periods, amaxs, wexc, order, step_factor)
    rows, lane0 = np.meshgrid(np.arange(nrow), np.arange(0, lp, lanes), indexing="ij")
    rows, lane0 = rows.ravel(), lane0.ravel()
    # most expensive units first, scheduled dynamically one at a time: balances the cores
    cost = nsteps[rows] * (order + jmax[rows])
    idx = np.argsort(-cost, kind="stable")
    n2 = 2 * p.n
    mono = np.empty((nrow, lp, n2, n2)) if keep else np.empty((1, 1, n2, n2))
    old = _kernels.set_chunksize(1)
    try:
        res = _kernels.batch_max_multiplier(
            p.kt, p.dt, p.gt, p.kdiag, p.ddiag, periods, nsteps, jmax, hf, ha, hph, sc,
            rows[idx].astype(np.int64), lane0[idx].astype(np.int64), lanes, order, keep, mono)
    finally:
        _kernels.set_chunksize(old)
    res = res[:, :ns]
    if keep:
        _lapack_unconverged(res, mono[:, :ns], p)
        return res, mono[:, :ns], nsteps
    if np.any(res < 0):
        _, mono, _ = evaluate(p, periods, harmonics, scales, order, True, step_factor, lanes,
                              "taylor")
        _lapack_unconverged(res, mono, p)
    return res, nsteps


def _lapack_unconverged(res: np.ndarray, mono: np.ndarray, p: Prepared) -> None:
    """Points whose compiled QR iteration did not converge (flagged -1): LAPACK, in place."""
    bad = np.argwhere(res < 0)
    s = np.r_[p.omega, np.ones(p.n)]
    for r, c in bad:
        res[r, c] = np.abs(np.linalg.eigvals(s[:, None] * mono[r, c] / s[None, :])).max()


POLY_TERMS = 16  # powers of the amplitude scale kept per sub-interval propagator
POLY_REACH = 0.6  # a priori bound on a_max ||G/omega|| tau: the 16th term is below 1e-16
POLY_TAIL = 1e-15  # a posteriori: last kept term / sum of terms (scaled max norm)
POLY_DROP = 1e-18  # Horner degree: terms below this fraction of the sum are not evaluated
POLY_MIN_LANES = 2 * POLY_TERMS
# per-step truncation bound of the grid path, set from a 1e-10 target on the multiplier. The
# bound (rate sqrt(w_max^2 + a g) + |D| + Omega) overestimates the error of the full solution,
# but the high powers of the amplitude carry polynomial-in-time factors whose Taylor
# coefficients decay more slowly: rows needing at most POLY_LOOSE_TERMS powers use 1e-14,
# the others the 1e-16 of the per-lane path. Measured: every point of the paper's arm
# (N = 1, 3, 6) and of the test models within 1e-13, 3e-10 near multiplier collisions (where
# the eigenvalue is sqrt-sensitive) as the per-lane path; tests: wide grids against order 30
# at half the step
POLY_STEP_TOL = 1e-14
POLY_LOOSE_TERMS = 12
POLY_LANES = 32  # lanes per evaluation unit (the eigenvalue sweeps run across them; 32 measured
# 25-35 % faster per lane than 16 on the N = 6 bench grid: the lane loops' fixed costs are shared)


@dataclass(frozen=True)
class PolyPlan:
    """Sub-interval layout of the amplitude-polynomial path (one entry per row / interval)."""

    count: np.ndarray  # (P,) sub-intervals per period
    first: np.ndarray  # (P,) index of the row's first interval
    nsteps: np.ndarray  # (I,) Taylor steps per interval
    jmax: np.ndarray  # (I,) excitation Taylor terms
    degree: np.ndarray  # (I,) Horner degree evaluated
    steps_per_period: np.ndarray  # (P,)
    npow: np.ndarray  # (I,) powers of the amplitude computed
    mirror: np.ndarray  # (P,) intervals cover half the period, reused at the opposite amplitude


def _harm_arrays(harmonics: list[np.ndarray], nrow: int):
    hmax = max(len(h) for h in harmonics)
    hf, ha, hph = (np.zeros((nrow, hmax)) for _ in range(3))
    for r, h in enumerate(harmonics):
        h = np.asarray(h, float).reshape(-1, 3)
        hf[r, :len(h)], ha[r, :len(h)], hph[r, :len(h)] = h[:, 0], h[:, 1], h[:, 2]
    return hf, ha, hph


def poly_terms(beta: float) -> int:
    """Powers kept for a sub-interval of a priori reach beta = a_max ||G/omega|| tau: the first
    omitted term beta^P / P! is below 1e-17 (at least 4, at most POLY_TERMS)."""
    pt, term = 1, beta
    while pt < POLY_TERMS and term > 1e-17:
        pt += 1
        term *= beta / pt
    return max(4, pt)


def _poly_coefficients(p: Prepared, spans, hf, ha, hph, amax, count, npow, order,
                       step_factor):
    """Coefficients of all rows' sub-interval propagators over [0, spans[r]] and the
    per-interval plan."""
    ci, t0, h, nst, jm = [], [], [], [], []
    wmaxs = np.max(np.abs(hf), axis=1)
    tols = np.where(np.asarray(npow) <= POLY_LOOSE_TERMS, POLY_STEP_TOL, STEP_TOL)
    nss = np.array([_rho_steps(p, spans[r], amax[r], wmaxs[r], order, step_factor, tols[r])
                    for r in range(spans.size)], np.int64)
    nss = np.maximum(nss, sideband_steps(p, spans, amax, wmaxs, order, step_factor, tols))
    sfs = -(-nss // count)
    hhs = spans / (count * sfs)
    jms = excitation_terms_many(wmaxs * hhs, order)
    for r in range(spans.size):
        c = int(count[r])
        sf = int(sfs[r])
        hh = float(hhs[r])
        j = int(jms[r])
        for k in range(c):
            ci.append(r)
            t0.append(k * sf * hh)
            h.append(hh)
            nst.append(sf)
            jm.append(j)
    ci = np.asarray(ci, np.int64)
    nst = np.asarray(nst, np.int64)
    jm = np.asarray(jm, np.int64)
    npi = np.asarray(npow, np.int64)[ci]
    units = static_balance(np.argsort(-(nst * (order + jm) * npi), kind="stable"))
    coef = _kernels.batch_poly_coefficients(
        p.kt, p.dt, p.gt, p.kdiag, p.ddiag, np.asarray(t0), np.asarray(h), nst, jm,
        hf[ci], ha[ci], hph[ci], order, POLY_TERMS, npi, units)
    return ci, nst, jm, coef, npi


POLY_MAX_BYTES = 2**28  # coefficient storage beyond which the per-lane path is used
HALF_PERIOD_TOL = 1e-12


def half_period_odd(hf: np.ndarray, ha: np.ndarray, periods: np.ndarray) -> np.ndarray:
    """Rows whose excitation changes sign under a half-period shift, e(t + T/2) = -e(t): every
    harmonic with a non-zero amplitude has an odd number of cycles per period. For those the
    propagator over the second half is the first half's at the opposite amplitude."""
    cyc = np.abs(hf) * periods[:, None] / (2 * np.pi)
    odd = (np.abs(cyc - np.round(cyc)) <= HALF_PERIOD_TOL * np.maximum(cyc, 1.0)) \
        & (np.round(cyc) % 2 == 1)
    return np.all(odd | (ha == 0.0), axis=1) & np.any(ha != 0.0, axis=1)


def _evaluate_poly(p: Prepared, periods, harmonics, scales, order, keep, step_factor):
    """The amplitude-polynomial path; None where the amplitudes need more sub-intervals than
    POLY_MAX_BYTES of coefficients allow (huge a0: the per-lane path is cheaper then)."""
    nrow, ns = scales.shape
    per_interval = POLY_TERMS * (2 * p.n) ** 2 * 8
    hf, ha, hph = _harm_arrays(harmonics, nrow)
    amax = np.max(np.abs(scales), axis=1) * np.sum(np.abs(ha), axis=1)
    mirror = half_period_odd(hf, ha, periods)
    spans = np.where(mirror, 0.5, 1.0) * periods  # time covered by the computed intervals
    count = np.maximum(1, np.ceil(amax * p.g_scaled * spans * step_factor / POLY_REACH))
    if float(np.sum(count)) * per_interval > POLY_MAX_BYTES:
        return None
    count = count.astype(np.int64)
    npow = np.array([poly_terms(a * p.g_scaled * t * step_factor / c)
                     for a, t, c in zip(amax, spans, count, strict=True)], np.int64)
    sv = np.r_[p.omega, np.ones(p.n)]
    pw = np.arange(POLY_TERMS)
    todo = np.arange(nrow)
    parts: dict[int, tuple] = {}
    for _ in range(20):
        ci, nst, jm, coef, npi = _poly_coefficients(
            p, spans[todo], hf[todo], ha[todo], hph[todo], amax[todo], count[todo],
            npow[todo], order, step_factor)
        with np.errstate(over="ignore", invalid="ignore"):
            mag = np.max(np.abs(coef * sv[None, None, :, None] / sv[None, None, None, :]),
                         axis=(2, 3)) * amax[todo][ci, None] ** pw
            tot = mag.sum(axis=1)
            bad = ~(mag[np.arange(ci.size), npi - 1] <= POLY_TAIL * tot)
            # Horner degree: the highest power above POLY_DROP of the sum (0 if none)
            above = mag > POLY_DROP * tot[:, None]
        degs = np.where(above.any(axis=1), pw[-1] - np.argmax(above[:, ::-1], axis=1), 0)
        badrows = np.zeros(todo.size, bool)
        badrows[ci[bad]] = True
        for k, r in enumerate(todo):
            if not badrows[k]:
                sel = ci == k
                parts[int(r)] = (coef[sel], nst[sel], jm[sel], degs[sel], npi[sel])
        todo = todo[badrows]
        if todo.size == 0:
            break
        # more powers first, then shorter sub-intervals
        full = npow[todo] >= POLY_TERMS
        count[todo[full]] *= 2
        npow[todo[~full]] = POLY_TERMS
        if float(np.sum(count)) * per_interval > POLY_MAX_BYTES:
            return None
    else:
        return None
    first = np.zeros(nrow, np.int64)
    first[1:] = np.cumsum(count)[:-1]
    coef = np.concatenate([parts[r][0] for r in range(nrow)])
    degree = np.concatenate([parts[r][3] for r in range(nrow)]).astype(np.int64)
    nst_all = np.concatenate([parts[r][1] for r in range(nrow)])
    lanes = POLY_LANES
    lp = -(-ns // lanes) * lanes
    sc = np.empty((nrow, lp))
    sc[:, :ns] = scales
    sc[:, ns:] = scales[:, -1:]
    rows, lane0 = np.meshgrid(np.arange(nrow), np.arange(0, lp, lanes), indexing="ij")
    rows, lane0 = rows.ravel(), lane0.ravel()
    reps = np.where(mirror, 2, 1)
    cost = np.add.reduceat(degree, first) * reps  # the rows' intervals are contiguous
    idx = static_balance(np.argsort(-(cost[rows] + 50 * (count * reps)[rows]), kind="stable"))
    n2 = 2 * p.n
    mono = np.empty((nrow, lp, n2, n2)) if keep else np.empty((1, 1, n2, n2))
    res = _kernels.batch_poly_max_multiplier(
        coef, first, count, mirror, degree, sc, rows[idx].astype(np.int64),
        lane0[idx].astype(np.int64), lanes, np.r_[p.omega, np.ones(p.n)], keep, mono)
    spp = np.add.reduceat(nst_all, first) * reps
    res = res[:, :ns]
    if np.any(res < 0):  # the compiled QR did not converge somewhere (never seen): LAPACK
        if not keep:
            _, mono, _ = _evaluate_poly(p, periods, harmonics, scales, order, True, step_factor)
        _lapack_unconverged(res, mono[:, :ns], p)
    global LAST_PLAN
    LAST_PLAN = PolyPlan(count, first, nst_all,
                         np.concatenate([parts[r][2] for r in range(nrow)]), degree, spp,
                         np.concatenate([parts[r][4] for r in range(nrow)]), mirror)
    if keep:
        return res, mono[:, :ns], spp
    return res, spp


LAST_PLAN: PolyPlan | None = None  # layout of the latest poly evaluation (for the benchmark)


def flops_per_point(n: int, nsteps: np.ndarray, jmax: np.ndarray, order: int = DEFAULT_ORDER,
                    kdiag: bool = True, ddiag: bool = True) -> np.ndarray:
    """Floating-point operations the kernel executes per grid point (FMA = 2)."""
    w = 2 * n
    per_k = 2 * n * n * w + 2 * w * n * (n if not kdiag else 1) + 3 * w * n \
        + 2 * w * n * (n if not ddiag else 1)
    conv = np.array([sum(2 * n * w * (min(k, int(j)) + 1) for k in range(order - 1))
                     for j in np.atleast_1d(jmax)])
    summ = 3 * (order + 1) * n * w
    return np.asarray(nsteps) * ((order - 1) * per_k + conv + summ)


def poly_flops(plan: PolyPlan, n: int, lanes: np.ndarray, order: int = DEFAULT_ORDER,
               kdiag: bool = True, ddiag: bool = True) -> dict[str, float]:
    """Floating-point operations (FMA = 2) of one poly-path evaluation, by part: coefficient
    recursion (once per row), Horner + interval products (per lane), eigenvalues (nominal
    10 (2N)^3 per lane, Golub & Van Loan's count for the real Schur eigenvalues)."""
    m2 = 2 * n
    coef = 0.0
    for ns, jm, npw in zip(plan.nsteps, plan.jmax, plan.npow, strict=True):
        w = 2 * n * int(npw)
        per_k = 2 * n * n * w + (1 if kdiag else 2 * n) * n * w + 2 * n * w \
            + (2 if ddiag else 2 * n) * n * w
        conv = sum(2 * n * w * (min(k, int(jm)) + 1) for k in range(order - 1))
        coef += int(ns) * ((order - 1) * per_k + conv + 3 * order * n * w)
    lanes = np.asarray(lanes, float)
    horner = 0.0
    for r in range(plan.count.size):
        deg = plan.degree[plan.first[r]:plan.first[r] + plan.count[r]]
        reps = 2 if plan.mirror[r] else 1
        horner += lanes[r] * (2 * m2 * m2 * float(deg.sum()) * reps
                              + 2 * m2**3 * (int(plan.count[r]) * reps - 1))
    eig = 10.0 * m2**3 * float(lanes.sum())
    return {"coefficients": coef, "lanes": horner, "eigenvalues": eig}
