"""Exception types shared by every layer."""


class FcrmInputError(ValueError):
    """Bad user input (config key, grid, flag); the message is one line naming the key."""
