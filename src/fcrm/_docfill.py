"""Numpydoc text that many public callables share, kept in one place and filled in by `docfill`.

A docstring line that holds only ``%(key)s`` (or ``%(key1, key2)s``) is replaced by those
fragments, indented as that line was; ``%(ex_key)s`` is an Examples heading, then fragment
key. The parameters of every ``plot(ax=None)``, the setup many Examples of a module share,
... are then worded once. Imports nothing from fcrm, so every layer may use it.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass
from typing import TypeVar, dataclass_transform

T = TypeVar("T")

FRAGMENTS: dict[str, str] = {
    "ax": "ax : matplotlib.axes.Axes, optional\n    Axes to draw on; a new figure when None.",
    "returns_axes": "Returns\n-------\nmatplotlib.axes.Axes\n    The Axes drawn on.",
}
# the Parameters and Returns of a plot(ax=None) method
FRAGMENTS["plot_ax"] = f"Parameters\n----------\n{FRAGMENTS['ax']}\n\n{FRAGMENTS['returns_axes']}"

_PLACEHOLDER = re.compile(r"^([ \t]*)%\(([\w, ]+)\)s[ \t]*$", re.MULTILINE)


def docfill(**extra: str) -> Callable[[T], T]:
    """Make a decorator that fills ``%(key)s`` lines from `FRAGMENTS` and `extra`.

    Parameters
    ----------
    **extra : str
        Fragments of one module (e.g. the setup lines its Examples share), by key.

    Returns
    -------
    callable
        The decorator: it replaces the placeholder lines of ``obj.__doc__`` and returns `obj`
        (a function or method; a class with its methods and properties). A key that names no
        fragment raises KeyError at import, not in the built docs.

    Examples
    --------
    >>> from fcrm._docfill import docfill
    >>> @docfill(setup=">>> x = 2")
    ... def double(x):
    ...     \'\'\'Double x.
    ...
    ...     Parameters
    ...     ----------
    ...     %(ax)s
    ...
    ...     Examples
    ...     --------
    ...     %(setup)s
    ...     \'\'\'
    >>> [line.strip() for line in double.__doc__.splitlines()[-3:-1]]
    ['--------', '>>> x = 2']
    """
    frags = {**FRAGMENTS, **extra}

    def frag(key: str) -> str:
        if key not in frags and key.startswith("ex_"):  # the Examples heading, then key
            return "Examples\n--------\n" + frags[key[3:]]
        return frags[key]

    def sub(m: re.Match) -> str:
        text = "\n".join(frag(k.strip()) for k in m.group(2).split(","))
        return "\n".join(m.group(1) + line if line else line for line in text.splitlines())

    def fill(obj: T) -> T:
        if obj.__doc__:
            obj.__doc__ = _PLACEHOLDER.sub(sub, obj.__doc__)
        if isinstance(obj, type):  # a class: its methods and properties too
            for name, member in list(vars(obj).items()):
                if isinstance(member, property) and member.__doc__:
                    # a property keeps its own copy of the getter's docstring
                    setattr(obj, name, member.getter(fill(member.fget)))
                elif callable(getattr(member, "__func__", member)):
                    fill(getattr(member, "__func__", member))
        return obj

    return _Filler(fill)


class _Filler:
    """The decorator `docfill` returns; ``.result`` also makes the class a result type."""

    def __init__(self, fill: Callable) -> None:
        self._fill = fill

    def __call__(self, obj: T) -> T:
        return self._fill(obj)

    @dataclass_transform(frozen_default=True, eq_default=False)
    def result(self, cls: type[T]) -> type[T]:
        """Fill the docstrings of `cls`, then make it the library's result type.

        A result is a frozen dataclass compared by identity (``eq=False``: it holds arrays),
        and the classes that fill their docstrings are declared by this one decorator.

        Parameters
        ----------
        cls : type
            The class to fill and freeze.

        Returns
        -------
        type
            `cls` as a frozen dataclass.

        Examples
        --------
        >>> import numpy as np
        >>> from fcrm._docfill import fill_doc
        >>> @fill_doc.result
        ... class Peak:
        ...     \'\'\'A peak.\'\'\'
        ...     value: np.ndarray
        >>> p = Peak(np.ones(2))
        >>> p == Peak(np.ones(2)), p.value.sum()
        (False, np.float64(2.0))
        """
        return dataclass(frozen=True, eq=False)(self._fill(cls))


fill_doc = docfill()
