"""fcrm.simulate compiled kernels: the folded right-hand side against the model's own numpy
equations, DOP853 step by step against scipy's DOP853, allocation-free integrator loops."""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

sys.path.insert(0, str(Path(__file__).parent))
from test_simulate_models import two_mode  # noqa: E402

from fcrm.config import load_config  # noqa: E402
from fcrm.rom import build_rom  # noqa: E402
from fcrm.simulate import harmonic_axial, harmonic_lateral  # noqa: E402
from fcrm.simulate.integrators import OK, dop853, dopri5, rk4  # noqa: E402
from fcrm.simulate.rhs import accel_into, model_tuple, state_derivative  # noqa: E402


def _nonsymmetric(rom):
    # an inertia tensor without the pair symmetries: M(q) is not symmetric, so the kernel
    # must take the pivoted-elimination path
    E = np.array(rom.inertia)
    E[0, 1, 0, 1] += 3.0
    E[1, 0, 0, 0] -= 2.0
    return dataclasses.replace(rom, inertia=E)


@pytest.mark.parametrize("case", ["two_mode", "nonsymmetric", "arm3", "arm5"])
def test_rhs_matches_numpy_equations(case):
    if case.startswith("arm"):
        rom = build_rom(load_config(), modes=int(case[-1]))
    else:
        rom = two_mode() if case == "two_mode" else _nonsymmetric(two_mode())
    mdl = model_tuple(rom)
    n = rom.modes
    assert mdl[11].ndim == (2 if case == "nonsymmetric" else 1) and mdl[12].ndim == n
    rng = np.random.default_rng(3)
    s = 1.0 / np.max(np.abs(rom.tip_shape))
    out, mw = np.empty(n), np.empty((n, n + 1))
    for _ in range(50):
        q, qd = 0.05 * s * rng.normal(size=n), 3.0 * s * rng.normal(size=n)
        ax, ay = 10 * rng.normal(size=2)
        assert accel_into(np.r_[q, qd], ax, ay, mdl, out, 0, mw)
        ref = rom.acceleration(q, qd, ax, ay)  # einsum over the full tensors + linalg.solve
        np.testing.assert_allclose(out, ref, rtol=0, atol=1e-12 * np.max(np.abs(ref)))


def test_singular_mass_reported_not_nan():
    rom = two_mode()
    mdl = model_tuple(dataclasses.replace(rom, mass=np.zeros((2, 2)),
                                          inertia=np.zeros((2, 2, 2, 2))))
    dy = np.full(4, 7.0)
    assert not state_derivative(0.0, np.full(4, 0.01), mdl, (harmonic_axial(1.0, 1.0)).pack(),
                                dy, np.empty((2, 3)))


def test_dop853_steps_match_scipy_dop853():
    # same fixed steps in both (tolerances so loose that every step is accepted, max step
    # h): the states and the 7th-order dense output must agree to rounding
    rom = two_mode(damped=True)
    mot = harmonic_axial(30.0, 7.3) + harmonic_lateral(2.0, 4.1)
    n = rom.modes
    y0 = np.array([0.02, -0.01, 0.3, 0.1])
    h, T = 2e-3, 0.2
    t_eval = np.linspace(0.0, T, 173)  # output times inside the steps

    def fun(t, y):
        ax = 30.0 * np.cos(2 * np.pi * 7.3 * t)
        ay = 2.0 * np.cos(2 * np.pi * 4.1 * t)
        return np.concatenate([y[n:], rom.acceleration(y[:n], y[n:], ax, ay)])

    ref = solve_ivp(fun, (0.0, T), y0, method="DOP853", t_eval=t_eval, first_step=h,
                    max_step=h, rtol=1e3, atol=1e3)
    assert ref.success
    Y = np.zeros((t_eval.size, 2 * n))
    st, rows, _, steps = dop853(model_tuple(rom), mot.pack(), y0, 0.0, t_eval, 1e3, 1e3, h, h,
                                1.0, 10**6, Y)
    assert st == OK and rows == t_eval.size and steps == round(T / h)
    scale = np.max(np.abs(ref.y), axis=1)
    assert np.max(np.abs(Y - ref.y.T) / scale) < 1e-12
    # and the steps are 8th order: against a tight reference the error is tiny at h = 2 ms
    tight = solve_ivp(fun, (0.0, T), y0, method="DOP853", t_eval=t_eval, rtol=1e-13,
                      atol=1e-16)
    assert np.max(np.abs(Y - tight.y.T) / scale) < 1e-9


def test_dop853_fewer_steps_same_accuracy_as_dopri5():
    rom = two_mode(damped=True)
    mot = harmonic_axial(30.0, 7.3) + harmonic_lateral(2.0, 4.1)
    mdl, exc = model_tuple(rom), mot.pack()
    y0 = np.array([0.02, -0.01, 0.0, 0.0])
    t = np.linspace(0.0, 4.0, 401)
    ref = np.zeros((t.size, 4))
    dopri5(mdl, exc, y0, 0.0, t, 1e-13, 1e-16, -1.0, np.inf, 1.0, 10**8, ref)
    out = {}
    for name, f in (("dop853", dop853), ("dopri5", dopri5)):
        Y = np.zeros((t.size, 4))
        st, rows, _, steps = f(mdl, exc, y0, 0.0, t, 1e-9, 1e-12, -1.0, np.inf, 1.0, 10**8, Y)
        assert st == OK and rows == t.size
        out[name] = (steps, np.max(np.abs(Y - ref)) / np.max(np.abs(ref)))
    assert out["dop853"][0] < out["dopri5"][0] / 3
    assert out["dop853"][1] < 1e-7 and out["dopri5"][1] < 1e-7


def test_integrator_loops_allocation_free():
    from numba.core.runtime import _nrt_python, rtsys

    rom = build_rom(load_config(), modes=3)
    mdl, exc = model_tuple(rom), harmonic_axial(25.0, 14.1).pack()
    y0 = np.zeros(6)
    y0[0] = 1e-3 / rom.tip_shape[0]
    runs = {
        "dop853": lambda k, Y: dop853(mdl, exc, y0, 0.0, np.linspace(0, 0.01 * k, k), 1e-9,
                                      1e-12, -1.0, np.inf, 1.0, 10**8, Y),
        "dopri5": lambda k, Y: dopri5(mdl, exc, y0, 0.0, np.linspace(0, 0.01 * k, k), 1e-9,
                                      1e-12, -1.0, np.inf, 1.0, 10**8, Y),
        "rk4": lambda k, Y: rk4(mdl, exc, y0, 0.0, 1e-4, 100 * (k - 1), 100, 1.0, Y),
    }
    _nrt_python.memsys_enable_stats()
    for name, run in runs.items():
        counts = []
        for k in (3, 3, 300):  # the first call may compile
            Y = np.zeros((k, 6))
            s0 = rtsys.get_allocation_stats().alloc
            assert run(k, Y)[0] == OK
            counts.append(rtsys.get_allocation_stats().alloc - s0)
        # only the workspaces of the wrapper, whatever the number of steps (~100x more)
        assert counts[1] == counts[2], (name, counts)


def test_wrong_state_size_rejected():
    mdl = model_tuple(two_mode())
    with pytest.raises(ValueError, match="2N"):
        rk4(mdl, harmonic_axial(1.0, 1.0).pack(), np.zeros(6), 0.0, 1e-3, 10, 1, 1.0,
            np.zeros((11, 6)))
