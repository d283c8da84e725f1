"""Numpydoc text that many public callables share, kept in one place and filled in by `docfill`.

A docstring line that holds only ``%(key)s`` (or ``%(key1, key2)s``) is replaced by those
fragments, indented as that line was: the parameters of every ``plot(ax=None, ...)``, the
modal state ``q, qd`` of the ROM methods, ... are then worded once. Imports nothing from fcrm,
so every layer may use it.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from typing import TypeVar

T = TypeVar("T")

FRAGMENTS: dict[str, str] = {
    # plot(ax=None, color=None, label=None) of the result types
    "ax": "ax : matplotlib.axes.Axes, optional\n    Axes to draw on; a new figure when None.",
    "color": "color : str, optional\n    Line colour.",
    "label": "label : str, optional\n    Legend label.",
    "ymax_mm": "ymax_mm : float, optional\n    Upper limit of the tip-amplitude axis [mm].",
    "returns_axes": "Returns\n-------\nmatplotlib.axes.Axes\n    The Axes drawn on.",
}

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

    def sub(m: re.Match) -> str:
        text = "\n".join(frags[k.strip()] for k in m.group(2).split(","))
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

    return fill


fill_doc = docfill()
