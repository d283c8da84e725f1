"""CLI commands (continuation)."""

from fcrm.cli.app import app  # noqa: F401
