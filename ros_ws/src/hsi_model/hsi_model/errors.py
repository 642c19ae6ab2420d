"""Exceptions raised by hsi_model.

Every error names the offending field and how to fix it, so that the ``hsi`` CLI can
print it as one clean line.
"""


class ModelError(Exception):
    """Base class of every error raised by hsi_model."""


class ConfigurationError(ModelError, ValueError):
    """A parameter is missing, out of range or inconsistent with another one."""


class PresetError(ModelError, KeyError):
    """An unknown bridge preset was requested."""

    def __str__(self) -> str:  # KeyError would otherwise quote the message
        return str(self.args[0]) if self.args else ""


class BlockError(ModelError, ValueError):
    """A WalkerBlock does not fit the model (shape, sample rate or continuity)."""


class ScenarioError(ModelError, ValueError):
    """A simulation scenario file or flag is invalid."""


def require_positive(name: str, value: float) -> float:
    """Return ``value`` as float, raising ConfigurationError unless it is finite and > 0."""
    v = float(value)
    if not (v > 0.0) or v != v or v == float("inf"):
        raise ConfigurationError(f"{name} must be a finite number > 0, got {value!r}")
    return v


def require_non_negative(name: str, value: float) -> float:
    """Return ``value`` as float, raising ConfigurationError unless it is finite and >= 0."""
    v = float(value)
    if not (v >= 0.0) or v == float("inf"):
        raise ConfigurationError(f"{name} must be a finite number >= 0, got {value!r}")
    return v
