"""The configured arm about its static equilibrium: sag model, periodic response, motion.

The expansion itself (SagModel, expand_about_equilibrium) is fcrm.statics.expansion, below
fcrm.rom, re-exported here; its module docstring writes out the exact equations of the
motion r = q - q0 about the equilibrium q0, in which the sag turns the axial ripple a_x into
a direct force a_x G q0 (a primary resonance at Omega = omega_p that the straight arm cannot
show). `linear_rom` is the linear part (M1, C, Kt, G) as a ReducedOrderModel, for Floquet
charts of the equilibrium; `linear_periodic_response` the harmonic-balance solution of the
linear periodic forced problem M1 r'' + C r' + (Kt - a cos(Omega t) G) r = a cos(Omega t) G q0
(an independent check of the time simulation about the equilibrium).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from fcrm.config import Config
from fcrm.errors import FcrmInputError
from fcrm.gravity._docs import doc
from fcrm.models import is_exact
from fcrm.rom import build_rom
from fcrm.statics.equilibrium import cubic_equilibrium, gravity_rom, static_state
from fcrm.statics.expansion import SagModel, expand_about_equilibrium
from fcrm.statics.loads import check_buckling, static_acceleration

__all__ = ["LinearPeriodicResponse", "SagModel", "expand_about_equilibrium",
           "linear_periodic_response", "sag_model", "simulate_about_equilibrium",
           "steady_about_equilibrium"]


@doc
def sag_model(config: Config, modes: int | None = None, base_axial_m_s2: float = 0.0,
              base_lateral_m_s2: float = 0.0) -> SagModel:
    """Build the SagModel: the cubic ROM expanded about its static equilibrium under gravity.

    %(arm)s
    modes : int, optional
        Modes of the ROM (default ``config.model.modes``).
    %(base_acc)s

    Returns
    -------
    SagModel
        Equilibrium q0 [m kg^1/2], tangent stiffness, quadratic and direct terms about it.

    %(buckles)s

    Examples
    --------
    %(level)s
    >>> from fcrm.gravity import sag_model
    >>> sag = sag_model(cfg)  # lying level: gravity is a lateral load
    >>> print(f"{sag.lateral_m_s2:.5f} m/s^2 lateral, tip {1e3 * sag.static_tip_m:.3f} mm")
    9.80665 m/s^2 lateral, tip -7.635 mm
    """
    check_buckling(config, base_axial_m_s2)
    ax, ay = static_acceleration(config, base_axial_m_s2, base_lateral_m_s2)
    return expand_about_equilibrium(gravity_rom(build_rom(config, modes), config, ax), ax, ay)


@dataclass(frozen=True, eq=False)
class LinearPeriodicResponse:
    """Harmonic-balance solution of the linear periodic forced problem about the equilibrium.
    frequency_hz [Hz], a0_m_s2 [m/s^2]; coefficients (2H+1, N) complex, r = sum_k c_k
    exp(i k Omega t); tip_amplitude_m: half the peak-to-peak tip deflection [m];
    truncation: relative size of the outermost harmonics (the HB's error indicator)."""

    frequency_hz: float
    a0_m_s2: float
    coefficients: np.ndarray
    tip_shape: np.ndarray
    tip_amplitude_m: float
    truncation: float

    def tip(self, t_s: np.ndarray) -> np.ndarray:
        """Tip deflection about the equilibrium [m] at times t [s]."""
        h = (self.coefficients.shape[0] - 1) // 2
        k = np.arange(-h, h + 1)
        ph = np.exp(1j * 2 * math.pi * self.frequency_hz * np.outer(np.asarray(t_s), k))
        return (ph @ (self.coefficients @ self.tip_shape)).real

    def to_dict(self) -> dict:
        """JSON-ready summary."""
        return {"frequency_hz": self.frequency_hz, "a0_m_s2": self.a0_m_s2,
                "tip_amplitude_mm": 1e3 * self.tip_amplitude_m,
                "truncation": self.truncation}


@doc
def linear_periodic_response(model: SagModel, frequency_hz: float, a0_m_s2: float,
                             harmonics: int = 12) -> LinearPeriodicResponse:
    """Solve the linear periodic response about the equilibrium by harmonic balance.

    The steady periodic solution of M1 r'' + C r' + (Kt - a0 cos(W t) G) r = a0 cos(W t) G q0
    (W = 2 pi frequency_hz) with `harmonics` harmonics: one complex linear solve.

    Parameters
    ----------
    model : SagModel
        The arm about its static equilibrium (`sag_model`).
    frequency_hz : float
        Frequency of the axial ripple [Hz], > 0.
    a0_m_s2 : float
        Amplitude of the axial ripple [m/s^2], >= 0.
    harmonics : int
        Harmonics H of the balance.

    Returns
    -------
    LinearPeriodicResponse
        Fourier coefficients, tip amplitude (half peak-to-peak) [m] and truncation [-].

    Raises
    ------
    FcrmInputError
        When the truncation indicator exceeds 1e-8 (raise `harmonics`) or the system is
        singular (inside a parametric tongue the periodic solution is not the attracting one:
        check with fcrm.floquet on ``model.linear_rom()``).

    Examples
    --------
    %(level)s
    >>> from fcrm.gravity import linear_periodic_response, sag_model
    >>> r = linear_periodic_response(sag_model(cfg), 10.0, 1.0)
    >>> print(f"{1e3 * r.tip_amplitude_m:.4f} mm")
    0.0153 mm
    """
    f, a = float(frequency_hz), float(a0_m_s2)
    if not (math.isfinite(f) and f > 0):
        raise FcrmInputError(f"frequency_hz: must be > 0 (got {frequency_hz})")
    if not (math.isfinite(a) and a >= 0):
        raise FcrmInputError(f"a0_m_s2: must be finite and >= 0 (got {a0_m_s2})")
    h = int(harmonics)
    n = model.modes
    om = 2 * math.pi * f
    m, c, k, g = model.mass, model.rom.damping, model.stiffness, model.rom.parametric
    size = (2 * h + 1) * n
    A = np.zeros((size, size), dtype=complex)
    b = np.zeros(size, dtype=complex)
    for i, kk in enumerate(range(-h, h + 1)):
        s = slice(i * n, (i + 1) * n)
        A[s, s] = -(kk * om) ** 2 * m + 1j * kk * om * c + k
        for j in (i - 1, i + 1):
            if 0 <= j <= 2 * h:
                A[s, j * n:(j + 1) * n] -= 0.5 * a * g
        if abs(kk) == 1:
            b[s] = 0.5 * a * model.direct_axial
    try:
        x = np.linalg.solve(A, b).reshape(2 * h + 1, n)
    except np.linalg.LinAlgError:
        raise FcrmInputError("linear_periodic_response: singular harmonic balance") from None
    tipc = x @ model.rom.tip_shape
    trunc = float(abs(tipc[0]) + abs(tipc[-1])) / max(float(np.abs(tipc).max()), 1e-300)
    if not np.all(np.isfinite(x)) or trunc > 1e-8:
        raise FcrmInputError(f"harmonics: {h} harmonics leave a truncation of {trunc:.1e}; "
                             "raise it")
    t = np.linspace(0.0, 1.0 / f, 2049)
    res = LinearPeriodicResponse(f, a, x, model.rom.tip_shape, 0.0, trunc)
    w = res.tip(t)
    return LinearPeriodicResponse(f, a, x, model.rom.tip_shape,
                                  0.5 * float(w.max() - w.min()), trunc)


def _equilibrium(model: Any, ax: float, ay: float) -> np.ndarray:
    """q0 of the cubic ROM or the exact model (which then is loaded) at rest [m kg^1/2]."""
    if is_exact(model):
        from fcrm.exact.equilibrium import exact_equilibrium

        return exact_equilibrium(model, ax, ay)[0]
    return cubic_equilibrium(model, ax, ay)[0]


@doc
def steady_about_equilibrium(model: Any, config: Config, frequency_hz: float, a0_m_s2: float,
                             base_axial_m_s2: float = 0.0, base_lateral_m_s2: float = 0.0,
                             **kwargs: Any) -> Any:
    """Run fcrm.simulate.steady_state about the static equilibrium under gravity.

    The axial ripple a0 cos(2 pi f t) [m/s^2, Hz] acts with gravity and the constant base
    acceleration; the run starts at rest at the model's static equilibrium (the amplitude is
    about the mean, i.e. about the equilibrium).

    Parameters
    ----------
    model : ReducedOrderModel or ExactModel
        Cubic ROM or exact model, built without gravity.
    config : Config
        The arm, with ``[gravity]``.
    frequency_hz : float
        Ripple frequency f [Hz].
    a0_m_s2 : float
        Ripple amplitude a0 [m/s^2].
    %(base_acc)s
    **kwargs : Any
        Further keywords of fcrm.simulate.steady_state (``q0``, ``qd0``, ``tol``, ...).

    Returns
    -------
    SteadyState
        Tip amplitude about the equilibrium [mm], status, period.

    Examples
    --------
    %(level)s
    >>> from fcrm.gravity import steady_about_equilibrium
    >>> st = steady_about_equilibrium(fcrm.build_rom(cfg), cfg, 10.0, 1.0)
    >>> print(f"{st.tip_amplitude_mm:.4f} mm ({st.status})")
    0.0153 mm (ok)
    """
    from fcrm.simulate import steady_state  # compiled kernels: loaded on use

    check_buckling(config, base_axial_m_s2)
    ax, ay = static_acceleration(config, base_axial_m_s2, base_lateral_m_s2)
    if not is_exact(model):
        model = gravity_rom(model, config, ax)
    q0 = _equilibrium(model, ax, ay)
    kwargs.setdefault("q0", q0)
    kwargs.setdefault("qd0", np.zeros(model.modes))
    # the Poincare test is relative to |q|, which here includes the sag q0: at the default
    # 1e-6 a 0.1 mm oscillation about a 17 mm sag would stop while still transient
    kwargs.setdefault("tol", 1e-9)
    return steady_state(model, frequency_hz, a0_m_s2, static_acceleration_m_s2=(ax, ay),
                        **kwargs)


@doc
def simulate_about_equilibrium(model: Any, config: Config, duration_s: float,
                               base_axial_m_s2: float = 0.0, base_lateral_m_s2: float = 0.0,
                               **kwargs: Any) -> tuple[Any, float]:
    """Run fcrm.simulate.simulate from rest at the static equilibrium under gravity.

    Gravity plus the constant base acceleration load the arm, with the excitation in kwargs
    (axial, lateral, motion).

    Parameters
    ----------
    model : ReducedOrderModel or ExactModel
        Cubic ROM or exact model (built without gravity, or under this same gravity).
    config : Config
        The arm, with ``[gravity]``.
    duration_s : float
        Simulated time [s].
    %(base_acc)s
    **kwargs : Any
        Further keywords of fcrm.simulate.simulate (``axial``, ``lateral``, ``motion``, ...).

    Returns
    -------
    result : SimulationResult
        ``tip_deflection_m`` is the motion about the equilibrium [m] (as fcrm.simulate does
        for a model built under gravity).
    static_tip_m : float
        Static tip deflection [m].

    Examples
    --------
    %(level)s
    >>> from fcrm.gravity import simulate_about_equilibrium
    >>> res, tip0 = simulate_about_equilibrium(fcrm.build_rom(cfg), cfg, 0.2)
    >>> print(f"static tip {1e3 * tip0:.3f} mm, motion about it < 1e-9 m:",
    ...       bool(abs(res.tip_deflection_m).max() < 1e-9))
    static tip -7.635 mm, motion about it < 1e-9 m: True
    """
    from fcrm.simulate import simulate  # compiled kernels: loaded on use
    from fcrm.simulate.steady import static_motion

    check_buckling(config, base_axial_m_s2)
    ax, ay = static_acceleration(config, base_axial_m_s2, base_lateral_m_s2)
    exact = is_exact(model)
    own = static_state(model)
    if own is not None and np.allclose(own[0], (ax, ay), rtol=1e-12, atol=0.0):
        # built under this gravity: fcrm.simulate applies it and measures about q0
        kwargs.setdefault("qd0", np.zeros(model.modes))
        kwargs.setdefault("q0", own[1])
        res = simulate(model, duration_s, **kwargs)
        return res, res.static_tip_m
    if own is not None:
        raise FcrmInputError("gravity: the model was built under another static load")
    if not exact:
        model = gravity_rom(model, config, ax)
    q0 = _equilibrium(model, ax, ay)
    tip0 = float(model.tip(q0)[0]) if exact else float(model.tip_shape @ q0)
    static = static_motion((ax, ay))
    motion = kwargs.pop("motion", None)
    kwargs.setdefault("q0", q0)
    kwargs.setdefault("qd0", np.zeros(model.modes))
    res = simulate(model, duration_s, motion=static if motion is None else static + motion,
                   **kwargs)
    return dataclasses.replace(res, tip_deflection_m=res.tip_deflection_m - tip0,
                               static_tip_m=tip0), tip0
