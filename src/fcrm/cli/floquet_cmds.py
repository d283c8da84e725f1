"""CLI commands (floquet)."""

from fcrm.cli.app import app  # noqa: F401
