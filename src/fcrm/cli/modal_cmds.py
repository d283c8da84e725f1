"""CLI commands (modal)."""

from fcrm.cli.app import app  # noqa: F401
