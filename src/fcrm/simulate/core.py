"""`simulate`: one time history of the N-mode model under a given base motion."""

from __future__ import annotations

import math
from typing import Any

import numba
import numpy as np

from fcrm._docfill import docfill
from fcrm.errors import FcrmInputError
from fcrm.exact._docs import SIMULATION_FRAGMENTS
from fcrm.excitation.kernel import base_acceleration
from fcrm.excitation.motion import BaseMotion, as_motion
from fcrm.simulate.integrators import OK, STATUS_TEXT, dop853, dopri5, rk4
from fcrm.simulate.rhs import accel_into, model_tuple
from fcrm.statics import static_state

LARGE_AMPLITUDE_FRACTION = 0.2  # |w_tip| / L beyond which the cubic model is not trusted

# Examples setup of the members: the one-mode ROM of the paper's arm
doc = docfill(**SIMULATION_FRAGMENTS, rom1=(
    ">>> import fcrm\n>>> from fcrm.simulate import simulate\n"
    ">>> rom = fcrm.build_rom(fcrm.load_config(), modes=1)"))


@doc.result
class SimulationResult:
    """Time history of a simulation (`simulate`).

    Under gravity (a model built with [gravity], fcrm.gravity) q is absolute, the tip
    deflection is measured about the static equilibrium (static_tip_m [m] is the sag), and
    the base accelerations are the excitation only (gravity's constant part left out).

    Parameters
    ----------
    %(history)s
    tip_deflection_m : numpy.ndarray
        Tip deflection (nt,) [m] (``tip_deflection_mm`` in [mm]).
    tip_acceleration_m_s2 : numpy.ndarray
        Tip acceleration relative to the base (nt,) [m/s^2].
    base_axial_acceleration_m_s2 : numpy.ndarray
        Base acceleration Rx'' (nt,) [m/s^2].
    base_lateral_acceleration_m_s2 : numpy.ndarray
        Base acceleration Ry'' (nt,) [m/s^2].
    base_position_m : numpy.ndarray
        Base position of a move (nt,) [m].
    base_speed_m_s : numpy.ndarray
        Base speed of a move (nt,) [m/s].
    bounded : bool
        False when the run was stopped (``|w_tip| > tip_limit_m`` or non-finite state); the
        arrays then end there.
    status : str
        Why the run ended.
    method : str
        The integrator.
    tip_limit_m : float
        Tip deflection [m] that stops a run.
    warning : str, optional
        Set when the run is not to be trusted as is.
    static_tip_m : float
        Static tip deflection (sag) [m] under gravity, else 0.

    Examples
    --------
    %(rom1)s
    >>> res = simulate(rom, 1.0, axial=(25.0, 14.17))  # inside the 2 f1 tongue
    >>> print(res.bounded, f"{res.tip_deflection_mm[0]:.1f} mm at t = 0")
    True 1.0 mm at t = 0
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    tip_deflection_m: np.ndarray
    tip_acceleration_m_s2: np.ndarray
    base_axial_acceleration_m_s2: np.ndarray
    base_lateral_acceleration_m_s2: np.ndarray
    base_position_m: np.ndarray
    base_speed_m_s: np.ndarray
    bounded: bool
    status: str
    method: str
    tip_limit_m: float
    warning: str | None = None
    static_tip_m: float = 0.0

    @property
    def tip_deflection_mm(self) -> np.ndarray:
        """Tip deflection [mm].

        %(returns_tip_mm)s

        Examples
        --------
        A free decay from 1 mm sampled once per damped period T_d falls by
        exp(-zeta omega T_d) per sample (one linear mode: 0.9391, then 0.8819):

        >>> import numpy as np
        %(rom1)s
        >>> td = 2 * np.pi / (rom.natural_frequencies[0] * np.sqrt(1 - rom.damping_ratios[0]**2))
        >>> print(simulate(rom, 2 * td, dt_s=td).tip_deflection_mm.round(4))
        [1.     0.9391 0.8819]
        """
        return 1e3 * self.tip_deflection_m

    def to_dict(self) -> dict:
        """JSON-ready dict (arrays as numpy; fcrm.jsonable.to_jsonable makes them lists).

        Returns
        -------
        dict
            Keys t_s, q, qd, tip_deflection_mm, the tip and base accelerations, base position
            and speed (carrying the SI units) and the run's bounded, status, method,
            tip_limit_m, warning, static_tip_m.

        Examples
        --------
        %(rom1)s
        >>> d = simulate(rom, 0.5, lateral=(1.0, 7.0)).to_dict()
        >>> d["bounded"], d["status"], float(d["t_s"][-1])
        (True, 'ok', 0.5)
        """
        return {"t_s": self.t, "q": self.q, "qd": self.qd,
                "tip_deflection_mm": self.tip_deflection_mm,
                "tip_acceleration_m_s2": self.tip_acceleration_m_s2,
                "base_axial_acceleration_m_s2": self.base_axial_acceleration_m_s2,
                "base_lateral_acceleration_m_s2": self.base_lateral_acceleration_m_s2,
                "base_position_m": self.base_position_m, "base_speed_m_s": self.base_speed_m_s,
                "bounded": self.bounded, "status": self.status, "method": self.method,
                "tip_limit_m": self.tip_limit_m, "warning": self.warning,
                "static_tip_m": self.static_tip_m}

    def plot(self, ax: Any = None, quantity: str = "tip") -> Any:
        """Plot the time history over t [s].

        Parameters
        ----------
        %(ax)s
        quantity : str
            ``"tip"`` (tip deflection [mm]) or ``"base"`` (base accelerations [m/s^2]).

        %(returns_axes)s

        Examples
        --------
        %(rom1)s
        >>> simulate(rom, 0.2, axial=(10.0, 14.0)).plot(quantity="base").get_xlabel()
        'time [s]'
        """
        from fcrm.plots.series import draw_time_series

        if quantity not in ("tip", "base"):
            raise FcrmInputError(f"quantity: must be 'tip' or 'base' (got {quantity!r})")
        return draw_time_series(self, ax, quantity)

    def to_xarray(self) -> Any:
        """Return the time history as an xarray.Dataset with dims (time_s, mode).

        Returns
        -------
        xarray.Dataset
            Variables q, qd over (time_s, mode); the tip deflection and acceleration, base
            accelerations, position and speed over time_s; SI units in the attrs.

        Examples
        --------
        %(rom1)s
        >>> ds = simulate(rom, 0.1).to_xarray()
        >>> ds.tip_deflection_mm.attrs["units"], ds.time_s.attrs["units"], ds.sizes["mode"]
        ('mm', 's', 1)
        """
        import xarray as xr

        mode = np.arange(1, self.q.shape[1] + 1)
        t = "time_s"
        ds = xr.Dataset(
            {"q": ((t, "mode"), self.q, {"units": "m kg^0.5"}),
             "qd": ((t, "mode"), self.qd, {"units": "m kg^0.5 / s"}),
             "tip_deflection_mm": (t, self.tip_deflection_mm, {"units": "mm"}),
             "tip_acceleration": (t, self.tip_acceleration_m_s2, {"units": "m/s^2"}),
             "base_axial_acceleration": (t, self.base_axial_acceleration_m_s2,
                                         {"units": "m/s^2"}),
             "base_lateral_acceleration": (t, self.base_lateral_acceleration_m_s2,
                                           {"units": "m/s^2"}),
             "base_position": (t, self.base_position_m, {"units": "m"}),
             "base_speed": (t, self.base_speed_m_s, {"units": "m/s"})},
            coords={t: (t, self.t, {"units": "s"}), "mode": mode},
            attrs={"bounded": int(self.bounded), "status": self.status, "method": self.method,
                   "tip_limit_m": self.tip_limit_m, "warning": self.warning or ""})
        return ds


def static_of(model) -> tuple | None:
    """((Rx''_s, Ry''_s) [m/s^2], q0) of a model built under gravity (fcrm.statics), else
    None."""
    return static_state(model)


def initial_state(rom, q0, qd0, initial_tip_m: float) -> np.ndarray:
    """y0 = [q0, qd0]; default q0 puts initial_tip_m [m] at the tip in mode 1's shape (about
    the static equilibrium under gravity)."""
    n = rom.modes
    if not math.isfinite(initial_tip_m):
        raise FcrmInputError(f"initial_tip: must be finite (got {initial_tip_m})")
    if q0 is None:
        st = static_of(rom)
        q0 = np.zeros(n) if st is None else np.array(st[1], dtype=float)
        if initial_tip_m != 0.0:
            q0[0] += initial_tip_m / rom.tip_shape[0]
    qd0 = np.zeros(n) if qd0 is None else qd0
    y0 = np.concatenate([np.asarray(q0, float).ravel(), np.asarray(qd0, float).ravel()])
    if y0.shape != (2 * n,) or not np.all(np.isfinite(y0)):
        raise FcrmInputError(f"q0/qd0: need {n} finite values each")
    return y0


@numba.njit(cache=True)
def _post(mdl: tuple, exc: tuple, t: np.ndarray, Y: np.ndarray, qdd: np.ndarray,
          ab: np.ndarray) -> None:
    n = Y.shape[1] // 2
    mw = np.empty((n, n + 1))
    harm, seg, rip, mv = exc
    for k in range(t.shape[0]):
        ax, ay = base_acceleration(t[k], harm, seg, rip, mv)
        ab[k, 0] = ax
        ab[k, 1] = ay
        accel_into(Y[k], ax, ay, mdl, qdd[k], 0, mw)


def default_step(rom, motion: BaseMotion, samples_per_period: int) -> float:
    """Output / RK4 step [s]: samples_per_period per shortest excitation period, and at
    least 8 per period of the highest retained mode."""
    fr = [h[2] for h in motion.harmonics if h[2] > 0 and h[1] != 0]
    f_hi = max(fr) if fr else float(np.min(rom.natural_frequencies_hz))
    # np.max, not [-1]: the model in both planes lists each plane's modes in turn
    return min(1.0 / (samples_per_period * f_hi),
               1.0 / (8 * float(np.max(rom.natural_frequencies_hz))))


def check_run_arguments(method: str, duration_s: float, rtol: float,
                        samples_per_period: int) -> None:
    """Validate the arguments every simulation path shares (raises FcrmInputError)."""
    if method not in ("dop853", "dopri5", "rk4"):
        raise FcrmInputError(f"method: must be 'dop853', 'dopri5' or 'rk4' (got {method!r})")
    if not (math.isfinite(duration_s) and duration_s > 0):
        raise FcrmInputError(f"duration: must be > 0 s (got {duration_s})")
    if not (math.isfinite(rtol) and rtol > 0):
        raise FcrmInputError(f"rtol: must be > 0 (got {rtol})")
    if samples_per_period < 2:
        raise FcrmInputError(f"samples_per_period: must be >= 2 (got {samples_per_period})")


def combined_motion(axial, lateral, motion: BaseMotion | None) -> BaseMotion:
    """The base motion of a run: harmonic axial + lateral parts plus any further motion."""
    mot = as_motion(axial, "axial") + as_motion(lateral, "lateral")
    return mot if motion is None else mot + motion


def run_motion(model, axial, lateral, motion: BaseMotion | None, duration_s: float,
               dt_s: float | None, samples_per_period: int
               ) -> tuple[BaseMotion, tuple | None, np.ndarray]:
    """The base motion of a run of either model (`combined_motion`, plus the model's static
    load under gravity), its static state (`static_of`: None without gravity) and its
    output instants [s] (`output_times`)."""
    mot = combined_motion(axial, lateral, motion)
    static = static_of(model)
    if static is not None:
        from fcrm.simulate.steady import static_motion  # steady imports this module

        mot = mot + static_motion(static[0])
    return mot, static, output_times(model, mot, duration_s, dt_s, samples_per_period)


def output_times(model, motion: BaseMotion, duration_s: float, dt_s: float | None,
                 samples_per_period: int) -> np.ndarray:
    """Output instants [s] 0 .. duration_s at a step of dt_s (default `default_step`),
    rounded so that they end exactly at duration_s."""
    dt = default_step(model, motion, samples_per_period) if dt_s is None else float(dt_s)
    if not (math.isfinite(dt) and dt > 0):
        raise FcrmInputError(f"dt: must be > 0 s (got {dt_s})")
    nstep = max(1, int(math.ceil(duration_s / dt - 1e-9)))
    if nstep > 20_000_000:
        raise FcrmInputError(f"dt: {nstep} output samples is too many; raise dt")
    return (duration_s / nstep) * np.arange(nstep + 1)


@doc
def simulate(rom, duration_s: float, axial=None, lateral=None, motion: BaseMotion | None = None,
             q0: np.ndarray | None = None, qd0: np.ndarray | None = None,
             initial_tip_m: float = 1e-3, method: str = "dop853", rtol: float = 1e-9,
             atol: float | None = None, tip_limit_m: float | None = None,
             dt_s: float | None = None, samples_per_period: int = 50,
             max_steps: int = 50_000_000) -> SimulationResult:
    """Integrate the nonlinear N-mode model for duration_s [s].

    DOP853 takes ~4x fewer steps than DP5 at rtol 1e-8 .. 1e-10; on a transient that grows
    exponentially (inside an instability tongue) its global error at the same rtol can be
    larger than DP5's, so tighten rtol by ~10x there. A run stops when
    ``|w_tip| > tip_limit_m`` or the state is not finite; it is then reported with
    bounded=False and its arrays end at the last good sample.

    Parameters
    ----------
    %(arm_model)s
    duration_s : float
        Simulated time [s].
    axial : tuple or BaseMotion, optional
        (amplitude [m/s^2], frequency [Hz]) of the harmonic base acceleration
        Rx'' = a cos(2 pi f t), or a BaseMotion.
    lateral : tuple or BaseMotion, optional
        Likewise for Ry''.
    motion : BaseMotion, optional
        Any further base motion (e.g. ``point_to_point(...)``).
    %(start)s
    method : str
        ``"dop853"`` (adaptive Dormand-Prince 8(5,3)), ``"dopri5"`` (Dormand-Prince 5(4))
        or ``"rk4"`` (fixed step dt_s).
    rtol : float
        Relative tolerance of the adaptive methods.
    atol : float, optional
        Absolute tolerance (default rtol * 1e-3 m scaled to modal units).
    tip_limit_m : float, optional
        Tip deflection [m] that stops the run (default rom.length).
    dt_s : float, optional
        Output interval [s] (dense output), the step of ``"rk4"``; default `default_step`.
    samples_per_period : int
        Output samples per excitation period when dt_s is not given.
    max_steps : int
        Largest number of integrator steps.

    Returns
    -------
    SimulationResult
        Time history [s] of the modal state, tip deflection [m] and base motion.

    Examples
    --------
    %(rom1)s
    >>> res = simulate(rom, 1.0, axial=(25.0, 14.17))
    >>> print(res.bounded, res.status, f"{res.t[-1]:.1f} s")
    True ok 1.0 s
    """
    check_run_arguments(method, duration_s, rtol, samples_per_period)
    lim = rom.length if tip_limit_m is None else float(tip_limit_m)
    if not (math.isfinite(lim) and lim > 0):
        raise FcrmInputError(f"tip_limit: must be > 0 m (got {tip_limit_m})")
    mot, st, t = run_motion(rom, axial, lateral, motion, duration_s, dt_s, samples_per_period)
    y0 = initial_state(rom, q0, qd0, initial_tip_m)
    nstep = t.size - 1
    dt = duration_s / nstep
    mdl = model_tuple(rom)
    exc = mot.pack()
    Y = np.zeros((nstep + 1, 2 * rom.modes))
    if method in ("dop853", "dopri5"):
        qs = 1e-3 / np.max(np.abs(rom.tip_shape))
        at = rtol * qs if atol is None else float(atol)
        step = dop853 if method == "dop853" else dopri5
        code, nrow, _, _ = step(mdl, exc, y0, 0.0, t, rtol, at, -1.0, np.inf, lim, max_steps,
                                Y)
    else:
        code, nrow = rk4(mdl, exc, y0, 0.0, dt, nstep, 1, lim, Y)
    t, Y = t[:nrow], Y[:nrow]
    n = rom.modes
    qdd = np.zeros((nrow, n))
    ab = np.zeros((nrow, 2))
    _post(mdl, exc, t, Y, qdd, ab)
    base = mot.evaluate(t) if mot.move is not None else None
    w = Y[:, :n] @ rom.tip_shape
    tip0 = 0.0
    if st is not None:
        tip0 = float(rom.tip_shape @ st[1])
        w = w - tip0
        ab -= np.asarray(st[0])[None, :]
    warn = None
    if nrow and np.max(np.abs(w)) > LARGE_AMPLITUDE_FRACTION * rom.length:
        warn = (f"tip deflection reached {np.max(np.abs(w)) / rom.length:.2f} L: the cubic "
                "model is past its range of validity")
    zeros = np.zeros(nrow)
    return SimulationResult(
        t=t, q=Y[:, :n].copy(), qd=Y[:, n:].copy(), tip_deflection_m=w,
        tip_acceleration_m_s2=qdd @ rom.tip_shape,
        base_axial_acceleration_m_s2=ab[:, 0].copy(),
        base_lateral_acceleration_m_s2=ab[:, 1].copy(),
        base_position_m=zeros if base is None else base["position_m"],
        base_speed_m_s=zeros if base is None else base["speed_m_s"],
        bounded=code == OK, status=STATUS_TEXT[code], method=method, tip_limit_m=lim,
        warning=warn, static_tip_m=tip0)
