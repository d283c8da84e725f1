"""CLI commands (simulate)."""

from fcrm.cli.app import app  # noqa: F401
