"""Geometrically exact reduced model of the arm (inextensible, unshearable Euler-Bernoulli).

The arm is described by its rotation angle, theta(s, t) = sum_i psi_i(s) q_i(t) with
psi_i = phi_i' the slopes of the linear modes (theta(0) = 0 at the clamp), so that to first
order the model is the linear modal model. In the moving base frame the centreline is

    x(s) = int_0^s cos theta,     y(s) = int_0^s sin theta        (exact, any rotation)

with mu = rho A ds + m_t delta(s - L) and the tip rotary inertia J_t:

    T = 1/2 int mu (x_t^2 + y_t^2) + 1/2 J_t theta_t(L)^2
    U = 1/2 EI int theta'^2 = 1/2 q^T K q                (curvature theta' is exact and linear)
    V_base = Rx''(t) int mu x + Ry''(t) int mu y          (base acceleration = uniform body force)

The cross term int mu (Rx' x_t + Ry' y_t) of the inertial kinetic energy equals
d/dt(...) - (Rx'' int mu x + Ry'' int mu y), hence V_base with a plus sign: to second order
int mu x = const - 1/2 q^T G q and int mu y = f^T q, which gives the cubic model's
`- Rx'' G q + Ry'' f`. With x_i = dx/dq_i = -int_0^s sin theta psi_i,
y_i = int_0^s cos theta psi_i and the velocity parts of the acceleration
h_x = -int_0^s cos theta theta_t^2, h_y = -int_0^s sin theta theta_t^2, virtual work gives

    M(q) q'' = -int mu [x_m (h_x + Rx'') + y_m (h_y + Ry'')] - K q - C q'
    M_mj(q)  = int mu (x_m x_j + y_m y_j) + J_t psi_m(L) psi_j(L)

with modal damping C = diag(2 zeta_p omega_p). Every integral is a composite Gauss quadrature;
running integrals use the panel-local spectral integration matrix (exact for the degree G-1
interpolant), so the tip values are the full integrals. The kernels are numba-compiled,
allocation-free, and write into caller-provided work arrays.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numba
import numpy as np
from numba import types
from numba.extending import overload

from fcrm import runge_kutta as _rk
from fcrm._docfill import docfill
from fcrm.config import Config
from fcrm.errors import FcrmInputError
from fcrm.exact.equilibrium import exact_equilibrium
from fcrm.excitation.kernel import base_accel, harmonic_acceleration  # noqa: F401 (re-export)
from fcrm.modal import modal_analysis
from fcrm.quadrature import _reference, composite_gauss
from fcrm.statics import EQUILIBRIUM_KEY, STATIC_KEY, check_buckling, static_acceleration

# the state and base-acceleration Parameters of the model's methods and kernels, and the
# Examples setup they share
_Q = "q : numpy.ndarray\n    Modal coordinates (N,) [m kg^1/2]."
_STATE = _Q + "\nqd : numpy.ndarray\n    Modal velocities (N,) [m kg^1/2 / s]."
_ARM = ">>> import fcrm\n>>> from fcrm.exact import build_exact_model"
doc = docfill(
    q=_Q, state=_STATE,
    state_base=_STATE + "\nax : float\n    Axial base acceleration Rx'' [m/s^2]."
    "\nay : float\n    Lateral base acceleration Ry'' [m/s^2].",
    arm=_ARM, np_arm=">>> import numpy as np\n" + _ARM)


def _frozen(a) -> np.ndarray:
    a = np.ascontiguousarray(np.array(a, dtype=np.float64))
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
@doc
class ExactModel:
    """N-mode geometrically exact arm model, SI units.

    Parameters
    ----------
    length : float
        Arm length L [m].
    rho_a : float
        Mass per length [kg/m].
    bending_stiffness : float
        EI [N m^2].
    tip_mass : float
        Payload [kg].
    tip_inertia : float
        Payload rotary inertia J_t [kg m^2].
    nodes : numpy.ndarray
        (Q,) composite Gauss nodes on [0, L] (panels x order) [m].
    weights : numpy.ndarray
        (Q,) Gauss weights [m].
    panels : int
        Quadrature panels.
    order : int
        Gauss points per panel.
    local_running : numpy.ndarray
        (G, G): int from the panel start to node a of the interpolant.
    local_weights : numpy.ndarray
        (G,) local weights.
    psi : numpy.ndarray
        (N, Q) = phi_i'(s) [kg^-1/2 m^-1] (theta = psi^T q in rad for q in m kg^1/2).
    phi : numpy.ndarray
        (N, Q) = int_0^s psi_i = phi_i(s).
    psi_tip : numpy.ndarray
        (N,) = phi_i'(L).
    tip_shape : numpy.ndarray
        (N,) = phi_i(L) (linear tip deflection).
    stiffness : numpy.ndarray
        K (N, N).
    damping : numpy.ndarray
        C (N, N).
    natural_frequencies : numpy.ndarray
        Linear natural frequencies (N,) [rad/s] (``natural_frequencies_hz`` in [Hz]).
    damping_ratios : numpy.ndarray
        (N,) [-].
    label : str
        Name of the model.
    meta : dict
        Build settings.

    Examples
    --------
    %(arm)s
    >>> model = build_exact_model(fcrm.load_config(), modes=1)
    >>> print(f"{model.natural_frequencies_hz[0]:.3f} Hz")
    7.086 Hz
    """

    length: float
    rho_a: float
    bending_stiffness: float
    tip_mass: float
    tip_inertia: float
    nodes: np.ndarray
    weights: np.ndarray
    panels: int
    order: int
    local_running: np.ndarray  # (G, G): int_{panel start}^{node a} of the interpolant
    local_weights: np.ndarray  # (G,)
    psi: np.ndarray
    phi: np.ndarray
    psi_tip: np.ndarray
    tip_shape: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    natural_frequencies: np.ndarray
    damping_ratios: np.ndarray
    label: str = ""
    meta: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        for name in ("nodes", "weights", "local_running", "local_weights", "psi", "phi",
                     "psi_tip", "tip_shape", "stiffness", "damping", "natural_frequencies",
                     "damping_ratios"):
            object.__setattr__(self, name, _frozen(getattr(self, name)))

    @property
    def modes(self) -> int:
        """Number of retained shape functions N.

        Returns
        -------
        int
            N, the rows of psi.

        Examples
        --------
        %(arm)s
        >>> build_exact_model(fcrm.load_config(), modes=2).modes
        2
        """
        return self.psi.shape[0]

    @property
    def natural_frequencies_hz(self) -> np.ndarray:
        """Linear natural frequencies [Hz].

        Returns
        -------
        numpy.ndarray
            natural_frequencies / (2 pi) (N,) [Hz].

        Examples
        --------
        The bare arm's clamped-free frequencies lambda_k^2 / (2 pi L^2) sqrt(EI / rho A),
        lambda = 1.87510, 4.69409: 7.0862 and 44.4083 Hz.

        %(arm)s
        >>> two = build_exact_model(fcrm.load_config(), modes=2)
        >>> two.natural_frequencies_hz.round(4).tolist()
        [7.0862, 44.4083]
        """
        return self.natural_frequencies / (2 * np.pi)

    def as_tuple(self) -> tuple:
        """Return the numba model tuple for the compiled kernels.

        Returns
        -------
        tuple
            The arrays (rho_a w, S, w_local, psi, psi_tip, K, C, par) with
            par = [m_t, J_t, L].

        Examples
        --------
        %(arm)s
        >>> mdl = build_exact_model(fcrm.load_config(), modes=1).as_tuple()
        >>> len(mdl), mdl[-1].tolist()  # bare arm: no tip mass or inertia, L = 0.4 m
        (8, [0.0, 0.0, 0.4])
        """
        return (np.ascontiguousarray(self.rho_a * self.weights), self.local_running,
                self.local_weights, self.psi, self.psi_tip, self.stiffness, self.damping,
                np.array([self.tip_mass, self.tip_inertia, self.length]))

    def workspace(self) -> tuple:
        """Fresh work arrays for the kernels (allocated once per integration).

        Returns
        -------
        tuple of numpy.ndarray
            The work arrays.

        Examples
        --------
        %(arm)s
        >>> ws = build_exact_model(fcrm.load_config(), modes=2).workspace()
        >>> [w.shape for w in ws]  # N = 2 modes on 24 quadrature nodes
        [(6, 24), (6,), (4, 24), (2, 3)]
        """
        n, q = self.psi.shape
        return (np.empty((2 * n + 2, q)), np.empty(2 * n + 2), np.empty((4, q)),
                np.empty((n, n + 1)))

    # --- numpy-facing helpers (call the compiled kernels) ---------------------------------
    def mass_and_force(self, q: np.ndarray, qd: np.ndarray, ax: float = 0.0,
                       ay: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """Return the mass matrix M(q) and the generalized force F with M q'' = F.

        Parameters
        ----------
        %(state_base)s

        Returns
        -------
        M : numpy.ndarray
            The mass matrix (N, N) [kg^0].
        F : numpy.ndarray
            The generalized force F(q, q', Rx'', Ry'') (N,) [m kg^1/2 / s^2].

        Examples
        --------
        At rest on a base at rest: the mass-normalised shapes give M = I and F = 0.

        %(np_arm)s
        >>> M, F = build_exact_model(fcrm.load_config(), modes=2).mass_and_force(np.zeros(2),
        ...                                                                      np.zeros(2))
        >>> bool(np.allclose(M, np.eye(2), atol=1e-12)), bool(np.all(F == 0.0))
        (True, True)
        """
        q, qd = _vec(q, self.modes), _vec(qd, self.modes)
        n = self.modes
        M = np.empty((n, n))
        F = np.empty(n)
        mass_force(q, qd, ax, ay, self.as_tuple(), self.workspace(), M, F)
        return M, F

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """State-dependent mass matrix M(q) (N, N).

        Parameters
        ----------
        %(q)s

        Returns
        -------
        numpy.ndarray
            The mass matrix M(q) (N, N) [kg^0].

        Examples
        --------
        A mass matrix is symmetric positive definite, deflected (here 3 cm at the tip) too:

        %(np_arm)s
        >>> M = build_exact_model(fcrm.load_config(), modes=2).mass_matrix(np.array([5e-3, 1e-3]))
        >>> bool(np.allclose(M, M.T)), bool(np.all(np.linalg.eigvalsh(M) > 0))
        (True, True)
        """
        return self.mass_and_force(q, np.zeros(self.modes))[0]

    def acceleration(self, q: np.ndarray, qd: np.ndarray, ax: float = 0.0,
                     ay: float = 0.0) -> np.ndarray:
        """Return q'' (N,) at base accelerations ax = Rx'', ay = Ry'' [m/s^2].

        Parameters
        ----------
        %(state_base)s

        Returns
        -------
        numpy.ndarray
            The modal accelerations q'' (N,) [m kg^1/2 / s^2].

        Examples
        --------
        At rest the lateral base acceleration drives each mode with the cubic ROM's linear
        forcing, q'' = -M0^-1 f Ry'':

        %(np_arm)s
        >>> cfg = fcrm.load_config()
        >>> qdd = build_exact_model(cfg, modes=2).acceleration(np.zeros(2), np.zeros(2), ay=1.0)
        >>> rom = fcrm.build_rom(cfg, modes=2)
        >>> bool(np.allclose(qdd, -np.linalg.solve(rom.mass, rom.forcing), rtol=1e-8))
        True
        """
        M, F = self.mass_and_force(q, qd, ax, ay)
        return np.linalg.solve(M, F)

    def energy(self, q: np.ndarray, qd: np.ndarray) -> float:
        """Kinetic + bending energy [J] (base at rest).

        Parameters
        ----------
        %(state)s

        Returns
        -------
        float
            Energy [J].

        Examples
        --------
        A static deflection stores omega^2 q^2 / 2 (mass-normalised mode 1): 0.5 *
        44.5238^2 * 1e-6 = 9.9118e-4 J for q = 1e-3 m kg^1/2.

        %(np_arm)s
        >>> bent = build_exact_model(fcrm.load_config(), modes=1)
        >>> print(f"{bent.energy(np.array([1e-3]), np.zeros(1)):.4e} J")
        9.9118e-04 J
        """
        q, qd = _vec(q, self.modes), _vec(qd, self.modes)
        return float(0.5 * qd @ self.mass_matrix(q) @ qd + 0.5 * q @ self.stiffness @ q)

    def tip(self, q: np.ndarray) -> tuple[float, float, float]:
        """Tip state of the configuration q.

        Parameters
        ----------
        %(q)s

        Returns
        -------
        tuple of float
            The transverse tip deflection y(L) [m], axial pull-back L - x(L) [m] and tip
            rotation theta(L) [rad].

        Examples
        --------
        A 1 mm deflection in mode 1's linear shape (phi_1(L) = 2 / sqrt(rho A L) = 6.0407
        for the bare arm): the tip is at 1 mm to 2e-6, pulled back by 1.5 um.

        %(np_arm)s
        >>> arm = build_exact_model(fcrm.load_config(), modes=1)
        >>> y, pull, theta = arm.tip(np.array([1e-3 / arm.tip_shape[0]]))
        >>> print(f"{1e3 * y:.5f} mm, {1e6 * pull:.2f} um, {arm.tip_shape[0]:.4f}")
        1.00000 mm, 1.45 um, 6.0407
        """
        q = _vec(q, self.modes)
        return tip_state(q, self.as_tuple())

    def centreline(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Return x(s), y(s) [m] at the quadrature nodes for the configuration q.

        Parameters
        ----------
        %(q)s

        Returns
        -------
        x : numpy.ndarray
            Axial positions [m].
        y : numpy.ndarray
            Transverse positions [m].

        Examples
        --------
        Undeflected, the centreline is the quadrature nodes on the x axis:

        %(np_arm)s
        >>> straight = build_exact_model(fcrm.load_config(), modes=1)
        >>> x, y = straight.centreline(np.zeros(1))
        >>> bool(np.allclose(x, straight.nodes)), float(abs(y).max())
        (True, 0.0)
        """
        q = _vec(q, self.modes)
        th = q @ self.psi
        ws = self.workspace()
        out = np.empty((2, self.nodes.size))
        centreline_into(th, self.as_tuple(), ws, out)
        return out[0], out[1]


def _vec(v, n: int) -> np.ndarray:
    v = np.ascontiguousarray(np.asarray(v, dtype=np.float64).reshape(-1))
    if v.size != n:
        raise FcrmInputError(f"q: expected {n} modal coordinates (got {v.size})")
    return v


def default_panels(modes: int) -> int:
    """Composite panels of order 8 used by build_exact_model: relative error of M and F below
    1e-12 at theta(L) ~ 1.2 rad for N <= 5 (tests/test_exact_model.py checks it)."""
    return max(2, modes + 1)


@doc
def build_exact_model(config: Config, modes: int | None = None, panels: int | None = None,
                      order: int = 8) -> ExactModel:
    """Build the geometrically exact N-mode model of the configured arm.

    Shape functions: slopes of the linear modes of fcrm.modal; damping as in
    fcrm.rom.build_rom: C = 2 zeta_p omega_p.

    Parameters
    ----------
    config : Config
        The arm.
    modes : int, optional
        Number of modes N >= 1 (default ``config.model.modes``).
    panels : int, optional
        Quadrature panels on [0, L] (default from N).
    order : int
        Gauss points per panel, >= 2.

    Returns
    -------
    ExactModel
        The model, integrated by fcrm.simulate.simulate / steady_state.

    Examples
    --------
    %(arm)s
    >>> model = build_exact_model(fcrm.load_config(), modes=1)
    >>> model.modes, model.length
    (1, 0.4)
    """
    n = config.model.modes if modes is None else int(modes)
    if n < 1:
        raise FcrmInputError(f"model.modes: must be >= 1 (got {n})")
    p = default_panels(n) if panels is None else int(panels)
    if p < 1 or order < 2:
        raise FcrmInputError("exact quadrature: panels >= 1 and order >= 2")
    modal = modal_analysis(config, n)
    L = config.beam.length
    x, w = composite_gauss(L, p, order)
    _, wref, Sref = _reference(order)
    h = L / p
    xl = np.array([L])
    omega = modal.omega_rad_s
    zeta = np.array(config.damping.ratios(list(omega * config.beam.time_scale)))
    psi = modal.shapes(x, 1)
    ei = config.beam.bending_stiffness
    # K_ij = EI int psi_i' psi_j' = omega_i^2 delta_ij for the exact modes; a finer rule than
    # the dynamics' keeps it at machine precision
    xf, wf = composite_gauss(L, max(8, 3 * n), 16)
    d2 = modal.shapes(xf, 2)
    K = ei * (d2 * wf) @ d2.T
    K = 0.5 * (K + K.T)
    C = np.diag(2.0 * zeta * omega)
    model = ExactModel(
        length=L, rho_a=config.beam.mass_per_length, bending_stiffness=ei,
        tip_mass=config.payload.mass, tip_inertia=config.payload.rotary_inertia,
        nodes=x, weights=w, panels=p, order=order, local_running=0.5 * h * Sref,
        local_weights=0.5 * h * wref, psi=psi, phi=modal.shapes(x, 0),
        psi_tip=modal.shapes(xl, 1)[:, 0], tip_shape=modal.shapes(xl, 0)[:, 0],
        stiffness=K, damping=C, natural_frequencies=omega, damping_ratios=zeta,
        label=f"exact, m_t = {config.payload.mass:g} kg",
        meta={"payload_mass_kg": config.payload.mass, "beta_l": modal.beta_l.tolist()})
    if config.gravity.active:
        # the static load and equilibrium ride along (fcrm.statics): fcrm.simulate then
        # runs about the equilibrium
        import dataclasses

        check_buckling(config)
        ax, ay = static_acceleration(config)
        q0 = exact_equilibrium(model, ax, ay)[0]
        model = dataclasses.replace(model, meta=dict(model.meta) | {
            STATIC_KEY: (ax, ay), EQUILIBRIUM_KEY: q0.tolist(),
            "static_tip_m": float(model.tip(q0)[0])})
    return model


# --- compiled kernels -------------------------------------------------------------------

@numba.njit(cache=True)
def _running(f: np.ndarray, S: np.ndarray, wl: np.ndarray, out: np.ndarray, row: int) -> float:
    """out[row, k] = int_0^{s_k} f (panel-wise spectral); returns int_0^L f."""
    g = wl.shape[0]
    npan = f.shape[0] // g
    off = 0.0
    for p in range(npan):
        b0 = p * g
        tot = 0.0
        for a in range(g):
            acc = 0.0
            for b in range(g):
                acc += S[a, b] * f[b0 + b]
            out[row, b0 + a] = off + acc
            tot += wl[a] * f[b0 + a]
        off += tot
    return off


@numba.njit(cache=True)
def mass_force(q: np.ndarray, qd: np.ndarray, ax: float, ay: float, mdl: tuple, ws: tuple,
               M: np.ndarray, F: np.ndarray) -> None:
    """Mass matrix M(q) and generalized force F (M q'' = F) into M (N, N) and F (N,)."""
    mw, S, wl, psi, ptip, K, C, par = mdl
    A, tot, tw, _ = ws
    n = q.shape[0]
    nq = psi.shape[1]
    mt = par[0]
    jt = par[1]
    c = tw[0]
    s = tw[1]
    om2 = tw[2]
    f = tw[3]
    for k in range(nq):
        th = 0.0
        om = 0.0
        for i in range(n):
            th += psi[i, k] * q[i]
            om += psi[i, k] * qd[i]
        c[k] = math.cos(th)
        s[k] = math.sin(th)
        om2[k] = om * om
    # rows 0..n-1: x_i(s); n..2n-1: y_i(s); 2n: h_x; 2n+1: h_y
    for i in range(n):
        for k in range(nq):
            f[k] = -s[k] * psi[i, k]
        tot[i] = _running(f, S, wl, A, i)
        for k in range(nq):
            f[k] = c[k] * psi[i, k]
        tot[n + i] = _running(f, S, wl, A, n + i)
    for k in range(nq):
        f[k] = -c[k] * om2[k]
    tot[2 * n] = _running(f, S, wl, A, 2 * n)
    for k in range(nq):
        f[k] = -s[k] * om2[k]
    tot[2 * n + 1] = _running(f, S, wl, A, 2 * n + 1)
    hxl = tot[2 * n] + ax
    hyl = tot[2 * n + 1] + ay
    for m in range(n):
        acc = 0.0
        for k in range(nq):
            acc += mw[k] * (A[m, k] * (A[2 * n, k] + ax) + A[n + m, k] * (A[2 * n + 1, k] + ay))
        acc += mt * (tot[m] * hxl + tot[n + m] * hyl)
        r = -acc
        for j in range(n):
            r -= K[m, j] * q[j] + C[m, j] * qd[j]
        F[m] = r
        for j in range(m, n):
            acc = 0.0
            for k in range(nq):
                acc += mw[k] * (A[m, k] * A[j, k] + A[n + m, k] * A[n + j, k])
            acc += mt * (tot[m] * tot[j] + tot[n + m] * tot[n + j]) + jt * ptip[m] * ptip[j]
            M[m, j] = acc
            M[j, m] = acc


@numba.njit(cache=True)
def _cholesky_solve(mw: np.ndarray, n: int, out: np.ndarray) -> bool:
    """Solve the SPD system held in mw[:, :n] | mw[:, n] in place; False if not SPD/finite."""
    for j in range(n):
        d = mw[j, j]
        for k in range(j):
            d -= mw[j, k] * mw[j, k]
        if not (d > 0.0) or not math.isfinite(d):
            return False
        d = math.sqrt(d)
        mw[j, j] = d
        for i in range(j + 1, n):
            v = mw[i, j]
            for k in range(j):
                v -= mw[i, k] * mw[j, k]
            mw[i, j] = v / d
    for i in range(n):
        v = mw[i, n]
        for k in range(i):
            v -= mw[i, k] * out[k]
        out[i] = v / mw[i, i]
    for i in range(n - 1, -1, -1):
        v = out[i]
        for k in range(i + 1, n):
            v -= mw[k, i] * out[k]
        out[i] = v / mw[i, i]
        if not math.isfinite(out[i]):
            return False
    return True


@numba.njit(cache=True)
@doc
def exact_accel(q: np.ndarray, qd: np.ndarray, ax: float, ay: float, mdl: tuple, ws: tuple,
                out: np.ndarray) -> bool:
    """Write the modal accelerations q'' into out at base accelerations ax, ay (compiled).

    Parameters
    ----------
    %(state_base)s
    mdl : tuple
        The compiled model, `ExactModel.as_tuple`.
    ws : tuple
        Work arrays, `ExactModel.workspace`.
    out : numpy.ndarray
        Output q'' (N,) [m kg^1/2 / s^2].

    Returns
    -------
    bool
        False when M(q) is singular or the result is not finite.

    Examples
    --------
    The compiled kernel behind `ExactModel.acceleration`:

    >>> import numpy as np
    >>> import fcrm
    >>> from fcrm.exact import build_exact_model, exact_accel
    >>> arm2 = build_exact_model(fcrm.load_config(), modes=2)
    >>> q, qd, out = np.array([0.01, 0.0]), np.array([0.0, 0.5]), np.empty(2)
    >>> ok = exact_accel(q, qd, 0.0, 9.80665, arm2.as_tuple(), arm2.workspace(), out)
    >>> ok, bool(np.allclose(out, arm2.acceleration(q, qd, 0.0, 9.80665)))
    (True, True)
    """
    mwk = ws[3]
    n = q.shape[0]
    M = mwk[:, :n]
    F = mwk[:, n]
    mass_force(q, qd, ax, ay, mdl, ws, M, F)
    return _cholesky_solve(mwk, n, out)


@numba.njit(cache=True)
def exact_rhs(t: float, y: np.ndarray, mdl: tuple, harm, ws: tuple,
              out: np.ndarray) -> bool:
    """Write dy/dt of the state y = [q, q'] at time t into out (compiled).

    Parameters
    ----------
    t : float
        Time [s].
    y : numpy.ndarray
        State [q, q'] (2N,) [m kg^1/2, m kg^1/2 / s].
    mdl : tuple
        The compiled model, `ExactModel.as_tuple`.
    harm : numpy.ndarray or tuple
        Harmonic rows (nh, 4) or the packed base motion (harm, seg, rip, mv) with moves and
        servo ripple (`fcrm.excitation.BaseMotion.pack`), see `fcrm.excitation.kernel`.
    ws : tuple
        Work arrays, `ExactModel.workspace`.
    out : numpy.ndarray
        Output dy/dt (2N,).

    Returns
    -------
    bool
        False on a singular or non-finite state.

    Examples
    --------
    At rest under a lateral acceleration of 1 m/s^2 the velocities are zero and the
    accelerations are `ExactModel.acceleration`'s:

    >>> import numpy as np
    >>> import fcrm
    >>> from fcrm.exact import build_exact_model, exact_rhs
    >>> from fcrm.excitation import lateral
    >>> rest = build_exact_model(fcrm.load_config(), modes=1)
    >>> dy = np.empty(2)
    >>> exact_rhs(0.0, np.zeros(2), rest.as_tuple(), lateral(1.0, 5.0).pack(), rest.workspace(),
    ...           dy)
    True
    >>> dy[0], bool(np.isclose(dy[1], rest.acceleration(np.zeros(1), np.zeros(1), ay=1.0)[0]))
    (np.float64(0.0), True)
    """
    n = y.shape[0] // 2
    ax, ay = base_accel(t, harm)
    for i in range(n):
        out[i] = y[n + i]
    return exact_accel(y[:n], y[n:], ax, ay, mdl, ws, out[n:])


# --- the exact model's binding to fcrm.runge_kutta's kernels (resolved by the tuple's type) ---

def _exact(mdl) -> bool:
    # as_tuple's 8 arrays (the cubic model's tuple has 13)
    return isinstance(mdl, types.BaseTuple) and len(mdl) == 8


@overload(_rk.rhs, inline="always")
def _bind_rhs(t, y, mdl, exc, dy, ws):
    if _exact(mdl):
        def impl(t, y, mdl, exc, dy, ws):
            return exact_rhs(t, y, mdl, exc, ws, dy)
        return impl


@overload(_rk.state_size, inline="always")
def _bind_size(mdl, y):
    if _exact(mdl):
        return lambda mdl, y: y.shape[0]


@overload(_rk.stop_value, inline="always")
def _bind_stop(mdl, y):
    if _exact(mdl):
        # psi_tip: a run stops on the tip rotation theta(L)
        return lambda mdl, y: _rk.weighted_sum(mdl[4], y)


@numba.njit(cache=True)
def kernel_workspace(mdl: tuple, n: int) -> tuple:
    """Fresh work arrays of the compiled kernels for n modes (as ExactModel.workspace)."""
    nq = mdl[3].shape[1]
    return (np.empty((2 * n + 2, nq)), np.empty(2 * n + 2), np.empty((4, nq)),
            np.empty((n, n + 1)))


@numba.njit(cache=True)
def tip_state(q: np.ndarray, mdl: tuple) -> tuple[float, float, float]:
    """(y(L) [m], L - x(L) [m], theta(L) [rad]) for modal coordinates q (one Gauss pass)."""
    _, _, wl, psi, ptip, _, _, par = mdl
    g = wl.shape[0]
    nq = psi.shape[1]
    xl = 0.0
    yl = 0.0
    for k in range(nq):
        th = 0.0
        for i in range(q.shape[0]):
            th += psi[i, k] * q[i]
        w = wl[k % g]
        xl += w * math.cos(th)
        yl += w * math.sin(th)
    tl = 0.0
    for i in range(q.shape[0]):
        tl += ptip[i] * q[i]
    return yl, par[2] - xl, tl


@numba.njit(cache=True)
def centreline_into(th: np.ndarray, mdl: tuple, ws: tuple, out: np.ndarray) -> None:
    """x(s), y(s) [m] at the nodes for the angle field th (Q,) into out (2, Q)."""
    S = mdl[1]
    wl = mdl[2]
    f = ws[2][3]
    for k in range(th.shape[0]):
        f[k] = math.cos(th[k])
    _running(f, S, wl, out, 0)
    for k in range(th.shape[0]):
        f[k] = math.sin(th[k])
    _running(f, S, wl, out, 1)
