"""The Lagrangian of a two-mode truncation, derived symbolically, against the code's tensors.

Generic (polynomial) shape functions that satisfy the clamp; symbolic rho A, EI, m_t, J_t.
Energies to quartic order: inextensible foreshortening u = -1/2 int w'^2, curvature
kappa^2 = w''^2 (1 + w'^2), tip rotation theta = asin w'(L) so theta'^2 = w'(L)'^2 (1 + w'(L)^2),
base motion (Rx, Ry) entering through the absolute velocities.
"""

import numpy as np
import sympy as sp

from fcrm.quadrature import composite_gauss
from fcrm.rom import galerkin_tensors

X, T = sp.symbols("x t", real=True)
L = sp.Integer(1)
RHOA, EI, MT, JT = sp.Rational(13, 10), sp.Rational(7, 5), sp.Rational(3, 10), sp.Rational(1, 20)
PHIS = [X**2, X**3 - X**2 / 3]


def _lagrange_equations():
    q = [sp.Function(f"q{i}")(T) for i in range(2)]
    rx, ry = sp.Function("Rx")(T), sp.Function("Ry")(T)
    w = sum(p * qi for p, qi in zip(PHIS, q, strict=True))
    wx, wxx = sp.diff(w, X), sp.diff(w, X, 2)
    s = sp.Symbol("s")
    u = -sp.Rational(1, 2) * sp.integrate(sp.expand(wx.subs(X, s) ** 2), (s, 0, X))
    ud, wd = sp.diff(u, T), sp.diff(w, T)
    tkin = sp.Rational(1, 2) * RHOA * sp.integrate(sp.expand((sp.diff(rx, T) + ud) ** 2
                                                             + (sp.diff(ry, T) + wd) ** 2),
                                                   (X, 0, L))
    tkin += sp.Rational(1, 2) * MT * ((sp.diff(rx, T) + ud.subs(X, L)) ** 2
                                      + (sp.diff(ry, T) + wd.subs(X, L)) ** 2)
    slope = wx.subs(X, L)
    tkin += sp.Rational(1, 2) * JT * sp.diff(slope, T) ** 2 * (1 + slope**2)
    vpot = sp.Rational(1, 2) * EI * sp.integrate(sp.expand(wxx**2 * (1 + wx**2)), (X, 0, L))
    lag = tkin - vpot
    eqs = [sp.expand(sp.diff(sp.diff(lag, sp.diff(qi, T)), T) - sp.diff(lag, qi)) for qi in q]
    return q, rx, ry, eqs


def _tensors():
    panels, order = 2, 16
    x, w = composite_gauss(1.0, panels, order)
    fs = [sp.lambdify(X, sp.diff(p, X, d), "numpy") for d in range(3) for p in PHIS]
    val = [np.array([np.broadcast_to(fs[2 * d + i](x), x.shape) for i in range(2)])
           for d in range(3)]
    t0 = np.array([float(p.subs(X, 1)) for p in PHIS])
    t1 = np.array([float(sp.diff(p, X).subs(X, 1)) for p in PHIS])
    return galerkin_tensors(x, w, *val, t0, t1, length=1.0, mass_per_length=float(RHOA),
                            bending_stiffness=float(EI), tip_mass=float(MT),
                            tip_rotary_inertia=float(JT), panels=panels, order=order)


def test_symbolic_lagrangian_matches_coefficient_formulas():
    q, rx, ry, eqs = _lagrange_equations()
    c = _tensors()
    rng = np.random.default_rng(3)
    for _ in range(4):
        qv, qd, qdd = rng.normal(size=(3, 2)) * 0.7
        ax, ay, vx, vy = rng.normal(size=4)
        subs = {}
        for i in range(2):
            subs[sp.diff(q[i], T, 2)] = qdd[i]
            subs[sp.diff(q[i], T)] = qd[i]
        subs[sp.diff(rx, T, 2)] = ax
        subs[sp.diff(ry, T, 2)] = ay
        subs[sp.diff(rx, T)] = vx  # must drop out: only base accelerations act
        subs[sp.diff(ry, T)] = vy
        sym = []
        for e in eqs:
            e = e.subs(subs)
            e = e.subs({q[0]: qv[0], q[1]: qv[1]})
            sym.append(float(e))
        mq = c["mass"] + np.einsum("mikl,i,k->ml", c["inertia"], qv, qv)
        code = (mq @ qdd + c["stiffness"] @ qv - ax * c["parametric"] @ qv + ay * c["forcing"]
                + np.einsum("mjkl,j,k,l->m", c["cubic"], qv, qv, qv)
                + np.einsum("mikl,i,k,l->m", c["inertia"], qv, qd, qd))
        np.testing.assert_allclose(code, sym, rtol=1e-10, atol=1e-10)
