"""Simulation and steady periodic response of the geometrically exact model."""

from __future__ import annotations

import math
import warnings
from typing import Any

import numpy as np

from fcrm._docfill import docfill
from fcrm.errors import FcrmInputError
from fcrm.exact._docs import SIMULATION_FRAGMENTS
from fcrm.exact.integrate import OK, STATUS_TEXT, dopri5_exact, harmonic_rows
from fcrm.exact.model import ExactModel, tip_state


def _quiet(func: str, call: str) -> str:
    # an Examples setup that calls the deprecated func without its DeprecationWarning
    return ('>>> import warnings\n>>> import fcrm\n'
            f'>>> from fcrm.exact import build_exact_model, {func}\n'
            '>>> model = build_exact_model(fcrm.load_config(), modes=1)\n'
            '>>> with warnings.catch_warnings():\n'
            '...     warnings.simplefilter("ignore", DeprecationWarning)\n'
            f'...     {call}')


# Examples setups: a short run of the deprecated simulate_exact, its steady state by
# shooting, a steady state by hand
doc = docfill(
    **SIMULATION_FRAGMENTS,
    run=_quiet("simulate_exact", "res = simulate_exact(model, 0.2, lateral=(0.5, 7.0))"),
    steady=_quiet("steady_exact", "st = steady_exact(model, lateral=(0.5, 7.0))"),
    orbit=(
        '>>> import numpy as np\n'
        '>>> from fcrm.exact.simulate import ExactSteadyState\n'
        '>>> st = ExactSteadyState(bounded=True, tip_amplitude_mm=12.63, pullback_mm=0.25,\n'
        '...                       period_s=1 / 7.0, residual=1e-9, state=np.zeros(2), t0_s=0.0)'),
)


@doc.result
class ExactSimulation:
    """Time history of the exact model.

    Parameters
    ----------
    %(history)s
    tip_deflection_m : numpy.ndarray
        Transverse tip deflection y(L) (nt,) [m].
    pullback_m : numpy.ndarray
        Axial pull-back L - x(L) (nt,) [m].
    tip_rotation_rad : numpy.ndarray
        Tip rotation theta(L) (nt,) [rad].
    bounded : bool
        False when the run stopped (non-finite state, or ``|theta(L)| > theta_limit_rad``);
        the arrays then end there.
    status : str
        Why the run ended.
    steps : int
        Accepted integrator steps.
    theta_limit_rad : float
        Tip rotation [rad] that stops a run.

    Examples
    --------
    %(run)s
    >>> res.bounded, res.status
    (True, 'ok')
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    tip_deflection_m: np.ndarray
    pullback_m: np.ndarray
    tip_rotation_rad: np.ndarray
    bounded: bool
    status: str
    steps: int
    theta_limit_rad: float

    @property
    def tip_deflection_mm(self) -> np.ndarray:
        """Transverse tip deflection y(L) [mm].

        %(returns_tip_mm)s

        Examples
        --------
        %(run)s
        >>> float(res.tip_deflection_mm[0]), res.tip_deflection_mm.shape == res.t.shape
        (0.0, True)
        """
        return 1e3 * self.tip_deflection_m

    def to_xarray(self) -> Any:
        """Return the time history as an xarray.Dataset with dims (time_s, mode).

        Returns
        -------
        xarray.Dataset
            Variables q, qd over (time_s, mode); tip_deflection_mm, pullback_mm,
            tip_rotation over time_s; units in the attrs, bounded, status and kinematics "exact".

        Examples
        --------
        %(run)s
        >>> ds = res.to_xarray()
        >>> ds.pullback_mm.attrs["units"], ds.tip_rotation.attrs["units"], ds.attrs["kinematics"]
        ('mm', 'rad', 'exact')
        """
        import xarray as xr

        mode = np.arange(1, self.q.shape[1] + 1)
        return xr.Dataset(
            {"q": (("time_s", "mode"), self.q, {"units": "m kg^0.5"}),
             "qd": (("time_s", "mode"), self.qd, {"units": "m kg^0.5 / s"}),
             "tip_deflection_mm": ("time_s", self.tip_deflection_mm, {"units": "mm"}),
             "pullback_mm": ("time_s", 1e3 * self.pullback_m, {"units": "mm"}),
             "tip_rotation": ("time_s", self.tip_rotation_rad, {"units": "rad"})},
            coords={"time_s": ("time_s", self.t, {"units": "s"}), "mode": mode},
            attrs={"bounded": int(self.bounded), "status": self.status,
                   "kinematics": "exact"})

    def to_dict(self) -> dict:
        """JSON-ready dict (arrays as numpy; fcrm.jsonable.to_jsonable makes them lists).

        Returns
        -------
        dict
            Keys t_s, q, qd, tip_deflection_mm, pullback_mm, tip_rotation_rad (carrying
            the units) and the run's bounded, status, steps, theta_limit_rad.

        Examples
        --------
        %(run)s
        >>> d = res.to_dict()
        >>> d["bounded"], d["steps"] > 0, float(d["t_s"][-1])
        (True, True, 0.2)
        """
        return {"t_s": self.t, "q": self.q, "qd": self.qd,
                "tip_deflection_mm": self.tip_deflection_mm,
                "pullback_mm": 1e3 * self.pullback_m, "tip_rotation_rad": self.tip_rotation_rad,
                "bounded": self.bounded, "status": self.status, "steps": self.steps,
                "theta_limit_rad": self.theta_limit_rad}

    def plot(self, ax: Any = None) -> Any:
        """Plot the transverse tip deflection [mm] over time [s].

        %(plot_ax)s

        Examples
        --------
        %(run)s
        >>> ax = res.plot()
        >>> ax.get_xlabel(), ax.get_ylabel()
        ('time [s]', 'tip deflection [mm]')
        """
        from fcrm.plots.series import draw_time_series

        return draw_time_series(self, ax, "tip")


def _initial(model: ExactModel, q0, qd0) -> np.ndarray:
    n = model.modes
    y0 = np.zeros(2 * n)
    for k, v in ((0, q0), (n, qd0)):
        if v is not None:
            v = np.asarray(v, dtype=float).reshape(-1)
            if v.size != n or not np.all(np.isfinite(v)):
                raise FcrmInputError(f"q0/qd0: expected {n} finite values")
            y0[k:k + n] = v
    return y0


def _deprecated(old: str, new: str) -> None:
    warnings.warn(f"fcrm.exact.{old} is deprecated (one public simulation path "
                  f"per model): use {new}", DeprecationWarning, stacklevel=3)


def simulate_exact(model: ExactModel, duration_s: float, axial: tuple | None = None,
                   lateral: tuple | None = None, q0=None, qd0=None,
                   t_eval: np.ndarray | None = None, samples_per_s: float | None = None,
                   rtol: float = 1e-9, atol: float = 1e-12, theta_limit_rad: float = math.pi,
                   max_steps: int = 50_000_000) -> ExactSimulation:
    """Integrate the exact model for duration_s [s] (deprecated: use fcrm.simulate.simulate).

    fcrm.simulate.simulate(model, ...) is the one public path for both models. Tolerances
    are DOPRI5's mixed ones on y = [q, q'].

    Parameters
    ----------
    model : ExactModel
        The model (`build_exact_model`).
    duration_s : float
        Simulated time [s].
    axial : tuple, optional
        (Rx'' amplitude [m/s^2], frequency [Hz][, phase rad]) of a cos base acceleration.
    lateral : tuple, optional
        Likewise for Ry''.
    q0 : numpy.ndarray, optional
        Initial modal coordinates [m kg^0.5] (default 0).
    qd0 : numpy.ndarray, optional
        Initial modal velocities [m kg^0.5 / s] (default 0).
    t_eval : numpy.ndarray, optional
        Output times [s].
    samples_per_s : float, optional
        Uniform output rate [1/s] (default 40 samples per period of the highest linear mode
        or excitation).
    rtol : float
        Relative tolerance.
    atol : float
        Absolute tolerance.
    theta_limit_rad : float
        Tip rotation [rad] that stops the run.
    max_steps : int
        Largest number of steps.

    Returns
    -------
    ExactSimulation
        Time history [s] of q, tip deflection [m], pull-back [m] and tip rotation [rad].

    Examples
    --------
    >>> import fcrm
    >>> from fcrm.exact import build_exact_model
    >>> from fcrm.simulate import simulate
    >>> model = build_exact_model(fcrm.load_config(), modes=1)
    >>> res = simulate(model, 0.5, axial=(25.0, 14.17))  # the replacement
    >>> res.bounded
    True
    """
    _deprecated("simulate_exact", "fcrm.simulate.simulate(model, duration_s, ...)")
    return _simulate(model, duration_s, axial, lateral, q0, qd0, t_eval, samples_per_s, rtol,
                     atol, theta_limit_rad, max_steps)


def _simulate(model: ExactModel, duration_s: float, axial, lateral, q0, qd0, t_eval,
              samples_per_s, rtol, atol, theta_limit_rad, max_steps) -> ExactSimulation:
    if not (math.isfinite(duration_s) and duration_s > 0):
        raise FcrmInputError(f"duration_s: must be finite and > 0 (got {duration_s})")
    if not (rtol > 0 and atol > 0):
        raise FcrmInputError("rtol/atol: must be > 0")
    harm = harmonic_rows(axial, lateral)
    y0 = _initial(model, q0, qd0)
    if t_eval is None:
        fmax = max([model.natural_frequencies_hz[0]] + [h[2] / (2 * math.pi) for h in harm])
        rate = 40.0 * fmax if samples_per_s is None else float(samples_per_s)
        t_eval = np.linspace(0.0, duration_s, int(math.ceil(duration_s * rate)) + 1)
    t_eval = np.ascontiguousarray(t_eval, dtype=np.float64)
    if t_eval.size and (np.any(np.diff(t_eval) < 0) or not np.all(np.isfinite(t_eval))):
        raise FcrmInputError("t_eval: must be finite and increasing")
    Y = np.zeros((t_eval.size, 2 * model.modes))
    mdl = model.as_tuple()
    hmax = 0.25 / max(model.natural_frequencies_hz[-1], 1e-9)
    st, rows, _, steps = dopri5_exact(mdl, harm, y0, 0.0, t_eval, rtol, atol, 0.0, hmax,
                                      theta_limit_rad, max_steps, Y)
    Y = Y[:rows]
    n = model.modes
    tips = np.array([tip_state(Y[k, :n], mdl) for k in range(rows)]).reshape(-1, 3)
    return ExactSimulation(t=t_eval[:rows], q=Y[:, :n], qd=Y[:, n:],
                           tip_deflection_m=tips[:, 0], pullback_m=tips[:, 1],
                           tip_rotation_rad=tips[:, 2], bounded=st == OK,
                           status=STATUS_TEXT[st], steps=int(steps),
                           theta_limit_rad=theta_limit_rad)


@doc.result
class ExactSteadyState:
    """Periodic response of the exact model (shooting).

    Parameters
    ----------
    bounded : bool
        False when the response diverged; tip_amplitude_mm, pullback_mm and residual are
        then None.
    tip_amplitude_mm : float or None
        Half peak-to-peak of y(L) [mm].
    pullback_mm : float or None
        Max of L - x(L) [mm].
    period_s : float
        Response period [s].
    residual : float or None
        Orbit residual ``|y(T) - y(0)| / |y|`` [-] (shooting converged when small).
    state : numpy.ndarray
        The orbit's initial state y0 = [q, q'] at t0_s [m kg^0.5, m kg^0.5 / s].
    t0_s : float
        Time of `state` [s].

    Examples
    --------
    %(steady)s
    >>> print(f"{st.tip_amplitude_mm:.2f} mm")
    12.63 mm
    """

    bounded: bool
    tip_amplitude_mm: float | None
    pullback_mm: float | None
    period_s: float
    residual: float | None
    state: np.ndarray
    t0_s: float

    def to_dict(self) -> dict:
        """JSON-ready summary (None where unbounded).

        Returns
        -------
        dict
            Keys bounded, tip_amplitude_mm [mm], pullback_mm [mm], period_s [s], residual,
            state, t0_s.

        Examples
        --------
        %(orbit)s
        >>> d = st.to_dict()
        >>> d["tip_amplitude_mm"], round(d["period_s"], 6)
        (12.63, 0.142857)
        """
        return {"bounded": self.bounded, "tip_amplitude_mm": self.tip_amplitude_mm,
                "pullback_mm": self.pullback_mm, "period_s": self.period_s,
                "residual": self.residual, "state": self.state, "t0_s": self.t0_s}

    def to_xarray(self) -> Any:
        """Return the scalars and the orbit's initial state as an xarray.Dataset.

        Returns
        -------
        xarray.Dataset
            Scalars NaN where unbounded, the initial state over ``state``; units in attrs.

        Examples
        --------
        %(orbit)s
        >>> ds = st.to_xarray()
        >>> float(ds.tip_amplitude_mm), ds.period_s.attrs["units"], ds.sizes["state"]
        (12.63, 's', 2)
        """
        import xarray as xr

        def val(v):
            return math.nan if v is None else v

        return xr.Dataset(
            {"tip_amplitude_mm": ((), val(self.tip_amplitude_mm), {"units": "mm"}),
             "pullback_mm": ((), val(self.pullback_mm), {"units": "mm"}),
             "period_s": ((), self.period_s, {"units": "s"}),
             "residual": ((), val(self.residual), {"units": "1"}),
             "state": ("state", np.asarray(self.state, float),
                       {"units": "m kg^0.5 (q), m kg^0.5/s (q')"})},
            attrs={"bounded": int(self.bounded), "t0_s": self.t0_s, "kinematics": "exact"})

    def plot(self, ax: Any = None, color: str | None = None, label: str | None = None) -> Any:
        """Plot the orbit as one point (response frequency 1/period_s [Hz], amplitude [mm]).

        %(point_plot)s

        Examples
        --------
        %(orbit)s
        >>> st.plot(label="exact").get_xlabel()
        'excitation frequency [Hz]'
        """
        from fcrm.plots.series import draw_steady_point

        return draw_steady_point(1.0 / self.period_s, self.tip_amplitude_mm, self.bounded, ax,
                                 color, label)


def _period_map(model, harm, y0, t0, period, rtol, atol, samples=400):
    t = t0 + np.linspace(0.0, period, samples + 1)
    Y = np.zeros((t.size, y0.size))
    hmax = 0.25 / model.natural_frequencies_hz[-1]
    st, rows, _, _ = dopri5_exact(model.as_tuple(), harm, y0, t0, t, rtol, atol, 0.0, hmax,
                                  math.pi, 10_000_000, Y)
    return st, Y[:rows]


@doc
def steady_exact(model: ExactModel, axial: tuple | None = None, lateral: tuple | None = None,
                 response_periods: int = 2, q0=None, qd0=None, settle_periods: int = 200,
                 shooting_iterations: int = 8, rtol: float = 1e-10, atol: float = 1e-13
                 ) -> ExactSteadyState:
    """Periodic response of the exact model by shooting (deprecated).

    Use fcrm.simulate.steady_state(model, frequency_hz, a0_m_s2, method="shooting", ...),
    the one public path for both models; see steady_shooting.

    Parameters
    ----------
    model : ExactModel
        The model (`build_exact_model`).
    axial : tuple, optional
        (Rx'' amplitude [m/s^2], frequency [Hz][, phase rad]).
    lateral : tuple, optional
        Likewise for Ry''.
    response_periods : int
        Response period in excitation periods.
    q0 : numpy.ndarray, optional
        Initial modal coordinates [m kg^0.5].
    qd0 : numpy.ndarray, optional
        Initial modal velocities [m kg^0.5 / s].
    settle_periods : int
        Excitation periods integrated before shooting.
    shooting_iterations : int
        Newton iterations of the shooting at most.
    rtol : float
        Relative tolerance of the integration.
    atol : float
        Absolute tolerance of the integration.

    Returns
    -------
    ExactSteadyState
        Tip amplitude [mm], pull-back [mm], period [s] and orbit residual.

    Examples
    --------
    %(steady)s
    >>> print(st.bounded, f"residual < 1e-9: {st.residual < 1e-9}")
    True residual < 1e-9: True
    """
    _deprecated("steady_exact", "fcrm.simulate.steady_state(model, ..., method='shooting')")
    return steady_shooting(model, axial, lateral, response_periods, q0, qd0, settle_periods,
                           shooting_iterations, rtol, atol)


def steady_shooting(model: ExactModel, axial: tuple | None = None,
                    lateral: tuple | None = None, response_periods: int = 2, q0=None,
                    qd0=None, settle_periods: int = 200, shooting_iterations: int = 8,
                    rtol: float = 1e-10, atol: float = 1e-13) -> ExactSteadyState:
    """Steady periodic response (the `method="shooting"` of fcrm.simulate.steady_state for
    the exact model): a transient of settle_periods excitation periods from (q0, qd0)
    (modal coordinates of the rotation field and their rates [1/s]), then Newton shooting on the
    response period (response_periods excitation periods: 2 for the principal parametric
    resonance, 1 for forced response) with a finite-difference monodromy matrix; axial /
    lateral: (amplitude [m/s^2], frequency [Hz][, phase rad]); rtol / atol: DOPRI5's."""
    harm = harmonic_rows(axial, lateral)
    if harm.shape[0] == 0:
        raise FcrmInputError("axial/lateral: give at least one excitation")
    freqs = harm[:, 2] / (2 * math.pi)
    fexc = float(freqs.max())
    if not fexc > 0:
        raise FcrmInputError("frequency_hz: must be > 0")
    period = response_periods / fexc
    y = _initial(model, q0, qd0)
    t0 = settle_periods / fexc
    if settle_periods > 0:
        sim = _simulate(model, t0, axial, lateral, y[:model.modes], y[model.modes:],
                        np.array([0.0, t0]), None, rtol, atol, math.pi, 50_000_000)
        if not sim.bounded:
            return ExactSteadyState(False, None, None, period, None, y, t0)
        y = np.concatenate([sim.q[-1], sim.qd[-1]])
    n2 = y.size
    res = math.inf
    for _ in range(shooting_iterations):
        st, Y = _period_map(model, harm, y, t0, period, rtol, atol)
        if st != OK:
            return ExactSteadyState(False, None, None, period, None, y, t0)
        r = Y[-1] - y
        scale = np.abs(y).max() + 1e-300
        res = float(np.abs(r).max() / scale)
        if res < 1e-10:
            break
        J = np.empty((n2, n2))
        for j in range(n2):
            d = 1e-7 * max(abs(y[j]), scale * 1e-2)
            yp = y.copy()
            yp[j] += d
            _, Yp = _period_map(model, harm, yp, t0, period, rtol, atol, samples=1)
            J[:, j] = (Yp[-1] - yp - r) / d
        y = y - np.linalg.solve(J, r)
    st, Y = _period_map(model, harm, y, t0, period, rtol, atol)
    if st != OK:
        return ExactSteadyState(False, None, None, period, None, y, t0)
    mdl = model.as_tuple()
    n = model.modes
    tips = np.array([tip_state(Y[k, :n], mdl) for k in range(Y.shape[0])])
    amp = 0.5 * (tips[:, 0].max() - tips[:, 0].min())
    return ExactSteadyState(True, 1e3 * amp, 1e3 * tips[:, 1].max(), period, res, y, t0)
