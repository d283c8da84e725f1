"""Interactive explorer in the browser (`fcrm explore`)."""

from fcrm.explore.server import create_server

__all__ = ["create_server"]
