"""CLI commands (perturbation)."""

from fcrm.cli.app import app  # noqa: F401
