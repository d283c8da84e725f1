"""Whether an arm explains measured modes, so that a fitted payload stands (`payload_verdict`).

The fit's residuals are tested against the frequency SDs widened by a model-error floor
(`MODEL_ERROR`: the Euler-Bernoulli arm is not exact), and the payload against a plausible
range."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from scipy.special import chdtrc, ndtr

from fcrm._docfill import docfill
from fcrm.config import Config
from fcrm.errors import FcrmInputError

if TYPE_CHECKING:
    from fcrm.identify._fit import Identification

#: relative model error [-] allowed beside each measured frequency SD: the Euler-Bernoulli arm
#: with a point payload is not exact (clamp compliance, shear, sensor mass; it reproduces the
#: paper's published bare-arm frequencies to 0.24 %)
MODEL_ERROR = 0.005
#: the arm explains the modes unless a misfit this unlikely or less (chi-square p-value of the
#: residuals, and Bonferroni p-value of the worst z-score) would arise from the SDs alone
P_VALUE_MIN = 1e-3
#: heaviest plausible payload [-], in multiples of the arm's own mass rho A L
MAX_MASS_RATIO = 50.0
#: a payload whose SD exceeds both its value and this fraction of the arm's mass [-] is not
#: determined by the modes
UNDETERMINED_MASS_FRACTION = 0.1
#: a fitted EI this many times above (or below) the config's is no longer the arm described
MAX_STIFFNESS_RATIO = 10.0


def describe_arm(config: Config) -> tuple[str, bool]:
    """The arm a payload fit assumes, in one phrase, and whether it is the built-in paper arm.

    Parameters
    ----------
    config : Config
        The arm.

    Returns
    -------
    tuple of (str, bool)
        ``"the built-in paper arm (L 0.4 m, ...)"`` or ``"the configured arm (...)"``: length
        [m], section (width x thickness [mm] where given; A [m^2], I [m^4]), E [Pa], density
        [kg/m^3] and mass [kg]; True where the beam is the built-in one.

    Examples
    --------
    >>> from fcrm import load_config
    >>> from fcrm.identify import describe_arm
    >>> text, builtin = describe_arm(load_config())
    >>> builtin, text.startswith("the built-in paper arm (L 0.4 m")
    (True, True)
    """
    b = config.beam
    ref = type(b)()
    props = ("length", "density", "youngs_modulus", "section_area", "section_second_moment")
    builtin = all(np.isclose(getattr(b, k), getattr(ref, k), rtol=1e-9, atol=0.0)
                  for k in props)
    width, thickness = getattr(b, "width", None), getattr(b, "thickness", None)
    section = (f"{1e3 * width:.4g} x {1e3 * thickness:.4g} mm, " if width and thickness
               else "")
    text = (f"L {b.length:.4g} m, {section}A {_sci(b.section_area)} m^2, "
            f"I {_sci(b.section_second_moment)} m^4, E {b.youngs_modulus / 1e9:.4g} GPa, "
            f"rho {b.density:.4g} kg/m^3, arm mass {b.mass_per_length * b.length:.3g} kg")
    return (f"the built-in paper arm ({text})" if builtin else f"the configured arm ({text})",
            builtin)


def _sci(v: float) -> str:
    """A small number as a person writes it: 1.35e-4, not 0.000135 or np.float64(...)."""
    return np.format_float_scientific(float(v), precision=4, trim="-", exp_digits=1)


def _p(v: float) -> str:
    return "p < 1e-300" if v < 1e-300 else f"p = {v:.2g}"


# the setup the Examples of PayloadVerdict's properties share: a verdict built by hand
_doc = docfill(verdict="""\
>>> from fcrm.identify import PayloadVerdict
>>> v = PayloadVerdict(explained=True, reason=None, arm="an arm", builtin_arm=False,
...                    z_scores=(0.5, -2.0), chi2=4.25, dof=1, p_value=0.04,
...                    model_error=0.005)""")


@_doc
@dataclass(frozen=True)
class PayloadVerdict:
    """Whether the arm explains the measured modes, and so whether the fitted payload stands.

    Returned by `payload_verdict` (and attached to `Identification.verdict`).

    Parameters
    ----------
    explained : bool
        True: the residuals are within the SDs (and the model-error floor) and the payload is
        plausible; the payload is reported. False: `reason` says why not.
    reason : str or None
        One line: why the payload is not reported (None where explained).
    arm : str
        The arm the fit assumed (`describe_arm`).
    builtin_arm : bool
        True where that arm is the built-in paper arm.
    z_scores : tuple of float
        (model - measured) / sqrt(sd^2 + (model_error measured)^2) per mode [-].
    chi2 : float
        Sum of the squared z-scores [-].
    dof : int
        Degrees of freedom: modes minus the fitted parameters not held at a bound (>= 0).
    p_value : float or None
        Chi-square probability of a misfit at least this large [-] (None: dof = 0).
    model_error : float
        The relative model-error floor used [-].
    sds_given : bool
        False where the fit had no frequency SDs: the z-scores are against the floor alone.

    Examples
    --------
    >>> from fcrm import load_config
    >>> from fcrm.identify import identify_payload
    >>> fit = identify_payload(load_config(), [42.9, 58.3], frequency_sd_hz=[0.3, 0.4])
    >>> fit.verdict.explained, fit.to_dict()["payload"]
    (False, None)
    """

    explained: bool
    reason: str | None
    arm: str
    builtin_arm: bool
    z_scores: tuple[float, ...]
    chi2: float
    dof: int
    p_value: float | None
    model_error: float
    sds_given: bool = True

    @property
    def against(self) -> str:
        """What the z-scores are measured against, in words.

        Examples
        --------
        %(verdict)s
        >>> v.against
        'the SDs and a 0.5 % model error'
        """
        floor = f"a {100 * self.model_error:.2g} % model error"
        return f"the SDs and {floor}" if self.sds_given else f"{floor} (no SDs given)"

    @property
    def chi2_per_dof(self) -> float | None:
        """The chi2 / dof [-] (None where dof = 0).

        Examples
        --------
        %(verdict)s
        >>> v.chi2_per_dof  # 0.5^2 + 2^2 over one degree of freedom
        4.25
        """
        return self.chi2 / self.dof if self.dof > 0 else None

    @property
    def worst_mode(self) -> int:
        """The mode (1-based) of the largest absolute z-score.

        Examples
        --------
        %(verdict)s
        >>> v.worst_mode
        2
        """
        return int(np.argmax(np.abs(self.z_scores))) + 1

    @property
    def worst_z(self) -> float:
        """The z-score of `worst_mode` [-].

        Examples
        --------
        %(verdict)s
        >>> v.worst_z
        -2.0
        """
        return float(self.z_scores[self.worst_mode - 1])

    def summary(self) -> str:
        """One line: the arm assumed and how well it explains the modes.

        Returns
        -------
        str
            ``"<arm>: chi2/dof ..., worst z ... (mode k) ...: explains the modes"`` (or
            ``: does not explain the modes`` and the reason's gist).

        Examples
        --------
        >>> from fcrm import load_config
        >>> from fcrm.identify import identify_payload
        >>> fit = identify_payload(load_config(), [3.479, 33.199, 103.314])
        >>> text = fit.verdict.summary()
        >>> text.startswith("the built-in paper arm"), text.endswith("explains the modes")
        (True, True)
        """
        per = ("chi2/dof n/a (as many unknowns as modes)" if self.dof == 0 else
               f"chi2/dof {self.chi2_per_dof:.3g} ({_p(self.p_value)})")
        return (f"{self.arm}: {per}, worst z {self.worst_z:+.3g} (mode {self.worst_mode}) "
                f"against {self.against}: "
                + ("explains the modes" if self.explained else "does not explain the modes"
                   if "does not explain" in (self.reason or "") else "implausible payload"))

    def to_dict(self) -> dict:
        """Return the verdict as a JSON-ready dict (``payload_fit`` of `fcrm identify --json`).

        Returns
        -------
        dict
            ``explained``, ``reason``, ``arm``, ``builtin_arm``, ``z_scores``, ``chi2``,
            ``dof``, ``chi2_per_dof``, ``p_value``, ``worst_z``, ``worst_mode``,
            ``model_error``, ``sds_given``.

        Examples
        --------
        >>> from fcrm import load_config
        >>> from fcrm.identify import identify_payload
        >>> d = identify_payload(load_config(), [3.479, 33.199, 103.314]).verdict.to_dict()
        >>> d["explained"], d["builtin_arm"], d["worst_mode"] in (1, 2, 3)
        (True, True, True)
        """
        return {"explained": self.explained, "reason": self.reason, "arm": self.arm,
                "builtin_arm": self.builtin_arm, "z_scores": list(self.z_scores),
                "chi2": self.chi2, "dof": self.dof, "chi2_per_dof": self.chi2_per_dof,
                "p_value": self.p_value, "worst_z": self.worst_z,
                "worst_mode": self.worst_mode, "model_error": self.model_error,
                "sds_given": self.sds_given}


def payload_verdict(config: Config, fit: Identification, *, model_error: float = MODEL_ERROR,
                    p_value_min: float = P_VALUE_MIN, max_mass_ratio: float = MAX_MASS_RATIO
                    ) -> PayloadVerdict:
    """Whether `config`'s arm explains the measured modes of `fit`, so the payload stands.

    Each mode's z-score is (model - measured) / sqrt(sd^2 + (model_error measured)^2), with
    sd the measured frequency's SD [Hz] (0 where none was given): the SDs widened by a
    relative model-error floor, since the Euler-Bernoulli arm is not exact. The arm does not
    explain the modes where a misfit this large would arise from those SDs with probability
    below `p_value_min`: the chi-square p-value of sum z^2 on dof = modes - free parameters,
    or the Bonferroni p-value of the worst abs(z) (n x two-sided normal tail). The payload is
    implausible where it exceeds `max_mass_ratio` times the arm's mass rho A L [kg], where its
    SD exceeds both its value and `UNDETERMINED_MASS_FRACTION` of the arm's mass, or where a
    fitted EI lies more than `MAX_STIFFNESS_RATIO` times off the config's.

    Parameters
    ----------
    config : Config
        The arm the fit assumed (`describe_arm` names it).
    fit : Identification
        A payload fit (`identify_payload`).
    model_error : float
        Relative model-error floor [-] (default `MODEL_ERROR`, 0.5 %).
    p_value_min : float
        Smallest p-value of a misfit the arm still explains [-] (default 1e-3).
    max_mass_ratio : float
        Heaviest plausible payload in multiples of the arm's mass [-] (default 50).

    Returns
    -------
    PayloadVerdict
        `explained`, the `reason` where not, the arm, z-scores, chi2, dof and p-value.

    Examples
    --------
    >>> from fcrm import load_config
    >>> from fcrm.identify import identify_payload, payload_verdict
    >>> cfg = load_config()
    >>> fit = identify_payload(cfg, [4.190, 34.28, 104.5], frequency_sd_hz=[0.01, 0.05, 0.2])
    >>> v = payload_verdict(cfg, fit)
    >>> v.explained, round(fit.mass, 3)
    (True, 0.05)
    >>> printer = identify_payload(cfg, [42.9, 58.3], frequency_sd_hz=[0.3, 0.4])
    >>> print(printer.verdict.reason)  # doctest: +ELLIPSIS
    the built-in paper arm does not explain the measured modes: chi2/dof ...
    """
    for name, v in (("model_error", model_error), ("p_value_min", p_value_min),
                    ("max_mass_ratio", max_mass_ratio)):
        if not (np.isfinite(v) and v >= 0):
            raise FcrmInputError(f"{name}: must be a finite number >= 0 (got {v})")
    arm, builtin = describe_arm(config)
    name = "the built-in paper arm" if builtin else "the configured arm"
    sds_given = fit.frequency_sd_hz is not None
    floor = f"a {100 * model_error:.2g} % model error"
    against = f"the SDs and {floor}" if sds_given else f"{floor} (no SDs given)"
    f = np.asarray(fit.measured_hz, float)
    sd = np.zeros_like(f) if fit.frequency_sd_hz is None else np.asarray(fit.frequency_sd_hz)
    scale = np.sqrt(sd**2 + (model_error * f) ** 2)
    scale = np.where(scale > 0, scale, 1e-12 * f)
    z = (np.asarray(fit.model_hz, float) - f) / scale
    chi2 = float(np.sum(z**2))
    free = len(fit.fitted) if fit.free is None else fit.free
    dof = max(f.size - free, 0)
    p = float(chdtrc(dof, chi2)) if dof > 0 else None
    worst = float(np.max(np.abs(z)))
    p_worst = min(1.0, f.size * 2.0 * float(ndtr(-worst)))
    k = int(np.argmax(np.abs(z))) + 1
    arm_mass = config.beam.mass_per_length * config.beam.length
    m_sd = (fit.sd or {}).get("mass")
    reason = None
    if (p is not None and p < p_value_min) or p_worst < p_value_min:
        per = (f"chi2/dof {chi2 / dof:.3g} ({_p(p)})" if dof > 0
               else "as many unknowns as modes")
        reason = (f"{name} does not explain the measured modes: {per}, worst z "
                  f"{float(z[k - 1]):+.3g} at mode {k} ({f[k - 1]:.4g} Hz measured, "
                  f"{fit.model_hz[k - 1]:.4g} Hz model) against {against}")
    elif fit.mass > max_mass_ratio * arm_mass:
        reason = (f"payload {fit.mass:.3g} kg is more than {max_mass_ratio:.3g} times the "
                  f"mass of {name} ({arm_mass:.3g} kg): not a plausible payload")
    elif m_sd is not None and m_sd > fit.mass and m_sd > UNDETERMINED_MASS_FRACTION * arm_mass:
        reason = (f"the measured modes do not determine the payload on {name}: "
                  f"{fit.mass:.3g} ± {m_sd:.2g} kg")
    elif "bending_stiffness" in fit.fitted:
        ratio = fit.bending_stiffness / config.beam.bending_stiffness
        if not 1 / MAX_STIFFNESS_RATIO <= ratio <= MAX_STIFFNESS_RATIO:
            reason = (f"the fitted EI is {ratio:.3g} times that of {name}: the modes are not "
                      f"of this arm")
    return PayloadVerdict(explained=reason is None, reason=reason, arm=arm,
                          builtin_arm=builtin, z_scores=tuple(z.tolist()), chi2=chi2, dof=dof,
                          p_value=p, model_error=float(model_error), sds_given=sds_given)
