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
