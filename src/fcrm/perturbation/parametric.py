"""Principal parametric resonance Omega ~ 2 omega_p: steady states, stability, transition curves.

Nontrivial steady states of the averaged system (see _core): with s = sqrt(p^2 - mu^2),

    lam r^2 = nu + s   or   lam r^2 = nu - s          (the quadratic in r^2, solved exactly)

The trivial state is unstable inside the tongue nu^2 < p^2 - mu^2. Stability of every state is
taken from the eigenvalues of the Cartesian Jacobian (never assumed from the branch name).
"""

from __future__ import annotations

import math

import numpy as np

from fcrm.errors import FcrmInputError, as_written
from fcrm.perturbation._core import (
    ModeCoefficients,
    averaged_jacobian,
    is_stable,
    mode_coefficients,
)
from fcrm.perturbation._export import doc

# the result types live in _parametric_results; re-exported so that they import from here too
from fcrm.perturbation._parametric_results import (
    Branch,
    ExcitationResponse,
    FrequencyResponse,
    TransitionCurve,
)
from fcrm.perturbation._parametric_results import _tolist as _tolist
from fcrm.rom_types import ReducedOrderModel


def _finite_array(name: str, x, positive: bool = False, nonneg: bool = False) -> np.ndarray:
    a = np.atleast_1d(np.asarray(x, dtype=float))
    if a.ndim != 1 or a.size == 0:
        raise FcrmInputError(f"{name}: must be a non-empty 1-D array")
    if not np.all(np.isfinite(a)):
        raise FcrmInputError(f"{name}: values must be finite")
    if positive and np.any(a <= 0):
        raise FcrmInputError(f"{name}: values must be > 0")
    if nonneg and np.any(a < 0):
        raise FcrmInputError(f"{name}: values must be >= 0")
    return a


def _scalar(name: str, x, positive: bool = False, nonneg: bool = False) -> float:
    try:
        v = float(x)
    except (TypeError, ValueError):
        raise FcrmInputError(f"{name}: must be a number (got {as_written(x)})") from None
    if not math.isfinite(v):
        raise FcrmInputError(f"{name}: must be finite (got {v})")
    if positive and v <= 0:
        raise FcrmInputError(f"{name}: must be > 0 (got {v})")
    if nonneg and v < 0:
        raise FcrmInputError(f"{name}: must be >= 0 (got {v})")
    return v


# --- states at one (nu, p) ------------------------------------------------------------------

def _nontrivial_r2(c: ModeCoefficients, nu: np.ndarray, p: float | np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray]:
    """(upper, lower) r^2 [q^2] of the nontrivial states; NaN where they do not exist."""
    nu = np.asarray(nu, float)
    p = np.broadcast_to(np.abs(np.asarray(p, float)), nu.shape)
    with np.errstate(invalid="ignore"):
        s = np.where(p >= c.mu, np.sqrt(np.maximum(p * p - c.mu**2, 0.0)), np.nan)
    if c.lam == 0.0:
        nan = np.full(nu.shape, np.nan)
        return nan, nan.copy()
    sg = math.copysign(1.0, c.lam)
    up = (nu + sg * s) / c.lam
    lo = (nu - sg * s) / c.lam
    tol = 1e-12 * (np.abs(nu) + np.nan_to_num(s) + c.mu) / abs(c.lam)
    up = np.where(up >= -tol, np.maximum(up, 0.0), np.nan)
    lo = np.where(lo >= -tol, np.maximum(lo, 0.0), np.nan)
    return up, lo


def _state_uv(c: ModeCoefficients, r2: np.ndarray, nu: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Cartesian (u, v) of a nontrivial state: sin g = mu/p, cos g = (lam r^2 - nu)/p,
    u = r cos(g/2), v = r sin(g/2) (the state -(u, v) is the same motion shifted by T)."""
    r2, nu, p = np.broadcast_arrays(np.asarray(r2, float), np.asarray(nu, float),
                                    np.asarray(p, float))
    g = np.arctan2(c.mu / p, (c.lam * r2 - nu) / p)
    r = np.sqrt(r2)
    return np.stack([r * np.cos(g / 2), r * np.sin(g / 2)], axis=-1)


def _stability(c: ModeCoefficients, uv: np.ndarray, f_hz: np.ndarray, a0: np.ndarray
               ) -> np.ndarray:
    jac = averaged_jacobian(c, uv, f_hz, a0)
    scale = c.mu + np.max(np.abs(jac)) if jac.size else 1.0
    return is_stable(jac, scale)


# --- critical excitation and transition curve ------------------------------------------------

@doc
def critical_a0(rom: ReducedOrderModel, mode: int) -> float:
    """Compute the threshold a0 above which the trivial state of `mode` is unstable.

    The minimum axial acceleration amplitude a0 [m/s^2] (at Omega = 2 omega_p):
    ``a0_c = 4 zeta omega^2 M0_pp / |G_pp|``; inf if G_pp = 0.

    Parameters
    ----------
    %(rom_mode)s

    Returns
    -------
    float
        First-order multiple-scales threshold [m/s^2].

    Examples
    --------
    >>> import fcrm
    >>> from fcrm import perturbation
    >>> rom = fcrm.build_rom(fcrm.load_config(overrides={"payload.mass": 0.05}))
    >>> print(f"a0_c = {perturbation.critical_a0(rom, mode=1):.3f} m/s^2")
    a0_c = 8.380 m/s^2
    """
    c = mode_coefficients(rom, mode)
    if c.parametric_gain == 0.0:
        return math.inf
    return float(c.a0_of_p(c.mu))


@doc
def transition_curve(rom: ReducedOrderModel, mode: int, a0_m_s2=None) -> TransitionCurve:
    """Transition curve of `mode`: Omega/2 - omega = +-sqrt(p^2 - mu^2), p = g_p a0/(4 L omega).

    Parameters
    ----------
    %(rom_mode)s
    a0_m_s2 : array_like, optional
        Axial amplitudes [m/s^2]. Default: a0_c sqrt(1 + s^2), s = 0..3 (61 points, uniform
        in tongue width).

    Returns
    -------
    TransitionCurve
        Boundary frequencies [Hz] over a0 [m/s^2] and the tongue's tip.

    %(ex_tongue)s
    >>> w, z = rom.natural_frequencies[0], rom.damping_ratios[0]
    >>> a0c = 4 * z * w**2 * rom.mass[0, 0] / abs(rom.parametric[0, 0])  # closed form
    >>> bool(abs(tongue.critical[1] / a0c - 1) < 1e-9)
    True
    """
    c = mode_coefficients(rom, mode)
    a0c = critical_a0(rom, mode)
    if not math.isfinite(a0c):
        raise FcrmInputError(f"mode {mode}: no parametric coupling (G_pp = 0)")
    if a0_m_s2 is None:
        a = a0c * np.sqrt(1.0 + np.linspace(0.0, 3.0, 61) ** 2)
    else:
        a = _finite_array("a0", a0_m_s2, nonneg=True)
    p = np.abs(c.p_of_a0(a))
    with np.errstate(invalid="ignore"):
        s = np.where(p >= c.mu, np.sqrt(np.maximum(p * p - c.mu**2, 0.0)), np.nan)
    return TransitionCurve(mode=c.mode, coefficients=c, a0_m_s2=a,
                           frequency_lower_hz=c.hz_of_nu(-s), frequency_upper_hz=c.hz_of_nu(s),
                           critical=(float(2 * c.frequency_hz), a0c))


# --- frequency response at fixed a0 ----------------------------------------------------------

@doc
def default_frequency_range(c: ModeCoefficients, a0_m_s2: float) -> tuple[float, float]:
    """Choose the excitation-frequency window around 2 f_p.

    Three tongue half-widths at a0 (or ten damping half-widths below threshold) on each side.

    Parameters
    ----------
    %(mode_c)s
    a0_m_s2 : float
        Axial amplitude [m/s^2].

    Returns
    -------
    tuple of float
        (lowest, highest) excitation frequency [Hz].

    %(ex_rom)s
    >>> lo, hi = perturbation.default_frequency_range(perturbation.mode_coefficients(rom, 1), 20.0)
    >>> print(f"{lo:.3f} .. {hi:.3f} Hz")
    7.541 .. 9.217 Hz
    """
    p = abs(float(c.p_of_a0(a0_m_s2)))
    s = math.sqrt(max(p * p - c.mu**2, 0.0))
    half = max(3.0 * s, 10.0 * c.mu)  # in nu [rad/s]
    return float(c.hz_of_nu(-half)), float(c.hz_of_nu(half))


def _branch_over_x(x: np.ndarray, r2: np.ndarray, x_end: list[float], r2_end: list[float]
                   ) -> tuple[np.ndarray, np.ndarray]:
    """Existing points of a branch plus its exact end points, sorted by x."""
    ok = np.isfinite(r2)
    xs = np.concatenate([x[ok], np.asarray(x_end, float)])
    rs = np.concatenate([r2[ok], np.asarray(r2_end, float)])
    xs, idx = np.unique(xs, return_index=True)
    return xs, rs[idx]


@doc
def frequency_response(rom: ReducedOrderModel, mode: int, a0_m_s2: float,
                       frequencies_hz=None) -> FrequencyResponse:
    """Compute all steady states of the averaged parametric system over frequency.

    Excitation frequencies [Hz] at axial amplitude a0 [m/s^2]; stability from the Jacobian
    eigenvalues.

    Parameters
    ----------
    %(rom_mode)s
    a0_m_s2 : float
        Axial base acceleration amplitude [m/s^2], >= 0.
    frequencies_hz : array_like, optional
        Excitation frequencies [Hz] (default: `default_frequency_range`, around 2 f_p).

    Returns
    -------
    FrequencyResponse
        Trivial and nontrivial branches (tip amplitude [mm], stability), backbone,
        bifurcations of the trivial state and the jumps of slow sweeps.

    Examples
    --------
    >>> import fcrm
    >>> from fcrm import perturbation
    >>> rom = fcrm.build_rom(fcrm.load_config(overrides={"payload.mass": 0.05}))
    >>> frc = perturbation.frequency_response(rom, 1, a0_m_s2=12.0)
    >>> [branch.name for branch in frc.branches]
    ['trivial', 'upper', 'lower']
    """
    c = mode_coefficients(rom, mode)
    a0 = _scalar("a0", a0_m_s2, nonneg=True)
    if frequencies_hz is None:
        lo, hi = default_frequency_range(c, a0)
        f = np.linspace(lo, hi, 401)
    else:
        f = np.unique(_finite_array("frequencies", frequencies_hz, positive=True))
    a0c = critical_a0(rom, mode)
    p = float(c.p_of_a0(a0))
    nu = c.nu_of_hz(f)
    pa = abs(p)
    s = math.sqrt(pa * pa - c.mu**2) if pa >= c.mu else math.nan
    inside = lambda fx: bool(f[0] <= fx <= f[-1])  # noqa: E731

    # trivial branch, with the tongue edges inserted
    edges = [] if math.isnan(s) else [float(c.hz_of_nu(-s)), float(c.hz_of_nu(s))]
    ft = np.unique(np.concatenate([f, [e for e in edges if inside(e)]]))
    stab_t = _stability(c, np.zeros(ft.shape + (2,)), ft, a0)
    branches = [Branch("trivial", "trivial", "frequency_hz", ft, np.zeros_like(ft), stab_t)]

    bif: list[tuple[float, str]] = []
    jumps: list[dict] = []
    rmax = 0.0
    if not math.isnan(s) and c.lam != 0.0 and p != 0.0:
        sg = math.copysign(1.0, c.lam)
        up, lo = _nontrivial_r2(c, nu, p)
        for name, r2, nu_end in (("upper", up, -sg * s), ("lower", lo, sg * s)):
            f_end = float(c.hz_of_nu(nu_end))
            xs, rs = _branch_over_x(f, r2, [f_end] if inside(f_end) else [],
                                    [0.0] if inside(f_end) else [])
            if xs.size == 0:
                continue
            uv = _state_uv(c, rs, c.nu_of_hz(xs), p)
            branches.append(Branch("nontrivial", name, "frequency_hz", xs,
                                   c.tip_mm(np.sqrt(rs)), _stability(c, uv, xs, a0)))
            rmax = max(rmax, float(np.sqrt(rs.max())))
        # the upper branch leaves the trivial state continuously (supercritical), the lower one
        # arrives at the other edge with the upper branch at lam r^2 = 2 s (subcritical: jump)
        f_sup, f_sub = float(c.hz_of_nu(-sg * s)), float(c.hz_of_nu(sg * s))
        if s > 0:
            bif = [(f_sup, "supercritical"), (f_sub, "subcritical")]
            jumps.append({"frequency_hz": f_sub, "from_mm": 0.0,
                          "to_mm": float(c.tip_mm(math.sqrt(2 * s / abs(c.lam)))),
                          "sweep": "down" if sg > 0 else "up"})
        else:
            bif = [(f_sup, "supercritical")]
    bb_r = np.linspace(0.0, max(rmax, float(c.modal_amplitude(1.0))), 101)
    return FrequencyResponse(
        mode=c.mode, a0_m_s2=a0, critical_a0_m_s2=a0c, coefficients=c,
        branches=tuple(branches), backbone_frequency_hz=c.hz_of_nu(c.lam * bb_r**2),
        backbone_tip_amplitude_mm=c.tip_mm(bb_r), saddle_nodes=(), bifurcations=tuple(bif),
        jumps=tuple(jumps))


# --- excitation response at fixed Omega ------------------------------------------------------

@doc
def excitation_response(rom: ReducedOrderModel, mode: int, frequency_hz: float,
                        a0_m_s2=None) -> ExcitationResponse:
    """Compute the steady states of `mode` against a0 at a fixed excitation frequency.

    Parameters
    ----------
    %(rom_mode)s
    frequency_hz : float
        Excitation frequency [Hz].
    a0_m_s2 : array_like, optional
        Axial amplitudes [m/s^2] (default: 0 .. 3 x the bifurcation a0, 301 points).

    Returns
    -------
    ExcitationResponse
        Branches (tip amplitude [mm], stability) over a0, the fold and the bifurcation a0.

    %(ex_resp)s
    >>> [branch.name for branch in resp.branches][:2]
    ['trivial', 'upper']
    """
    c = mode_coefficients(rom, mode)
    fz = _scalar("frequency", frequency_hz, positive=True)
    nu = float(c.nu_of_hz(fz))
    if c.parametric_gain == 0.0:
        raise FcrmInputError(f"mode {mode}: no parametric coupling (G_pp = 0)")
    a0_sn = float(c.a0_of_p(c.mu))
    a0_b = float(c.a0_of_p(math.hypot(c.mu, nu)))
    a = (np.linspace(0.0, 3.0 * a0_b, 301) if a0_m_s2 is None
         else np.unique(_finite_array("a0", a0_m_s2, nonneg=True)))
    inside = lambda x: bool(a[0] <= x <= a[-1])  # noqa: E731
    sgn_g = math.copysign(1.0, c.parametric_gain)
    at = np.unique(np.concatenate([a, [a0_b] if inside(a0_b) else []]))
    branches = [Branch("trivial", "trivial", "a0_m_s2", at, np.zeros_like(at),
                       _stability(c, np.zeros(at.shape + (2,)), fz, at))]
    sub = c.lam != 0.0 and nu * c.lam > 0
    character = "subcritical" if sub else "supercritical"
    saddle = None
    if c.lam != 0.0:
        p_grid = sgn_g * np.abs(c.p_of_a0(a))
        up, lo = _nontrivial_r2(c, np.full(a.shape, nu), p_grid)
        r2_sn = nu / c.lam
        ends = {"upper": ([a0_sn], [r2_sn]) if sub else ([a0_b], [0.0]),
                "lower": ([a0_sn, a0_b], [r2_sn, 0.0]) if sub else ([], [])}
        for name, r2 in (("upper", up), ("lower", lo)):
            xe, re_ = ends[name]
            keep = [k for k, x in enumerate(xe) if inside(x)]
            xs, rs = _branch_over_x(a, r2, [xe[k] for k in keep], [re_[k] for k in keep])
            if xs.size == 0:
                continue
            pp = sgn_g * np.abs(c.p_of_a0(xs))
            uv = _state_uv(c, rs, np.full(xs.shape, nu), pp)
            branches.append(Branch("nontrivial", name, "a0_m_s2", xs, c.tip_mm(np.sqrt(rs)),
                                   _stability(c, uv, fz, xs)))
        if sub:
            saddle = (a0_sn, float(c.tip_mm(math.sqrt(r2_sn))))
    return ExcitationResponse(mode=c.mode, frequency_hz=fz, coefficients=c,
                              branches=tuple(branches), saddle_node=saddle,
                              bifurcation_a0_m_s2=a0_b, character=character)


@doc
def steady_amplitude(rom: ReducedOrderModel, mode: int, frequency_hz: float, a0_m_s2: float
                     ) -> float:
    """Compute the steady tip amplitude [mm] of `mode` at an excitation frequency and a0.

    It is the largest *stable* steady state (the upper branch where it coexists with the
    stable trivial state, i.e. the state reached from a large initial deflection or a sweep
    that starts on the resonance); 0.0 where the trivial state is the only stable one; inf
    where no state is stable (linear mode, Lambda = 0, inside the tongue: unbounded growth).

    Parameters
    ----------
    %(rom_mode)s
    frequency_hz : float
        Excitation frequency [Hz].
    a0_m_s2 : float
        Axial amplitude [m/s^2].

    Returns
    -------
    float
        Tip amplitude [mm] (0.0, or inf when unbounded).

    %(ex_rom)s
    >>> print(f"{perturbation.steady_amplitude(rom, 1, 8.5, 20.0):.1f} mm")
    502.1 mm
    """
    c = mode_coefficients(rom, mode)
    fz = _scalar("frequency", frequency_hz, positive=True)
    a0 = _scalar("a0", a0_m_s2, nonneg=True)
    nu, p = float(c.nu_of_hz(fz)), float(c.p_of_a0(a0))
    best = -1.0
    if p != 0.0:
        up, lo = _nontrivial_r2(c, np.array([nu, nu]), p)
        for r2 in (up[0], lo[0]):
            if np.isfinite(r2) and r2 > 0:
                uv = _state_uv(c, np.array([r2]), np.array([nu]), np.array([p]))
                if _stability(c, uv, fz, a0)[0]:
                    best = max(best, float(c.tip_mm(math.sqrt(r2))))
    if best >= 0:
        return best
    if _stability(c, np.zeros((1, 2)), fz, a0)[0]:
        return 0.0
    return math.inf
