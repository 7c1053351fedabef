"""Configuration spaces: Lie-group arithmetic and sampling, distances, nearest neighbours."""

from .configuration_space import ConfigurationSpace

__all__ = ["ConfigurationSpace"]
