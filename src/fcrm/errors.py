"""Exception types shared by every layer."""


class FcrmInputError(ValueError):
    """Bad user input (config key, grid, flag); the message is one line naming the key.

    The CLI prints the message and exits with status 2; library messages name API
    parameters.

    Examples
    --------
    >>> from fcrm.errors import FcrmInputError
    >>> from fcrm.fem import assemble
    >>> from fcrm import load_config
    >>> try:
    ...     assemble(load_config(), elements=0)
    ... except FcrmInputError as exc:
    ...     print(exc)
    elements: must be in [1, 2000] (got 0)
    """


def as_written(value: object) -> str:
    """Show a value in an error message as a person writes it.

    Numbers, numpy's included, print plainly (``0.5``, not ``np.float64(0.5)``); text and
    anything else keep their repr, so a string shows its quotes.

    Parameters
    ----------
    value : object
        The offending value.

    Returns
    -------
    str
        Its text for the message.

    Examples
    --------
    >>> import numpy as np
    >>> from fcrm.errors import as_written
    >>> as_written(np.float64(1234.57)), as_written(3), as_written("abc")
    ('1234.57', '3', "'abc'")
    """
    import numbers

    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        return repr(value)
    if isinstance(value, numbers.Integral):
        return str(int(value))
    return f"{float(value):.12g}"
