"""Solving the circular whirl's harmonic equations (`fcrm.whirl.circular`): the branch
parametrised by the tip radius, its roots, the rotating-frame exponents and the backbone."""

from __future__ import annotations

import numpy as np

from fcrm.errors import FcrmInputError
from fcrm.rom_types import ReducedOrderModel
from fcrm.whirl.rom3d import out_of_plane_forcing

SCAN_POINTS = 200  # tip radii on the branch between SMALL x the search limit and the limit
BACKBONE_POINTS = 60  # tip radii of the backbone, up to the search limit
SMALL = 0.02  # below SMALL x the limit the radii are spaced geometrically (from 1e-6 x)
NEWTON_TOL = 1e-13  # relative step of Newton's method on the branch
NEWTON_ITER = 40
STEP_COMPLEX = 1e-30  # complex step of the Jacobians (exact to round-off)
GROWTH_RTOL = 1e-7  # an exponent's real part below this x max |lambda| counts as not growing


def _rotate(n: int) -> np.ndarray:
    """(2N, 2N) generator J of the rotation about x: (w, v) -> (-v, w) mode by mode."""
    z, e = np.zeros((n, n)), np.eye(n)
    return np.block([[z, -e], [e, z]])


def _eom(rom: ReducedOrderModel, fy: np.ndarray, q, qd, qdd, rz, ry):
    """Residual of the equations of motion (complex-step safe: no conj, no abs)."""
    return (rom.mass @ qdd + np.einsum("mikl,i,k,l->m", rom.inertia, q, q, qdd)
            + rom.damping @ qd + rom.stiffness @ q
            + np.einsum("mjkl,j,k,l->m", rom.cubic, q, q, q)
            + np.einsum("mikl,i,k,l->m", rom.inertia, q, qd, qd)
            + rz * rom.forcing + ry * fy)


def whirl_residual(rom: ReducedOrderModel, amplitudes: np.ndarray, omega_rad_s: float,
                   forcing: complex) -> np.ndarray:
    """Complex residual of the circular whirl's harmonic equations (N,).

    Parameters
    ----------
    rom : ReducedOrderModel
        A model in both planes of an isotropic arm (`build_spatial_rom`), 2N coordinates.
    amplitudes : numpy.ndarray
        (N,) complex modal amplitudes A [m kg^0.5]: q_w = Re(A e^{i Omega t}),
        q_v = Im(A e^{i Omega t}).
    omega_rad_s : float
        Whirl (and base) angular frequency Omega [rad/s].
    forcing : complex
        Complex base acceleration F [m/s^2]: Rz'' = Re(F e^{i Omega t}),
        Ry'' = Im(F e^{i Omega t}).

    Returns
    -------
    numpy.ndarray
        (N,) complex residual r_w + i r_v of the equations of motion at t = 0 [m kg^0.5/s^2];
        zero exactly on a whirl (then at every t).

    Examples
    --------
    >>> import numpy as np
    >>> from fcrm import load_config
    >>> from fcrm.whirl import build_spatial_rom
    >>> from fcrm.whirl.circular import whirl_residual
    >>> rom3 = build_spatial_rom(load_config(overrides={"beam.section": "round_bar",
    ...                                                 "beam.diameter": 0.01}), 1)
    >>> w = float(rom3.natural_frequencies[0])
    >>> a = -rom3.forcing[0] * 1.0 / (w**2 - (0.5 * w)**2 + 1j * 0.5 * w * rom3.damping[0, 0])
    >>> bool(abs(whirl_residual(rom3, np.array([a * 1e-6]), 0.5 * w, 1e-6)[0]) < 1e-14)
    True
    """
    a = np.asarray(amplitudes)
    q = np.concatenate([a.real, a.imag])
    r = _residual_real(rom, out_of_plane_forcing(rom), q, omega_rad_s, float(np.real(forcing)),
                       float(np.imag(forcing)))
    return _complex(r)


def _complex(r):
    n = len(r) // 2
    return r[:n] + 1j * r[n:]


def _residual_real(rom, fy, q, omega, fr, fi):
    jq = _rotate(len(q) // 2) @ q
    return _eom(rom, fy, q, omega * jq, -omega**2 * q, fr, fi)


def _jacobian(fun, x):
    """Jacobian of a real-analytic map by the complex step."""
    cols = []
    for j in range(len(x)):
        xj = x.astype(complex)
        xj[j] += 1j * STEP_COMPLEX
        cols.append(fun(xj).imag / STEP_COMPLEX)
    return np.array(cols).T


class _Branch:
    """The whirl branch at one Omega, parametrised by the tip radius rho.

    Unknowns x = [q (2N) = (Re A, Im A), Re F, Im F]; equations: the 2N real residuals and
    tip(A) = rho (the tip's complex amplitude real: the phase reference)."""

    def __init__(self, rom, omega):
        self.rom, self.omega = rom, omega
        self.fy = out_of_plane_forcing(rom)
        n = rom.modes // 2
        self.n = n
        self.tip = np.asarray(rom.tip_shape[:n])
        jr = _rotate(n)
        # on q(t) = R(Omega t) q: q' = Omega J q, q'' = -Omega^2 q, so the residual at t = 0 is
        # lin q + P[q, q, q] + Re F f_z + Im F f_y
        self.lin = rom.stiffness - omega**2 * rom.mass + omega * rom.damping @ jr
        e = rom.inertia
        self.cubic = (rom.cubic - omega**2 * e
                      + omega**2 * np.einsum("mikl,ka,lb->miab", e, jr, jr))
        self.cols = np.stack([rom.forcing, self.fy], axis=1)

    def equations(self, x, rho):
        n = self.n
        q = x[:2 * n]
        r = self.lin @ q + np.einsum("mjkl,j,k,l->m", self.cubic, q, q, q) + self.cols @ x[2 * n:]
        return np.concatenate([r, [self.tip @ x[:n] - rho, self.tip @ x[n:2 * n]]])

    def jacobian(self, x):
        n = self.n
        q = x[:2 * n]
        c = self.cubic
        d = (np.einsum("mjkl,k,l->mj", c, q, q) + np.einsum("mjkl,j,l->mk", c, q, q)
             + np.einsum("mjkl,j,k->ml", c, q, q))
        top = np.hstack([self.lin + d, self.cols])
        z = np.zeros(n)
        rows = np.array([np.concatenate([self.tip, z, [0.0, 0.0]]),
                         np.concatenate([z, self.tip, [0.0, 0.0]])])
        return np.vstack([top, rows])

    def seed(self, rho):
        """Linear solution at tip radius rho (the mode nearest resonance when singular)."""
        rom, n, w = self.rom, self.n, self.omega
        z = (rom.stiffness[:n, :n] - w**2 * rom.mass[:n, :n] + 1j * w * rom.damping[:n, :n])
        k = int(np.argmin(abs(rom.natural_frequencies[:n] - w)))
        a = np.zeros(n, complex)
        a[k] = rho / self.tip[k]
        f = 0.0
        if np.linalg.cond(z) < 1e12:
            g = np.linalg.solve(z, rom.forcing[:n])
            if abs(self.tip @ g) > 1e-9 * abs(self.tip) @ abs(g):
                f = -rho / (self.tip @ g)
                a = -f * g
        return np.concatenate([a.real, a.imag, [np.real(f), np.imag(f)]])

    def solve(self, rho, x0):
        x = np.array(x0, dtype=float)
        for _ in range(NEWTON_ITER):
            jac = self.jacobian(x)
            try:
                dx = np.linalg.solve(jac, -self.equations(x, rho))
            except np.linalg.LinAlgError:
                return None
            x = x + dx
            if not np.all(np.isfinite(x)):
                return None
            if np.linalg.norm(dx) <= NEWTON_TOL * max(np.linalg.norm(x), 1e-300):
                return x
        return None


def _exponents(rom, fy, q, omega, force):
    """Eigenvalues of the whirl's linearisation in the frame rotating with Omega [1/s]."""
    n2 = len(q)
    jr = _rotate(n2 // 2)

    def rate(y):
        p, pd = y[:n2], y[n2:]
        qd = pd + omega * (jr @ p)
        rhs = -_eom(rom, fy, p, qd, np.zeros(n2), force.real, force.imag)
        mass = rom.mass + np.einsum("mikl,i,k->ml", rom.inertia, p, p)
        qdd = np.linalg.solve(mass, rhs)
        return np.concatenate([pd, qdd - 2 * omega * (jr @ pd) + omega**2 * p])

    return np.linalg.eigvals(_jacobian(rate, np.concatenate([q, np.zeros(n2)])))


def _backbone(rom, radii, omega_guess):
    """Undamped free whirl: Omega [rad/s] at each tip radius (NaN past a failure)."""
    n = rom.modes // 2
    fy, tip = out_of_plane_forcing(rom), np.asarray(rom.tip_shape[:n])
    rom0 = _undamped(rom)
    k = int(np.argmin(abs(rom.natural_frequencies[:n] - omega_guess)))
    x = np.zeros(n + 1)
    out = np.full(len(radii), np.nan)

    def eqs(y, rho):
        q = np.concatenate([y[:n], np.zeros(n, dtype=y.dtype)])
        r = _residual_real(rom0, fy, q, np.sqrt(y[n]), 0.0, 0.0)[:n]
        return np.concatenate([r, [tip @ y[:n] - rho]])

    x[k], x[n] = 0.0, rom.natural_frequencies[k] ** 2
    for j, rho in enumerate(radii):
        if j == 0:
            x[:n] = 0.0
            x[k] = rho / tip[k]
        for _ in range(NEWTON_ITER):
            dx = np.linalg.solve(_jacobian(lambda y, r=rho: eqs(y, r), x), -eqs(x, rho))
            x = x + dx
            if not np.all(np.isfinite(x)) or x[n] <= 0:
                return out
            if np.linalg.norm(dx / np.maximum(abs(x), 1e-300)[[0] * n + [n]]) <= NEWTON_TOL:
                break
        else:
            return out
        out[j] = np.sqrt(x[n])
    return out


def _undamped(rom):
    from dataclasses import replace

    return replace(rom, damping=np.zeros_like(rom.damping))


def _roots(rom, omega, accel, rmax):
    """Every tip radius in (0, rmax] where |F|(rho) = a, with the branch's unknowns."""
    br = _Branch(rom, omega)
    radii = np.concatenate([rmax * np.geomspace(1e-6, SMALL, SCAN_POINTS // 4, endpoint=False),
                            np.linspace(SMALL * rmax, rmax, SCAN_POINTS)])
    xs, g = [], []
    x = br.seed(radii[0])
    for rho in radii:
        x = br.solve(rho, x if not xs else 2 * xs[-1] - xs[-2] if len(xs) > 1 else xs[-1])
        if x is None:
            break
        xs.append(x)
        g.append(np.hypot(x[-2], x[-1]) - accel)
    top = float(radii[len(xs) - 1]) if xs else 0.0
    out = []
    if accel == 0.0:
        return out, top
    if g and g[0] > 0.0:  # below the first radius: the linear response
        out.append((float(radii[0] * (accel / (g[0] + accel))), br.solve(
            radii[0] * accel / (g[0] + accel), xs[0] * accel / (g[0] + accel))))
    for j in range(len(g) - 1):
        if g[j] == 0.0:
            out.append((float(radii[j]), xs[j]))
        elif g[j] * g[j + 1] < 0.0:
            out.append(_refine(br, accel, radii[j], radii[j + 1], xs[j], xs[j + 1]))
        elif 0 < j and g[j] > 0.0 and g[j] < g[j - 1] and g[j] <= g[j + 1]:
            # a dip between grid points (near the backbone, little damping): its minimum
            rm, xm = _dip(br, accel, radii[j - 1], radii[j + 1], xs[j])
            if xm is not None and np.hypot(xm[-2], xm[-1]) < accel:
                out.append(_refine(br, accel, radii[j - 1], rm, xs[j - 1], xm))
                out.append(_refine(br, accel, rm, radii[j + 1], xm, xs[j + 1]))
    return out, top


def _dip(br, accel, r0, r1, x_mid):
    from scipy.optimize import minimize_scalar

    def g(rho):
        x = br.solve(rho, x_mid)
        return np.inf if x is None else np.hypot(x[-2], x[-1])

    rm = minimize_scalar(g, bounds=(r0, r1), method="bounded",
                         options={"xatol": 1e-12 * r1}).x
    return float(rm), br.solve(rm, x_mid)


def _refine(br, accel, r0, r1, x0, x1):
    from scipy.optimize import brentq

    def g(rho):
        t = (rho - r0) / (r1 - r0)
        x = br.solve(rho, (1 - t) * x0 + t * x1)
        if x is None:
            raise FcrmInputError("circular whirl: Newton's method failed on the branch")
        return np.hypot(x[-2], x[-1]) - accel

    rho = brentq(g, r0, r1, xtol=1e-15 * r1, rtol=1e-15)
    t = (rho - r0) / (r1 - r0)
    return float(rho), br.solve(rho, (1 - t) * x0 + t * x1)
