"""CLI commands (envelope)."""

from fcrm.cli.app import app  # noqa: F401
