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

from fcrm.errors import FcrmInputError
from fcrm.excitation.kernel import base_acceleration, move_state

_DIRS = {"axial": 0, "lateral": 1}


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

    segments: (ns, 5) rows (t_start [s], x [m], v [m/s], a [m/s^2], jerk [m/s^3]); the last
    row is the rest state at the end. ripple: (nr, 5) rows (order, value, phase [rad], kind,
    direction), see fcrm.excitation.kernel. direction: "axial" | "lateral"; screw_lead in m/rev.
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

    harmonics: tuple of (direction, amplitude [m/s^2], frequency [Hz], phase [rad]).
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
        """Common period [s] of the harmonics if their frequencies are commensurate
        (ratios of integers up to 8) and there is no move, else None."""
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
        """The numba excitation tuple (harm, seg, rip, mv) (see fcrm.excitation.kernel)."""
        harm = np.array([[_DIRS[d], a, 2 * math.pi * f, p] for d, a, f, p in self.harmonics],
                        dtype=np.float64).reshape(-1, 4)
        if self.move is None:
            return harm, np.zeros((0, 5)), np.zeros((0, 5)), np.array([0.0, 0.0, 1.0])
        m = self.move
        return (harm, np.ascontiguousarray(m.segments), np.ascontiguousarray(m.ripple),
                np.array([1.0, _DIRS[m.direction], m.screw_lead_m]))

    def evaluate(self, t: np.ndarray) -> dict[str, np.ndarray]:
        """Base accelerations Rx'', Ry'' [m/s^2] and the move's position [m] / speed [m/s]
        at the times t [s] (same numba code the integrators use)."""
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


def harmonic(direction: str, amplitude_m_s2: float, frequency_hz: float,
             phase_rad: float = 0.0) -> BaseMotion:
    """One harmonic base acceleration a cos(2 pi f t + phase) [m/s^2, Hz] along direction."""
    _direction(direction)
    a = _finite(f"{direction}_amplitude", amplitude_m_s2)
    f = _finite(f"{direction}_frequency", frequency_hz)
    return BaseMotion(((direction, a, f, _finite("phase", phase_rad, None)),),
                      label=f"{direction} {a:g} m/s^2 @ {f:g} Hz")


def harmonic_axial(amplitude_m_s2: float, frequency_hz: float,
                   phase_rad: float = 0.0) -> BaseMotion:
    """Axial (parametric) base acceleration Rx'' = a cos(2 pi f t + phase)."""
    return harmonic("axial", amplitude_m_s2, frequency_hz, phase_rad)


def harmonic_lateral(amplitude_m_s2: float, frequency_hz: float,
                     phase_rad: float = 0.0) -> BaseMotion:
    """Lateral (forcing) base acceleration Ry'' = a cos(2 pi f t + phase)."""
    return harmonic("lateral", amplitude_m_s2, frequency_hz, phase_rad)


def axial(a0_m_s2: float, frequency_hz: float, phase_rad: float = 0.0) -> BaseMotion:
    """The keyword helper ``axial(a0_m_s2=..., frequency_hz=...)``: Rx'' = a0 cos(2 pi f t +
    phase_rad) with a0 [m/s^2] >= 0, f [Hz] >= 0, phase [rad]."""
    return harmonic("axial", a0_m_s2, frequency_hz, phase_rad)


# the keyword helper lateral(amplitude_m_s2=..., frequency_hz=..., phase_rad=0.0)
lateral = harmonic_lateral


def as_motion(spec, direction: str) -> BaseMotion:
    """Adapter of the older positional forms: None, a BaseMotion, or (amplitude [m/s^2],
    frequency [Hz][, phase [rad]]) along direction ("axial" | "lateral") -> BaseMotion."""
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
    """(frequency_hz [Hz], a0_m_s2 [m/s^2], lateral_amplitude_m_s2 [m/s^2],
    lateral_frequency_hz [Hz] or None) of a motion made of at most one axial and one lateral
    zero-phase harmonic: the positional form of the analyses that take one excitation
    frequency (steady_state). Raises FcrmInputError naming `excitation` otherwise."""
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
    """Rest-to-rest move of the base over distance_m [m] with speed limit [m/s] and
    acceleration limit [m/s^2]; profile "trapezoidal" or "s-curve" (jerk limit jerk_m_s3
    [m/s^3], default 20 a^2 / v_max). A distance too short for the speed limit gives a
    triangular (reduced peak speed) profile.

    ripple: servo ripple as harmonics of the motor rotation (theta = 2 pi x / screw_lead_m
    [m/rev]), entries (order, speed-ripple fraction) or (order, fraction, phase [rad]).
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
    """Ripple rows (nr, 5) from the config's drive.harmonics (orders in motor rotations;
    electrical orders multiplied by drive.pole_pairs) and the screw lead [m/rev]."""
    rows = []
    for h in cfg.drive.harmonics:
        order = h.order * (cfg.drive.pole_pairs if h.reference == "electrical" else 1)
        if h.speed_ripple is not None:
            rows.append((order, h.speed_ripple, h.phase, 0.0, _DIRS[h.direction]))
        else:
            rows.append((order, h.acceleration, h.phase, 1.0, _DIRS[h.direction]))
    return np.array(rows, dtype=float).reshape(-1, 5), cfg.drive.screw_lead


def with_ripple(motion: BaseMotion, ripple_rows: np.ndarray) -> BaseMotion:
    """The same base motion with its move's ripple replaced by explicit (nr, 5) rows."""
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
    """The same base motion with its move's commanded acceleration convolved with the pulse
    train (times_s [s] >= 0, amplitudes > 0, normalised here to sum 1): an input shaper.

    The shaped position is sum_i a_i x(t - t_i), again piecewise cubic (breakpoints at every
    segment start shifted by every t_i); it ends at rest at the same distance, max(times_s)
    later. The servo ripple keeps following the (shaped) motor angle."""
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
