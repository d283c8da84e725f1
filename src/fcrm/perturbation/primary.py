"""Primary resonance Omega ~ omega_p to lateral base acceleration Ry'' = ay cos(Omega t).

Steady states of the averaged system (see _core), x = r^2, sig = Omega - omega, F = f ay/(2 m w):

    lam^2 x^3 - 2 sig lam x^2 + (sig^2 + mu^2) x - F^2 = 0        (the cubic in r^2)

All its real roots are positive (the left side is < 0 for x <= 0); there are one or three.
Folds (saddle nodes) in frequency are the real roots sig of the cubic's discriminant, a
quartic in sig; the fold amplitude is the double root.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.polynomial import Polynomial as Poly

from fcrm.errors import FcrmInputError
from fcrm.perturbation._core import (
    TWO_PI,
    ModeCoefficients,
    is_stable,
    mode_coefficients,
    primary_jacobian,
)
from fcrm.perturbation._export import JsonAlias, backbone_response_dict, branches_dataset, doc
from fcrm.perturbation.parametric import Branch, _finite_array, _scalar
from fcrm.rom_types import ReducedOrderModel


def _cubic_roots(c: ModeCoefficients, sig: float, F: float) -> np.ndarray:
    """Distinct positive real roots x [q^2] of the cubic, ascending."""
    lam, mu = c.lam, c.mu
    if lam == 0.0:
        return np.array([F * F / (sig * sig + mu * mu)])
    roots = np.roots([lam * lam, -2 * sig * lam, sig * sig + mu * mu, -F * F])
    scale = max(np.abs(roots).max(), 1e-300)
    # polish: Newton steps on the cubic remove the np.roots error near double roots
    real = np.sort(roots[np.abs(roots.imag) <= 1e-7 * scale].real)
    out = []
    for x in real:
        for _ in range(3):
            g = x * (mu * mu + (sig - lam * x) ** 2) - F * F
            dg = 3 * lam * lam * x * x - 4 * sig * lam * x + sig * sig + mu * mu
            if dg == 0:
                break
            x = x - g / dg
        if x > 0 and (not out or abs(x - out[-1]) > 1e-9 * scale):
            out.append(x)
    return np.array(out)


def _folds(c: ModeCoefficients, F: float) -> list[tuple[float, float]]:
    """(sig [rad/s], x [q^2]) of the saddle nodes: discriminant of the cubic in x vanishes."""
    lam, mu = c.lam, c.mu
    if lam == 0.0 or F == 0.0:
        return []
    s = Poly([0.0, 1.0])
    a, b, cc, d = Poly([lam * lam]), -2 * lam * s, s * s + mu * mu, Poly([-F * F])
    disc = 18 * a * b * cc * d - 4 * b**3 * d + b * b * cc * cc - 4 * a * cc**3 - 27 * a * a * d * d
    disc = disc.trim(tol=0)
    out = []
    for r in disc.roots():
        if abs(r.imag) > 1e-8 * (abs(r.real) + mu):
            continue
        sig = float(r.real)
        # double root of the cubic = root of its derivative with the smallest residual
        cand = np.roots([3 * lam * lam, -4 * sig * lam, sig * sig + mu * mu])
        cand = cand[np.abs(cand.imag) <= 1e-8 * np.abs(cand).max()].real
        if cand.size == 0:
            continue
        res = np.abs(cand * (mu * mu + (sig - lam * cand) ** 2) - F * F)
        x = float(cand[np.argmin(res)])
        if x > 0:
            out.append((sig, x))
    return sorted(out)


def _uv(c: ModeCoefficients, x: np.ndarray, sig: np.ndarray, F: float) -> np.ndarray:
    d = sig - c.lam * x
    den = c.mu**2 + d * d
    return np.stack([d * F / den, -c.mu * F / den], axis=-1)


@dataclass(frozen=True)
@doc
class PrimaryResponse(JsonAlias):
    """Duffing-type response of `mode` to a lateral base acceleration over frequency.

    Lateral base acceleration lateral_m_s2 [m/s^2] over excitation frequency [Hz].
    branches: nontrivial segments between folds ("upper", "middle", "lower", or "response"
    without folds); backbone frequency [Hz] f_NL vs tip amplitude [mm];
    saddle_nodes (frequency_hz, tip_amplitude_mm); peak (frequency_hz, tip_amplitude_mm).

    Parameters
    ----------
    mode : int
        Mode number p, 1-based.
    lateral_m_s2 : float
        Lateral base acceleration amplitude [m/s^2].
    coefficients : ModeCoefficients
        The mode's averaged-equation coefficients.
    peak : tuple of float
        (frequency_hz [Hz], tip_amplitude_mm [mm]) of the largest response.
    branches : tuple of Branch
        Nontrivial segments between folds over excitation frequency [Hz].
    backbone_frequency_hz, backbone_tip_amplitude_mm : numpy.ndarray
        Backbone f_NL [Hz] vs tip amplitude [mm].
    saddle_nodes : tuple
        Folds (frequency_hz [Hz], tip_amplitude_mm [mm]).

    %(ex_primary)s
    >>> w, z = rom.natural_frequencies[0], rom.damping_ratios[0]
    >>> linear_mm = 1e3 * abs(rom.tip_shape[0] * rom.forcing[0]) * 0.5 / (2 * z * w * w)
    >>> bool(abs(resp.peak[1] / linear_mm - 1) < 5e-3)  # small amplitude: the linear peak
    True
    """

    mode: int
    lateral_m_s2: float
    coefficients: ModeCoefficients
    peak: tuple[float, float]
    branches: tuple[Branch, ...]
    backbone_frequency_hz: np.ndarray
    backbone_tip_amplitude_mm: np.ndarray
    saddle_nodes: tuple[tuple[float, float], ...]

    def to_xarray(self) -> Any:
        """Return the branches (over ``point``) and the backbone as an xarray Dataset.

        Returns
        -------
        xarray.Dataset
            Tip amplitudes [mm] over frequency_hz [Hz]; lateral_m_s2 [m/s^2] in the attrs.

        %(ex_primary)s
        >>> resp.to_xarray().attrs["lateral_m_s2"]
        0.5
        """
        return branches_dataset(
            self.branches, {"mode": self.mode, "lateral_m_s2": self.lateral_m_s2},
            (self.backbone_frequency_hz, self.backbone_tip_amplitude_mm))

    def plot(self, ax: Any = None, color: str | None = None, label: str | None = None,
             ymax_mm: float | None = None) -> Any:
        """Draw the Duffing curve: stable branches solid, unstable dashed, backbone, folds.

        %(plot_doc_ymax)s

        %(ex_primary)s
        >>> ax = resp.plot(color="k", label="ay = 0.5 m/s^2")
        """
        from fcrm.plots.perturbation import draw_frequency_response

        return draw_frequency_response(self, ax, color, label, ymax_mm)

    def to_dict(self) -> dict:
        """Return branches, backbone, saddle nodes and peak as a JSON-ready dict.

        Returns
        -------
        dict
            SI values; tip amplitudes in mm.

        %(ex_primary)s
        >>> isinstance(resp.to_dict(), dict)
        True
        """
        return {"mode": self.mode, "lateral_m_s2": self.lateral_m_s2,
                **backbone_response_dict(self),
                "peak": {"frequency_hz": self.peak[0], "tip_amplitude_mm": self.peak[1]}}


@doc
def default_primary_range(c: ModeCoefficients, lateral_m_s2: float) -> tuple[float, float]:
    """Choose the frequency window [Hz] around f_p: ten damping half-widths and the peak.

    Parameters
    ----------
    %(mode_c)s
    lateral_m_s2 : float
        Lateral base acceleration amplitude [m/s^2].

    Returns
    -------
    tuple of float
        (lowest, highest) excitation frequency [Hz].

    %(ex_primary)s
    >>> lo, hi = perturbation.default_primary_range(resp.coefficients, 0.5)
    >>> print(f"{lo:.3f} .. {hi:.3f} Hz")
    3.771 .. 4.610 Hz
    """
    F = abs(c.forcing_gain * lateral_m_s2) / (2 * c.omega)
    shift = c.lam * (F / c.mu) ** 2 if c.mu > 0 else 0.0
    w = 10.0 * c.mu
    lo, hi = c.omega - w + min(0.0, 1.3 * shift), c.omega + w + max(0.0, 1.3 * shift)
    return max(lo, 0.05 * c.omega) / TWO_PI, hi / TWO_PI


@doc
def primary_resonance(rom: ReducedOrderModel, mode: int, lateral_amplitude_m_s2: float,
                      frequencies_hz=None) -> PrimaryResponse:
    """Compute the steady states of the averaged primary-resonance system over frequency.

    Excitation frequencies [Hz] at a lateral base acceleration amplitude [m/s^2]; stability
    from the Jacobian eigenvalues.

    Parameters
    ----------
    %(rom_mode)s
    lateral_amplitude_m_s2 : float
        Lateral base acceleration amplitude [m/s^2], > 0.
    frequencies_hz : array_like, optional
        Excitation frequencies [Hz] (default: `default_primary_range`, 401 points).

    Returns
    -------
    PrimaryResponse
        Branches (tip amplitude [mm], stability), backbone, saddle nodes and the peak
        (frequency [Hz], tip amplitude [mm]).

    Examples
    --------
    >>> import fcrm
    >>> from fcrm import perturbation
    >>> rom = fcrm.build_rom(fcrm.load_config(overrides={"payload.mass": 0.05}))
    >>> peak_hz, peak_mm = perturbation.primary_resonance(rom, 1, 0.2).peak
    """
    c = mode_coefficients(rom, mode)
    ay = _scalar("lateral", lateral_amplitude_m_s2, positive=True)
    if c.mu <= 0:
        raise FcrmInputError(f"mode {mode}: primary resonance needs damping > 0")
    if frequencies_hz is None:
        lo, hi = default_primary_range(c, ay)
        f = np.linspace(lo, hi, 401)
    else:
        f = np.unique(_finite_array("frequencies", frequencies_hz, positive=True))
    F = c.forcing_gain * ay / (2 * c.omega)
    Fa = abs(F)
    if Fa == 0.0:
        raise FcrmInputError(f"mode {mode}: no lateral coupling (f_p = 0)")
    sig_grid = TWO_PI * f - c.omega
    inside = lambda s: bool(sig_grid[0] <= s <= sig_grid[-1])  # noqa: E731
    folds = [fd for fd in _folds(c, Fa) if inside(fd[0])]
    x_peak = (Fa / c.mu) ** 2
    pts = [(s, x) for s in sig_grid for x in _cubic_roots(c, s, Fa)]
    pts += folds
    if inside(c.lam * x_peak):
        pts.append((c.lam * x_peak, x_peak))
    sig = np.array([q[0] for q in pts])
    x = np.array([q[1] for q in pts])
    # order along the curve: below the backbone (sig < lam x) by rising x, then above it by
    # falling x; the curve is a graph sig(x) on each side, so this ordering is complete.
    d = sig - c.lam * x
    below = d < 0
    order = np.concatenate([np.flatnonzero(below)[np.argsort(x[below])],
                            np.flatnonzero(~below)[np.argsort(-x[~below])]])
    sig, x = sig[order], x[order]
    uv = _uv(c, x, sig, F)
    jac = primary_jacobian(c, uv, (sig + c.omega) / TWO_PI)
    stab = is_stable(jac, c.mu + np.abs(jac).max())
    # split at the folds (each segment is a graph over frequency)
    cut = [0]
    for sf, xf in folds:
        k = int(np.argmin(np.abs(sig - sf) + np.abs(x - xf) * abs(c.lam)))
        cut.append(k)
    cut = sorted(set(cut)) + [len(sig) - 1]
    segs = [(cut[i], cut[i + 1]) for i in range(len(cut) - 1) if cut[i + 1] > cut[i]] or \
        [(0, len(sig) - 1)]
    names = ["response"] if len(segs) == 1 else []
    if len(segs) > 1:
        # along the arc: end segment with the peak = upper, the other end = lower
        top = int(np.argmax([x[a:b + 1].max() for a, b in segs]))
        names = ["middle"] * len(segs)
        names[top] = "upper"
        names[len(segs) - 1 - top] = "lower"
    branches = []
    for (a, b), name in zip(segs, names, strict=True):
        fs = (sig[a:b + 1] + c.omega) / TWO_PI
        o = np.argsort(fs, kind="stable")
        branches.append(Branch("nontrivial", name, "frequency_hz", fs[o],
                               c.tip_mm(np.sqrt(x[a:b + 1]))[o], stab[a:b + 1][o]))
    bb_x = np.linspace(0.0, x_peak, 101)
    return PrimaryResponse(
        mode=c.mode, lateral_m_s2=ay, coefficients=c, branches=tuple(branches),
        backbone_frequency_hz=(c.omega + c.lam * bb_x) / TWO_PI,
        backbone_tip_amplitude_mm=c.tip_mm(np.sqrt(bb_x)),
        saddle_nodes=tuple(((s + c.omega) / TWO_PI, float(c.tip_mm(math.sqrt(xx))))
                           for s, xx in folds),
        peak=(float((c.omega + c.lam * x_peak) / TWO_PI), float(c.tip_mm(math.sqrt(x_peak)))))
