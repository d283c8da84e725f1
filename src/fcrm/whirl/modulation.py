"""Multiple scales for principal parametric resonance of one mode in both planes (docs/spatial.md,
"The one-to-one resonance").

Near Omega = 2 omega_k the in-plane and out-of-plane k-th modes are both parametrically
resonant (a one-to-one internal resonance when the section is square or nearly so). With
q_m = Re(A_m(t) e^{i nu t}), nu = Omega / 2, on the two resonant coordinates m = k (w) and
N + k (v), first-order multiple scales (equivalently, averaging over one period) give

    dA_m/dt = -i / (2 nu) H_m(A),
    H_m = (nu^2 - omega_m^2) A_m - 2 i zeta_m omega_m nu A_m + (a0 g_m / 2) conj(A_m) - N_m(A),

with N_m the e^{i nu t} harmonic of the cubic forces K3[q, q, q] + E[q, q, q''] + E[q, q', q']
(q'' -> -nu^2 q at this order), exact for trilinear forms:
Re(X e) Re(Y e) Re(Z e) -> Re(1/4 (X Y conj Z + X conj Y Z + conj X Y Z) e).
The error is of the next order: relative O(a0 g / omega^2, zeta, (tip amplitude / L)^2).
Fixed points A' = 0 are the periodic responses at Omega / 2; an eigenvalue lambda of the
slow flow's Jacobian is a Floquet exponent: multiplier ~ exp(lambda 2 pi / nu).
(Past 500 lines for its docstrings: every public method carries a checked Example.)
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from fcrm._docfill import docfill
from fcrm.config import Config
from fcrm.errors import FcrmInputError
from fcrm.whirl._laurent import nonplanar_starts
from fcrm.whirl.rom3d import build_spatial_rom, check_out_of_plane

KINDS = ("trivial", "planar_in", "planar_out", "nonplanar")
ZERO_AMPLITUDE = 1e-9  # |A| / (scale of the responses) below which a plane is at rest
NEWTON_TOL = 1e-12  # relative residual of a fixed point


# the setup the Examples share: the nearly square tube of docs/spatial.md and its equations;
# the parameters many methods share
_doc = docfill(near_square="""\
A nearly square aluminium tube (19.5 x 20 mm, L 0.8 m) driven axially at 40.2 Hz,
about twice its first frequencies (20.21 Hz in-plane, 19.80 Hz out-of-plane):

>>> import numpy as np
>>> from fcrm import load_config
>>> from fcrm.whirl import one_to_one
>>> cfg = load_config(overrides={"beam.section": "rect_tube", "beam.width": 0.0195,
...     "beam.height": 0.02, "beam.wall": 0.0015, "beam.length": 0.8,
...     "beam.material": "aluminium_6061", "payload.mass": 0.1, "damping.ratio": 0.003})
>>> eq = one_to_one(cfg)""", state="""\
state : numpy.ndarray
    (4,) real state (Re A_w, Im A_w, Re A_v, Im A_v) [m kg^0.5].""", f_a0="""\
frequency_hz : float
    Axial excitation frequency Omega / (2 pi) [Hz] (the response is at half of it).
a0_m_s2 : float
    Amplitude of the axial base acceleration [m/s^2].""")


def _harmonic(t: np.ndarray, x: np.ndarray, y: np.ndarray, z: np.ndarray) -> np.ndarray:
    """e^{i nu t} amplitude of T_mjkl x_j y_k z_l for x = Re(X e^{i nu t}) etc."""
    return 0.25 * (np.einsum("mjkl,j,k,l->m", t, x, y, np.conj(z))
                   + np.einsum("mjkl,j,k,l->m", t, x, np.conj(y), z)
                   + np.einsum("mjkl,j,k,l->m", t, np.conj(x), y, z))


@_doc
@dataclass(frozen=True, eq=False)
class ModulationEquations:
    """Slow flow of the k-th mode's principal parametric resonance in both planes (SI).

    Parameters
    ----------
    omega_rad_s : numpy.ndarray
        (2,) natural frequencies [rad/s] of the in-plane and out-of-plane k-th modes.
    zeta : numpy.ndarray
        (2,) their damping ratios [-].
    parametric : numpy.ndarray
        (2,) g_m [kg^0 m^-1]: the axial base acceleration's coefficient per unit modal mass.
    cubic, inertia : numpy.ndarray
        (2, 2, 2, 2) restrictions of the model's K3 and E to the two coordinates, per unit
        modal mass.
    tip_shape : numpy.ndarray
        (2,) tip deflection [m] per unit modal coordinate of each plane.
    mode : int
        The mode k (1-based).
    meta : dict, optional
        ``modes_per_plane`` (N of the model the coefficients come from) and ``isotropic``
        (True where both planes' stiffnesses are equal: a rotated orbit is a response too).

    Examples
    --------
    >>> from fcrm import load_config
    >>> from fcrm.whirl import one_to_one
    >>> cfg = load_config(overrides={"beam.section": "rect_tube", "beam.width": 0.02,
    ...     "beam.height": 0.02, "beam.wall": 0.0015})
    >>> eq = one_to_one(cfg)
    >>> eq.mode, eq.meta["isotropic"], eq.cubic.shape
    (1, True, (2, 2, 2, 2))
    """

    omega_rad_s: np.ndarray
    zeta: np.ndarray
    parametric: np.ndarray
    cubic: np.ndarray
    inertia: np.ndarray
    tip_shape: np.ndarray
    mode: int
    meta: dict = field(default_factory=dict)

    def residual(self, amplitudes: np.ndarray, frequency_hz: float, a0_m_s2: float
                 ) -> np.ndarray:
        """H(A) (2,) complex [m/s^2 kg^0.5]: zero at a periodic response at Omega / 2.

        Parameters
        ----------
        amplitudes : numpy.ndarray
            (2,) complex amplitudes (A_w, A_v) [m kg^0.5] of the two coordinates.
        %(f_a0)s

        Returns
        -------
        numpy.ndarray
            (2,) complex H_w, H_v [m/s^2 kg^0.5].

        Examples
        --------
        %(near_square)s
        >>> a = eq.planar_amplitudes(40.2, 300.0)[0]
        >>> bool(np.abs(eq.residual(np.array([a, 0.0]), 40.2, 300.0)).max() < 1e-9)
        True
        """
        a = np.asarray(amplitudes, dtype=complex)
        nu = np.pi * frequency_hz
        lin = self._linear(a, frequency_hz, a0_m_s2)
        iv = 1j * nu * a
        non = (_harmonic(self.cubic, a, a, a) - nu**2 * _harmonic(self.inertia, a, a, a)
               + _harmonic(self.inertia, a, iv, iv))
        return lin - non

    def coefficients(self, frequency_hz: float) -> np.ndarray:
        """The cubic coefficients c_m of the slow flow's nonlinear terms N_w and N_v.

        N_w = c_w0 abs(A_w)^2 A_w + c_w1 abs(A_v)^2 A_w + c_w2 A_v^2 conj(A_w), and N_v likewise
        with the planes swapped (the only cubic terms that are invariant under time shifts
        and under A_v -> -A_v, A_w -> -A_w).

        Parameters
        ----------
        frequency_hz : float
            Axial excitation frequency [Hz] (the inertia terms depend on it).

        Returns
        -------
        numpy.ndarray
            (2, 3) complex [kg^-1 s^-2]: row 0 c_w0, c_w1, c_w2; row 1 those of N_v.

        Examples
        --------
        %(near_square)s
        >>> eq.coefficients(40.2).shape
        (2, 3)
        """
        def n(a):
            return (self.residual(np.zeros(2), frequency_hz, 0.0)
                    - self.residual(np.asarray(a, dtype=complex), frequency_hz, 0.0)
                    + self._linear(np.asarray(a, dtype=complex), frequency_hz, 0.0))
        out = np.empty((2, 3), dtype=complex)
        for m in (0, 1):
            o = 1 - m
            e_m, both, quad = np.zeros(2, complex), np.ones(2, complex), np.ones(2, complex)
            e_m[m] = 1.0
            quad[o] = 1j
            c0, n1, n2 = n(e_m)[m], n(both)[m], n(quad)[m]
            out[m] = [c0, 0.5 * (n1 + n2) - c0, 0.5 * (n1 - n2)]
        return out

    def _linear(self, a: np.ndarray, frequency_hz: float, a0_m_s2: float) -> np.ndarray:
        nu = np.pi * frequency_hz
        w, z = self.omega_rad_s, self.zeta
        return ((nu**2 - w**2) * a - 2j * z * w * nu * a
                + 0.5 * a0_m_s2 * self.parametric * np.conj(a))

    def slow_flow(self, state: np.ndarray, frequency_hz: float, a0_m_s2: float) -> np.ndarray:
        """d/dt of the real state (Re A_w, Im A_w, Re A_v, Im A_v) [m kg^0.5 / s].

        Parameters
        ----------
        %(state, f_a0)s

        Returns
        -------
        numpy.ndarray
            (4,) its time derivative [m kg^0.5 / s].

        Examples
        --------
        %(near_square)s
        >>> float(np.abs(eq.slow_flow(np.zeros(4), 40.2, 300.0)).max())  # at rest it stays
        0.0
        """
        a = np.asarray(state[0::2]) + 1j * np.asarray(state[1::2])
        da = -0.5j / (np.pi * frequency_hz) * self.residual(a, frequency_hz, a0_m_s2)
        out = np.empty(4)
        out[0::2], out[1::2] = da.real, da.imag
        return out

    def jacobian(self, state: np.ndarray, frequency_hz: float, a0_m_s2: float,
                 scale: float) -> np.ndarray:
        """4 x 4 Jacobian of `slow_flow` [1/s].

        Central differences: exact for the cubic flow up to a relative (step / scale)^2 =
        1e-12.

        Parameters
        ----------
        %(state, f_a0)s
        scale : float
            Amplitude scale of the responses [m kg^0.5], > 0 (the step is 1e-6 of it).

        Returns
        -------
        numpy.ndarray
            (4, 4) [1/s].

        Examples
        --------
        %(near_square)s

        At rest the in-plane exponents are -zeta omega +- sqrt((a0 g / (4 nu))^2 - ((nu^2 -
        omega^2) / (2 nu))^2), nu = pi f (Mathieu's first tongue):

        >>> f, a0, nu = 40.2, 300.0, np.pi * 40.2
        >>> w, z, g = eq.omega_rad_s[0], eq.zeta[0], eq.parametric[0]
        >>> lam = -z * w + np.sqrt((a0 * g / (4 * nu))**2 - ((nu**2 - w**2) / (2 * nu))**2)
        >>> eig = np.linalg.eigvals(eq.jacobian(np.zeros(4), f, a0, 0.08)[:2, :2])
        >>> bool(np.isclose(eig.real.max(), lam, rtol=1e-6))
        True
        """
        h = 1e-6 * scale
        jac = np.empty((4, 4))
        for j in range(4):
            e = np.zeros(4)
            e[j] = h
            jac[:, j] = (self.slow_flow(state + e, frequency_hz, a0_m_s2)
                         - self.slow_flow(state - e, frequency_hz, a0_m_s2)) / (2 * h)
        return jac

    def planar_amplitudes(self, frequency_hz: float, a0_m_s2: float, plane: int = 0
                          ) -> list[complex]:
        """The nontrivial fixed points with the other plane at rest (closed form), A [m kg^0.5].

        (nu^2 - omega^2 - c abs(A)^2)^2 + (2 zeta omega nu)^2 = (a0 g / 2)^2, c = N(1).

        Parameters
        ----------
        %(f_a0)s
        plane : int, default 0
            0: the in-plane coordinate (w) responds, 1: the out-of-plane one (v).

        Returns
        -------
        list of complex
            The amplitudes A [m kg^0.5] (none below the damping's threshold a0 g / 2 = 2 zeta
            omega nu; one of each +-A pair).

        Examples
        --------
        %(near_square)s
        >>> a = eq.planar_amplitudes(40.2, 300.0)
        >>> len(a), f"{1e3 * abs(a[0] * eq.tip_shape[0]):.0f} mm"  # the tip's amplitude
        (1, '202 mm')
        >>> eq.planar_amplitudes(40.2, 100.0)  # below the threshold, 115.8 m/s^2
        []
        """
        nu = np.pi * frequency_hz
        w, z, g = self.omega_rad_s[plane], self.zeta[plane], self.parametric[plane]
        unit = np.zeros(2, dtype=complex)
        unit[plane] = 1.0
        c = float((self.residual(np.zeros(2), frequency_hz, 0.0)[plane]
                   - self.residual(unit, frequency_hz, 0.0)[plane]
                   + (nu**2 - w**2) - 2j * z * w * nu).real)
        p, d, gam = 0.5 * a0_m_s2 * abs(g), nu**2 - w**2, 2 * z * w * nu
        if p <= gam or c == 0.0:
            return []
        out = []
        for sign in (1.0, -1.0):
            x2 = (d + sign * np.sqrt(p * p - gam * gam)) / c
            if x2 > 0:
                r = np.sqrt(x2)
                e = -((d - c * x2) - 1j * gam) / (0.5 * a0_m_s2 * g)  # = e^{-2 i phase}
                out.append(r * np.exp(-0.5j * np.angle(e)))
        return out

    def fixed_points(self, frequency_hz: float, a0_m_s2: float) -> list[dict[str, Any]]:
        """Every fixed point found: the trivial one, the planar ones and the nonplanar ones.

        The planar ones of both planes come in closed form, the nonplanar ones from the roots
        of one polynomial (one of each +-A_w, +-A_v pair kept).

        Parameters
        ----------
        %(f_a0)s

        Returns
        -------
        list of dict
            ``kind`` (one of KINDS), ``amplitudes`` (2,) complex A [m kg^0.5],
            ``tip_amplitude_mm`` (2,) [mm] in-plane and out-of-plane, ``eigenvalues`` (4,)
            complex [1/s], ``stable`` (bool).

        Examples
        --------
        %(near_square)s
        >>> [p["kind"] for p in eq.fixed_points(40.2, 300.0)]
        ['trivial', 'planar_in', 'planar_out', 'planar_out', 'nonplanar']
        """
        pts = [np.zeros(2, dtype=complex)]
        for plane in (0, 1):
            for amp in self.planar_amplitudes(frequency_hz, a0_m_s2, plane):
                a = np.zeros(2, dtype=complex)
                a[plane] = amp
                pts.append(a)
        scale = max([np.abs(p).max() for p in pts] + [self._backbone_scale(frequency_hz)])
        for a in self._nonplanar(frequency_hz, a0_m_s2, scale):
            if not any(np.allclose(_canonical(a), _canonical(b), rtol=1e-6,
                                   atol=1e-6 * scale) for b in pts):
                pts.append(a)
        return [self._describe(a, frequency_hz, a0_m_s2, scale) for a in pts]

    def _backbone_scale(self, frequency_hz: float) -> float:
        nu = np.pi * frequency_hz
        unit = np.array([1.0, 0.0], dtype=complex)
        c = abs(self.residual(unit, frequency_hz, 0.0)[0]
                - (nu**2 - self.omega_rad_s[0] ** 2 - 2j * self.zeta[0] * self.omega_rad_s[0] * nu))
        return float(np.sqrt(max(abs(nu**2 - self.omega_rad_s[0] ** 2),
                                 2 * self.zeta[0] * self.omega_rad_s[0] * nu) / max(c, 1e-300)))

    def _nonplanar(self, f: float, a0: float, scale: float) -> list[np.ndarray]:
        """Nonplanar fixed points: the unit-circle roots of one Laurent polynomial
        (`_laurent.nonplanar_starts`: np.roots, none missed), polished by Newton."""
        if a0 <= 0.0:
            return []
        nu = np.pi * f
        w, z = self.omega_rad_s, self.zeta
        out = []
        for s0 in nonplanar_starts(nu**2 - w**2 - 2j * z * w * nu, self.coefficients(f),
                                   0.5 * a0 * self.parametric):
            a = self._newton(s0, f, a0, scale)
            if a is not None and np.all(np.abs(a) > ZERO_AMPLITUDE * scale):
                out.append(a)
        return out

    def _newton(self, s: np.ndarray, f: float, a0: float, scale: float) -> np.ndarray | None:
        ref = None
        for _ in range(60):
            r = self.slow_flow(s, f, a0)
            if ref is None:
                ref = max(float(np.linalg.norm(r)), 1e-300)
            jac = self.jacobian(s, f, a0, scale)
            try:
                step = np.linalg.solve(jac, r)
            except np.linalg.LinAlgError:
                return None
            if not np.all(np.isfinite(step)):
                return None
            s = s - step
            if np.linalg.norm(s) > 1e3 * scale:
                return None
            if np.linalg.norm(step) < NEWTON_TOL * max(np.linalg.norm(s), 1e-30 * scale):
                return s[0::2] + 1j * s[1::2]
        return None

    def _describe(self, a: np.ndarray, f: float, a0: float, scale: float) -> dict[str, Any]:
        state = np.empty(4)
        state[0::2], state[1::2] = a.real, a.imag
        lam = np.linalg.eigvals(self.jacobian(state, f, a0, scale))
        at_rest = np.abs(a) <= ZERO_AMPLITUDE * scale
        kind = KINDS[0] if at_rest.all() else KINDS[1] if at_rest[1] else KINDS[2] \
            if at_rest[0] else KINDS[3]
        return {"kind": kind, "amplitudes": a, "tip_amplitude_mm": 1e3 * np.abs(a * self.tip_shape),
                "eigenvalues": lam, "stable": bool(np.max(lam.real) < 0.0)}

    def whirl_exponent(self, frequency_hz: float, a0_m_s2: float) -> float | None:
        """Largest real part [1/s] of the out-of-plane eigenvalues at the in-plane response.

        The in-plane fixed point of the larger amplitude is taken; > 0 means it whirls.

        Parameters
        ----------
        %(f_a0)s

        Returns
        -------
        float or None
            The exponent [1/s] (None: no in-plane fixed point).

        Examples
        --------
        %(near_square)s
        >>> eq.whirl_exponent(40.2, 250.0) < 0 < eq.whirl_exponent(40.2, 300.0)
        True
        """
        amps = self.planar_amplitudes(frequency_hz, a0_m_s2, 0)
        if not amps:
            return None
        a = max(amps, key=abs)
        state = np.array([a.real, a.imag, 0.0, 0.0])
        jac = self.jacobian(state, frequency_hz, a0_m_s2, abs(a))
        lam = np.linalg.eigvals(jac[2:, 2:])
        if self.meta.get("isotropic"):
            # the rotated orbit: eigenvalue 0 by the symmetry about the arm's axis
            lam = np.delete(lam, np.argmin(np.abs(lam)))
        return float(np.max(lam.real))

    def onset_a0(self, frequency_hz: float, a0_max_m_s2: float, samples: int = 200
                 ) -> float | None:
        """Smallest a0 [m/s^2] up to a0_max at which the in-plane response whirls.

        Sampled on `samples` points above the damping's threshold, refined by Brent's method
        to 1e-9 relative.

        Parameters
        ----------
        frequency_hz : float
            Axial excitation frequency [Hz].
        a0_max_m_s2 : float
            Largest axial acceleration amplitude searched [m/s^2].
        samples : int, default 200
            Number of sampled amplitudes.

        Returns
        -------
        float or None
            The onset amplitude [m/s^2] (None: no whirl up to a0_max).

        Examples
        --------
        %(near_square)s
        >>> print(f"{eq.onset_a0(40.2, 400.0, samples=20):.1f} m/s^2")
        259.1 m/s^2
        """
        from scipy.optimize import brentq

        nu = np.pi * frequency_hz
        w, z, g = self.omega_rad_s[0], self.zeta[0], abs(self.parametric[0])
        edge = 4.0 * z * w * nu / g  # a0 g / 2 = 2 zeta w nu: no response below
        if not edge < a0_max_m_s2:
            return None
        grid = np.linspace(edge, a0_max_m_s2, samples + 1)[1:]

        def ex(a):
            e = self.whirl_exponent(frequency_hz, a)
            return -np.inf if e is None else e

        vals = [ex(a) for a in grid]
        for i, v in enumerate(vals):
            if v > 0:
                if i == 0:
                    return float(grid[0])
                return float(brentq(ex, grid[i - 1], grid[i], xtol=1e-9 * grid[i]))
        return None


def _canonical(a: np.ndarray) -> np.ndarray:
    """A with each component's sign fixed (the flow is symmetric under A_w -> -A_w and
    A_v -> -A_v)."""
    out = a.copy()
    for i, z in enumerate(a):
        flip = z.real < 0 if abs(z.real) > 1e-9 * abs(z) else z.imag < 0
        if flip:
            out[i] = -z
    return out


def one_to_one(config: Config, mode: int = 1, modes: int | None = 1) -> ModulationEquations:
    """The modulation equations of mode k's principal parametric resonance in both planes.

    Parameters
    ----------
    config : Config
        An arm the nonlinear model in both planes takes (`fcrm.whirl.check_isotropic`).
    mode : int
        The mode k, 1-based: the one resonant in both planes (Omega near 2 omega_k).
    modes : int, optional
        Modes per plane N of the model the coefficients come from (default 1: the same model
        `whirl_multipliers(..., modes=1)` integrates; the other modes enter only at the next
        order).

    Returns
    -------
    ModulationEquations
        The slow flow of the two resonant coordinates.

    Examples
    --------
    >>> from fcrm import load_config
    >>> from fcrm.whirl import one_to_one
    >>> cfg = load_config(overrides={"beam.section": "rect_tube", "beam.width": 0.02,
    ...     "beam.height": 0.02, "beam.wall": 0.0015, "payload.mass": 0.1})
    >>> eq = one_to_one(cfg)
    >>> f = eq.omega_rad_s[0] / 3.14159265
    >>> [p["kind"] for p in eq.fixed_points(f, 0.0)]
    ['trivial']
    """
    rom3 = build_spatial_rom(config, modes)
    check_out_of_plane(rom3)
    n = rom3.modes // 2
    if not 1 <= mode <= n:
        raise FcrmInputError(f"mode: must be 1 to {n}, the modes per plane (got {mode})")
    idx = np.array([mode - 1, n + mode - 1])
    m0 = np.diag(rom3.mass)[idx]
    ix = np.ix_(idx, idx, idx, idx)
    return ModulationEquations(
        omega_rad_s=rom3.natural_frequencies[idx], zeta=rom3.damping_ratios[idx],
        parametric=np.diag(rom3.parametric)[idx] / m0,
        cubic=rom3.cubic[ix] / m0[:, None, None, None],
        inertia=rom3.inertia[ix] / m0[:, None, None, None],
        tip_shape=np.array([rom3.tip_shape[idx[0]],
                            rom3.meta["out_of_plane_tip_shape"][idx[1]]]),
        mode=mode, meta={"modes_per_plane": n, "isotropic": abs(
            rom3.meta["out_of_plane_stiffness_ratio"] - 1.0) <= 1e-9})

