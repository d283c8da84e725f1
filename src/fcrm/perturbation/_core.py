"""Single-mode coefficients and the first-order averaged equations (derivation:
docs/perturbation.md).

Mode p of the ROM, diagonal terms only (m = M0_pp, c = C_pp, k = K_pp, g = G_pp, f = f_p,
k3 = K3_pppp, e = E_pppp), physical time t [s], modal amplitude q [m kg^0.5]:

    m q'' + c q' + k q - Rx''(t) g q + Ry''(t) f + k3 q^3 + e (q^2 q'' + q q'^2) = 0

With omega^2 = k/m, mu = zeta omega = c/(2m), Lambda = (3 k3 - 2 omega^2 e)/m and
lam = Lambda/(8 omega), first-order multiple scales gives

  parametric, Rx'' = a0 cos(Omega t), q = u cos(Omega t/2) + v sin(Omega t/2):
      u' = -mu u + ( p - nu + lam r^2) v,   v' = -mu v + ( p + nu - lam r^2) u,
      nu = Omega/2 - omega, p = g a0/(4 m omega), r^2 = u^2 + v^2;
  primary, Ry'' = ay cos(Omega t), q = u cos(Omega t) + v sin(Omega t):
      u' = -mu u + (lam r^2 - sig) v,        v' = -mu v + (sig - lam r^2) u - F,
      sig = Omega - omega, F = f ay/(2 m omega).

No bookkeeping parameter appears: every coefficient is a physical rate [1/s] or [1/(s q^2)].
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from fcrm.errors import FcrmInputError, as_written
from fcrm.perturbation._export import JsonAlias, doc
from fcrm.rom_types import ReducedOrderModel
from fcrm.statics import effective_backbone, expand_about_equilibrium, static_state

TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
@doc
class ModeCoefficients(JsonAlias):
    """Averaged-equation coefficients of one mode (1-based index `mode`), SI units.

    Returned by `mode_coefficients`; q denotes the modal amplitude unit [m kg^0.5].

    Parameters
    ----------
    mode : int
        Mode number, 1-based.
    omega : float
        Natural frequency [rad/s].
    frequency_hz : float
        Natural frequency [Hz].
    zeta : float
        Damping ratio [-].
    mass : float
        M0_pp [kg-equivalent of the modal normalisation].
    parametric_gain : float
        Parametric gain g_p = L G_pp/M0_pp [-] (q'' + ... - (Rx''/L) g_p q = 0).
    forcing_gain : float
        Forcing gain f_p/M0_pp [kg^-0.5].
    cubic : float
        K3_pppp/M0_pp [1/(s^2 q^2)].
    inertia : float
        E_pppp/M0_pp [1/q^2].
    nonlinear_coefficient : float
        Lambda = 3 cubic - 2 omega^2 inertia [1/(s^2 q^2)].
    kappa : float
        Backbone coefficient [-]: omega_NL = omega (1 + kappa (w_tip/L)^2).
    tip_shape : float
        ``|phi_p(L)|`` [m/q].
    length : float
        Arm length L [m].
    character : str
        "hardening", "softening" or "linear".
    coupling : float
        Largest relative off-diagonal entry of M0 and K in row p [-] (0 for exact modes).

    Attributes
    ----------
    mu : float
        Modal decay rate zeta omega [1/s].
    lam : float
        Lambda / (8 omega) [rad/s per q^2].

    %(ex_c)s
    >>> print(f"f = {c.frequency_hz:.3f} Hz, kappa = {c.kappa:.4f}, {c.character}")
    f = 4.190 Hz, kappa = 0.0229, hardening
    """

    mode: int
    omega: float
    frequency_hz: float
    zeta: float
    mass: float
    parametric_gain: float
    forcing_gain: float
    cubic: float
    inertia: float
    nonlinear_coefficient: float
    kappa: float
    tip_shape: float
    length: float
    character: str
    coupling: float

    @property
    def mu(self) -> float:
        """Modal decay rate zeta omega [1/s].

        %(ex_c)s
        >>> print(f"{c.mu:.4f} 1/s")
        0.2632 1/s
        """
        return self.zeta * self.omega

    @property
    def lam(self) -> float:
        """Frequency shift per squared modal amplitude Lambda/(8 omega) [rad/s per q^2].

        %(ex_c)s
        >>> print(f"{c.lam:.2f} rad/s per (m^2 kg)")
        49.30 rad/s per (m^2 kg)
        """
        return self.nonlinear_coefficient / (8.0 * self.omega)

    def p_of_a0(self, a0_m_s2: float | np.ndarray) -> float | np.ndarray:
        """Compute the parametric rate p = g_p a0 / (4 L omega).

        Parameters
        ----------
        a0_m_s2 : float or numpy.ndarray
            Axial base acceleration amplitude [m/s^2].

        Returns
        -------
        float or numpy.ndarray
            The parametric coefficient p [1/s].

        %(ex_c)s
        >>> print(f"{c.p_of_a0(25.0):.4f} 1/s")
        0.7854 1/s
        """
        return self.parametric_gain * np.asarray(a0_m_s2, float) / (4.0 * self.length * self.omega)

    def a0_of_p(self, p: float | np.ndarray) -> float | np.ndarray:
        """Invert `p_of_a0` (``|g_p|`` used: the sign of g_p only shifts the response phase).

        Parameters
        ----------
        p : float or numpy.ndarray
            Parametric rate [1/s].

        Returns
        -------
        float or numpy.ndarray
            Axial amplitude a0 [m/s^2].

        %(ex_c)s
        >>> print(f"{c.a0_of_p(c.p_of_a0(25.0)):.6f} m/s^2")
        25.000000 m/s^2
        """
        return 4.0 * self.length * self.omega * np.asarray(p, float) / abs(self.parametric_gain)

    def tip_mm(self, r: float | np.ndarray) -> float | np.ndarray:
        """Convert a modal amplitude to the tip deflection amplitude.

        Parameters
        ----------
        r : float or numpy.ndarray
            Modal amplitude [m kg^0.5].

        Returns
        -------
        float or numpy.ndarray
            Tip deflection amplitude [mm].

        %(ex_c)s
        >>> print(f"{c.tip_mm(0.01):.2f} mm")
        36.19 mm
        """
        return 1e3 * self.tip_shape * np.asarray(r, float)

    def modal_amplitude(self, tip_mm: float | np.ndarray) -> float | np.ndarray:
        """Convert a tip amplitude to the modal amplitude (inverse of `tip_mm`).

        Parameters
        ----------
        tip_mm : float or numpy.ndarray
            Tip deflection amplitude [mm].

        Returns
        -------
        float or numpy.ndarray
            Modal amplitude [m kg^0.5].

        %(ex_c)s
        >>> print(f"{c.modal_amplitude(c.tip_mm(0.01)):.4f} m kg^0.5")
        0.0100 m kg^0.5
        """
        return np.asarray(tip_mm, float) / (1e3 * self.tip_shape)

    def nu_of_hz(self, frequency_hz: float | np.ndarray) -> float | np.ndarray:
        """Compute the parametric detuning nu = Omega/2 - omega.

        Parameters
        ----------
        frequency_hz : float or numpy.ndarray
            Excitation frequency Omega / (2 pi) [Hz].

        Returns
        -------
        float or numpy.ndarray
            The detuning nu [rad/s].

        %(ex_c)s
        >>> print(f"{c.nu_of_hz(2 * c.frequency_hz + 1.0):.4f} rad/s")  # 1 Hz above 2 f1: pi
        3.1416 rad/s
        """
        return 0.5 * TWO_PI * np.asarray(frequency_hz, float) - self.omega

    def hz_of_nu(self, nu: float | np.ndarray) -> float | np.ndarray:
        """Convert a parametric detuning to the excitation frequency (inverse of `nu_of_hz`).

        Parameters
        ----------
        nu : float or numpy.ndarray
            Detuning [rad/s].

        Returns
        -------
        float or numpy.ndarray
            Excitation frequency [Hz].

        %(ex_c)s
        >>> print(f"{c.hz_of_nu(0.0):.3f} Hz")  # twice the natural frequency
        8.379 Hz
        """
        return 2.0 * (self.omega + np.asarray(nu, float)) / TWO_PI

    def to_dict(self) -> dict:
        """Return the coefficients as a JSON-ready dict (the fields plus ``mu_1_s``).

        Returns
        -------
        dict
            The fields in SI units and ``mu_1_s`` [1/s].

        %(ex_c)s
        >>> c.to_dict()["character"]
        'hardening'
        """
        d = asdict(self)
        d["mu_1_s"] = self.mu
        return d

    def to_xarray(self) -> Any:
        """Return the coefficients as an xarray Dataset of scalars.

        Returns
        -------
        xarray.Dataset
            One scalar variable per coefficient, units in each variable's attrs.

        %(ex_c)s
        >>> c.to_xarray()["omega"].attrs["units"]
        'rad/s'
        """
        import xarray as xr

        units = {"omega": "rad/s", "frequency_hz": "Hz", "zeta": "1", "mass": "1",
                 "parametric_gain": "1", "forcing_gain": "kg^-0.5", "cubic": "1/(s^2 q^2)",
                 "inertia": "1/q^2", "nonlinear_coefficient": "1/(s^2 q^2)", "kappa": "1",
                 "tip_shape": "m/q", "length": "m", "coupling": "1"}
        return xr.Dataset({k: ((), getattr(self, k), {"units": u}) for k, u in units.items()},
                          attrs={"mode": self.mode, "character": self.character})

    def plot(self, ax: Any = None, color: str | None = None, label: str | None = None) -> Any:
        """Plot the backbone f_NL = f_p (1 + kappa (w_tip/L)^2) [Hz] vs tip amplitude [mm].

        Drawn up to the cubic model's 0.2 L.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw on; a new figure when None.
        color : str, optional
            Line colour.
        label : str, optional
            Legend label (default "mode p backbone").

        %(returns_axes)s

        %(ex_c)s
        >>> ax = c.plot()
        """
        from fcrm.plots._axes import axes

        ax = axes(ax)
        w = np.linspace(0.0, 0.2 * self.length, 101)
        ax.plot(self.frequency_hz * (1.0 + self.kappa * (w / self.length) ** 2), 1e3 * w,
                color=color, ls="-.", label=label or f"mode {self.mode} backbone")
        ax.set_xlabel("free-vibration frequency f_NL [Hz]")
        ax.set_ylabel("tip amplitude [mm]")
        return ax


def check_mode(rom: ReducedOrderModel, mode: int) -> int:
    """Zero-based index of the 1-based `mode`, or FcrmInputError."""
    if isinstance(mode, bool) or not isinstance(mode, int | np.integer):
        raise FcrmInputError(f"mode: must be an integer (got {as_written(mode)})")
    if not 1 <= int(mode) <= rom.modes:
        raise FcrmInputError(f"mode: must be between 1 and {rom.modes} (got {mode})")
    return int(mode) - 1


@doc
def mode_coefficients(rom: ReducedOrderModel, mode: int) -> ModeCoefficients:
    """Single-mode averaged-equation coefficients of `mode` (1 = fundamental) of `rom`.

    Uses the diagonal terms only; `coupling` reports the largest relative off-diagonal entry of
    M0 and K in row p (0 for exact modes), i.e. how good that single-mode reduction is.
    A model built under gravity is taken about its static equilibrium (M(q0), Kt) and its
    nonlinear_coefficient is the effective one with the sag's quadratic terms.

    Parameters
    ----------
    rom : ReducedOrderModel
        The N-mode model (`fcrm.rom.build_rom`).
    mode : int
        Mode number, 1-based, in [1, N].

    Returns
    -------
    ModeCoefficients
        Frequency omega [rad/s], zeta [-], gains, nonlinear coefficients, kappa [-], tip
        shape [m/q].

    %(ex_c)s
    >>> print(f"2 f1 = {2 * c.frequency_hz:.3f} Hz, p/a0 = {c.p_of_a0(1.0):.4f} 1/s per m/s^2")
    2 f1 = 8.379 Hz, p/a0 = 0.0314 1/s per m/s^2
    """
    i = check_mode(rom, mode)
    mass, stiffness, kappa_eff = rom.mass, rom.stiffness, None
    static = static_state(rom)
    if static is not None:
        # built under gravity: about its static equilibrium, with the quadratic terms of
        # the sag condensed into an effective backbone coefficient (fcrm.statics.backbone)
        (ax, ay), _ = static
        sag = expand_about_equilibrium(rom, ax, ay)
        mass, stiffness = sag.mass, sag.stiffness
        kappa_eff = effective_backbone(sag, int(mode)).backbone_coefficient
    m = float(mass[i, i])
    k = float(stiffness[i, i])
    if not (m > 0 and k > 0):
        raise FcrmInputError(f"mode {mode}: M0_pp and K_pp must be positive")
    omega = math.sqrt(k / m)
    zeta = float(rom.damping[i, i]) / (2.0 * math.sqrt(k * m))
    L = float(rom.length)
    cubic = float(rom.cubic[i, i, i, i]) / m
    inertia = float(rom.inertia[i, i, i, i]) / m
    lam_big = 3.0 * cubic - 2.0 * omega**2 * inertia
    phi = abs(float(rom.tip_shape[i]))
    if phi == 0.0:
        raise FcrmInputError(f"mode {mode}: tip_shape is zero, tip amplitude undefined")
    if kappa_eff is not None:
        lam_big = kappa_eff * 8.0 * omega**2 * phi**2 / L**2
    kappa = lam_big * L**2 / (8.0 * omega**2 * phi**2)
    tol = 1e-12 * (abs(3.0 * cubic) + abs(2.0 * omega**2 * inertia))
    character = "hardening" if lam_big > tol else "softening" if lam_big < -tol else "linear"
    off_m = np.delete(np.abs(mass[i]), i)
    off_k = np.delete(np.abs(stiffness[i]), i)
    coupling = float(max(off_m.max(initial=0.0) / m, off_k.max(initial=0.0) / k))
    return ModeCoefficients(
        mode=int(mode), omega=omega, frequency_hz=omega / TWO_PI, zeta=zeta, mass=m,
        parametric_gain=L * float(rom.parametric[i, i]) / m,
        forcing_gain=float(rom.forcing[i]) / m, cubic=cubic, inertia=inertia,
        nonlinear_coefficient=lam_big, kappa=kappa, tip_shape=phi, length=L,
        character=character, coupling=coupling)


# --- averaged equations (parametric, Cartesian), vectorised over leading axes --------------

@doc
def averaged_rhs(c: ModeCoefficients, uv: np.ndarray, frequency_hz: float | np.ndarray,
                 a0_m_s2: float | np.ndarray) -> np.ndarray:
    """Evaluate the right side (u', v') of the averaged parametric system.

    q(t) = u cos(Omega t/2) + v sin(Omega t/2), Rx'' = a0 cos(Omega t), Omega = 2 pi f.

    %(averaged_params)s

    Returns
    -------
    numpy.ndarray
        (..., 2) rates (u', v') [m kg^0.5 / s].

    %(ex_c)s
    >>> perturbation.averaged_rhs(c, [0.0, 0.0], 8.38, 25.0).tolist()  # the trivial solution
    [0.0, 0.0]
    """
    uv = np.asarray(uv, float)
    u, v = uv[..., 0], uv[..., 1]
    nu, p = c.nu_of_hz(frequency_hz), c.p_of_a0(a0_m_s2)
    r2 = u * u + v * v
    return np.stack([-c.mu * u + (p - nu + c.lam * r2) * v,
                     -c.mu * v + (p + nu - c.lam * r2) * u], axis=-1)


@doc
def averaged_jacobian(c: ModeCoefficients, uv: np.ndarray, frequency_hz: float | np.ndarray,
                      a0_m_s2: float | np.ndarray) -> np.ndarray:
    """Evaluate the Jacobian d(u', v')/d(u, v) of `averaged_rhs`.

    %(averaged_params)s

    Returns
    -------
    numpy.ndarray
        (..., 2, 2) Jacobian [1/s].

    Examples
    --------
    >>> import numpy as np
    %(c)s
    >>> j = perturbation.averaged_jacobian(c, [0.0, 0.0], 2 * c.frequency_hz, 25.0)
    >>> growth = np.linalg.eigvals(j).real.max()  # -mu + p at exact resonance
    >>> bool(np.isclose(growth, c.p_of_a0(25.0) - c.mu))
    True
    """
    uv = np.asarray(uv, float)
    u, v = uv[..., 0], uv[..., 1]
    nu, p = c.nu_of_hz(frequency_hz), c.p_of_a0(a0_m_s2)
    r2, lam = u * u + v * v, c.lam
    j = np.empty(np.broadcast(u, nu, p).shape + (2, 2))
    j[..., 0, 0] = -c.mu + 2 * lam * u * v
    j[..., 0, 1] = p - nu + lam * r2 + 2 * lam * v * v
    j[..., 1, 0] = p + nu - lam * r2 - 2 * lam * u * u
    j[..., 1, 1] = -c.mu - 2 * lam * u * v
    return j


@doc
def averaged_rhs_polar(c: ModeCoefficients, a: float | np.ndarray, gamma: float | np.ndarray,
                       frequency_hz: float | np.ndarray, a0_m_s2: float | np.ndarray
                       ) -> tuple[np.ndarray, np.ndarray]:
    """Evaluate the polar form (a', gamma') of the averaged parametric system.

    With q = a cos(Omega t/2 - gamma/2): a' = -mu a + p a sin(gamma),
    a gamma' = 2 nu a + 2 p a cos(gamma) - 2 lam a^3.

    Parameters
    ----------
    %(mode_c)s
    a : float or numpy.ndarray
        Amplitude [m kg^0.5].
    gamma : float or numpy.ndarray
        Phase [rad].
    %(f_a0)s

    Returns
    -------
    da : numpy.ndarray
        The amplitude rate a' [m kg^0.5 / s].
    dgamma : numpy.ndarray
        The phase rate gamma' [rad/s].

    %(ex_c)s
    >>> da, dg = perturbation.averaged_rhs_polar(c, 0.0, 0.0, 2 * c.frequency_hz, 25.0)
    >>> print(f"{float(dg):.4f} rad/s")  # 2 p at a = 0, nu = 0
    1.5707 rad/s
    """
    a, gamma = np.asarray(a, float), np.asarray(gamma, float)
    nu, p = c.nu_of_hz(frequency_hz), c.p_of_a0(a0_m_s2)
    da = -c.mu * a + p * a * np.sin(gamma)
    dg = 2 * nu + 2 * p * np.cos(gamma) - 2 * c.lam * a * a
    return da, dg


@doc
def primary_rhs(c: ModeCoefficients, uv: np.ndarray, frequency_hz: float | np.ndarray,
                lateral_m_s2: float | np.ndarray) -> np.ndarray:
    """Evaluate the averaged primary-resonance system (u', v').

    q = u cos(Omega t) + v sin(Omega t), Ry'' = ay cos(Omega t) [m/s^2], Omega = 2 pi f.

    Parameters
    ----------
    %(cuv)s
    %(f)s
    lateral_m_s2 : float or numpy.ndarray
        Lateral base acceleration amplitude ay [m/s^2].

    Returns
    -------
    numpy.ndarray
        (..., 2) rates (u', v') [m kg^0.5 / s].

    %(ex_c)s
    >>> du, dv = perturbation.primary_rhs(c, [0.0, 0.0], c.frequency_hz, 0.5)
    >>> bool(dv == -c.forcing_gain * 0.5 / (2 * c.omega))  # at rest: pure forcing F
    True
    """
    uv = np.asarray(uv, float)
    u, v = uv[..., 0], uv[..., 1]
    sig = TWO_PI * np.asarray(frequency_hz, float) - c.omega
    F = c.forcing_gain * np.asarray(lateral_m_s2, float) / (2 * c.omega)
    r2 = u * u + v * v
    return np.stack([-c.mu * u + (c.lam * r2 - sig) * v,
                     -c.mu * v + (sig - c.lam * r2) * u - F], axis=-1)


@doc
def primary_jacobian(c: ModeCoefficients, uv: np.ndarray, frequency_hz: float | np.ndarray
                     ) -> np.ndarray:
    """Evaluate the Jacobian of `primary_rhs` (independent of the forcing).

    Parameters
    ----------
    %(cuv)s
    %(f)s

    Returns
    -------
    numpy.ndarray
        (..., 2, 2) Jacobian [1/s].

    %(ex_c)s
    >>> j = perturbation.primary_jacobian(c, [0.0, 0.0], c.frequency_hz)
    >>> bool(j[0, 0] == -c.mu)
    True
    """
    uv = np.asarray(uv, float)
    u, v = uv[..., 0], uv[..., 1]
    sig = TWO_PI * np.asarray(frequency_hz, float) - c.omega
    r2, lam = u * u + v * v, c.lam
    j = np.empty(np.broadcast(u, sig).shape + (2, 2))
    j[..., 0, 0] = -c.mu + 2 * lam * u * v
    j[..., 0, 1] = lam * r2 - sig + 2 * lam * v * v
    j[..., 1, 0] = sig - lam * r2 - 2 * lam * u * u
    j[..., 1, 1] = -c.mu - 2 * lam * u * v
    return j


def is_stable(jac: np.ndarray, scale: float) -> np.ndarray:
    """Stable where every eigenvalue of jac (..., 2, 2) has real part <= 1e-9 * scale [1/s]
    (marginal points, e.g. exact bifurcations, count as stable)."""
    jac = np.asarray(jac, float)
    if jac.size == 0:
        return np.zeros(jac.shape[:-2], bool)
    ev = np.linalg.eigvals(jac)
    return ev.real.max(axis=-1) <= 1e-9 * scale
