"""CLI commands (report)."""

from fcrm.cli.app import app  # noqa: F401
