"""CLI commands (sweep)."""

from fcrm.cli.app import app  # noqa: F401
