"""Reading a configuration: TOML files, ``--set key=value`` assignments, `load_config`."""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

from fcrm.config._config import Config, ConfigError, _validate
from fcrm.errors import FcrmInputError


def parse_value(text: str) -> Any:
    """Parse a `--set key=value` right-hand side as a TOML value; bare words stay strings.

    Parameters
    ----------
    text : str
        The value text.

    Returns
    -------
    object
        The TOML value (int, float, bool, list, ...) or `text` itself.

    Examples
    --------
    >>> from fcrm.config import parse_value
    >>> parse_value("0.05"), parse_value("[0.01, 0.02]"), parse_value("exact")
    (0.05, [0.01, 0.02], 'exact')
    """
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def parse_assignments(items: list[str] | None) -> dict[str, Any]:
    """Turn ["a.b=1", ...] into {"a.b": 1, ...}.

    Parameters
    ----------
    items : list of str, optional
        ``key=value`` strings; None is no overrides.

    Returns
    -------
    dict
        Dotted keys to values parsed with `parse_value`.

    Raises
    ------
    ConfigError
        On an item without "=".

    Examples
    --------
    >>> from fcrm.config import parse_assignments
    >>> parse_assignments(["payload.mass=0.05", "model.kinematics=exact"])
    {'payload.mass': 0.05, 'model.kinematics': 'exact'}
    """
    out: dict[str, Any] = {}
    for item in items or []:
        if "=" not in item:
            raise ConfigError(f"overrides {item!r}: expected key=value")
        k, v = item.split("=", 1)
        out[k.strip()] = parse_value(v.strip())
    return out


def read_toml(path: str | Path, name: str,
              error: type[FcrmInputError] = ConfigError) -> dict[str, Any]:
    """Read the tables of a TOML file (a config, a sweep spec).

    Parameters
    ----------
    path : str or Path
        The file.
    name : str
        What the error message calls the file: the API parameter or the key it came from.
    error : type, default ConfigError
        The FcrmInputError subclass raised.

    Returns
    -------
    dict
        The parsed tables, as `tomllib` gives them.

    Raises
    ------
    FcrmInputError
        Of type `error`: ``"<name> <path>: file not found"`` or ``"... invalid TOML (...)"``.

    Examples
    --------
    >>> from fcrm.config import read_toml
    >>> try:
    ...     read_toml("missing.toml", "path")
    ... except ValueError as exc:
    ...     print(exc)
    path missing.toml: file not found
    """
    p = Path(path)
    if not p.is_file():
        raise error(f"{name} {p}: file not found")
    try:
        return tomllib.loads(p.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{name} {p}: invalid TOML ({exc})") from None


def load_config(
    path: str | Path | None = None, overrides: dict[str, Any] | None = None
) -> Config:
    """Load and validate a TOML config (or the paper defaults), then apply dotted overrides.

    Parameters
    ----------
    path : str or Path, optional
        TOML file with the sections of `Config` (all SI: m, kg, Pa, Hz, m/s^2). None: the
        arm of Ju et al. (2017).
    overrides : dict, optional
        Dotted keys and values applied after the file, e.g. ``{"payload.mass": 0.05}`` [kg];
        the same validation as the file and as the CLI's ``--set``.

    Returns
    -------
    Config
        The validated, immutable configuration.

    Raises
    ------
    ConfigError
        One line naming the key and the constraint (unknown key, wrong type, out of range).

    Examples
    --------
    >>> import fcrm
    >>> cfg = fcrm.load_config(overrides={"payload.mass": 0.05, "damping.ratio": 0.02})
    >>> heavier = cfg.with_overrides({"payload.mass": 0.1})
    >>> print(f"{heavier.payload.mass} kg, zeta = {heavier.damping.ratio}")
    0.1 kg, zeta = 0.02
    """
    data: dict[str, Any] = {}
    if path is not None:
        data = read_toml(path, "path")
        for section, body in data.items():
            if section not in Config.model_fields:
                raise ConfigError(f"{section}: unknown key")
            if not isinstance(body, dict):
                raise ConfigError(f"{section}: must be a table")
    cfg = _validate(data)
    if overrides:
        cfg = cfg.with_overrides(overrides)
    return cfg

