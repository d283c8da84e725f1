"""The periodic problem: excitation, parameter map, and the pointwise residual with its
derivatives (vectorised over time samples).

Residual of the equations of motion at one instant (physical units, SI):

    r(q, v, a, t) = M(q) a + C v + K q - Rx''(t) G q + Ry''(t) f + K3[q,q,q] + E[q,v,v]

with (M(q) a)_m = M0_ml a_l + E_mikl q_i q_k a_l. Harmonic balance projects r; shooting solves
r = 0 for a. Only one excitation direction is periodic at a time: axial Rx'' = A cos(Omega t)
(parametric: the response period is 2 pi / (Omega / 2)) or lateral Ry'' = A cos(Omega t)
(forced: response period 2 pi / Omega).

Under gravity (a model built with [gravity]: fcrm.statics.static_state gives the constant base
acceleration (Rx''_s, Ry''_s) and the static equilibrium q0) the unknowns are the motion about
the equilibrium, q = q0 + y, and the residual is the full one at q0 + y under Rx''_s + Rx''(t),
Ry''_s + Ry''(t), less its static value at (q0, Rx''_s, Ry''_s) (zero to 1e-12; subtracted so
that y = 0 is the equilibrium exactly). This is the expansion of fcrm.statics.expansion term
for term (quadratic terms Q[y,y] and Md[y], tangent stiffness Kt, mass M(q0)) and the
parametric term acting on the sag, -Rx''(t) G q0: with a lateral sag (q0 != 0) an axial
ripple forces the arm directly at Omega, so the response period is then the excitation period
(Excitation.direct) and the solution has no symmetry (harmonic balance keeps the constant and
every harmonic; it always does).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from fcrm.errors import FcrmInputError
from fcrm.rom_types import ReducedOrderModel
from fcrm.statics import galerkin_linearisation, static_state

PARAMETERS = ("excitation.axial_frequency", "excitation.axial_amplitude", "payload.mass",
              "excitation.lateral_frequency", "excitation.lateral_amplitude")


@dataclass(frozen=True)
class Excitation:
    """One harmonic base acceleration of a continuation problem.

    The periodic response has base angular frequency `base_omega` [rad/s]: Omega/2 for
    axial (half-harmonics of parametric resonance), Omega for lateral, and Omega for axial
    with `direct` (the ripple acting on a static sag forces the arm at Omega: gravity, set
    by the continuation problem from the model's static equilibrium).

    Parameters
    ----------
    direction : str
        ``"axial"`` or ``"lateral"``.
    amplitude_m_s2 : float
        Amplitude [m/s^2].
    frequency_hz : float
        Frequency [Hz].
    direct : bool, default False
        The axial excitation also forces the arm directly (a sag under gravity): the
        response period is then the excitation period, 1/f.

    Examples
    --------
    >>> from fcrm.continuation import Excitation
    >>> e = Excitation("axial", 12.6, 8.4)
    >>> print(f"{e.base_omega:.3f} rad/s, {e.period_s:.4f} s")
    26.389 rad/s, 0.2381 s
    """

    direction: str
    amplitude_m_s2: float
    frequency_hz: float
    direct: bool = False

    @classmethod
    def from_motion(cls, motion: Any) -> Excitation:
        """The continuation excitation of a `fcrm.excitation.BaseMotion` of one harmonic.

        Parameters
        ----------
        motion : BaseMotion
            Exactly one axial or lateral harmonic a cos(2 pi f t) [m/s^2, Hz], zero phase,
            no move (e.g. ``fcrm.excitation.axial(a0_m_s2=12.6, frequency_hz=8.4)``).

        Returns
        -------
        Excitation
            The same direction, amplitude [m/s^2] and frequency [Hz].

        Raises
        ------
        FcrmInputError
            Naming `excitation`, for any other motion (continuation follows orbits of one
            periodic excitation component).

        Examples
        --------
        >>> from fcrm.continuation import Excitation
        >>> from fcrm.excitation import axial
        >>> Excitation.from_motion(axial(a0_m_s2=12.6, frequency_hz=8.4))
        Excitation(direction='axial', amplitude_m_s2=12.6, frequency_hz=8.4, direct=False)
        """
        from fcrm.excitation import BaseMotion

        if not isinstance(motion, BaseMotion):
            raise FcrmInputError(f"excitation: expected 'axial', 'lateral' or a "
                                 f"fcrm.excitation.BaseMotion (got {motion!r})")
        if motion.move is not None or len(motion.harmonics) != 1 or motion.harmonics[0][3]:
            raise FcrmInputError(f"excitation: continuation takes a BaseMotion of exactly one "
                                 f"zero-phase harmonic, no move (got {len(motion.harmonics)} "
                                 f"harmonic(s){' and a move' if motion.move else ''})")
        d, a, f, _ = motion.harmonics[0]
        return cls(d, float(a), float(f))

    @property
    def index(self) -> int:
        """Harmonic of the base frequency at which the excitation acts.

        Returns
        -------
        int
            2 for a parametric (axial, not direct) excitation, else 1.

        Examples
        --------
        >>> from fcrm.continuation import Excitation
        >>> Excitation("axial", 12.6, 8.4).index, Excitation("lateral", 0.5, 4.2).index
        (2, 1)
        """
        return 2 if self.direction == "axial" and not self.direct else 1

    @property
    def forced(self) -> bool:
        """True if the response is forced (lateral, or axial on a sag): no trivial branch.

        Returns
        -------
        bool
            Whether the straight arm at rest is not a solution.

        Examples
        --------
        >>> from fcrm.continuation import Excitation
        >>> Excitation("axial", 12.6, 8.4).forced, Excitation("axial", 1.0, 4.2, direct=True).forced
        (False, True)
        """
        return self.direction == "lateral" or self.direct

    @property
    def base_omega(self) -> float:
        """Base angular frequency of the periodic response [rad/s].

        Returns
        -------
        float
            2 pi f / `index` [rad/s].

        Examples
        --------
        A lateral excitation at 4.2 Hz: 2 pi 4.2 = 26.389 rad/s.

        >>> from fcrm.continuation import Excitation
        >>> print(f"{Excitation('lateral', 0.5, 4.2).base_omega:.3f} rad/s")
        26.389 rad/s
        """
        return 2 * math.pi * self.frequency_hz / self.index

    @property
    def period_s(self) -> float:
        """Response (base) period [s]: 2/f_axial or 1/f_lateral.

        Returns
        -------
        float
            2 pi / `base_omega` [s].

        Examples
        --------
        >>> from fcrm.continuation import Excitation
        >>> Excitation("axial", 12.6, 8.0).period_s, Excitation("lateral", 0.5, 4.0).period_s
        (0.25, 0.25)
        """
        return 2 * math.pi / self.base_omega


def _rebuild(config: Any, mass: float, modes: int) -> ReducedOrderModel:
    from fcrm.rom import build_rom
    return build_rom(config.with_overrides({"payload.mass": float(mass)}), modes=modes)


def equilibrium_of(rom: Any) -> tuple[float, float, np.ndarray] | None:
    """(Rx''_s, Ry''_s) [m/s^2] and q0 [m kg^0.5] of a model built under gravity
    (fcrm.statics.static_state), else None."""
    st = static_state(rom)
    if st is None:
        return None
    (ax, ay), q0 = st
    return ax, ay, q0


def check_gravity(rom: Any, config: Any, parameter: str) -> None:
    """The model and the config agree on gravity: a config with gravity needs a model built
    from it (fcrm.rom.build_rom(config) carries its static load and equilibrium), and
    payload.mass (the model rebuilt from the config) needs a config with the model's gravity."""
    grav = getattr(config, "gravity", None)
    on = grav is not None and grav.active
    built = static_state(rom) is not None
    if on and not built:
        raise FcrmInputError(f"rom: built without gravity, but config sets gravity (axial "
                             f"{grav.axial_m_s2:.6g}, lateral {grav.lateral_m_s2:.6g} m/s^2); "
                             "build the model from this config (fcrm.models.build_model), "
                             "or set gravity.orientation = none")
    if built and config is not None and parameter == "payload.mass" and not on:
        raise FcrmInputError("config: payload.mass rebuilds the model from the config, which "
                             "has no gravity while rom was built under gravity; pass the "
                             "config the model was built from")


@dataclass(frozen=True, eq=False)
class Problem:
    """The model plus the excitation, with one scalar continuation parameter."""

    rom: ReducedOrderModel
    excitation: Excitation
    parameter: str
    config: Any = None

    def __post_init__(self) -> None:
        if self.parameter not in PARAMETERS:
            raise FcrmInputError(f"parameter: must be one of {', '.join(PARAMETERS)} "
                                 f"(got {self.parameter!r})")
        if self.parameter == "payload.mass" and self.config is None:
            raise FcrmInputError("payload.mass: continuation needs the config (config=...)")
        check_gravity(self.rom, self.config, self.parameter)
        eq = equilibrium_of(self.rom)
        # a sag (q0 != 0) turns the axial ripple into a direct force at Omega
        sag = eq is not None and bool(np.any(eq[2] != 0.0))
        if sag != self.excitation.direct:
            object.__setattr__(self, "excitation", replace(self.excitation, direct=sag))
        object.__setattr__(self, "_cache", {})

    @property
    def value(self) -> float:
        """Current value of the parameter (Hz, m/s^2 or kg)."""
        return self.parameter_value(self.excitation, self.rom)

    def parameter_value(self, exc: Excitation, rom: ReducedOrderModel) -> float:
        p = self.parameter
        if p.endswith("_frequency"):
            return exc.frequency_hz
        if p.endswith("_amplitude"):
            return exc.amplitude_m_s2
        return float(rom.meta.get("payload_mass_kg", self.config.payload.mass))

    def at(self, lam: float) -> tuple[ReducedOrderModel, Excitation]:
        """(model, excitation) with the parameter set to lam."""
        p = self.parameter
        if p.endswith("_frequency"):
            return self.rom, replace(self.excitation, frequency_hz=float(lam))
        if p.endswith("_amplitude"):
            return self.rom, replace(self.excitation, amplitude_m_s2=float(lam))
        key = round(float(lam), 15)
        cache = self._cache  # type: ignore[attr-defined]
        if key not in cache:
            if len(cache) > 64:
                cache.clear()
            cache[key] = _rebuild(self.config, max(float(lam), 0.0), self.rom.modes)
        return cache[key], self.excitation


def linear_frequencies_hz(rom: Any) -> np.ndarray:
    """Natural frequencies [Hz] of the linearisation about the static equilibrium under
    gravity (M(q0), Kt of fcrm.statics.galerkin_linearisation; the exact model: its own
    linear frequencies), else rom.natural_frequencies_hz."""
    from fcrm.models import is_exact

    eq = equilibrium_of(rom)
    if eq is None or is_exact(rom):
        return np.asarray(rom.natural_frequencies_hz, float)
    m, k = galerkin_linearisation(rom, eq[2], eq[0])
    w2 = np.sort(np.linalg.eigvals(np.linalg.solve(m, k)).real)
    return np.sqrt(np.maximum(w2, 0.0)) / (2 * math.pi)


def _cub(t: np.ndarray, x: np.ndarray, y: np.ndarray, z: np.ndarray) -> np.ndarray:
    return np.einsum("mikl,ti,tk,tl->tm", t, x, y, z, optimize=True)


def _raw_residual(rom: ReducedOrderModel, q: np.ndarray, v: np.ndarray, a: np.ndarray,
                  ax: np.ndarray, ay: np.ndarray) -> np.ndarray:
    return (a @ rom.mass.T + v @ rom.damping.T + q @ rom.stiffness.T
            - ax[:, None] * (q @ rom.parametric.T) + ay[:, None] * rom.forcing[None, :]
            + _cub(rom.cubic, q, q, q) + _cub(rom.inertia, q, q, a) + _cub(rom.inertia, q, v, v))


def residual(rom: ReducedOrderModel, q: np.ndarray, v: np.ndarray, a: np.ndarray,
             ax: np.ndarray, ay: np.ndarray) -> np.ndarray:
    """r (T, N) at T instants; q, v, a (T, N) [m kg^0.5, /s, /s^2]; ax, ay (T,) [m/s^2].

    Under gravity q is the motion about the static equilibrium and ax, ay the excitation
    only (module doc): the residual at q0 + q under the static load plus ax, ay, less its
    static value."""
    eq = equilibrium_of(rom)
    if eq is None:
        return _raw_residual(rom, q, v, a, ax, ay)
    sx, sy, q0 = eq
    one = np.ones(1)
    r0 = _raw_residual(rom, q0[None, :], np.zeros((1, q0.size)), np.zeros((1, q0.size)),
                       sx * one, sy * one)
    return _raw_residual(rom, q + q0, v, a, ax + sx, ay + sy) - r0


def _shift(rom: ReducedOrderModel, q: np.ndarray, ax: np.ndarray
           ) -> tuple[np.ndarray, np.ndarray]:
    # (q0 + q, Rx''_s + ax) under gravity: the Jacobians are those of the full equations there
    eq = equilibrium_of(rom)
    return (q, ax) if eq is None else (q + eq[2], ax + eq[0])


def residual_jacobians(rom: ReducedOrderModel, q: np.ndarray, v: np.ndarray, a: np.ndarray,
                       ax: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """dr/dq, dr/dv, dr/da, each (T, N, N): exact derivatives of `residual` (no symmetry of
    the tensors assumed, so the ju2017 formulation is handled too); about the equilibrium
    under gravity, as `residual`."""
    q, ax = _shift(rom, q, ax)
    K3, E = rom.cubic, rom.inertia
    ein = np.einsum
    jq = (rom.stiffness[None] - ax[:, None, None] * rom.parametric[None]
          + ein("mnkl,tk,tl->tmn", K3, q, q, optimize=True)
          + ein("mjnl,tj,tl->tmn", K3, q, q, optimize=True)
          + ein("mjkn,tj,tk->tmn", K3, q, q, optimize=True)
          + ein("mnkl,tk,tl->tmn", E, q, a, optimize=True)
          + ein("minl,ti,tl->tmn", E, q, a, optimize=True)
          + ein("mnkl,tk,tl->tmn", E, v, v, optimize=True))
    jv = (rom.damping[None] + ein("minl,ti,tl->tmn", E, q, v, optimize=True)
          + ein("mikn,ti,tk->tmn", E, q, v, optimize=True))
    ja = rom.mass[None] + ein("mikn,ti,tk->tmn", E, q, q, optimize=True)
    return jq, jv, ja


def excitation_signals(exc: Excitation, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(Rx'', Ry'') at base phases tau = base_omega t [m/s^2]."""
    c = exc.amplitude_m_s2 * np.cos(exc.index * tau)
    z = np.zeros_like(tau)
    return (c, z) if exc.direction == "axial" else (z, c)


def excitation_amplitude_derivative(exc: Excitation, tau: np.ndarray, rom: ReducedOrderModel,
                                    q: np.ndarray) -> np.ndarray:
    """d r / d A (T, N) for the amplitude A of the excitation [per m/s^2] (under gravity
    the axial ripple acts on q0 + q: the direct force on the sag)."""
    c = np.cos(exc.index * tau)
    if exc.direction == "axial":
        q = _shift(rom, q, np.zeros(1))[0]
        return -c[:, None] * (q @ rom.parametric.T)
    return c[:, None] * rom.forcing[None, :]


def tip_scale(rom: ReducedOrderModel) -> np.ndarray:
    """Per-mode unit that makes modal coordinates read as mm of tip deflection (N,)."""
    s = 1e3 * np.abs(rom.tip_shape)
    return np.where(s > 1e-12, s, 1e3 * np.abs(rom.tip_shape).max() + 1e-300)


def half_peak_to_peak(w: np.ndarray) -> float:
    """Half the peak-to-peak value of a periodic signal sampled uniformly over one period,
    the extremes refined by a parabola through the three samples around each (periodic)."""
    w = np.asarray(w, dtype=float)

    def peak(y: np.ndarray) -> float:
        i = int(np.argmax(y))
        ym, y0, yp = y[i - 1], y[i], y[(i + 1) % y.size]
        den = ym - 2 * y0 + yp
        return float(y0 - 0.125 * (yp - ym) ** 2 / den) if den < 0 else float(y0)

    return 0.5 * (peak(w) + peak(-w))
