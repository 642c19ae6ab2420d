"""Exceptions of the simulated lab.

A configuration mistake raises :class:`SimConfigError` naming the field and the fix, so the
``hsi simulate`` command and the sim node can print one clean line instead of a traceback.
"""
from __future__ import annotations


class SimError(Exception):
    """Base class of every error raised by ``hsi_acquisition.sim``."""


class SimConfigError(SimError, ValueError):
    """A simulator parameter is missing, of the wrong type or out of its physical range."""


class SimModelError(SimError, RuntimeError):
    """The bridge model (hsi_model) is unavailable or returned something off-contract."""


def require_positive(field: str, value: object, unit: str) -> float:
    """Return ``value`` as float if it is a finite number > 0, else raise naming ``field``."""
    number = _as_float(field, value, unit)
    if not number > 0.0:
        raise SimConfigError(f"{field} must be > 0 {unit}, got {value!r}")
    return number


def require_non_negative(field: str, value: object, unit: str) -> float:
    """Return ``value`` as float if it is a finite number ≥ 0, else raise naming ``field``."""
    number = _as_float(field, value, unit)
    if number < 0.0:
        raise SimConfigError(f"{field} must be ≥ 0 {unit}, got {value!r}")
    return number


def require_fraction(field: str, value: object) -> float:
    """Return ``value`` as float if it lies in [0, 1], else raise naming ``field``."""
    number = _as_float(field, value, "(fraction)")
    if not 0.0 <= number <= 1.0:
        raise SimConfigError(f"{field} must lie in [0, 1], got {value!r}")
    return number


def _as_float(field: str, value: object, unit: str) -> float:
    if isinstance(value, bool):
        raise SimConfigError(f"{field} must be a number in {unit}, got the boolean {value!r}")
    try:
        number = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise SimConfigError(f"{field} must be a number in {unit}, got {value!r}") from None
    if number != number or number in (float("inf"), float("-inf")):
        raise SimConfigError(f"{field} must be finite, got {value!r}")
    return number
