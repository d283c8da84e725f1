"""Independent geometrically exact check: a planar corotational Euler-Bernoulli beam FE.

Crisfield (1991, Vol. 1, Sec. 7.3) two-node corotational element: the element's rigid motion is
taken out exactly (current chord length l and angle beta), the local deformations

    u_l = l - l0,   theta_1l = theta_1 - (beta - beta0),   theta_2l = theta_2 - (beta - beta0)

are small and carry the linear Euler-Bernoulli stiffness (N = EA u_l / l0, moments
EI / l0 [[4, 2], [2, 4]]); internal force f = B^T [N, M1, M2] and the consistent tangent
K = B^T K_l B + N z z^T / l + (M1 + M2)(r z^T + z r^T) / l^2. Nodal DOFs (u, w, theta) in the
base frame (node 0 clamped). Mass: lumped, rho A l0 per node (half at the ends) plus the tip
mass, nodal rotary inertia rho A l0^3 / 24 plus J_t at the tip (the beam's own rotary inertia
is O(l0^2) and vanishes with the mesh). Base accelerations act as the body force -m (Rx'', Ry'')
on every nodal mass. Damping: Kelvin-Voigt on the local deformation rates,
f_d = B^T (beta_kv K_l) B v, i.e. material damping of the curvature and axial strain rates; in
the rotation-angle model this is exactly C = beta_kv K (zeta_p = beta_kv omega_p / 2).

Time integration: generalized-alpha (Chung & Hulbert 1993), second order, rho_inf = 0.9 by
default: it damps the (physically meaningless) stiff axial/rotational nodal modes within a few
dozen steps, while the algorithmic damping of the bending modes is O((omega dt)^3), ~3e-10 at
400 steps per period, far below any modal damping used here. Full Newton iterations with the
consistent tangent and a banded LDL^T solve.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from fcrm.config import Config
from fcrm.errors import FcrmInputError
from fcrm.excitation.kernel import harmonic_acceleration


@dataclass(frozen=True, eq=False)
class CorotationalBeam:
    """FE model: elements; l0 [m]; EA [N]; EI [N m^2]; kv, kv_axial Kelvin-Voigt times [s]
    for bending and axial strain; mass (3 n_free,) lumped diagonal [kg, kg m^2]; nodal
    translational masses node_mass (n_free,) [kg] (body-force weights)."""

    elements: int
    length: float
    l0: float
    ea: float
    ei: float
    kv: float
    kv_axial: float
    mass: np.ndarray
    node_mass: np.ndarray

    @property
    def dofs(self) -> int:
        """Free DOFs 3 * elements."""
        return 3 * self.elements

    def params(self) -> np.ndarray:
        """[l0, EA, EI, kv, kv_axial] for the kernels."""
        return np.array([self.l0, self.ea, self.ei, self.kv, self.kv_axial])


def build_corotational(config: Config, elements: int = 40, kelvin_voigt_s: float = 0.0,
                       kelvin_voigt_axial_s: float | None = None) -> CorotationalBeam:
    """Corotational FE of the configured arm; kelvin_voigt_s = beta [s] (stiffness-
    proportional damping: zeta_p = beta omega_p / 2), axial default equal to bending."""
    if elements < 2:
        raise FcrmInputError(f"elements: must be >= 2 (got {elements})")
    if not (kelvin_voigt_s >= 0 and math.isfinite(kelvin_voigt_s)):
        raise FcrmInputError("kelvin_voigt_s: must be finite and >= 0")
    b = config.beam
    L, rho_a = b.length, b.mass_per_length
    l0 = L / elements
    mt = np.full(elements, rho_a * l0)
    mt[-1] = 0.5 * rho_a * l0 + config.payload.mass
    jr = np.full(elements, rho_a * l0**3 / 24.0)
    jr[-1] = 0.5 * jr[0] + config.payload.rotary_inertia
    mass = np.empty(3 * elements)
    mass[0::3], mass[1::3], mass[2::3] = mt, mt, jr
    ka = kelvin_voigt_s if kelvin_voigt_axial_s is None else kelvin_voigt_axial_s
    return CorotationalBeam(elements, L, l0, b.youngs_modulus * b.section_area,
                            b.bending_stiffness, kelvin_voigt_s, ka, mass, mt)


# --- element and assembly ----------------------------------------------------------------

@numba.njit(cache=True)
def _element(e: int, u: np.ndarray, v: np.ndarray, par: np.ndarray, fe: np.ndarray,
             ke: np.ndarray, ce: np.ndarray, idx: np.ndarray, B: np.ndarray,
             sc: np.ndarray) -> None:
    """Internal + damping force fe (6,), tangent ke and damping matrix ce (6, 6) of element e;
    idx (6,) global free DOF numbers (-1 for the clamped node); B (3, 6), sc (4, 6) scratch."""
    l0, ea, ei, kv, kva = par[0], par[1], par[2], par[3], par[4]
    d = sc[0]
    dv = sc[1]
    r = sc[2]
    z = sc[3]
    for c in range(3):
        idx[c] = 3 * (e - 1) + c if e >= 1 else -1
        idx[3 + c] = 3 * e + c
    for a in range(6):
        if idx[a] >= 0:
            d[a] = u[idx[a]]
            dv[a] = v[idx[a]]
        else:
            d[a] = 0.0
            dv[a] = 0.0
    x21 = l0 + d[3] - d[0]
    z21 = d[4] - d[1]
    ln = math.sqrt(x21 * x21 + z21 * z21)
    c = x21 / ln
    s = z21 / ln
    alpha = math.atan2(z21, x21)  # beta - beta0 (straight reference, beta0 = 0)
    t1 = d[2] - alpha
    t2 = d[5] - alpha
    # local rotations are small; wrapping only guards against a full turn of the element
    t1 = math.atan2(math.sin(t1), math.cos(t1))
    t2 = math.atan2(math.sin(t2), math.cos(t2))
    r[0], r[1], r[2], r[3], r[4], r[5] = -c, -s, 0.0, c, s, 0.0
    z[0], z[1], z[2], z[3], z[4], z[5] = s, -c, 0.0, -s, c, 0.0
    for a in range(6):
        B[0, a] = r[a]
        B[1, a] = -z[a] / ln
        B[2, a] = -z[a] / ln
    B[1, 2] += 1.0
    B[2, 5] += 1.0
    ka = ea / l0
    k4 = 4.0 * ei / l0
    k2 = 2.0 * ei / l0
    N = ka * (ln - l0)
    M1 = k4 * t1 + k2 * t2
    M2 = k2 * t1 + k4 * t2
    # Kelvin-Voigt on the local deformation rates B v
    r0 = 0.0
    r1 = 0.0
    r2 = 0.0
    for a in range(6):
        r0 += B[0, a] * dv[a]
        r1 += B[1, a] * dv[a]
        r2 += B[2, a] * dv[a]
    g0 = N + kva * ka * r0
    g1 = M1 + kv * (k4 * r1 + k2 * r2)
    g2 = M2 + kv * (k2 * r1 + k4 * r2)
    msum = M1 + M2
    for a in range(6):
        fe[a] = B[0, a] * g0 + B[1, a] * g1 + B[2, a] * g2
        b1a = k4 * B[1, a] + k2 * B[2, a]
        b2a = k2 * B[1, a] + k4 * B[2, a]
        for b in range(6):
            kax = ka * B[0, a] * B[0, b]
            kbe = b1a * B[1, b] + b2a * B[2, b]
            ke[a, b] = kax + kbe + N * z[a] * z[b] / ln \
                + msum * (r[a] * z[b] + z[a] * r[b]) / (ln * ln)
            ce[a, b] = kva * kax + kv * kbe


@numba.njit(cache=True)
def assemble(u: np.ndarray, v: np.ndarray, par: np.ndarray, nel: int, F: np.ndarray,
             KB: np.ndarray, CB: np.ndarray) -> None:
    """Global internal + damping force F and banded (lower, 6 diagonals) tangent KB, CB."""
    fe = np.empty(6)
    ke = np.empty((6, 6))
    ce = np.empty((6, 6))
    idx = np.empty(6, dtype=np.int64)
    B = np.empty((3, 6))
    sc = np.empty((4, 6))
    F[:] = 0.0
    KB[:, :] = 0.0
    CB[:, :] = 0.0
    for e in range(nel):
        _element(e, u, v, par, fe, ke, ce, idx, B, sc)
        for a in range(6):
            ia = idx[a]
            if ia < 0:
                continue
            F[ia] += fe[a]
            for b in range(6):
                ib = idx[b]
                if ib < 0 or ib > ia:
                    continue
                KB[ia, ia - ib] += ke[a, b]
                CB[ia, ia - ib] += ce[a, b]


@numba.njit(cache=True)
def band_ldl_solve(A: np.ndarray, rhs: np.ndarray, out: np.ndarray) -> bool:
    """Solve A x = rhs for symmetric A in lower band storage A[i, d] = A_(i, i-d) by LDL^T
    without pivoting (in place). The effective Newmark matrix of a pre-bent arm can be
    indefinite (moment terms of the geometric stiffness against the small nodal rotary
    inertia) but is dominated by its diagonal; False on a (near-)zero pivot."""
    n, bw = A.shape
    b = bw - 1
    scale = 0.0
    for i in range(n):
        scale = max(scale, abs(A[i, 0]))
    for j in range(n):
        dj = A[j, 0]
        for k in range(max(0, j - b), j):
            dj -= A[j, j - k] ** 2 * A[k, 0]
        if not (abs(dj) > 1e-13 * scale) or not math.isfinite(dj):
            return False
        A[j, 0] = dj
        for i in range(j + 1, min(n, j + b + 1)):
            sij = A[i, i - j]
            for k in range(max(0, i - b), j):
                sij -= A[i, i - k] * A[j, j - k] * A[k, 0]
            A[i, i - j] = sij / dj
    for i in range(n):
        sv = rhs[i]
        for k in range(max(0, i - b), i):
            sv -= A[i, i - k] * out[k]
        out[i] = sv
    for i in range(n):
        out[i] /= A[i, 0]
    for i in range(n - 1, -1, -1):
        sv = out[i]
        for k in range(i + 1, min(n, i + b + 1)):
            sv -= A[k, k - i] * out[k]
        out[i] = sv
    return True


@numba.njit(cache=True)
def _external(t: float, harm: np.ndarray, node_mass: np.ndarray, fx: np.ndarray) -> None:
    ax, ay = harmonic_acceleration(t, harm)
    for k in range(node_mass.shape[0]):
        fx[3 * k] = -node_mass[k] * ax
        fx[3 * k + 1] = -node_mass[k] * ay
        fx[3 * k + 2] = 0.0


@numba.njit(cache=True)
def newmark(par: np.ndarray, nel: int, mass: np.ndarray, node_mass: np.ndarray,
            harm: np.ndarray, u: np.ndarray, v: np.ndarray, t0: float, dt: float,
            nsteps: int, stride: int, tol: float, rho_inf: float, out: np.ndarray
            ) -> tuple[int, int, int]:
    """Generalized-alpha (Chung & Hulbert 1993) from (u, v) at t0 for nsteps of dt [s],
    advancing u, v in place; rho_inf = 1 is the trapezoidal rule. Every stride steps writes
    (t, u_tip, w_tip, theta_tip, kinetic energy) into out. Returns (status, max Newton
    iterations, rows); status 0 ok, 2 non-finite / singular, 3 Newton did not converge."""
    n = u.shape[0]
    am = (2.0 * rho_inf - 1.0) / (rho_inf + 1.0)
    af = rho_inf / (rho_inf + 1.0)
    gamma = 0.5 - am + af
    beta = 0.25 * (1.0 - am + af) ** 2
    a = np.empty(n)
    F = np.empty(n)
    F0 = np.empty(n)
    KB = np.empty((n, 6))
    CB = np.empty((n, 6))
    fx = np.empty(n)
    fx0 = np.empty(n)
    R = np.empty(n)
    du = np.empty(n)
    up = np.empty(n)
    vp = np.empty(n)
    a0 = np.empty(n)
    assemble(u, v, par, nel, F0, KB, CB)
    _external(t0, harm, node_mass, fx0)
    for i in range(n):
        a[i] = (fx0[i] - F0[i]) / mass[i]
    itmax = 0
    io = 0
    cm = (1.0 - am) / (beta * dt * dt)
    cc = (1.0 - af) * gamma / (beta * dt)
    for k in range(nsteps + 1):
        if k % stride == 0:
            out[io, 0] = t0 + k * dt
            out[io, 1] = u[n - 3]
            out[io, 2] = u[n - 2]
            out[io, 3] = u[n - 1]
            ek = 0.0
            for i in range(n):
                ek += 0.5 * mass[i] * v[i] * v[i]
            out[io, 4] = ek
            io += 1
        if k == nsteps:
            break
        _external(t0 + (k + 1) * dt, harm, node_mass, fx)
        for i in range(n):
            a0[i] = a[i]
            up[i] = u[i] + dt * v[i] + dt * dt * (0.5 - beta) * a[i]
            vp[i] = v[i] + dt * (1 - gamma) * a[i]
            u[i] = up[i] + dt * dt * beta * a[i]  # predictor: constant acceleration
        conv = False
        for it in range(30):
            for i in range(n):
                a[i] = (u[i] - up[i]) / (beta * dt * dt)
                v[i] = vp[i] + gamma * dt * a[i]
            assemble(u, v, par, nel, F, KB, CB)
            for i in range(n):
                R[i] = ((1 - af) * (fx[i] - F[i]) + af * (fx0[i] - F0[i])
                        - mass[i] * ((1 - am) * a[i] + am * a0[i]))
                for d in range(6):
                    KB[i, d] = (1 - af) * KB[i, d] + cc * CB[i, d]
                KB[i, 0] += cm * mass[i]
            if not band_ldl_solve(KB, R, du):
                return 2, itmax, io
            big = 0.0
            for i in range(n):
                u[i] += du[i]
                big = max(big, abs(du[i]))
            if not math.isfinite(big):
                return 2, itmax, io
            if big < tol:
                conv = True
                itmax = max(itmax, it + 1)
                break
        if not conv:
            return 3, itmax, io
        for i in range(n):
            a[i] = (u[i] - up[i]) / (beta * dt * dt)
            v[i] = vp[i] + gamma * dt * a[i]
        # forces at the converged state for the next step's alpha averages
        assemble(u, v, par, nel, F0, KB, CB)
        for i in range(n):
            fx0[i] = fx[i]
    return 0, itmax, io


@dataclass(frozen=True, eq=False)
class FEResult:
    """FE time history (every `stride` steps): t [s], tip transverse deflection w [m],
    pull-back -u [m], tip rotation [rad], kinetic energy [J]; final state u, v; bounded;
    newton_max (most Newton iterations in a step)."""

    t: np.ndarray
    tip_deflection_m: np.ndarray
    pullback_m: np.ndarray
    tip_rotation_rad: np.ndarray
    kinetic_energy_j: np.ndarray
    u: np.ndarray
    v: np.ndarray
    bounded: bool
    newton_max: int


def simulate_fe(beam: CorotationalBeam, duration_s: float, dt_s: float, harm: np.ndarray,
                u0: np.ndarray | None = None, v0: np.ndarray | None = None,
                stride: int = 1, t0: float = 0.0, tol: float = 1e-12,
                rho_inf: float = 0.9) -> FEResult:
    """Integrate the FE from (u0, v0) at t0 [s] for duration_s with step dt_s [s]; harm are
    harmonic base-acceleration rows (fcrm.exact.integrate.harmonic_rows)."""
    if not (dt_s > 0 and duration_s > 0 and math.isfinite(duration_s)):
        raise FcrmInputError("dt_s/duration_s: must be finite and > 0")
    n = beam.dofs
    u = np.zeros(n) if u0 is None else np.array(u0, dtype=float)
    v = np.zeros(n) if v0 is None else np.array(v0, dtype=float)
    nsteps = int(round(duration_s / dt_s))
    out = np.zeros((nsteps // stride + 1, 5))
    st, it, rows = newmark(beam.params(), beam.elements, beam.mass, beam.node_mass,
                           np.ascontiguousarray(harm, dtype=float), u, v, t0, dt_s, nsteps,
                           stride, tol, rho_inf, out)
    out = out[:rows]
    return FEResult(out[:, 0], out[:, 2], -out[:, 1], out[:, 3], out[:, 4], u, v, st == 0, it)


def linear_frequencies(beam: CorotationalBeam, count: int = 3) -> np.ndarray:
    """Lowest linear natural frequencies [rad/s] of the FE about the straight arm."""
    from scipy.linalg import eigh

    n = beam.dofs
    F = np.empty(n)
    KB = np.empty((n, 6))
    CB = np.empty((n, 6))
    assemble(np.zeros(n), np.zeros(n), beam.params(), beam.elements, F, KB, CB)
    K = np.zeros((n, n))
    for d in range(6):
        i = np.arange(d, n)
        K[i, i - d] = KB[d:, d]
        K[i - d, i] = KB[d:, d]
    w2 = eigh(K, np.diag(beam.mass), eigvals_only=True, subset_by_index=[0, 3 * count])
    # the axial modes are far above; keep the bending ones (lowest)
    return np.sqrt(w2[:count])
