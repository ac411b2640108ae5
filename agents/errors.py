"""The one error every configuration check of ``agents`` raises (the command lines turn it
into one line and status 2)."""

from __future__ import annotations


class ConfigError(ValueError):
    """A bad configuration value, raised before any training starts."""


__all__ = ["ConfigError"]
