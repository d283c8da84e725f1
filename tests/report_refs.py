"""Independent reference values for tests/test_report.py: closed forms, our own FE, our own
right-hand sides, shooting and monodromies (scipy), written from the model's definition
(docs/model.md) without fcrm's modal, rom, fem, simulate, floquet, continuation, envelope,
shaping or exact code paths (the ROM matrices are used where a check is of an analysis, not of
the model: Floquet, shooting, time simulation)."""

from __future__ import annotations

import functools

L_ARM, RHO_A, EI = 0.4, 2030 * 1.35e-4, 25e9 * 4.5e-11  # the paper arm (README)


@functools.cache
def tip_mass_mode(m_t, p, formulation="consistent"):
    """Mode p of the arm with a point tip mass m_t [kg], independent of fcrm.modal / fcrm.rom:
    beta L by brentq on 1 + cos b cosh b + (m_t / rho A L) b (cos b sinh b - sin b cosh b)
    (docs/model.md, the paper's Eq. 25; scanned / cosh b), the cos/cosh shape with
    phi''(L) = 0, and the Galerkin integrals of docs/model.md by Gauss-Legendre quadrature.
    Returns omega [rad/s], f [Hz], g = L G_pp / M0_pp, kappa (backbone coefficient), |phi(L)|,
    |f_p|, phi(L) f_p [m] (sign-free product) and shapes(x) -> (phi, phi', phi'') of the
    mass-normalised shape. formulation "ju2017": the paper's printed terms (tip mass halved
    in G, Eq. 15 cubic, Eq. 17 inertia; src/fcrm/rom.py)."""
    import math

    import numpy as np
    from scipy.optimize import brentq

    mb = m_t / (RHO_A * L_ARM)

    def h(b):
        return (1 + math.cos(b) * math.cosh(b) + mb * b * (math.cos(b) * math.sinh(b)
                                                          - math.sin(b) * math.cosh(b))) \
            / math.cosh(b)

    grid = np.arange(0.05, (p - 0.5) * math.pi + 0.6, 0.01)
    vals = [h(b) for b in grid]
    roots = [brentq(h, grid[i], grid[i + 1], xtol=1e-15) for i in range(grid.size - 1)
             if vals[i] * vals[i + 1] < 0]
    b = roots[p - 1]
    s = (math.cosh(b) + math.cos(b)) / (math.sinh(b) + math.sin(b))
    k = b / L_ARM

    def shapes(x):  # phi, phi', phi'' of the unnormalised shape
        c, o, h_, i = np.cosh(k * x), np.cos(k * x), np.sinh(k * x), np.sin(k * x)
        return (c - o - s * (h_ - i), k * (h_ + i - s * (c - o)), k * k * (c + o - s * (h_ + i)))

    # the integrands are entire: 80-point Gauss-Legendre is exact to rounding for modes 1-3
    gx, gw = np.polynomial.legendre.leggauss(80)
    x, wq = 0.5 * L_ARM * (gx + 1), 0.5 * L_ARM * gw
    p0, p1, p2 = shapes(x)
    pl = float(shapes(np.array([L_ARM]))[0][0])
    # a(x) = int_0^x phi'^2 at every node, by the same rule on [0, x]
    a = np.array([0.5 * xi * np.sum(gw * shapes(0.5 * xi * (gx + 1))[1] ** 2) for xi in x])
    beta = float(np.sum(wq * p1**2))  # a(L)
    w = k * k * math.sqrt(EI / RHO_A)
    M = RHO_A * float(np.sum(wq * p0**2)) + m_t * pl**2
    tip = 0.5 if formulation == "ju2017" else 1.0
    G = RHO_A * float(np.sum(wq * (L_ARM - x) * p1**2)) + tip * m_t * beta
    if formulation == "ju2017":
        K3 = 2 * EI * float(np.sum(wq * p2**2)) * beta
        E = RHO_A * float(np.sum(wq * a**2)) + m_t * L_ARM * float(np.sum(wq * p1**4))
    else:
        K3 = 2 * EI * float(np.sum(wq * p2**2 * p1**2))
        E = RHO_A * float(np.sum(wq * a**2)) + m_t * beta**2
    kappa = (3 * K3 / (8 * w * w) - E / 4) * L_ARM**2 / (M * pl**2)
    force = (RHO_A * float(np.sum(wq * p0)) + tip * m_t * pl) / math.sqrt(M)
    return {"omega": w, "f": w / (2 * math.pi), "g": L_ARM * G / M, "kappa": kappa,
            "tip": abs(pl) / math.sqrt(M), "force": abs(force),
            "tip_force": pl * force / math.sqrt(M),
            "shapes": lambda x: tuple(d / math.sqrt(M) for d in shapes(np.asarray(x)))}


ZETA = 0.01  # the paper arm's modal damping ratio (README)


def half_hz(md, a0):
    """First-order half-width [Hz] of the tongue of mode md at a0 [m/s^2] (NaN below it)."""
    import math

    eps = a0 * md["g"] / (L_ARM * md["omega"] ** 2)
    return 0.5 * md["f"] * math.sqrt(eps * eps - 16 * ZETA**2) if eps > 4 * ZETA else math.nan


def a0_crit(md):
    return 4 * ZETA * md["omega"] ** 2 * L_ARM / md["g"]


def rom_accel(rom):
    """Batched accelerations (b, N) of M(q) q'' = -(C q' + (K - ax G) q + ay f + K3[q,q,q]
    + E[q,q',q']), M(q) = M0 + E[q,q,.] (docs/model.md), written here from the ROM's
    matrices with numpy (not fcrm.simulate's compiled right-hand side)."""
    import numpy as np

    M0, C, K, G, f, K3, E = (np.asarray(a) for a in (rom.mass, rom.damping, rom.stiffness,
                                                      rom.parametric, rom.forcing, rom.cubic,
                                                      rom.inertia))
    n = M0.shape[0]
    k3 = K3.reshape(n, n**3)  # (m, ijk) on q_i q_j q_k
    ev = E.reshape(n, n**3)  # (m, ikl) on q_i q'_k q'_l
    em = E.transpose(0, 3, 1, 2).reshape(n * n, n * n)  # (ml, ik) on q_i q_k

    def acc(q, v, ax, ay):
        b = q.shape[0]
        qq = (q[:, :, None] * q[:, None, :]).reshape(b, n * n)
        vv = (v[:, :, None] * v[:, None, :]).reshape(b, 1, n * n)
        rhs = (v @ C.T + q @ (K - ax * G).T + ay * f
               + (qq[:, :, None] * q[:, None, :]).reshape(b, n**3) @ k3.T
               + (q[:, :, None] * vv).reshape(b, n**3) @ ev.T)
        mq = M0 + (qq @ em.T).reshape(b, n, n)
        return np.linalg.solve(mq, -rhs[..., None])[..., 0]

    return acc


def shoot(rom, f_hz, a0, y0, periods=2, rtol=1e-8, model=None):
    """Periodic orbit (period `periods`/f) under Rx'' = a0 cos(2 pi f t) by Newton shooting:
    scipy DOP853 on the state and its variational equations (Jacobian by complex step,
    exact to rounding), of the ROM (rom_accel) or of model = (acc, n, tip) (batched
    accelerations, modes, tip deflection [m] of q (n, k)). Returns the initial state, the
    monodromy matrix and the tip amplitude [mm] (half peak-to-peak over the period, 4000
    samples of the dense output)."""
    import math

    import numpy as np
    from scipy.integrate import solve_ivp

    if model is None:
        model = (rom_accel(rom), rom.modes, lambda q: np.asarray(rom.tip_shape) @ q)
    acc, n, tip = model
    w, h = 2 * math.pi * f_hz, 1e-30
    pert = 1j * h * np.eye(2 * n)

    def var(t, z):
        y = z[: 2 * n][None, :] + pert
        dy = np.concatenate([y[:, n:], acc(y[:, :n], y[:, n:], a0 * math.cos(w * t), 0.0)], 1)
        return np.concatenate([dy[0].real,
                               (dy.imag.T / h @ z[2 * n:].reshape(2 * n, 2 * n)).ravel()])

    y, period = np.asarray(y0, float), periods / f_hz
    for _ in range(12):
        s = solve_ivp(var, (0, period), np.concatenate([y, np.eye(2 * n).ravel()]),
                      method="DOP853", rtol=rtol, atol=1e-3 * rtol)
        phi = s.y[2 * n:, -1].reshape(2 * n, 2 * n)
        res = s.y[: 2 * n, -1] - y
        if np.linalg.norm(res) < 1e-9 * np.linalg.norm(y):
            break
        y = y - np.linalg.solve(phi - np.eye(2 * n), res)
    else:
        raise AssertionError(f"shooting did not converge at {f_hz} Hz")

    def plain(t, z):
        return np.concatenate([z[n:], acc(z[None, :n], z[None, n:], a0 * math.cos(w * t),
                                          0.0)[0]])

    s = solve_ivp(plain, (0, period), y, method="DOP853", rtol=rtol, atol=1e-3 * rtol,
                  dense_output=True)
    wt = tip(s.sol(np.linspace(0, period, 4000))[:n])
    return y, phi, 0.5e3 * float(np.ptp(wt))


def elastica(m_t, modes, nodes=24):
    """Our own geometrically exact model of the arm (not fcrm.exact): inextensible elastica
    with rotation field theta(s, t) = sum_i phi_i'(s) q_i(t) (tip-mass modes,
    tip_mass_mode), r(s) = int_0^s (cos theta, sin theta), Lagrange's equations
    int mu J^T (r_rel'' + R'') ds + K q + C q' = 0 with J = dr/dq, mu = rho A + m_t delta_L,
    K = EI int theta_q' theta_q'^T, C = diag(2 zeta omega). One Gauss-Legendre panel of
    `nodes` points with its exact running-integral matrix (16 and 48 nodes give the same
    accelerations to 1e-14). Returns (acc, n, tip): batched
    accelerations (complex-safe) and the tip deflection y(L) [m] of q (n, k)."""
    import numpy as np
    from numpy.polynomial import legendre as leg

    xi, wq = leg.leggauss(nodes)
    x, w = 0.5 * L_ARM * (xi + 1), 0.5 * L_ARM * wq
    vand = leg.legvander(xi, nodes - 1)
    vint = np.stack([leg.legval(xi, leg.legint(np.eye(nodes)[k], lbnd=-1))
                     for k in range(nodes)], axis=1)
    S = 0.5 * L_ARM * vint @ np.linalg.inv(vand)  # (S f)(x_q) = int_0^x_q f
    md = [tip_mass_mode(m_t, k + 1) for k in range(modes)]
    psi = np.array([d["shapes"](x)[1] for d in md])  # theta = psi^T q (N, Q)
    dpsi = np.array([d["shapes"](x)[2] for d in md])
    K = EI * (dpsi * w) @ dpsi.T
    C = np.diag([2 * ZETA * d["omega"] for d in md])

    def acc(q, v, ax, ay):
        th, thd = q @ psi, v @ psi  # (b, Q)
        c, sn = np.cos(th), np.sin(th)
        jx, jy = -S @ (sn[:, :, None] * psi.T), S @ (c[:, :, None] * psi.T)  # (b, Q, N)
        jxw, jyw = (jx * w[:, None]).transpose(0, 2, 1), (jy * w[:, None]).transpose(0, 2, 1)
        jxl, jyl = -(sn * w) @ psi.T, (c * w) @ psi.T  # J(L) (b, N)
        cen = thd**2
        cx, cy = -(c * cen) @ S.T + ax, -(sn * cen) @ S.T + ay  # r_rel'' - J q'' + R''
        cxl, cyl = -(c * cen) @ w + ax, -(sn * cen) @ w + ay
        mass = (RHO_A * (jxw @ jx + jyw @ jy)
                + m_t * (jxl[:, :, None] * jxl[:, None, :] + jyl[:, :, None] * jyl[:, None, :]))
        force = (RHO_A * (jxw @ cx[..., None] + jyw @ cy[..., None])[..., 0]
                 + m_t * (jxl * cxl[:, None] + jyl * cyl[:, None]) + q @ K.T + v @ C.T)
        return np.linalg.solve(mass, -force[..., None])[..., 0]

    def tip(q):
        return w @ np.sin(psi.T @ q)

    return acc, modes, tip


def linear_multiplier(rom, f_hz, a0):
    """max |Floquet multiplier| of the trivial state under Rx'' = a0 cos(2 pi f t): scipy
    DOP853 on the linear variational equations over one period."""
    import math

    import numpy as np
    from scipy.integrate import solve_ivp

    n = rom.modes
    mi = np.linalg.inv(rom.mass)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-mi @ rom.stiffness, -mi @ rom.damping]])
    B = np.zeros_like(A)
    B[n:, :n] = mi @ rom.parametric
    w = 2 * math.pi * f_hz
    s = solve_ivp(lambda t, y: ((A + a0 * math.cos(w * t) * B) @ y.reshape(2 * n, 2 * n))
                  .ravel(), (0, 1 / f_hz), np.eye(2 * n).ravel(), method="DOP853",
                  rtol=1e-11, atol=1e-14)
    return float(np.abs(np.linalg.eigvals(s.y[:, -1].reshape(2 * n, 2 * n))).max())


def ripple_multiplier(rom, v, scale=1.0):
    """max |Floquet multiplier| over the drive's period 1/f_rot (f_rot = v / lead) of the
    ROM's trivial state under the drive's axial speed ripple at traverse speed v [m/s]: each
    harmonic (order n, electrical orders times the pole pairs; fraction r) gives
    Rx'' = scale r v 2 pi n f_rot cos(2 pi n f_rot t + phase) (the derivative of the speed
    ripple r v sin(n theta + phase), theta = 2 pi f_rot t at constant speed); scipy DOP853
    on the linear variational equations."""
    import math

    import numpy as np
    from scipy.integrate import solve_ivp

    from fcrm.config import load_config

    drive = load_config().drive
    f_rot = v / drive.screw_lead
    harm = []
    for h in drive.harmonics:
        if h.direction == "axial":
            n = h.order * (drive.pole_pairs if h.reference == "electrical" else 1)
            harm.append((2 * math.pi * n * f_rot, scale * h.speed_ripple * v * 2 * math.pi
                         * n * f_rot, h.phase))
    n = rom.modes
    mi = np.linalg.inv(rom.mass)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-mi @ rom.stiffness, -mi @ rom.damping]])
    B = np.zeros_like(A)
    B[n:, :n] = mi @ rom.parametric

    def rhs(t, y):
        ax = sum(a * math.cos(w * t + ph) for w, a, ph in harm)
        return ((A + ax * B) @ y.reshape(2 * n, 2 * n)).ravel()

    s = solve_ivp(rhs, (0, 1 / f_rot), np.eye(2 * n).ravel(), method="DOP853", rtol=1e-11,
                  atol=1e-14)
    return float(np.abs(np.linalg.eigvals(s.y[:, -1].reshape(2 * n, 2 * n))).max())


def zv_vibration(f_design, zeta_design, f, zeta):
    """Residual vibration of the ZV shaper (Singer & Seering; Klipper's shaper_defs.py:
    K = exp(-zeta pi / sqrt(1 - zeta^2)), pulses 1/(1+K), K/(1+K) at 0 and t_d/2,
    t_d = 1 / (f sqrt(1 - zeta^2))) on a mode f [Hz], zeta (Klipper's estimate_shaper)."""
    import math

    import numpy as np

    df = math.sqrt(1 - zeta_design**2)
    k = math.exp(-zeta_design * math.pi / df)
    a, t = np.array([1.0, k]) / (1 + k), np.array([0.0, 0.5 / (f_design * df)])
    w = 2 * math.pi * f
    wd = w * math.sqrt(1 - zeta**2)
    decay = a * np.exp(-zeta * w * (t[-1] - t))
    return float(math.hypot(np.sum(decay * np.sin(wd * t)), np.sum(decay * np.cos(wd * t))))


G_STD = 9.80665  # m/s^2, standard gravity (the [gravity] orientations)


@functools.cache
def fe_arm(ne=60):
    """Our own Hermite-cubic FE of the clamped arm (not fcrm.fem): stiffness K, consistent
    mass M (without payload), geometric stiffness of self-weight Ks = int rho A (L - x) w'^2
    and of a unit tip load Kt = int w'^2 (3-point Gauss per element: exact for a linear axial
    force), clamp removed; the payload adds to the last translational DOF."""
    import numpy as np

    h = L_ARM / ne
    ke = EI / h**3 * np.array([[12, 6 * h, -12, 6 * h], [6 * h, 4 * h * h, -6 * h, 2 * h * h],
                               [-12, -6 * h, 12, -6 * h], [6 * h, 2 * h * h, -6 * h, 4 * h * h]])
    me = RHO_A * h / 420 * np.array([[156, 22 * h, 54, -13 * h],
                                     [22 * h, 4 * h * h, 13 * h, -3 * h * h],
                                     [54, 13 * h, 156, -22 * h],
                                     [-13 * h, -3 * h * h, -22 * h, 4 * h * h]])
    gx, gw = np.polynomial.legendre.leggauss(3)
    xi, wq = 0.5 * (gx + 1), 0.5 * gw
    dn = np.stack([(-6 * xi + 6 * xi**2) / h, 1 - 4 * xi + 3 * xi**2, (6 * xi - 6 * xi**2) / h,
                   -2 * xi + 3 * xi**2])  # dN/dx (4, 3)
    nd = 2 * (ne + 1)
    K, M, Ks, Kt = (np.zeros((nd, nd)) for _ in range(4))
    for e in range(ne):
        sl = slice(2 * e, 2 * e + 4)
        x = (e + xi) * h
        K[sl, sl] += ke
        M[sl, sl] += me
        Ks[sl, sl] += h * (dn * (wq * RHO_A * (L_ARM - x))) @ dn.T
        Kt[sl, sl] += h * (dn * wq) @ dn.T
    return tuple(a[2:, 2:] for a in (K, M, Ks, Kt))


def fe_f1(m_t, ax_static, ne=60):
    """First frequency [Hz] of the arm with payload m_t [kg] under the constant axial base
    acceleration ax_static [m/s^2] (docs/model.md: K - Rx''_s Kg[N], N = rho A (L - x) + m_t;
    hanging Rx''_s = -g, standing +g), by scipy eigh on our FE."""
    import math

    from scipy.linalg import eigh

    K, M, Ks, Kt = fe_arm(ne)
    M = M.copy()
    M[-2, -2] += m_t
    # the largest eigenvalue 1/omega^2 of (M, K - ax Kg) is accurate to rounding; the smallest
    # of (K - ax Kg, M) loses ~cond(K) eps (1e-7 at 60 elements)
    n = M.shape[0]
    lam = eigh(M, K - ax_static * (Ks + m_t * Kt), eigvals_only=True,
               subset_by_index=[n - 1, n - 1])
    return 1 / (2 * math.pi * math.sqrt(lam[0]))


def simulate_tip_mm(rom, t_eval, accel, breaks=(), rtol=1e-8):
    """Tip deflection [mm] at t_eval [s] of the ROM from rest under base accelerations
    accel(t) -> (Rx'', Ry''), by scipy DOP853 on our own right-hand side (rom_accel),
    restarted at the breakpoints (jumps of the input)."""
    import numpy as np
    from scipy.integrate import solve_ivp

    n, acc = rom.modes, rom_accel(rom)
    t_eval = np.asarray(t_eval, float)

    def rhs(t, y):
        ax, ay = accel(t)
        return np.concatenate([y[n:], acc(y[None, :n], y[None, n:], ax, ay)[0]])

    edges = sorted({0.0, *(b for b in breaks if 0 < b < t_eval[-1]), float(t_eval[-1])})
    y, out = np.zeros(2 * n), np.empty(t_eval.size)
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        sel = (t_eval >= a) & ((t_eval < b) | (b == edges[-1]))
        ts = t_eval[sel]
        ts = ts if ts.size and ts[-1] >= b else np.concatenate([ts, [b]])

        def seg(t, y, a=a, b=b):  # the input on (a, b), evaluated away from its jumps
            return rhs(min(max(t, a + 1e-12 * (b - a)), b - 1e-12 * (b - a)), y)

        s = solve_ivp(seg, (a, b), y, method="DOP853", rtol=rtol, atol=1e-4 * rtol, t_eval=ts)
        out[sel] = 1e3 * (np.asarray(rom.tip_shape) @ s.y[:n, :int(sel.sum())])
        y = s.y[:, -1]
    return out


def s_curve_move_with_ripple(vmax, d=0.4, a=1.0):
    """The report's Fig. 11 move built here from its definition: rest-to-rest along the arm,
    d [m], speed limit vmax [m/s], acceleration a [m/s^2], jerk limit 20 a^2 / vmax
    (fcrm.excitation.point_to_point's documented default), with the config drive's ripple at
    the motor angle theta = 2 pi x / lead: a speed ripple r v sin(n theta + phase) adds its
    derivative r (a sin + v n theta' cos) along the arm, the lateral run-out adds
    A sin(n theta + phase) while the base moves. Returns state(t) -> (x, v, a) of the nominal
    move, accel(t) -> (Rx'', Ry'') and the times where the jerk jumps."""
    import math

    from fcrm.config import load_config

    drive = load_config().drive
    lead = drive.screw_lead
    rip = [(h.order * (drive.pole_pairs if h.reference == "electrical" else 1), h)
           for h in drive.harmonics]
    j = 20 * a * a / vmax
    ramp = [(a / j, 0.0, j), (vmax / a - a / j, a, 0.0), (a / j, a, -j)]  # (dt, a0, jerk)
    cruise = (d - vmax * sum(p[0] for p in ramp)) / vmax
    pieces = ramp + [(cruise, 0.0, 0.0)] + [(dt, -a0, -jj) for dt, a0, jj in ramp]
    starts, t, x, v = [], 0.0, 0.0, 0.0
    for dt, a0, jj in pieces:
        starts.append((t, x, v, a0, jj))
        x, v, t = x + dt * (v + dt * (0.5 * a0 + jj * dt / 6)), v + dt * (a0 + 0.5 * jj * dt), \
            t + dt
    end = t

    def state(tt):
        if tt >= end:
            return d, 0.0, 0.0
        t0, x0, v0, a0, jj = next(s for s in reversed(starts) if tt >= s[0])
        s = tt - t0
        return x0 + s * (v0 + s * (0.5 * a0 + jj * s / 6)), v0 + s * (a0 + 0.5 * jj * s), \
            a0 + jj * s

    def accel(tt):
        x, v, acc = state(tt)
        th, thd = 2 * math.pi * x / lead, 2 * math.pi * v / lead
        out = [acc, 0.0]
        for n, h in rip:
            arg = n * th + h.phase
            if h.speed_ripple is not None:
                val = h.speed_ripple * (acc * math.sin(arg) + v * n * thd * math.cos(arg))
            else:
                val = h.acceleration * math.sin(arg) if v != 0 else 0.0
            out[0 if h.direction == "axial" else 1] += val
        return tuple(out)

    return state, accel, [s[0] for s in starts[1:]] + [end]

