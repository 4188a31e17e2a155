"""The package version (one place; read by the results writers and the facade)."""

__version__ = "0.1.0"
