"""CLI commands (explore)."""

from fcrm.cli.app import app  # noqa: F401
