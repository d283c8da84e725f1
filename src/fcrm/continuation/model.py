"""The periodic problem: excitation, parameter map, and the pointwise residual with its
derivatives (vectorised over time samples).

Residual of the equations of motion at one instant (physical units, SI):

    r(q, v, a, t) = M(q) a + C v + K q - Rx''(t) G q + Ry''(t) f + K3[q,q,q] + E[q,v,v]

with (M(q) a)_m = M0_ml a_l + E_mikl q_i q_k a_l. Harmonic balance projects r; shooting solves
r = 0 for a. Only one excitation direction is periodic at a time: axial Rx'' = A cos(Omega t)
(parametric: the response period is 2 pi / (Omega / 2)) or lateral Ry'' = A cos(Omega t)
(forced: response period 2 pi / Omega).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from fcrm.errors import FcrmInputError
from fcrm.rom_types import ReducedOrderModel
from fcrm.statics import static_state

PARAMETERS = ("excitation.axial_frequency", "excitation.axial_amplitude", "payload.mass",
              "excitation.lateral_frequency", "excitation.lateral_amplitude")


@dataclass(frozen=True)
class Excitation:
    """One harmonic base acceleration of a continuation problem.

    The periodic response has base angular frequency `base_omega` [rad/s]: Omega/2 for
    axial (half-harmonics of parametric resonance), Omega for lateral.

    Parameters
    ----------
    direction : str
        ``"axial"`` or ``"lateral"``.
    amplitude_m_s2 : float
        Amplitude [m/s^2].
    frequency_hz : float
        Frequency [Hz].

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

    @property
    def index(self) -> int:
        """Harmonic of the base frequency at which the excitation acts."""
        return 2 if self.direction == "axial" else 1

    @property
    def base_omega(self) -> float:
        """Base angular frequency of the periodic response [rad/s]."""
        return 2 * math.pi * self.frequency_hz / self.index

    @property
    def period_s(self) -> float:
        """Response (base) period [s]: 2/f_axial or 1/f_lateral."""
        return 2 * math.pi / self.base_omega


def _rebuild(config: Any, mass: float, modes: int) -> ReducedOrderModel:
    from fcrm.rom import build_rom
    return build_rom(config.with_overrides({"payload.mass": float(mass)}), modes=modes)


GRAVITY_ADVICE = ("continuation's harmonic balance and shooting equations leave the static "
                  "load out; build the model without gravity.*, or use fcrm.floquet / "
                  "fcrm.gravity.steady_about_equilibrium, which run about the equilibrium")


def check_no_gravity(rom: Any, config: Any = None) -> None:
    """Refuse a model built under gravity (its meta carries the static load,
    fcrm.statics.static_state) or a config with gravity: the equations here are those about
    the straight arm, so the branches would silently ignore sag and prestress."""
    static = static_state(rom)
    if static is not None:
        (ax, ay), _ = static
        raise FcrmInputError(f"rom: built under gravity (static load Rx''_s = {ax:.6g}, "
                             f"Ry''_s = {ay:.6g} m/s^2); {GRAVITY_ADVICE}")
    grav = getattr(config, "gravity", None)
    if grav is not None and grav.active:
        raise FcrmInputError(f"config: gravity is set (axial {grav.axial_m_s2:.6g}, lateral "
                             f"{grav.lateral_m_s2:.6g} m/s^2); {GRAVITY_ADVICE}")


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
        check_no_gravity(self.rom, self.config)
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


def _cub(t: np.ndarray, x: np.ndarray, y: np.ndarray, z: np.ndarray) -> np.ndarray:
    return np.einsum("mikl,ti,tk,tl->tm", t, x, y, z, optimize=True)


def residual(rom: ReducedOrderModel, q: np.ndarray, v: np.ndarray, a: np.ndarray,
             ax: np.ndarray, ay: np.ndarray) -> np.ndarray:
    """r (T, N) at T instants; q, v, a (T, N) [m kg^0.5, /s, /s^2]; ax, ay (T,) [m/s^2]."""
    return (a @ rom.mass.T + v @ rom.damping.T + q @ rom.stiffness.T
            - ax[:, None] * (q @ rom.parametric.T) + ay[:, None] * rom.forcing[None, :]
            + _cub(rom.cubic, q, q, q) + _cub(rom.inertia, q, q, a) + _cub(rom.inertia, q, v, v))


def residual_jacobians(rom: ReducedOrderModel, q: np.ndarray, v: np.ndarray, a: np.ndarray,
                       ax: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """dr/dq, dr/dv, dr/da, each (T, N, N): exact derivatives of `residual` (no symmetry of
    the tensors assumed, so the ju2017 formulation is handled too)."""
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
    """d r / d A (T, N) for the amplitude A of the excitation [per m/s^2]."""
    c = np.cos(exc.index * tau)
    if exc.direction == "axial":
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
