"""CLI commands (rom)."""

from fcrm.cli.app import app  # noqa: F401
