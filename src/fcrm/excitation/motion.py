"""The one description of the base motion: harmonic axial / lateral accelerations, their
sums, and a point-to-point move (trapezoidal or S-curve velocity profile, optionally input
shaped) with servo (drive) ripple.

Rx'' (axial, along the arm) enters the model parametrically, Ry'' (lateral) as a force.
A `BaseMotion` is immutable; `+` superposes two of them (at most one move).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from fcrm._docfill import docfill
from fcrm.errors import FcrmInputError
from fcrm.excitation.kernel import base_acceleration, move_state

_DIRS = {"axial": 0, "lateral": 1}

# the Parameters of one harmonic a cos(2 pi f t + phase)
doc = docfill(harmonic="""\
amplitude_m_s2 : float
    Amplitude a [m/s^2], >= 0.
frequency_hz : float
    Frequency f [Hz], >= 0.
phase_rad : float, default 0.0
    Phase [rad].""")


def _finite(name: str, v: float, lo: float | None = 0.0, strict: bool = False) -> float:
    v = float(v)
    if not math.isfinite(v):
        raise FcrmInputError(f"{name}: must be finite (got {v})")
    if lo is not None and (v <= lo if strict else v < lo):
        raise FcrmInputError(f"{name}: must be {'>' if strict else '>='} {lo} (got {v})")
    return v


def _direction(d: str) -> int:
    if d not in _DIRS:
        raise FcrmInputError(f"direction: must be 'axial' or 'lateral' (got {d!r})")
    return _DIRS[d]


@dataclass(frozen=True)
class Move:
    """A rest-to-rest move of the base: piecewise-cubic position segments.

    Parameters
    ----------
    segments : numpy.ndarray
        (ns, 5) rows (t_start [s], x [m], v [m/s], a [m/s^2], jerk [m/s^3]); the last row is
        the rest state at the end.
    ripple : numpy.ndarray
        (nr, 5) rows (order, value, phase [rad], kind, direction), see fcrm.excitation.kernel.
    direction : str
        "axial" or "lateral".
    screw_lead_m : float
        Screw lead [m/rev].
    distance_m : float
        Move distance [m].
    duration_s : float
        Move duration [s].

    Examples
    --------
    >>> from fcrm.excitation import point_to_point
    >>> move = point_to_point(0.2, max_speed_m_s=0.5, acceleration_m_s2=5.0)
    >>> print(f"{move.move.duration_s:.2f} s")  # 0.1 s ramps + 0.3 s cruise
    0.50 s
    """

    segments: np.ndarray
    ripple: np.ndarray
    direction: str
    screw_lead_m: float
    distance_m: float
    duration_s: float


@dataclass(frozen=True)
class BaseMotion:
    """Base acceleration history: harmonics a cos(2 pi f t + phase) plus an optional move.

    Parameters
    ----------
    harmonics : tuple
        Tuples (direction, amplitude [m/s^2], frequency [Hz], phase [rad]).
    move : Move, optional
        A point-to-point move of the base.
    label : str, default ""
        Legend text.

    Attributes
    ----------
    period_s : float or None
        Common period of the harmonics [s].

    Examples
    --------
    >>> from fcrm.excitation import axial, lateral
    >>> motion = axial(a0_m_s2=25.0, frequency_hz=14.0) + lateral(0.5, 7.0)
    >>> motion.period_s
    0.14285714285714285
    """

    harmonics: tuple = ()
    move: Move | None = None
    label: str = field(default="")

    def __add__(self, other: BaseMotion) -> BaseMotion:
        if self.move is not None and other.move is not None:
            raise FcrmInputError("move: at most one point-to-point move per base motion")
        return BaseMotion(self.harmonics + other.harmonics, self.move or other.move,
                          " + ".join(x for x in (self.label, other.label) if x))

    @property
    def period_s(self) -> float | None:
        """Common period [s] of the harmonics, or None.

        None unless the frequencies are commensurate (ratios of integers up to 8) and there is
        no move.

        Examples
        --------
        >>> from fcrm.excitation import axial
        >>> axial(25.0, 10.0).period_s
        0.1
        """
        fr = [h[2] for h in self.harmonics if h[1] != 0.0 and h[2] > 0.0]
        if self.move is not None or not fr:
            return None
        f0 = min(fr)
        for den in range(1, 9):
            base = f0 / den
            if all(abs(f / base - round(f / base)) < 1e-9 * f / base for f in fr):
                return 1.0 / base
        return None

    def pack(self) -> tuple:
        """Pack the motion into the numba excitation tuple (see fcrm.excitation.kernel).

        Returns
        -------
        tuple of numpy.ndarray
            (harm (nh, 4), seg (ns, 5), rip (nr, 5), mv (3,)).

        Examples
        --------
        >>> from fcrm.excitation import axial
        >>> harm, seg, rip, mv = axial(25.0, 10.0).pack()
        >>> harm.shape, seg.shape
        ((1, 4), (0, 5))
        """
        harm = np.array([[_DIRS[d], a, 2 * math.pi * f, p] for d, a, f, p in self.harmonics],
                        dtype=np.float64).reshape(-1, 4)
        if self.move is None:
            return harm, np.zeros((0, 5)), np.zeros((0, 5)), np.array([0.0, 0.0, 1.0])
        m = self.move
        return (harm, np.ascontiguousarray(m.segments), np.ascontiguousarray(m.ripple),
                np.array([1.0, _DIRS[m.direction], m.screw_lead_m]))

    def evaluate(self, t: np.ndarray) -> dict[str, np.ndarray]:
        """Evaluate the base accelerations and the move's position and speed at times t.

        The same numba code the integrators use.

        Parameters
        ----------
        t : numpy.ndarray
            Times [s].

        Returns
        -------
        dict of str to numpy.ndarray
            Keys axial_acceleration_m_s2, lateral_acceleration_m_s2 [m/s^2], position_m
            [m], speed_m_s [m/s].

        Examples
        --------
        >>> from fcrm.excitation import axial
        >>> axial(25.0, 10.0).evaluate([0.0, 0.05])["axial_acceleration_m_s2"].tolist()
        [25.0, -25.0]
        """
        harm, seg, rip, mv = self.pack()
        t = np.asarray(t, dtype=float)
        ax = np.empty_like(t)
        ay = np.empty_like(t)
        x = np.zeros_like(t)
        v = np.zeros_like(t)
        for i, ti in enumerate(t):
            ax[i], ay[i] = base_acceleration(ti, harm, seg, rip, mv)
            if self.move is not None:
                x[i], v[i], _ = move_state(ti, seg)
        return {"axial_acceleration_m_s2": ax, "lateral_acceleration_m_s2": ay,
                "position_m": x, "speed_m_s": v}


@doc
def harmonic(direction: str, amplitude_m_s2: float, frequency_hz: float,
             phase_rad: float = 0.0) -> BaseMotion:
    """Build one harmonic base acceleration a cos(2 pi f t + phase) along direction.

    Parameters
    ----------
    direction : {"axial", "lateral"}
        Along the arm (parametric) or across it (forcing).
    %(harmonic)s

    Returns
    -------
    BaseMotion
        The one-harmonic motion.

    Examples
    --------
    >>> from fcrm.excitation import harmonic
    >>> harmonic("lateral", 0.5, 7.0).label
    'lateral 0.5 m/s^2 @ 7 Hz'
    """
    _direction(direction)
    a = _finite(f"{direction}_amplitude", amplitude_m_s2)
    f = _finite(f"{direction}_frequency", frequency_hz)
    return BaseMotion(((direction, a, f, _finite("phase", phase_rad, None)),),
                      label=f"{direction} {a:g} m/s^2 @ {f:g} Hz")


def _one_direction(direction: str, kind: str, symbol: str, example: str, result: str):
    """harmonic() with its direction fixed: the public harmonic_axial / harmonic_lateral."""
    def build(amplitude_m_s2: float, frequency_hz: float, phase_rad: float = 0.0) -> BaseMotion:
        return harmonic(direction, amplitude_m_s2, frequency_hz, phase_rad)

    build.__name__ = build.__qualname__ = f"harmonic_{direction}"
    build.__doc__ = f"""Build {kind} base acceleration {symbol} = a cos(2 pi f t + phase).

    Parameters
    ----------
    %(harmonic)s

    Returns
    -------
    BaseMotion
        The one-harmonic {direction} motion.

    Examples
    --------
    >>> from fcrm.excitation import harmonic_{direction}
    >>> harmonic_{direction}({example}).harmonics
    {result}
    """
    return doc(build)


harmonic_axial = _one_direction("axial", "an axial (parametric)", "Rx''", "25.0, 14.0",
                                "(('axial', 25.0, 14.0, 0.0),)")
harmonic_lateral = _one_direction("lateral", "a lateral (forcing)", "Ry''", "0.5, 7.0",
                                  "(('lateral', 0.5, 7.0, 0.0),)")


def axial(a0_m_s2: float, frequency_hz: float, phase_rad: float = 0.0) -> BaseMotion:
    """Build Rx'' = a0 cos(2 pi f t + phase_rad): the keyword helper of the axial excitation.

    Parameters
    ----------
    a0_m_s2 : float
        Amplitude a0 [m/s^2], >= 0.
    frequency_hz : float
        Frequency f [Hz], >= 0.
    phase_rad : float, default 0.0
        Phase [rad].

    Returns
    -------
    BaseMotion
        The one-harmonic axial motion.

    Examples
    --------
    >>> from fcrm.excitation import axial
    >>> axial(a0_m_s2=25.0, frequency_hz=14.1).label
    'axial 25 m/s^2 @ 14.1 Hz'
    """
    return harmonic("axial", a0_m_s2, frequency_hz, phase_rad)


# the keyword helper lateral(amplitude_m_s2=..., frequency_hz=..., phase_rad=0.0)
lateral = harmonic_lateral


def as_motion(spec, direction: str) -> BaseMotion:
    """Adapt the older positional forms of an excitation to a BaseMotion.

    Parameters
    ----------
    spec : None, BaseMotion or tuple of float
        None (no excitation), a BaseMotion (returned as is), or (amplitude [m/s^2],
        frequency [Hz][, phase [rad]]).
    direction : {"axial", "lateral"}
        Direction of a tuple spec.

    Returns
    -------
    BaseMotion
        The motion.

    Examples
    --------
    >>> from fcrm.excitation import as_motion
    >>> as_motion((25.0, 14.0), "axial").harmonics
    (('axial', 25.0, 14.0, 0.0),)
    """
    if spec is None:
        return BaseMotion()
    if isinstance(spec, BaseMotion):
        return spec
    try:
        vals = tuple(float(v) for v in spec)
    except TypeError:
        raise FcrmInputError(f"{direction}: expected (amplitude_m_s2, frequency_hz)") from None
    if len(vals) not in (2, 3):
        raise FcrmInputError(f"{direction}: expected (amplitude_m_s2, frequency_hz)")
    return harmonic(direction, *vals)


def harmonic_parts(motion: BaseMotion) -> tuple[float, float, float, float | None]:
    """Split a motion of at most one axial and one lateral zero-phase harmonic into numbers.

    The positional form of the analyses that take one excitation frequency (steady_state).

    Parameters
    ----------
    motion : BaseMotion
        At most one axial and one lateral harmonic, zero phase, no move.

    Returns
    -------
    tuple
        (frequency_hz [Hz], a0_m_s2 [m/s^2], lateral_amplitude_m_s2 [m/s^2],
        lateral_frequency_hz [Hz] or None).

    Raises
    ------
    FcrmInputError
        Naming `excitation`, for any other motion.

    Examples
    --------
    >>> from fcrm.excitation import axial, harmonic_parts, lateral
    >>> harmonic_parts(axial(25.0, 14.0) + lateral(0.5, 7.0))
    (14.0, 25.0, 0.5, 7.0)
    """
    ax = [h for h in motion.harmonics if h[0] == "axial"]
    la = [h for h in motion.harmonics if h[0] == "lateral"]
    if (motion.move is not None or len(ax) > 1 or len(la) > 1 or not motion.harmonics
            or any(h[3] != 0.0 for h in motion.harmonics)):
        raise FcrmInputError("excitation: this analysis takes one axial and / or one lateral "
                             "harmonic with zero phase (no move)")
    if ax:
        f, a0 = ax[0][2], ax[0][1]
    else:
        f, a0 = la[0][2], 0.0
    return f, a0, (la[0][1] if la else 0.0), (la[0][2] if la else None)


def _accel_time(v: float, a: float, j: float | None) -> float:
    """Duration [s] of a symmetric rest-to-v acceleration phase."""
    if j is None:
        return v / a
    if v >= a * a / j:
        return v / a + a / j
    return 2.0 * math.sqrt(v / j)


def _phases(v: float, a: float, j: float | None) -> list[tuple[float, float, float]]:
    """(duration, acceleration at start, jerk) of the acceleration phase up to speed v."""
    if j is None:
        return [(v / a, a, 0.0)]
    if v >= a * a / j:
        tj = a / j
        return [(tj, 0.0, j), (v / a - a / j, a, 0.0), (tj, a, -j)]
    tj = math.sqrt(v / j)
    return [(tj, 0.0, j), (tj, j * tj, -j)]


def point_to_point(distance_m: float, max_speed_m_s: float, acceleration_m_s2: float,
                   profile: str = "trapezoidal", jerk_m_s3: float | None = None,
                   screw_lead_m: float = 0.01, ripple: tuple = (),
                   direction: str = "axial", start_s: float = 0.0) -> BaseMotion:
    """Build a rest-to-rest move of the base with speed and acceleration limits.

    The move covers distance_m [m] with speed limit [m/s] and acceleration limit [m/s^2];
    profile "trapezoidal" or "s-curve" (jerk limit jerk_m_s3 [m/s^3], default
    20 a^2 / v_max). A distance too short for the speed limit gives a triangular (reduced peak
    speed) profile.

    Parameters
    ----------
    distance_m : float
        Move distance [m], > 0.
    max_speed_m_s : float
        Speed limit [m/s], > 0.
    acceleration_m_s2 : float
        Acceleration limit [m/s^2], > 0.
    profile : {"trapezoidal", "s-curve"}
        Velocity profile.
    jerk_m_s3 : float, optional
        Jerk limit of the s-curve [m/s^3] (default 20 a^2 / v_max).
    screw_lead_m : float, default 0.01
        Screw lead [m/rev].
    ripple : tuple
        Servo ripple as harmonics of the motor rotation (theta = 2 pi x / screw_lead_m),
        entries (order, speed-ripple fraction) or (order, fraction, phase [rad]).
    direction : {"axial", "lateral"}
        Direction of the move.
    start_s : float, default 0.0
        Start time [s], >= 0.

    Returns
    -------
    BaseMotion
        The move (no harmonics).

    Examples
    --------
    >>> from fcrm.excitation import point_to_point
    >>> move = point_to_point(0.2, max_speed_m_s=0.5, acceleration_m_s2=5.0)
    >>> print(f"peak speed {move.evaluate([0.25])['speed_m_s'][0]:.2f} m/s")
    peak speed 0.50 m/s
    """
    d = _finite("move.distance", distance_m, 0.0, strict=True)
    vmax = _finite("move.max_speed", max_speed_m_s, 0.0, strict=True)
    a = _finite("move.acceleration", acceleration_m_s2, 0.0, strict=True)
    lead = _finite("move.screw_lead", screw_lead_m, 0.0, strict=True)
    t0 = _finite("move.start", start_s)
    dirn = _direction(direction)
    if profile not in ("trapezoidal", "s-curve"):
        raise FcrmInputError(f"move.profile: must be 'trapezoidal' or 's-curve' (got {profile!r})")
    j = None
    if profile == "s-curve":
        j = 20.0 * a * a / vmax if jerk_m_s3 is None else _finite("move.jerk", jerk_m_s3, 0.0,
                                                                 strict=True)
    # peak speed: vmax, or lower if the move is too short to reach it (bisection, monotone)
    v = vmax
    if v * _accel_time(v, a, j) > d:
        lo, hi = 0.0, vmax
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if mid * _accel_time(mid, a, j) < d else (lo, mid)
        v = lo
    acc = _phases(v, a, j)
    cruise = max(d - v * _accel_time(v, a, j), 0.0) / v
    pieces = acc + [(cruise, 0.0, 0.0)] + [(dt, -a0, -jj) for dt, a0, jj in acc]
    rows = []
    t, x, vel = t0, 0.0, 0.0
    for dt, a0, jj in pieces:
        if dt <= 0.0:
            continue
        rows.append((t, x, vel, a0, jj))
        x += dt * (vel + dt * (0.5 * a0 + jj * dt / 6.0))
        vel += dt * (a0 + 0.5 * jj * dt)
        t += dt
    rows.append((t, d, 0.0, 0.0, 0.0))  # exact rest state at the end
    rip = []
    for r in ripple:
        order = _finite("move.ripple order", r[0], 0.0, strict=True)
        frac = _finite("move.ripple fraction", r[1])
        ph = float(r[2]) if len(r) > 2 else 0.0
        rip.append((order, frac, ph, 0.0, dirn))
    mv = Move(np.array(rows, dtype=float), np.array(rip, dtype=float).reshape(-1, 5),
              direction, lead, d, t - t0)
    return BaseMotion((), mv, f"{profile} move {d:g} m")


def drive_ripple(cfg, direction: str = "axial") -> tuple[np.ndarray, float]:
    """Build the ripple rows of the config's drive and its screw lead.

    Orders are in motor rotations; electrical orders are multiplied by drive.pole_pairs.

    Parameters
    ----------
    cfg : Config
        The configuration (its ``drive`` section).
    direction : str, default "axial"
        Kept for the call signature; each harmonic carries its own direction.

    Returns
    -------
    rows : numpy.ndarray
        (nr, 5) ripple rows (order, value, phase [rad], kind, direction).
    screw_lead : float
        Screw lead [m/rev].

    Examples
    --------
    >>> from fcrm import load_config
    >>> from fcrm.excitation import drive_ripple
    >>> rows, lead = drive_ripple(load_config())
    >>> rows.shape, lead
    ((3, 5), 0.01)
    """
    rows = []
    for h in cfg.drive.harmonics:
        order = h.order * (cfg.drive.pole_pairs if h.reference == "electrical" else 1)
        if h.speed_ripple is not None:
            rows.append((order, h.speed_ripple, h.phase, 0.0, _DIRS[h.direction]))
        else:
            rows.append((order, h.acceleration, h.phase, 1.0, _DIRS[h.direction]))
    return np.array(rows, dtype=float).reshape(-1, 5), cfg.drive.screw_lead


def with_ripple(motion: BaseMotion, ripple_rows: np.ndarray) -> BaseMotion:
    """Return the same base motion with its move's ripple replaced by explicit rows.

    Parameters
    ----------
    motion : BaseMotion
        A motion with a point-to-point move.
    ripple_rows : numpy.ndarray
        (nr, 5) rows (order, value, phase [rad], kind, direction), e.g. from `drive_ripple`.

    Returns
    -------
    BaseMotion
        The motion with the new ripple.

    Examples
    --------
    >>> from fcrm import load_config
    >>> from fcrm.excitation import drive_ripple, point_to_point, with_ripple
    >>> rows, _ = drive_ripple(load_config())
    >>> with_ripple(point_to_point(0.2, 0.5, 5.0), rows).move.ripple.shape
    (3, 5)
    """
    if motion.move is None:
        raise FcrmInputError("move: ripple needs a point-to-point move")
    m = motion.move
    mv = Move(m.segments, np.asarray(ripple_rows, dtype=float).reshape(-1, 5), m.direction,
              m.screw_lead_m, m.distance_m, m.duration_s)
    return BaseMotion(motion.harmonics, mv, motion.label)


def _segment_state(seg: np.ndarray, tau: float, probe: float) -> np.ndarray:
    """(x, v, a, jerk) at time tau [s] of the move segment in force at time probe [s]
    (probe inside the interval that starts at tau, so that round-off in tau cannot pick the
    neighbouring segment)."""
    if probe < seg[0, 0]:
        return np.array([seg[0, 1], 0.0, 0.0, 0.0])
    k = int(np.searchsorted(seg[:, 0], probe, side="right")) - 1
    dt = tau - seg[k, 0]
    x0, v0, a0, j = seg[k, 1:5]
    return np.array([x0 + dt * (v0 + dt * (0.5 * a0 + j * dt / 6.0)),
                     v0 + dt * (a0 + 0.5 * j * dt), a0 + j * dt, j])


def shaped_move(motion: BaseMotion, times_s, amplitudes) -> BaseMotion:
    """Input-shape a move: convolve its commanded acceleration with a pulse train.

    The shaped position is sum_i a_i x(t - t_i), again piecewise cubic (breakpoints at every
    segment start shifted by every t_i); it ends at rest at the same distance, max(times_s)
    later. The servo ripple keeps following the (shaped) motor angle.

    Parameters
    ----------
    motion : BaseMotion
        A motion with a point-to-point move.
    times_s : array_like
        Pulse times [s], >= 0.
    amplitudes : array_like
        Pulse amplitudes, >= 0 with a positive sum (normalised here to sum 1).

    Returns
    -------
    BaseMotion
        The shaped motion.

    Examples
    --------
    >>> from fcrm.excitation import point_to_point, shaped_move
    >>> shaped = shaped_move(point_to_point(0.2, 0.5, 5.0), [0.0, 0.1], [0.5, 0.5])
    >>> print(f"{shaped.move.duration_s:.2f} s")  # 0.1 s longer
    0.60 s
    """
    if motion.move is None:
        raise FcrmInputError("shaper: needs a point-to-point move")
    t = np.asarray(times_s, float).ravel()
    a = np.asarray(amplitudes, float).ravel()
    if (t.size == 0 or t.shape != a.shape or not np.all(np.isfinite(t))
            or not np.all(np.isfinite(a)) or np.any(t < 0) or np.any(a < 0) or a.sum() <= 0):
        raise FcrmInputError("shaper: pulse times must be finite and >= 0, amplitudes >= 0 "
                             "with a positive sum")
    a = a / a.sum()
    m = motion.move
    seg = m.segments
    tb = np.sort((seg[:, 0][:, None] + t[None, :]).ravel())
    tb = tb[np.concatenate([[True], np.diff(tb) > 1e-12 * max(tb[-1], 1.0)])]
    rows = []
    for tk, tn in zip(tb[:-1], tb[1:], strict=True):
        st = np.zeros(4)
        for ti, ai in zip(t, a, strict=True):
            st += ai * _segment_state(seg, tk - ti, 0.5 * (tk + tn) - ti)
        rows.append((tk, *st))
    rows.append((tb[-1], seg[-1, 1], 0.0, 0.0, 0.0))  # exact rest state at the end
    mv = Move(np.array(rows, dtype=float), m.ripple, m.direction, m.screw_lead_m,
              m.distance_m, float(tb[-1] - seg[0, 0]))
    return BaseMotion(motion.harmonics, mv, motion.label + " (shaped)")
