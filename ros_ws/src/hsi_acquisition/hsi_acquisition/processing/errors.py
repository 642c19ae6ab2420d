"""Exceptions raised by the processing core.

Pure functions raise these on bad input so a CLI or node can print one clean line.
The streaming :class:`~hsi_acquisition.processing.processor.Processor` never raises on
bad *data*; it only raises :class:`ConfigurationError` / :class:`LayoutError` at
construction.
"""


class ProcessingError(Exception):
    """Base class of every processing-core error."""


class ConfigurationError(ProcessingError, ValueError):
    """A processing parameter is out of range; the message names the field and the fix."""


class LayoutError(ConfigurationError):
    """The load-cell layout cannot give a walker position (degenerate or inconsistent)."""


class SignalError(ProcessingError, ValueError):
    """An input array has the wrong shape, length or content for the requested step."""


def require_positive(name: str, value: float, unit: str) -> float:
    """Return ``value`` as float or raise naming ``name`` when it is not finite and > 0."""
    value = float(value)
    if not value > 0.0 or value != value or value == float("inf"):
        raise ConfigurationError(f"{name} must be a finite positive number of {unit}, got {value!r}")
    return value
