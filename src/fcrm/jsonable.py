"""JSON-ready values: numpy arrays and scalars to lists and numbers, NaN/inf to null.

Used by the CLI's --json output and the explorer's HTTP answers (one convention for both)."""

from __future__ import annotations

import math
import warnings
from typing import Any

import numpy as np

__all__ = ["to_jsonable", "JsonAlias"]


def to_jsonable(obj: Any) -> Any:
    """Return obj with numpy values as Python ones and non-finite floats as None (JSON null)."""
    if isinstance(obj, dict):
        return {k: to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, np.generic):
        return to_jsonable(obj.item())
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


class JsonAlias:
    """Mixin of the result types: to_json_dict(), the deprecated name of their to_dict()."""

    def to_json_dict(self) -> dict:
        """Deprecated alias of to_dict() (warns DeprecationWarning).

        Returns
        -------
        dict
            As ``to_dict()``.

        Examples
        --------
        >>> import warnings
        >>> from fcrm.jsonable import JsonAlias
        >>> class Result(JsonAlias):
        ...     def to_dict(self):
        ...         return {"tip_mm": 1.5}
        >>> with warnings.catch_warnings(record=True) as caught:
        ...     warnings.simplefilter("always")
        ...     old = Result().to_json_dict()
        >>> old, caught[0].category.__name__
        ({'tip_mm': 1.5}, 'DeprecationWarning')
        """
        warnings.warn("to_json_dict() is deprecated, use to_dict()", DeprecationWarning,
                      stacklevel=2)
        return self.to_dict()
