"""The whole arm (`Config`), its error type and the dotted-key overrides it validates.

Overrides (``{"payload.mass": 0.05}``) are applied to a plain dict of the sections and the
result validated again, so a file, ``--set`` and `Config.with_overrides` share one path.
"""

from __future__ import annotations

import math
from typing import Any

from pydantic import ValidationError, model_validator

from fcrm.config._beam import DIRECT, MATERIAL_KEYS, _keys
from fcrm.config._geometry import ALL_DIMENSIONS, DIMENSIONS
from fcrm.config._sections import (
    Beam,
    Damping,
    Drive,
    Excitation,
    Gravity,
    Model,
    Payload,
    _Frozen,
)
from fcrm.errors import FcrmInputError


class ConfigError(FcrmInputError):
    """Bad configuration input; the message is one line naming the key and the constraint.

    Examples
    --------
    >>> from fcrm.config import ConfigError, load_config
    >>> try:
    ...     load_config(overrides={"payload.mass": -1.0})
    ... except ConfigError as exc:
    ...     print(str(exc).split(":")[0])
    payload.mass
    """


class Config(_Frozen):
    """One arm: beam, payload, damping, base excitation, model options, drive, gravity.

    Parameters
    ----------
    beam : Beam
        The arm's geometry and material [SI].
    payload : Payload
        Tip payload [kg, kg m^2].
    damping : Damping
        Modal damping [-].
    excitation : Excitation
        Harmonic base acceleration [m/s^2, Hz].
    model : Model
        Reduced-order model options.
    drive : Drive
        Screw drive [m/rev, m/s].
    gravity : Gravity
        Gravity in the arm's frame [m/s^2].

    Attributes
    ----------
    mass_ratio : float
        m_t / (rho A L) [-].
    inertia_ratio : float
        J_t / (rho A L^3) [-].

    Examples
    --------
    >>> from fcrm import load_config
    >>> cfg = load_config(overrides={"payload.mass": 0.05})
    >>> print(f"m_bar = {cfg.mass_ratio:.4f}")
    m_bar = 0.4561
    """

    beam: Beam = Beam()
    payload: Payload = Payload()
    damping: Damping = Damping()
    excitation: Excitation = Excitation()
    model: Model = Model()
    drive: Drive = Drive()
    gravity: Gravity = Gravity()

    @model_validator(mode="after")
    def _spatial(self) -> Config:
        p, length = self.payload, self.beam.length
        if math.hypot(p.offset_y, p.offset_z) > length:
            key = "offset_y" if abs(p.offset_y) >= abs(p.offset_z) else "offset_z"
            raise ValueError(f"payload.{key}: the payload's centre of mass lies "
                             f"{math.hypot(p.offset_y, p.offset_z):g} m from the tip's axis, "
                             f"more than the arm's length beam.length = {length:g} m")
        if self.model.planes == 2 and self.beam.shape is None:
            raise ValueError("model.planes: 2 needs a section shape (beam.section and its "
                             "dimensions); beam.area and beam.second_moment give neither the "
                             "out-of-plane bending stiffness nor the torsion constant")
        return self

    @property
    def mass_ratio(self) -> float:
        """Payload ratio m_bar = m_t / (rho A L) of the paper [-].

        Examples
        --------
        >>> from fcrm import load_config
        >>> print(f"{load_config(overrides={'payload.mass': 0.1}).mass_ratio:.4f}")
        0.9122
        """
        return self.payload.mass / (self.beam.mass_per_length * self.beam.length)

    @property
    def inertia_ratio(self) -> float:
        """Rotary-inertia ratio j_bar = J_t / (rho A L^3) [-].

        Examples
        --------
        >>> from fcrm import load_config
        >>> load_config().inertia_ratio
        0.0
        """
        return self.payload.rotary_inertia / (self.beam.mass_per_length * self.beam.length**3)

    def with_overrides(self, overrides: dict[str, Any]) -> Config:
        """Return a new validated config with dotted-key overrides applied.

        Parameters
        ----------
        overrides : dict
            Dotted keys and values, e.g. ``{"payload.mass": 0.1}`` [kg] (SI throughout).

        Returns
        -------
        Config
            The new configuration; this one is unchanged.

        Raises
        ------
        ConfigError
            One line naming the dotted key and the constraint it breaks.

        Examples
        --------
        >>> from fcrm import load_config
        >>> load_config().with_overrides({"beam.length": 0.5}).beam.length
        0.5
        """
        data = self.model_dump(exclude_none=True)
        data["beam"] = self.beam.given()  # not the values resolved from material and paper
        data["payload"] = self.payload.given()  # not the inertias resolved from each other
        _apply(data, overrides)
        return _validate(data)


_ALIASES = {"rotary_inertia": "rotary_inertia"}


def _beam_pops(beam: dict[str, Any], names: set[str], shape: str) -> None:
    """Drop the given beam keys that the overridden `names` replace (the same override set
    keeps what it gives): a section given one way replaces the other way, a new material
    replaces the material properties, a new shape its dimensions."""
    keep = set(names)
    drop: set[str] = set()
    if names & set(DIRECT):
        drop |= {*ALL_DIMENSIONS, "section"}
    shape_keys = names & {*ALL_DIMENSIONS, "section"}
    if shape_keys:
        old_direct = [k for k in DIRECT if k in beam and k not in names]
        if old_direct:
            need = DIMENSIONS.get(shape, ())
            missing = [k for k in need if k not in names]
            if missing:
                key = sorted(shape_keys)[0]
                raise ConfigError(
                    f"beam.{key}: this arm's section is given by beam.area and "
                    f"beam.second_moment; give the whole section instead "
                    f"({_keys(need)}, or beam.section with its dimensions)")
            drop |= set(DIRECT)
    if "section" in names:
        drop |= set(ALL_DIMENSIONS) - set(DIMENSIONS.get(shape, ()))
    if "material" in names:
        drop |= set(MATERIAL_KEYS)
    for k in drop - keep:
        beam.pop(k, None)


def _apply(data: dict[str, Any], overrides: dict[str, Any]) -> None:
    names: dict[str, set[str]] = {}
    for key in overrides:
        parts = key.split(".")
        if len(parts) != 2 or parts[0] not in Config.model_fields:
            raise ConfigError(f"{key}: unknown key")
        section, name = parts
        sec_model = Config.model_fields[section].annotation
        if name not in sec_model.model_fields:
            raise ConfigError(f"{key}: unknown key")
        names.setdefault(section, set()).add(name)
    for section, given in names.items():
        data.setdefault(section, {})
        if section == "beam":
            shape = str(overrides.get("beam.section", data["beam"].get("section", "rect")))
            _beam_pops(data["beam"], given, shape)
        if section == "damping":
            for name in given:
                other = "dimensionless" if name == "ratio" else "ratio"
                if other not in given:
                    data["damping"].pop(other, None)
        if section == "payload":
            # the inertia about the tip and the one about the centre of mass: one replaces
            # the other (the one not given is resolved again from the parallel axes)
            for name, other in (("rotary_inertia", "inertia_yy"),
                                ("inertia_yy", "rotary_inertia")):
                if name in given and other not in given:
                    data["payload"].pop(other, None)
        if section == "gravity":
            # one form replaces the other, as for the beam section
            for name in given:
                drop = (("orientation", "g") if name in ("axial", "lateral")
                        else ("axial", "lateral"))
                for other in drop:
                    if other not in given:
                        data["gravity"].pop(other, None)
    for key, value in overrides.items():
        section, name = key.split(".")
        if isinstance(value, list):
            value = tuple(value)
        data[section][name] = value


def _validate(data: dict[str, Any]) -> Config:
    try:
        return Config.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        loc = ".".join(str(p) for p in err["loc"] if not isinstance(p, int))
        loc = loc.replace(".function-after[_number(), float]", "")
        msg = err["msg"].removeprefix("Value error, ")
        key = loc if loc else "config"
        if msg.startswith(("beam.", "damping.", "drive.", "gravity:", "payload.", "model.")):
            raise ConfigError(msg) from None
        raise ConfigError(f"{key}: {msg}") from None


DEFAULT = Config()
