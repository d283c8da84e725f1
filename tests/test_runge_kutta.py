"""Issue 17: one explicit Runge-Kutta kernel per kind (fcrm.runge_kutta), generated for each
model by binding its right-hand side, serving the cubic ROM and the exact model alike."""

from __future__ import annotations

import numpy as np
import pytest
from numba.core.caching import NullCache

from fcrm import build_rom, load_config
from fcrm import runge_kutta as rk
from fcrm.excitation import axial


def _models():
    from fcrm.exact import build_exact_model

    cfg = load_config()
    return build_rom(cfg, modes=1), build_exact_model(cfg, modes=1)


def _order(run, h: float) -> float:
    # observed order of accuracy from steps h, h/2, h/4 (Richardson: log2 of the error ratio)
    a, b, c = run(h), run(h / 2), run(h / 4)
    return float(np.log2(np.max(np.abs(a - b)) / np.max(np.abs(b - c))))


def test_one_rk4_kernel_serves_both_models_at_fourth_order():
    from fcrm.exact.integrate import rk4_exact
    from fcrm.simulate.integrators import rk4
    from fcrm.simulate.rhs import model_tuple

    rom, ex = _models()
    exc = axial(a0_m_s2=25.0, frequency_hz=14.17).pack()
    y0 = np.array([0.02 / rom.tip_shape[0], 0.0])  # 20 mm: the cubic terms matter
    T = 0.2

    def cubic(h):
        n = round(T / h)
        Y = np.zeros((2, 2))
        st, _ = rk4(model_tuple(rom), exc, y0, 0.0, T / n, n, n, 1.0, Y)
        assert st == rk.OK
        return Y[1]

    def exact(h):
        n = round(T / h)
        Y = np.zeros((n + 1, 2))
        st, rows = rk4_exact(ex.as_tuple(), exc, y0, 0.0, T / n, n, np.pi, Y)
        assert st == rk.OK and rows == n + 1
        return Y[-1]

    h = 1.0 / (14.17 * 25)
    assert _order(cubic, h) == pytest.approx(4.0, abs=0.3)
    assert _order(exact, h) == pytest.approx(4.0, abs=0.3)
    # one kernel (compiled once per model type), cached on disk
    assert rk4.py_func.__globals__["rk4_loop"] is rk.rk4_loop
    assert rk4_exact.py_func.__globals__["rk4_loop"] is rk.rk4_loop
    for kernel in (rk.rk4_loop, rk.rk4_step, rk.adaptive, rk.run_adaptive):
        assert not isinstance(kernel._cache, NullCache)


def test_exact_dopri5_is_the_shared_kernel_and_meets_its_tolerance():
    from scipy.integrate import solve_ivp

    from fcrm.exact.integrate import dopri5_exact
    from fcrm.exact.model import exact_rhs

    _, ex = _models()
    mdl, exc = ex.as_tuple(), axial(a0_m_s2=25.0, frequency_hz=14.17).pack()
    y0 = np.array([0.05 / ex.tip_shape[0], 0.0])
    t = np.linspace(0.0, 0.5, 26)
    Y = np.zeros((t.size, 2))
    st, rows, _, _ = dopri5_exact(mdl, exc, y0, 0.0, t, 1e-10, 1e-12, -1.0, 0.01, np.pi,
                                  10**6, Y)
    assert st == rk.OK and rows == t.size
    ws = ex.workspace()

    def f(tt, y):
        dy = np.empty(2)
        assert exact_rhs(tt, y, mdl, exc, ws, dy)
        return dy

    ref = solve_ivp(f, (0.0, 0.5), y0, method="DOP853", t_eval=t, rtol=1e-12, atol=1e-14).y.T
    err = np.max(np.abs(Y - ref), axis=0) / np.max(np.abs(ref), axis=0)
    assert np.all(err < 1e-7), err
    from fcrm.simulate.integrators import dop853, dopri5

    for entry in (dopri5_exact, dopri5, dop853):
        assert entry.py_func.__globals__["run_adaptive"] is rk.run_adaptive
