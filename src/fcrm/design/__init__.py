"""Sizing the arm: the lightest arm (and fastest cycle) that meets the requirements."""
