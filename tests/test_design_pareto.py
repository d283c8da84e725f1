"""`fcrm design` with two objectives: the mass / cycle-time front of NSGA-II against a dense
brute-force grid of the same 2-variable problem."""

import numpy as np

from fcrm.design import optimise_design, parse_design_spec
from fcrm.design.evaluate import margins, requirement_values

SPEC = {"arm": {"model.modes": 1},
        "variables": {"beam.thickness": [0.002, 0.006], "beam.width": [0.02, 0.06]},
        "requirements": {"max_residual_mm": 0.05, "min_frequency_hz": 6.0,
                         "payloads": [0.05, 0.05, 1],
                         "move": {"distance_m": 0.1, "max_accel_m_s2": 5.0}},
        "objectives": {"minimise": ["mass", "cycle_time"]}}


def test_front_not_dominated_by_a_brute_force_grid():
    spec = parse_design_spec(SPEC)
    res = optimise_design(spec, verify=False, pop=10, gens=6)
    front = np.array([[d["objectives"]["mass_kg"], d["objectives"]["cycle_time_s"]]
                      for d in res.designs])
    assert len(front) >= 3 and np.all(np.diff(front[:, 0]) > 0)  # sorted by mass
    assert np.all(np.diff(front[:, 1]) < 0)  # a trade-off: heavier is faster
    n = 8
    hs, ws = np.linspace(0.002, 0.006, n), np.linspace(0.02, 0.06, n)
    obj = np.full((n, n, 2), np.inf)
    for i, h in enumerate(hs):
        for j, w in enumerate(ws):
            ev = requirement_values(spec, spec.config({"beam.thickness": h, "beam.width": w}))
            if min(margins(spec, ev["values"]).values()) >= 0:
                obj[i, j] = ev["mass_kg"], ev["cycle_time_s"]
    assert np.isfinite(obj).any()
    # the grid's resolution at each point: the largest change of each objective to a
    # feasible neighbour
    res_ = np.zeros_like(obj)
    for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1)):
        nb = np.full_like(obj, np.nan)
        src = obj[max(di, 0):n + min(di, 0), max(dj, 0):n + min(dj, 0)]
        nb[max(-di, 0):n + min(-di, 0), max(-dj, 0):n + min(-dj, 0)] = src
        with np.errstate(invalid="ignore"):
            d = np.abs(nb - obj)
        res_ = np.fmax(res_, np.where(np.isfinite(d), d, 0.0))
    g = obj[np.isfinite(obj[..., 0])]
    r = res_[np.isfinite(obj[..., 0])]
    for m, t in front:
        beyond = (g[:, 0] + r[:, 0] < m) & (g[:, 1] + r[:, 1] < t)
        assert not beyond.any(), (m, t, g[beyond][:3])
    # and the lightest returned design is as light as the grid's lightest
    assert front[0, 0] <= g[:, 0].min() + r[g[:, 0].argmin(), 0]
