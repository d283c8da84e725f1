"""The circular whirl of an isotropic arm, geometrically exact, against the cubic model.

Run: .venv/bin/python validation/whirl_exact.py

The base moves on a circle in the y-z plane (Rz'' = a cos Omega t, Ry'' = a sin Omega t). In
the frame rotating with Omega about the x axis the undamped circular whirl is a static
equilibrium of an inextensible elastica in the plane spanned by x and the rotating radial
direction e_r. With s the arc length, theta(s) the angle of the tangent from x towards e_r,
r(s) the radial deflection from the clamp and F(s) the radial force the outer part (s, L]
exerts on the inner part (the axial force is zero: every load is radial):

    theta' = M / EI,   M' = -cos(theta) F,   r' = sin(theta),   F' = -rho A (Omega^2 r - a),
    theta(0) = 0, r(0) = 0,
    F(L) = m_t (Omega^2 r(L) - a),   M(L) = J_t Omega^2 sin(theta_L) cos(theta_L).

The distributed load rho A (Omega^2 r - a) is the centrifugal force of the absolute distance
r - a / Omega^2 from the axis (the base itself runs on the circle of radius a / Omega^2
behind e_r). The tip moment: the payload (I_xx = 0 about its own axis t, J_t about the
transverse axes) turns with the angular velocity Omega e_x = Omega (cos theta t - sin theta n),
n = -sin theta e_x + cos theta e_r, so its angular momentum is H = -J_t Omega sin theta n,
which turns with the frame: dH/dt = Omega e_x x H = -J_t Omega^2 sin theta cos theta e_phi
(e_phi = e_x x e_r). That is the moment the arm applies to the payload; the payload applies
+J_t Omega^2 sin theta cos theta e_phi to the arm, turning the tip away from the axis (a
spinning rod seeks the plane normal to its spin). It is the derivative of the payload's
kinetic energy 1/2 J_t Omega^2 sin^2 theta with respect to theta.

Solved by shooting on (M(0), F(0)) (and a or Omega^2 when the tip radius is prescribed),
DOP853 at rtol 1e-12, checked against rtol 1e-10 and against scipy's solve_bvp. The static
limit Omega -> 0 with a massless arm is Bisshopp & Drucker's elastica under a tip load,
evaluated here by quadrature of its first integral.
"""

from __future__ import annotations

import sys
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.integrate import IntegrationWarning, quad, solve_bvp, solve_ivp
from scipy.optimize import brentq

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT / "src") not in sys.path:
    sys.path.insert(0, str(ROOT / "src"))

RTOL = 1e-12
ARM = {"beam.section": "rect_tube", "beam.width": 0.02, "beam.height": 0.02,
       "beam.wall": 0.0015, "beam.material": "aluminium_6061", "beam.length": 0.8,
       "payload.mass": 0.1}


@dataclass(frozen=True)
class Arm:
    """EI [N m^2], rho A [kg/m], L [m], tip mass m_t [kg], transverse inertia J_t [kg m^2]."""

    ei: float
    rho_a: float
    length: float
    tip_mass: float
    tip_inertia: float

    @classmethod
    def from_config(cls, cfg) -> Arm:
        b, p = cfg.beam, cfg.payload
        props = b.properties()
        return cls(b.youngs_modulus * props["second_moment"], b.density * props["area"],
                   b.length, p.mass, p.rotary_inertia)

    # dimensionless: lengths / L, forces / (EI / L^2), masses / (rho A L), time / T
    @property
    def time(self) -> float:
        return float(np.sqrt(self.rho_a * self.length**4 / self.ei))

    @property
    def accel(self) -> float:
        return self.ei / (self.rho_a * self.length**3)


def newton(res, u0, tol=1e-11, iters=60):
    """Newton's method with a forward-difference Jacobian; max |residual| <= tol."""
    u = np.array(u0, dtype=float)
    r = np.array(res(u))
    for _ in range(iters):
        if np.max(abs(r)) <= tol:
            return u
        h = 1e-7 * np.maximum(abs(u), 1e-3)
        jac = np.array([(np.array(res(u + h[j] * np.eye(len(u))[j])) - r) / h[j]
                        for j in range(len(u))]).T
        u = u - np.linalg.solve(jac, r)
        r = np.array(res(u))
    raise RuntimeError(f"shooting did not converge (max residual {np.max(abs(r)):.3g})")


def _rhs(om2, acc):
    def f(s, y):
        th, m, r, fr = y
        return np.array([m, -np.cos(th) * fr, np.sin(th), -(om2 * r - acc)])
    return f


def _shoot(arm: Arm, om2, acc, m0, f0, rtol=RTOL, dense=False):
    """Integrate from the clamp (dimensionless); returns the tip state (or the solution)."""
    sol = solve_ivp(_rhs(om2, acc), (0.0, 1.0), [0.0, m0, 0.0, f0], method="DOP853",
                    rtol=rtol, atol=rtol * 1e-2, dense_output=dense)
    return sol if dense else sol.y[:, -1]


def _tip_residual(arm: Arm, om2, acc, y):
    mt, jt = arm.tip_mass / (arm.rho_a * arm.length), arm.tip_inertia / (arm.rho_a
                                                                         * arm.length**3)
    th, m, r, fr = y
    return [fr - mt * (om2 * r - acc), m - jt * om2 * np.sin(th) * np.cos(th)]


def whirl_at_radius(arm: Arm, omega: float, radius: float, guess=None, rtol=RTOL,
                    free: str = "accel"):
    """The exact whirl with tip radius `radius` [m] at Omega [rad/s]: returns (a [m/s^2] or
    Omega [rad/s] (free="omega", a = 0), tip slope [rad], unknowns for the next guess).

    `radius` is signed along e_r (negative: the tip behind the base's acceleration)."""
    om2 = (omega * arm.time) ** 2
    rho = radius / arm.length

    def res(u):
        m0, f0, p = u
        o2, acc = (p, 0.0) if free == "omega" else (om2, p)
        y = _shoot(arm, o2, acc, m0, f0, rtol)
        return _tip_residual(arm, o2, acc, y) + [y[2] - rho]

    if guess is None:
        guess = [0.0, 0.0, om2 if free == "omega" else 0.0]
    u = newton(res, guess)
    y = _shoot(arm, u[2] if free == "omega" else om2, 0.0 if free == "omega" else u[2],
               u[0], u[1], rtol)
    value = np.sqrt(u[2]) / arm.time if free == "omega" else u[2] * arm.accel
    return float(value), float(y[0]), u


def whirl_bvp(arm: Arm, omega: float, accel: float, guess_u, tol=1e-10):
    """The same whirl by scipy's collocation (solve_bvp) at given (Omega, a): tip radius [m]."""
    om2, acc = (omega * arm.time) ** 2, accel / arm.accel
    s = np.linspace(0.0, 1.0, 41)
    y0 = _shoot(arm, om2, acc, guess_u[0], guess_u[1], dense=True).sol(s)

    def bc(ya, yb):
        return np.array([ya[0], ya[2]] + _tip_residual(arm, om2, acc, yb))

    sol = solve_bvp(lambda x, y: _rhs(om2, acc)(x, y), bc, s, y0, tol=tol, max_nodes=100000)
    if not sol.success:
        raise RuntimeError(sol.message)
    return float(sol.y[2, -1] * arm.length)


def tip_load_elastica(alpha: float) -> tuple[float, float]:
    """Bisshopp & Drucker: cantilever under a tip load P of fixed direction normal to the
    clamp, alpha = P L^2 / EI. Returns (tip deflection / L, tip angle [rad]).

    From EI phi'' = -P cos phi, phi'(L) = 0: 1/2 phi'^2 = alpha (sin phi_L - sin phi) / L^2,
    so L = int_0^phi_L dphi / sqrt(2 alpha (sin phi_L - sin phi)) fixes phi_L, and
    delta = int_0^phi_L sin phi dphi / sqrt(...) (regular in t with sin phi = sin phi_L - t^2)."""
    def integral(phil, g):  # sin phi = sin phi_L - t^2: dphi / sqrt(...) = 2 dt / cos phi
        def h(t):
            sp = np.sin(phil) - t * t
            return 2.0 * g(sp) / np.sqrt(1.0 - sp * sp)
        return quad(h, 0.0, np.sqrt(np.sin(phil)), epsabs=0.0, epsrel=1e-10, limit=200)[0] \
            / np.sqrt(2 * alpha)

    with warnings.catch_warnings():  # trial angles near pi / 2 on the way (not the root)
        warnings.simplefilter("ignore", IntegrationWarning)
        phil = brentq(lambda p: integral(p, lambda _: 1.0) - 1.0, 1e-9, np.pi / 2 - 1e-6,
                      xtol=1e-15)
    return integral(phil, lambda sp: sp), phil


def static_check(alpha: float = 1.0) -> tuple[float, float]:
    """Omega -> 0, massless arm, tip mass: the shooting against the elastica quadrature."""
    # massless arm, EI = L = 1, the tip force -alpha along e_r
    def res(u):
        sol = solve_ivp(lambda s, y: [y[1], -np.cos(y[0]) * y[3], np.sin(y[0]), 0.0],
                        (0.0, 1.0), [0.0, u[0], 0.0, -alpha], method="DOP853", rtol=RTOL,
                        atol=1e-14)
        return [sol.y[1, -1]], sol.y[:, -1]
    u = newton(lambda u: res(u)[0], [-alpha])
    tip = res(u)[1]
    return float(-tip[2]), float(tip_load_elastica(alpha)[0])


def cubic_radius(cfg, omega: float, accel: float, near: float, modes: int) -> float:
    """The cubic model's tip radius at (Omega, a): the root nearest `near` [m] (> 0)."""
    from fcrm.whirl.circular import circular_whirl

    res = circular_whirl(cfg, omega / (2 * np.pi), accel, modes=modes,
                         max_tip_radius_m=min(2.5 * near, cfg.beam.length))
    r = res.tip_radius_m[0]
    r = r[np.isfinite(r)]
    return float(r[np.argmin(abs(r - near))])


def compare(cfg, omega: float, fractions, modes: int = 4):
    """Rows (w/L, a, exact radius, cubic radius, relative difference) at Omega [rad/s]; the
    exact whirl is found at each tip radius (signed: below resonance it trails, r < 0)."""
    arm = Arm.from_config(cfg)
    sign = -1.0 if omega < _linear_first(arm) else 1.0
    rows, u = [], None
    for fr in np.concatenate([np.linspace(0.005, fractions[0], 6)[:-1], fractions]):
        a, _, u = whirl_at_radius(arm, omega, sign * fr * arm.length, u)
        if fr in fractions:
            rc = cubic_radius(cfg, omega, abs(a), fr * arm.length, modes)
            rows.append((fr, abs(a), fr * arm.length, rc, rc / (fr * arm.length) - 1))
    return rows


def backbone(cfg, fractions, modes: int = 4):
    """Rows (w/L, exact free whirl frequency [Hz], cubic one [Hz], relative difference)."""
    from fcrm.whirl.circular import circular_whirl

    arm = Arm.from_config(cfg)
    om = _linear_first(arm)
    radii = np.concatenate([np.linspace(0.005, fractions[0], 6)[:-1], fractions])
    rows, u = [], _linear_mode(arm, om, radii[0] * arm.length)
    for fr in radii:
        w, _, u = whirl_at_radius(arm, om, fr * arm.length, u, free="omega")
        if fr in fractions:
            fc = float(circular_whirl(cfg, om / (2 * np.pi), 0.0, modes=modes,
                                      max_tip_radius_m=fr * arm.length
                                      ).backbone_frequency_hz[-1])
            rows.append((fr, w / (2 * np.pi), fc, fc / (w / (2 * np.pi)) - 1))
    return rows


def _linear_first(arm: Arm) -> float:
    def det(om2):
        # linear: theta small, shoot two unit solutions, tip conditions' determinant
        mt = arm.tip_mass / (arm.rho_a * arm.length)
        jt = arm.tip_inertia / (arm.rho_a * arm.length**3)
        cols = []
        for m0, f0 in ((1.0, 0.0), (0.0, 1.0)):
            y = solve_ivp(lambda s, y: [y[1], -y[3], y[0], -om2 * y[2]], (0, 1),
                          [0.0, m0, 0.0, f0], method="DOP853", rtol=RTOL, atol=1e-14).y[:, -1]
            cols.append([y[3] - mt * om2 * y[2], y[1] - jt * om2 * y[0]])
        return np.linalg.det(np.array(cols))

    grid = np.linspace(0.5, 12.5, 49) ** 2
    vals = [det(g) for g in grid]
    k = next(i for i in range(len(grid) - 1) if vals[i] * vals[i + 1] < 0)
    return float(np.sqrt(brentq(det, grid[k], grid[k + 1], xtol=1e-14)) / arm.time)


def _linear_mode(arm: Arm, omega: float, radius: float) -> list[float]:
    """Shooting unknowns (M(0), F(0), Omega^2) of the linear mode at Omega with tip radius."""
    om2 = (omega * arm.time) ** 2
    y1 = _shoot(arm, om2, 0.0, 1e-6, 0.0)
    y2 = _shoot(arm, om2, 0.0, 0.0, 1e-6)
    res1, res2 = _tip_residual(arm, om2, 0.0, y1), _tip_residual(arm, om2, 0.0, y2)
    c = -res1[0] / res2[0]  # F(0) per M(0) on the mode
    r = (y1[2] + c * y2[2]) / 1e-6
    scale = radius / arm.length / r
    return [scale, scale * c, om2]


def main() -> None:
    from fcrm import load_config

    d, ref = static_check(1.0)
    print(f"static tip load PL^2/EI = 1: shooting {d:.10f} L, elastica quadrature {ref:.10f} L "
          f"(Bisshopp & Drucker 0.30172 L)")
    for label, extra in (("J_t = 0", {}), ("J_t = 1e-3 kg m^2", {"payload.rotary_inertia": 1e-3,
                                                                 "payload.inertia_zz": 1e-3})):
        cfg = load_config(overrides=ARM | extra | {"damping.ratio": 0.0})
        arm = Arm.from_config(cfg)
        w1 = _linear_first(arm)
        print(f"\n{label}: first bending frequency (exact BVP) {w1 / (2 * np.pi):.6f} Hz")
        fr = [0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4]
        for ratio in (0.5,):
            om = ratio * w1
            print(f"Omega = {ratio} omega_1 = {om / (2 * np.pi):.4f} Hz, 4 modes per plane")
            print("| w/L | a [m/s^2] | exact [mm] | cubic [mm] | difference | diff/(w/L)^2 |")
            print("|---:|---:|---:|---:|---:|---:|")
            for f, a, re, rc, e in compare(cfg, om, fr):
                print(f"| {f:.2f} | {a:.4g} | {1e3 * re:.3f} | {1e3 * rc:.3f} | {100 * e:+.3f} % "
                      f"| {e / f**2:+.4f} |")
        print("backbone (a = 0): free whirl frequency")
        print("| w/L | exact [Hz] | cubic [Hz] | difference |")
        print("|---:|---:|---:|---:|")
        for f, we, wc, e in backbone(cfg, fr):
            print(f"| {f:.2f} | {we:.5f} | {wc:.5f} | {100 * e:+.3f} % |")


if __name__ == "__main__":
    main()
