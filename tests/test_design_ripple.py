"""`fcrm design` with the ripple-margin requirement active: the returned arm is outside every
parametric tongue over the whole payload x speed range, checked by an independent Floquet
evaluation (the one-mode model's monodromy integrated by scipy on a finer grid)."""

import numpy as np
from scipy.integrate import solve_ivp

from fcrm.design import optimise_design, parse_design_spec

LEAD, ACC, K = 0.01, 5.0, 2.0  # screw lead [m/rev], axial ripple [m/s^2], required margin
ARM = {"model.modes": 1, "drive.screw_lead": LEAD,
       "drive.harmonics": [{"order": 1, "direction": "axial", "acceleration": ACC}]}


def _max_multipliers(spec, thickness, payloads, speeds, scale):
    """Largest |multiplier| of M q'' + C q' + K q - a(t) G q = 0, a = scale ACC cos(2 pi t / T),
    T = LEAD / v (one motor turn), for every payload at the speeds given and, densely, around
    the tongue centres 2 f1 / n = v / LEAD (n = 1..4): all monodromies at once."""
    from fcrm.rom import build_rom

    cs, ks, gs, ts = [], [], [], []
    for p in payloads:
        rom = build_rom(spec.config({"beam.thickness": thickness, "payload.mass": p}))
        m = rom.mass[0, 0]
        c, k, g = rom.damping[0, 0] / m, rom.stiffness[0, 0] / m, rom.parametric[0, 0] / m
        f1 = np.sqrt(k) / (2 * np.pi)
        centres = [LEAD * 2 * f1 / n * (1 + e) for n in range(1, 5)
                   for e in np.linspace(-0.01, 0.01, 21)]
        v = np.concatenate([speeds, [x for x in centres if speeds[0] <= x <= speeds[-1]]])
        cs += [c] * v.size
        ks += [k] * v.size
        gs += [g] * v.size
        ts += list(LEAD / v)
    c, k, g, t = (np.array(x) for x in (cs, ks, gs, ts))
    n = t.size

    def rhs(tau, y):  # tau = t / T in [0, 1]; y = (q, q') for two initial conditions
        q, v = y.reshape(4, n)[0::2], y.reshape(4, n)[1::2]
        a = scale * ACC * np.cos(2 * np.pi * tau)
        return np.stack([t * v[0], -t * (c * v[0] + (k - a * g) * q[0]),
                         t * v[1], -t * (c * v[1] + (k - a * g) * q[1])]).ravel()

    y0 = np.concatenate([np.ones(n), np.zeros(n), np.zeros(n), np.ones(n)])
    y = solve_ivp(rhs, (0, 1), y0, method="DOP853", rtol=1e-10, atol=1e-12).y[:, -1]
    q1, v1, q2, v2 = y.reshape(4, n)
    tr, det = q1 + v2, q1 * v2 - q2 * v1
    disc = np.sqrt((tr**2 - 4 * det).astype(complex))
    return np.maximum(abs((tr + disc) / 2), abs((tr - disc) / 2))


def test_ripple_margin_active_design_outside_every_tongue():
    # payloads only at the range's ends (the worst payload lies between: the refinement finds
    # it), speeds 0.1 m/s apart (a tongue is far narrower)
    spec = parse_design_spec({"arm": ARM, "variables": {"beam.thickness": [0.001, 0.004]},
                              "requirements": {"min_ripple_margin": K, "payloads": [0.0, 0.1, 2],
                                               "speeds": [0.02, 0.5, 6]}})
    res = optimise_design(spec, first_look=8)
    best = res.best
    h = best["variables"]["beam.thickness"]
    r = best["requirements"]["min_ripple_margin"]
    assert r["active"] and best["verified"]
    pay, spd = np.linspace(0.0, 0.1, 11), np.linspace(0.02, 0.5, 321)
    # the unconstrained optimum (the thinnest arm) sits inside a tongue
    assert _max_multipliers(spec, 0.001, pay[::2], spd[::2], 1.0).max() > 1.05
    # the returned arm: stable everywhere at the drive's ripple and at K times it
    assert _max_multipliers(spec, h, pay, spd, 1.0).max() < 1.0
    mu_k = _max_multipliers(spec, h, pay, spd, K)
    assert mu_k.max() < 1.0 + 1e-3
    # and the requirement binds: K times the ripple reaches a tongue's edge ...
    assert mu_k.max() > 1.0 - 2e-2
    # ... a 1 % thinner arm is inside it (independently of the grids the optimiser used)
    assert _max_multipliers(spec, 0.99 * h, pay, spd, K).max() > 1.0
