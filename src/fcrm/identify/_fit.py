"""The payload fit: m_t (J_t, EI) to measured natural frequencies (`identify_payload`)."""

from __future__ import annotations

import warnings
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from scipy.optimize import least_squares

from fcrm._docfill import docfill
from fcrm.config import Config
from fcrm.errors import FcrmInputError
from fcrm.identify._verdict import PayloadVerdict, payload_verdict
from fcrm.modal import modal_analysis

_doc = docfill(fit=(
    ">>> from fcrm.identify import Identification\n"
    ">>> fit = Identification(mass=0.0843, rotary_inertia=0.0, bending_stiffness=1.125,\n"
    "...                      measured_hz=(3.479,), model_hz=(3.479,), residuals=(0.0,),\n"
    '...                      fitted=("mass",))'))


@dataclass(frozen=True)
@_doc
class Identification:
    """Fitted payload mass [kg], rotary inertia [kg m^2], EI [N m^2]; per-mode residuals.

    Returned by `identify_payload`.

    Parameters
    ----------
    mass : float
        Fitted (or fixed) payload mass m_t [kg].
    rotary_inertia : float
        Payload rotary inertia J_t [kg m^2] (the config's value unless fitted).
    bending_stiffness : float
        EI [N m^2] (the config's value unless fitted).
    measured_hz : tuple of float
        Measured natural frequencies of modes 1, 2, ... [Hz].
    model_hz : tuple of float
        The fitted model's natural frequencies [Hz].
    residuals : tuple of float
        Relative residuals (model - measured) / measured [-].
    fitted : tuple of str
        Names of the fitted parameters ("mass", "rotary_inertia", "bending_stiffness").
    sd : dict, optional
        Standard deviations [kg, kg m^2, N m^2] propagated from the frequency SDs (None: no
        SDs given).
    chi2 : float, optional
        Chi-square sum ((model - measured) / sd)^2 [-] (None: no SDs given).
    frequency_sd_hz : tuple of float, optional
        The measured frequencies' SDs [Hz] (None: none given).
    verdict : PayloadVerdict, optional
        Whether the arm explains the modes (`payload_verdict`; None: not judged, the payload
        stands). Where it does not, `to_dict` reports ``"payload": None`` with the reason.
    free : int, optional
        Fitted parameters not held at a bound (None: all of `fitted`).

    Examples
    --------
    >>> from fcrm import load_config
    >>> from fcrm.identify import identify_payload
    >>> fit = identify_payload(load_config(), [3.479])
    >>> print(f"m_t = {fit.mass:.4f} kg")
    m_t = 0.0843 kg
    """

    mass: float
    rotary_inertia: float
    bending_stiffness: float
    measured_hz: tuple[float, ...]
    model_hz: tuple[float, ...]
    residuals: tuple[float, ...]  # relative (model - measured) / measured
    fitted: tuple[str, ...]
    # standard deviations [kg, kg m^2, N m^2] propagated from the frequency SDs (None: no SDs)
    sd: dict[str, float] | None = None
    chi2: float | None = None  # sum ((model - measured) / sd)^2
    frequency_sd_hz: tuple[float, ...] | None = None
    verdict: PayloadVerdict | None = None
    free: int | None = None

    @property
    def explained(self) -> bool:
        """True where the payload stands (the arm explains the modes, or no verdict).

        Examples
        --------
        >>> from fcrm import load_config
        >>> from fcrm.identify import identify_payload
        >>> identify_payload(load_config(), [3.479, 33.199, 103.314]).explained
        True
        """
        return self.verdict is None or self.verdict.explained

    def to_xarray(self) -> Any:
        """Return the fit as an xarray Dataset.

        Returns
        -------
        xarray.Dataset
            Over ``mode``: measured and model frequencies [Hz], relative residuals [-]; the
            fitted parameters [SI] in the attrs.

        %(ex_fit)s
        >>> fit.to_xarray().attrs["mass_kg"]
        0.0843
        """
        import xarray as xr

        mode = np.arange(1, len(self.measured_hz) + 1)
        return xr.Dataset(
            {"measured_hz": ("mode", np.asarray(self.measured_hz, float), {"units": "Hz"}),
             "model_hz": ("mode", np.asarray(self.model_hz, float), {"units": "Hz"}),
             "residual": ("mode", np.asarray(self.residuals, float), {"units": "1"})},
            coords={"mode": mode},
            attrs={"mass_kg": self.mass, "rotary_inertia_kg_m2": self.rotary_inertia,
                   "bending_stiffness_n_m2": self.bending_stiffness,
                   "fitted": list(self.fitted), "payload_explained": int(self.explained)})

    def plot(self, ax: Any = None) -> Any:
        """Plot measured vs fitted natural frequency [Hz] per mode.

        %(plot_ax)s

        %(ex_fit)s
        >>> ax = fit.plot()
        """
        from fcrm.plots._axes import axes

        ax = axes(ax)
        mode = np.arange(1, len(self.measured_hz) + 1)
        ax.plot(mode, self.measured_hz, "o", mfc="none", label="measured")
        label = (f"model, m_t = {self.mass:.4g} kg" if self.explained
                 else "model (does not explain the modes)")
        ax.plot(mode, self.model_hz, "x", label=label)
        ax.set_yscale("log")
        ax.set_xlabel("mode")
        ax.set_ylabel("natural frequency [Hz]")
        ax.legend(fontsize=8)
        return ax

    def to_dict(self) -> dict:
        """Return the fit as a JSON-ready dict (the keys of `fcrm identify --json`).

        Returns
        -------
        dict
            ``payload`` (mass [kg], rotary_inertia [kg m^2], SDs; None where the arm does not
            explain the modes), ``payload_reason`` (why not; None where it does),
            ``payload_fit`` (`PayloadVerdict.to_dict`, None without a verdict),
            ``bending_stiffness_n_m2``, ``fitted``, ``measured_hz``, ``model_hz``,
            ``residuals``, ``rms_relative_residual``.

        %(ex_fit)s
        >>> fit.to_dict()["payload"]
        {'mass': 0.0843, 'rotary_inertia': 0.0}
        """
        payload = {"mass": self.mass, "rotary_inertia": self.rotary_inertia}
        out: dict = {}
        if self.sd is not None:
            payload["mass_sd"] = self.sd.get("mass", 0.0)
            payload["rotary_inertia_sd"] = self.sd.get("rotary_inertia", 0.0)
            out = {"bending_stiffness_sd_n_m2": self.sd.get("bending_stiffness", 0.0),
                   "chi2": self.chi2}
        return {"payload": payload if self.explained else None,
                "payload_reason": None if self.explained else self.verdict.reason,
                "payload_fit": None if self.verdict is None else self.verdict.to_dict(),
                "bending_stiffness_n_m2": self.bending_stiffness, **out,
                "fitted": list(self.fitted), "measured_hz": list(self.measured_hz),
                "model_hz": list(self.model_hz), "residuals": list(self.residuals),
                "rms_relative_residual": float(np.sqrt(np.mean(np.square(self.residuals))))}

    def to_json_dict(self) -> dict:
        """Return `to_dict` (deprecated alias).

        Returns
        -------
        dict
            As `to_dict`.

        %(ex_fit)s
        >>> import warnings
        >>> with warnings.catch_warnings(record=True) as caught:
        ...     warnings.simplefilter("always")
        ...     old = fit.to_json_dict()
        >>> old == fit.to_dict(), caught[0].category.__name__
        (True, 'DeprecationWarning')
        """
        warnings.warn("to_json_dict() is deprecated, use to_dict()", DeprecationWarning,
                      stacklevel=2)
        return self.to_dict()


def identify_payload(config: Config, frequencies_hz: list[float], rotary_inertia: bool = False,
                     stiffness: bool = False, frequency_sd_hz: list[float] | None = None
                     ) -> Identification:
    """Fit the payload mass (optionally J_t and/or EI) to measured natural frequencies.

    A least-squares fit of m_t [kg] (J_t [kg m^2], EI [N m^2]) to the first
    len(frequencies_hz) natural frequencies [Hz].

    Without `frequency_sd_hz` the residuals are relative, (model - measured) / measured.
    With it (one SD [Hz] per frequency) they are weighted, (model - measured) / sd, and the
    parameters' SDs follow from the fit's Jacobian, (J^T J)^-1, scaled by chi^2 / dof when
    the misfit exceeds the SDs (dof = frequencies - unknowns > 0).

    Parameters
    ----------
    config : Config
        The arm whose payload (and optionally rotary inertia, bending stiffness) is fitted.
    frequencies_hz : list of float
        Measured natural frequencies of modes 1, 2, ... [Hz], strictly increasing.
    rotary_inertia : bool
        Fit the payload's rotary inertia J_t [kg m^2] too.
    stiffness : bool
        Fit the bending stiffness EI [N m^2] too.
    frequency_sd_hz : list of float, optional
        One standard deviation [Hz] per frequency (weighted fit with parameter SDs).

    Returns
    -------
    Identification
        The fitted mass [kg] (rotary inertia, EI), per-mode residuals and SDs, and the
        `PayloadVerdict` (`payload_verdict` with its defaults): whether the arm explains the
        modes, so that the payload stands.

    Examples
    --------
    >>> import fcrm
    >>> from fcrm.identify import identify_payload
    >>> fit = identify_payload(fcrm.load_config(), [3.479, 33.199, 103.314])
    >>> print(f"m_t = {fit.mass:.4f} kg")
    m_t = 0.0843 kg
    """
    f = np.asarray(frequencies_hz, dtype=float)
    if f.size == 0 or not np.all(np.isfinite(f)) or np.any(f <= 0):
        raise FcrmInputError("frequencies_hz: need positive finite values [Hz]")
    if np.any(np.diff(f) <= 0):
        raise FcrmInputError("frequencies_hz: must be strictly increasing (modes 1, 2, ...)")
    names = ["mass"] + (["rotary_inertia"] if rotary_inertia else []) \
        + (["bending_stiffness"] if stiffness else [])
    if len(names) > f.size:
        raise FcrmInputError(f"frequencies_hz: {len(names)} unknowns need at least "
                             f"{len(names)} frequencies")
    b = config.beam
    ml, ei0 = b.mass_per_length * b.length, b.bending_stiffness
    scales = {"mass": ml, "rotary_inertia": ml * b.length**2, "bending_stiffness": ei0}

    def model(p: np.ndarray) -> np.ndarray:
        vals = dict(zip(names, p * np.array([scales[n] for n in names]), strict=True))
        over = {"payload.mass": vals["mass"],
                "payload.rotary_inertia": vals.get("rotary_inertia",
                                                   config.payload.rotary_inertia)}
        cfg = config.with_overrides(over)
        res = modal_analysis(cfg, f.size)
        ratio = vals.get("bending_stiffness", ei0) / ei0
        return res.frequencies_hz * np.sqrt(ratio)

    if frequency_sd_hz is not None:
        sd = np.asarray(frequency_sd_hz, dtype=float)
        if sd.shape != f.shape or not np.all(np.isfinite(sd)) or np.any(sd <= 0):
            raise FcrmInputError("frequency_sd_hz: need one positive finite SD [Hz] per "
                                 "frequency")
        weight = 1.0 / sd
    else:
        weight = 1.0 / f

    def resid(p: np.ndarray) -> np.ndarray:
        return (model(p) - f) * weight

    x0 = np.array([config.payload.mass / ml + 0.1] + [0.01] * rotary_inertia + [1.0] * stiffness)
    lo = np.zeros(len(names))
    if stiffness:
        lo[names.index("bending_stiffness")] = 1e-3
    best = None
    for start in (x0, x0 * 5 + 0.5):
        sol = least_squares(resid, start, bounds=(lo, np.inf), xtol=1e-12, ftol=1e-12)
        if best is None or sol.cost < best.cost:
            best = sol
    vals = dict(zip(names, best.x * np.array([scales[n] for n in names]), strict=True))
    fm = model(best.x)
    sds, chi2 = None, None
    if frequency_sd_hz is not None:
        chi2 = float(np.sum(best.fun**2))
        dof = f.size - len(names)
        cov = np.linalg.pinv(best.jac.T @ best.jac) * (max(1.0, chi2 / dof) if dof > 0 else 1.0)
        sds = {n: float(np.sqrt(max(cov[i, i], 0.0)) * scales[n]) for i, n in enumerate(names)}
    # a parameter held at its bound (a payload of 0 where the modes ask for less) is not free
    free = int(np.sum(best.x > lo + 1e-9))
    fit = Identification(
        mass=float(vals["mass"]),
        rotary_inertia=float(vals.get("rotary_inertia", config.payload.rotary_inertia)),
        bending_stiffness=float(vals.get("bending_stiffness", ei0)),
        measured_hz=tuple(f.tolist()), model_hz=tuple(fm.tolist()),
        residuals=tuple((fm / f - 1).tolist()), fitted=tuple(names), sd=sds, chi2=chi2,
        frequency_sd_hz=None if frequency_sd_hz is None else tuple(sd.tolist()), free=free)
    return replace(fit, verdict=payload_verdict(config, fit))


