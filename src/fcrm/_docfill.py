"""Numpydoc text that many public callables share, kept in one place and filled in by `docfill`.

A docstring line that holds only ``%(key)s`` (or ``%(key1, key2)s``) is replaced by those
fragments, indented as that line was; ``%(ex_key)s`` is an Examples heading, then fragment
key. The parameters of every ``plot(ax=None)``, the setup many Examples of a module share,
... are then worded once. Imports nothing from fcrm, so every layer may use it.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from typing import TypeVar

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

    return fill


fill_doc = docfill()
