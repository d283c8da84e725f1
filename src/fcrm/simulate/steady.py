"""Steady periodic response: transient detection by Poincare sampling at the excitation period,
amplitude (half the peak-to-peak tip deflection), period-doubling and quasi-periodic flags."""

from __future__ import annotations

import math
from typing import Any

import numba
import numpy as np

from fcrm._docfill import docfill
from fcrm.errors import FcrmInputError
from fcrm.exact._docs import SIMULATION_FRAGMENTS
from fcrm.excitation.motion import BaseMotion, harmonic_axial, harmonic_lateral
from fcrm.runge_kutta import check_rk4_steps, rk4_step
from fcrm.simulate.core import LARGE_AMPLITUDE_FRACTION, initial_state
from fcrm.simulate.integrators import OK, STATUS_TEXT, dopri5
from fcrm.simulate.rhs import model_tuple, tip_value

# layout of the kernel's result vector
R_STATUS, R_AMP, R_MULT, R_CONV, R_QUASI, R_PERIODS, R_H = range(7)
NRES = 7


@numba.njit(cache=True)
def _dist2(a: np.ndarray, b: np.ndarray, n: int, om: float) -> float:
    d = 0.0
    for i in range(n):
        d += (a[i] - b[i]) ** 2 + ((a[n + i] - b[n + i]) / om) ** 2
    return d


@numba.njit(cache=True)
def _norm2(a: np.ndarray, n: int, om: float) -> float:
    d = 0.0
    for i in range(n):
        d += a[i] ** 2 + (a[n + i] / om) ** 2
    return d


@numba.njit(cache=True)
def _span(pmax: np.ndarray, pmin: np.ndarray, k0: int, k1: int) -> float:
    hi = -np.inf
    lo = np.inf
    for k in range(k0, k1):
        hi = max(hi, pmax[k])
        lo = min(lo, pmin[k])
    return 0.5 * (hi - lo)


@numba.njit(cache=True)
def poincare_check(P: np.ndarray, D1: np.ndarray, k: int, nmax: int, tol: float,
                   atol_q: float, n: int, om: float, pmax: np.ndarray, pmin: np.ndarray,
                   res: np.ndarray) -> bool:
    """After Poincare point k (ring buffer P of 2 nmax + 1 states, D1 the distances of
    successive points): True, with res[R_CONV] = 1, res[R_MULT] = m and res[R_AMP], if the
    points repeat with period m <= nmax to tol (relative) + atol_q (absolute); the absolute
    part only for a state below atol_q or with tol |P| >= atol_q."""
    R = P.shape[0]
    ik = k % R
    for m in range(1, nmax + 1):
        if k < 2 * m:
            break
        good = True
        for j in range(m):
            a = P[(k - j) % R]
            b = P[(k - j - m) % R]
            a2 = _norm2(a, n, om)
            rel = tol * math.sqrt(a2)
            d2 = _dist2(a, b, n, om)
            # the absolute floor counts for a state that has decayed to it or is large enough
            # that the floor is at most the relative part; a small state that still grows
            # (in a tongue, from a re-seeded start) passes the floor at its turning point,
            # yet is no orbit (issue 17)
            floor = a2 <= atol_q * atol_q or rel >= atol_q
            if d2 > (rel + atol_q) ** 2 or (d2 > rel * rel and not floor):
                good = False
                break
        if good and m > 1:
            # a genuine period-m orbit has macroscopically distinct, steady successive
            # points; a decaying transient at a half-integer frequency ratio does not
            lim = tol * math.sqrt(_norm2(P[ik], n, om)) + atol_q
            if D1[ik] < 100.0 * lim or abs(D1[ik] - D1[(k - m) % R]) > lim:
                good = False
        if good:
            res[R_CONV] = 1.0
            res[R_MULT] = m
            res[R_AMP] = _span(pmax, pmin, k - m + 1, k + 1)
            return True
    return False


@numba.njit(cache=True)
def finish_steady(res: np.ndarray, pmax: np.ndarray, pmin: np.ndarray, k: int, status: int,
                  h: float) -> None:
    """Status, period count and last step into res; for a run that ended without a periodic
    orbit, the late amplitude and the quasi-periodic flag."""
    res[R_STATUS] = status
    res[R_PERIODS] = k
    res[R_H] = h
    if status == OK and res[R_CONV] == 0.0:
        # not periodic: a stationary envelope over two windows means quasi-periodic (or chaotic)
        w = max(1, k // 4)
        a1 = _span(pmax, pmin, k - 2 * w + 1, k - w + 1)
        a2 = _span(pmax, pmin, k - w + 1, k + 1)
        res[R_AMP] = a2
        if abs(a2 - a1) <= 1e-2 * a2:
            res[R_QUASI] = 1.0


@numba.njit(cache=True)
def steady_kernel(mdl: tuple, exc: tuple, y: np.ndarray, period: float, use_rk4: bool,
                  spp: int, rtol: float, atol: float, tip_limit: float, min_periods: int,
                  max_periods: int, tol: float, atol_q: float, nmax: int, h0: float,
                  res: np.ndarray) -> None:
    """Integrate whole excitation periods from state y (updated in place to the last
    Poincare point) until the Poincare points repeat with period n <= nmax:
    |P_k - P_(k-n)| <= tol |P_k| + atol_q for the last n points (q and q'/Omega metric).

    spp samples (rk4: steps) per period give the tip extrema (parabolic refinement).
    res <- (status, amplitude [m], n, converged, quasi-periodic, periods, last dopri5 step).
    """
    n2 = y.shape[0]
    n = n2 // 2
    tip = mdl[7]
    om = 2.0 * math.pi / period
    R = 2 * nmax + 1
    P = np.zeros((R, n2))
    D1 = np.zeros(R)  # distance between successive Poincare points
    pmax = np.full(max_periods + 1, -np.inf)
    pmin = np.full(max_periods + 1, np.inf)
    k1 = np.empty(n2)
    k2 = np.empty(n2)
    ys = np.empty(n2)
    mw = np.empty((n, n + 1))
    te = np.empty(spp)
    Yd = np.empty((spp, n2))
    for i in range(n2):
        P[0, i] = y[i]
    s2 = tip_value(y, tip)
    s1 = s2
    h = h0
    res[R_CONV] = 0.0
    res[R_QUASI] = 0.0
    res[R_MULT] = 0.0
    status = OK
    k = 0
    while k < max_periods:
        k += 1
        t0 = 0.0  # the excitation is periodic: restart the clock each period
        if use_rk4:
            hh = period / spp
        else:
            for j in range(spp):
                te[j] = (j + 1) * period / spp
            te[spp - 1] = period
            st, nrow, h, _ = dopri5(mdl, exc, y, t0, te, rtol, atol, h, period, tip_limit,
                                    100000000, Yd)
            if st != OK:
                status = st
                break
        for j in range(spp):
            if use_rk4:
                if not rk4_step(mdl, exc, t0 + j * hh, y, hh, k1, k2, ys, mw):
                    status = 2
                    break
                s = tip_value(y, tip)
                if not math.isfinite(s):
                    status = 2
                    break
                if abs(s) > tip_limit:
                    status = 1
                    break
            else:
                s = tip_value(Yd[j], tip)
            # extrema of the sampled tip deflection, refined by a parabola through 3 samples
            pmax[k] = max(pmax[k], s)
            pmin[k] = min(pmin[k], s)
            den = s2 - 2.0 * s1 + s
            if den != 0.0 and ((s1 >= s2 and s1 >= s) or (s1 <= s2 and s1 <= s)):
                ext = s1 - (s2 - s) ** 2 / (8.0 * den)
                pmax[k] = max(pmax[k], ext)
                pmin[k] = min(pmin[k], ext)
            s2 = s1
            s1 = s
        if status != OK:
            break
        if not use_rk4:
            for i in range(n2):
                y[i] = Yd[spp - 1, i]
        ik = k % R
        for i in range(n2):
            P[ik, i] = y[i]
        D1[ik] = math.sqrt(_dist2(P[ik], P[(k - 1) % R], n, om))
        if k < min_periods:
            continue
        if poincare_check(P, D1, k, nmax, tol, atol_q, n, om, pmax, pmin, res):
            break
    finish_steady(res, pmax, pmin, k, status, h)


# Examples setups: the steady state inside the 2 f1 tongue; for the members an unbounded
# result built by hand (a run is costly)
doc = docfill(**SIMULATION_FRAGMENTS, tongue=(
    '>>> import fcrm\n'
    '>>> from fcrm.simulate import steady_state\n'
    '>>> rom = fcrm.build_rom(fcrm.load_config(), modes=1)\n'
    '>>> st = steady_state(rom, 14.17, 25.0)  # inside the 2 f1 tongue'), diverged=(
    '>>> import numpy as np\n'
    '>>> from fcrm.simulate import SteadyState\n'
    '>>> st = SteadyState(bounded=False, tip_amplitude_mm=None, period_s=None,\n'
    '...                  excitation_period_s=0.0706, period_multiple=2, converged=False,\n'
    '...                  period_doubling=False, quasi_periodic=False, transient_s=3.1,\n'
    '...                  periods_simulated=44, final_state=np.zeros(2), status="unbounded")'))


@doc.result
class SteadyState:
    """Steady response under harmonic base excitation.

    Parameters
    ----------
    bounded : bool
        False when the response diverged.
    tip_amplitude_mm : float or None
        Half the peak-to-peak tip deflection [mm] over one response period (None if
        unbounded).
    period_s : float or None
        Response period [s] = period_multiple x excitation period.
    excitation_period_s : float
        Excitation period T [s].
    period_multiple : int
        Response period in excitation periods.
    converged : bool
        A periodic orbit was found.
    period_doubling : bool
        The orbit's period is at least twice the period expected for that excitation (2T for
        purely parametric, T otherwise).
    quasi_periodic : bool
        Not periodic up to max_multiple periods but with a stationary envelope
        (quasi-periodic or chaotic).
    transient_s : float
        Simulated time until the Poincare points repeated [s].
    periods_simulated : int
        Excitation periods simulated.
    final_state : numpy.ndarray
        [q, q'] at the last Poincare point [m kg^0.5, m kg^0.5 / s].
    status : str
        ``"ok"``, or why not.
    warning : str, optional
        Set when the result is not to be trusted as is.

    Examples
    --------
    %(tongue)s
    >>> print(f"{st.tip_amplitude_mm:.1f} mm, period {st.period_multiple} T")
    201.4 mm, period 2 T
    """

    bounded: bool
    tip_amplitude_mm: float | None
    period_s: float | None
    excitation_period_s: float
    period_multiple: int
    converged: bool
    period_doubling: bool
    quasi_periodic: bool
    transient_s: float
    periods_simulated: int
    final_state: np.ndarray
    status: str
    warning: str | None = None

    def to_dict(self) -> dict:
        """JSON-ready summary (no arrays).

        Returns
        -------
        dict
            The scalar fields (tip_amplitude_mm [mm], period_s [s], ...).

        Examples
        --------
        A diverged run keeps None where there is no amplitude (null in JSON):

        %(diverged)s
        >>> d = st.to_dict()
        >>> d["bounded"], d["tip_amplitude_mm"], d["status"]
        (False, None, 'unbounded')
        """
        return {k: getattr(self, k) for k in (
            "bounded", "tip_amplitude_mm", "period_s", "excitation_period_s", "period_multiple",
            "converged", "period_doubling", "quasi_periodic", "transient_s",
            "periods_simulated", "status", "warning")}

    def to_xarray(self) -> Any:
        """Return the scalars and the final state as an xarray.Dataset.

        Returns
        -------
        xarray.Dataset
            Variables tip_amplitude_mm [mm] (NaN when unbounded), the periods [s] and the
            final state over ``state`` (q then q'); units in the attrs.

        Examples
        --------
        %(diverged)s
        >>> ds = st.to_xarray()
        >>> bool(np.isnan(ds.tip_amplitude_mm)), ds.excitation_period_s.attrs["units"]
        (True, 's')
        """
        import xarray as xr

        nan = float("nan")
        amp = nan if self.tip_amplitude_mm is None else self.tip_amplitude_mm
        per = nan if self.period_s is None else self.period_s
        return xr.Dataset(
            {"tip_amplitude_mm": ((), amp, {"units": "mm"}),
             "period_s": ((), per, {"units": "s"}),
             "excitation_period_s": ((), self.excitation_period_s, {"units": "s"}),
             "transient_s": ((), self.transient_s, {"units": "s"}),
             "final_state": ("state", np.asarray(self.final_state, float),
                             {"units": "m kg^0.5 (q), m kg^0.5/s (q')"})},
            attrs={"bounded": int(self.bounded), "converged": int(self.converged),
                   "period_multiple": self.period_multiple,
                   "period_doubling": int(self.period_doubling),
                   "quasi_periodic": int(self.quasi_periodic),
                   "periods_simulated": self.periods_simulated, "status": self.status,
                   "warning": self.warning or ""})

    def plot(self, ax: Any = None, color: str | None = None, label: str | None = None) -> Any:
        """Plot the steady state as one point (excitation frequency [Hz], tip amplitude [mm]).

        %(point_plot)s

        Examples
        --------
        The unbounded point is a cross on the frequency axis:

        %(diverged)s
        >>> st.plot(label="diverged").get_xlabel()
        'excitation frequency [Hz]'
        """
        from fcrm.plots.series import draw_steady_point

        return draw_steady_point(1.0 / self.excitation_period_s, self.tip_amplitude_mm,
                                 self.bounded, ax, color, label)


def check_steady_arguments(method: str, samples_per_period: int, min_periods: int,
                           max_periods: int, max_multiple: int) -> None:
    """Validate the steady-state search's arguments (raises FcrmInputError)."""
    if method not in ("dopri5", "rk4"):
        raise FcrmInputError(f"method: must be 'dopri5' or 'rk4' (got {method!r})")
    if samples_per_period < 4:
        raise FcrmInputError(f"samples_per_period: must be >= 4 (got {samples_per_period})")
    if not (1 <= max_multiple <= 64 and 1 <= min_periods <= max_periods):
        raise FcrmInputError("max_periods: need 1 <= min_periods <= max_periods, "
                             "1 <= max_multiple <= 64")


def excitation_motion(frequency_hz: float, a0_m_s2: float, lateral_amplitude_m_s2: float,
                      lateral_frequency_hz: float | None):
    """Harmonic base motion and its period [s] (raises if the frequencies are incommensurate)."""
    for name, v in (("frequency", frequency_hz), ("a0", a0_m_s2),
                    ("lateral_amplitude", lateral_amplitude_m_s2)):
        if not (math.isfinite(v) and v >= 0):
            raise FcrmInputError(f"{name}: must be finite and >= 0 (got {v})")
    fl = frequency_hz if lateral_frequency_hz is None else float(lateral_frequency_hz)
    mot = harmonic_axial(a0_m_s2, frequency_hz)
    if lateral_amplitude_m_s2 > 0:
        mot = mot + harmonic_lateral(lateral_amplitude_m_s2, fl)
    if frequency_hz <= 0 and not (lateral_amplitude_m_s2 > 0 and fl > 0):
        raise FcrmInputError("frequency: must be > 0 Hz")
    per = mot.period_s
    if per is None:
        if a0_m_s2 == 0 and lateral_amplitude_m_s2 == 0:
            per = 1.0 / frequency_hz
        else:
            raise FcrmInputError("lateral_frequency: must be commensurate with the axial one "
                                 "(integer ratio up to 8)")
    return mot, per


def static_motion(static_acceleration_m_s2: tuple[float, float] | None) -> BaseMotion:
    """Constant base acceleration (Rx''_s, Ry''_s) [m/s^2] (e.g. gravity, fcrm.gravity) as
    zero-frequency harmonic rows; an empty motion for None or (0, 0)."""
    if static_acceleration_m_s2 is None:
        return BaseMotion()
    ax, ay = (float(v) for v in static_acceleration_m_s2)
    if not (math.isfinite(ax) and math.isfinite(ay)):
        raise FcrmInputError("static_acceleration_m_s2: must be finite")
    rows = tuple((d, v, 0.0, 0.0) for d, v in (("axial", ax), ("lateral", ay)) if v != 0.0)
    return BaseMotion(rows, label="static" if rows else "")


@doc
def steady_state(rom, frequency_hz: float, a0_m_s2: float, lateral_amplitude_m_s2: float = 0.0,
                 lateral_frequency_hz: float | None = None, q0: np.ndarray | None = None,
                 qd0: np.ndarray | None = None, initial_tip_m: float = 1e-3,
                 method: str = "dopri5", samples_per_period: int = 50, rtol: float = 1e-9,
                 atol: float | None = None, tol: float | None = None,
                 atol_tip_m: float = 1e-9, min_periods: int = 20, max_periods: int = 5000,
                 max_multiple: int = 8, tip_limit_m: float | None = None,
                 static_acceleration_m_s2: tuple[float, float] | None = None) -> SteadyState:
    """Steady response to Rx'' = a0 cos(2 pi f t) [m/s^2, Hz] plus an optional lateral one.

    The lateral base acceleration is Ry'' = a_l cos(2 pi f_l t). Convergence: Poincare
    points repeat to tol (relative) + atol_tip_m [m] (tip-equivalent absolute floor). The
    amplitude is half the peak-to-peak tip deflection, i.e. about the mean.

    Parameters
    ----------
    %(arm_model)s
    frequency_hz : float
        Axial excitation frequency f [Hz].
    a0_m_s2 : float
        Axial excitation amplitude a0 [m/s^2].
    lateral_amplitude_m_s2 : float
        Lateral amplitude a_l [m/s^2].
    lateral_frequency_hz : float, optional
        Lateral frequency f_l [Hz] (default f).
    %(start)s
    method : str
        ``"dopri5"`` (rtol / atol, samples_per_period dense-output samples) or ``"rk4"``
        (samples_per_period fixed steps per period).
    samples_per_period : int
        Samples (or steps) per excitation period.
    rtol : float
        Relative tolerance of ``"dopri5"``.
    atol : float, optional
        Absolute tolerance of ``"dopri5"`` (default from rtol, in modal units).
    tol : float, optional
        Relative tolerance of the Poincare test; default 1e-6, or 1e-9 under a static load
        (the test is relative to ``|q|``, which then includes the sag).
    atol_tip_m : float
        Absolute floor of the Poincare test, tip-equivalent [m].
    min_periods : int
        Periods simulated before testing.
    max_periods : int
        Periods simulated at most.
    max_multiple : int
        Largest response period tested, in excitation periods.
    tip_limit_m : float, optional
        Tip deflection [m] reported as unbounded (default the arm's length).
    static_acceleration_m_s2 : tuple of float, optional
        A constant base acceleration (Rx''_s, Ry''_s) [m/s^2] added to the excitation
        (gravity: fcrm.gravity.static_acceleration; start from its equilibrium); default:
        the model's own under gravity (a model built with [gravity]: it then starts at its
        static equilibrium, plus initial_tip_m in mode 1).

    Returns
    -------
    SteadyState
        Tip amplitude [mm], period [s], convergence and bifurcation flags.

    Examples
    --------
    %(tongue)s
    >>> print(st.status, f"{st.tip_amplitude_mm:.1f} mm")
    ok 201.4 mm
    """
    mot, per, tol, parametric_only = steady_setup(
        rom, method, frequency_hz, a0_m_s2, lateral_amplitude_m_s2, lateral_frequency_hz,
        samples_per_period, min_periods, max_periods, max_multiple, static_acceleration_m_s2,
        tol)
    lim = rom.length if tip_limit_m is None else float(tip_limit_m)
    y = initial_state(rom, q0, qd0, initial_tip_m)
    qs = 1e-3 / np.max(np.abs(rom.tip_shape))
    at = rtol * qs if atol is None else float(atol)
    res = np.zeros(NRES)
    steady_kernel(model_tuple(rom), mot.pack(), y, per, method == "rk4", samples_per_period,
                  rtol, at, lim, min_periods, max_periods, tol,
                  atol_tip_m / np.max(np.abs(rom.tip_shape)), max_multiple, -1.0, res)
    return _result(rom, res, per, y, parametric_only)


def _result(rom, res: np.ndarray, per: float, y: np.ndarray, parametric_only: bool
            ) -> SteadyState:
    return steady_result(res, per, y, parametric_only, STATUS_TEXT, rom.length)


def steady_setup(model, method: str, frequency_hz: float, a0_m_s2: float,
                 lateral_amplitude_m_s2: float, lateral_frequency_hz: float | None,
                 samples_per_period: int, min_periods: int, max_periods: int,
                 max_multiple: int, static_acceleration_m_s2: tuple[float, float] | None,
                 tol: float | None) -> tuple[BaseMotion, float, float, bool]:
    """Validate a steady-state search (either model) and build its excitation.

    Returns the base motion (plus the static load: the argument's, else the model's own
    under gravity), its period [s], the Poincare tolerance (default 1e-6, 1e-9 under a
    static load) and whether the excitation is purely parametric (axial only).
    """
    from fcrm.simulate.core import static_of

    check_steady_arguments(method, samples_per_period, min_periods, max_periods, max_multiple)
    mot, per = excitation_motion(frequency_hz, a0_m_s2, lateral_amplitude_m_s2,
                                 lateral_frequency_hz)
    if method == "rk4":
        check_rk4_steps(float(np.max(model.natural_frequencies)), per, samples_per_period)
    own = static_of(model)
    if static_acceleration_m_s2 is None and own is not None:
        static_acceleration_m_s2 = own[0]
    static = static_motion(static_acceleration_m_s2)
    if tol is None:
        tol = 1e-9 if static.harmonics else 1e-6
    parametric_only = (a0_m_s2 > 0 and lateral_amplitude_m_s2 == 0
                       and not any(h[0] == "lateral" for h in static.harmonics))
    return mot + static, per, tol, parametric_only


def steady_result(res: np.ndarray, per: float, y: np.ndarray, parametric_only: bool,
                  status_text: dict, length_m: float | None = None) -> SteadyState:
    """The SteadyState of a steady-state kernel's result vector res (layout R_*), for the
    excitation period per [s] and the final Poincare point y; length_m [m]: the cubic
    model's, for its range-of-validity warning (None: no such warning)."""
    st = int(res[R_STATUS])
    bounded = st == OK
    conv = bool(res[R_CONV]) and bounded
    mult = int(res[R_MULT]) if conv else 0
    amp = float(res[R_AMP]) if bounded else None
    base = 2 if parametric_only else 1
    warn = None
    if not bounded:
        warn = f"unbounded: {status_text[st]}"
    elif length_m is not None and amp > LARGE_AMPLITUDE_FRACTION * length_m:
        warn = (f"amplitude {amp / length_m:.2f} L: the cubic model is past its range of "
                "validity")
    elif not conv:
        warn = ("no periodic orbit up to the period budget: "
                + ("stationary envelope (quasi-periodic or chaotic)" if res[R_QUASI]
                   else "still transient"))
    return SteadyState(
        bounded=bounded, tip_amplitude_mm=None if amp is None else 1e3 * amp,
        period_s=mult * per if conv else None, excitation_period_s=per, period_multiple=mult,
        converged=conv, period_doubling=conv and mult >= 2 * base,
        quasi_periodic=bool(res[R_QUASI]) and bounded, transient_s=float(res[R_PERIODS]) * per,
        periods_simulated=int(res[R_PERIODS]), final_state=y.copy(), status=status_text[st],
        warning=warn)
