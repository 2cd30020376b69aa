"""Exceptions of ``sampex_att_ros.core``: all derive from :class:`SampexAttError`."""

from __future__ import annotations

from sampex_att_ros.errors import SampexAttError

__all__ = [
    "CoreError",
    "EphemerisError",
    "FieldModelError",
    "TimeError",
    "TleError",
]


class CoreError(SampexAttError, ValueError):
    """Bad input to a core algorithm; the message names the parameter."""


class TimeError(CoreError):
    """A time value (year, day of year, second of day, t_s) is out of range."""


class TleError(CoreError):
    """A two-line element set is malformed; the message names the line and problem."""


class EphemerisError(CoreError):
    """Orbit propagation failed; the message names the time and the sgp4 error code."""


class FieldModelError(CoreError):
    """A magnetic field model cannot be evaluated (e.g. date outside its coefficients)."""
