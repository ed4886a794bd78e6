"""Workbench: Drake models and optimisation of published soft grippers."""

__version__ = "0.1.0"
