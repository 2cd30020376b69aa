"""The project's exceptions, in one place: every error raised on bad input derives from
:class:`SampexAttError`, and its message names the file, topic, field or parameter at fault.

The classes are grouped by where the input comes from (a core algorithm's arguments, files
and messages, node parameters, the simulator's scenarios); each layer raises its own
group and catches the root.  This module imports nothing, so every layer may use it.
"""

from __future__ import annotations

__all__ = [
    "AcsConfigError",
    "BagError",
    "ConfigError",
    "CoreError",
    "EphemerisError",
    "EstimatorLoadError",
    "FieldModelError",
    "IoError",
    "MdfError",
    "MessageDefinitionError",
    "NodeStartError",
    "ParameterError",
    "ParamsFileError",
    "PsSetError",
    "SampexAttError",
    "ScenarioError",
    "ScoringError",
    "SimError",
    "TimeError",
    "TimeOffsetError",
    "TleError",
]


class SampexAttError(Exception):
    """Bad input or configuration; the message names the file, topic, field or parameter."""


# -- core: the arguments of an algorithm and configurations -----------------------------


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


class ConfigError(CoreError):
    """A configuration value has the wrong type or is out of range; the message names it."""


class AcsConfigError(ConfigError):
    """An ACS parameter has the wrong type or is out of range; the message names it."""


class ScoringError(CoreError):
    """Bad input to a scoring function; the message names the parameter."""


class TimeOffsetError(CoreError):
    """The input cannot give a time offset (no TAM, too few samples, no PS overlap)."""


# -- io: files, messages and the registry ---------------------------------------------


class IoError(SampexAttError):
    """Bad file or message input (base of the io errors); the message names the file or topic."""


class MessageDefinitionError(IoError):
    """A message type has no definition, or its definition does not parse."""


class BagError(IoError):
    """A bag is missing, unreadable, truncated, or would be overwritten."""


class MdfError(IoError):
    """An MDF-style set table is missing, malformed, or would be overwritten."""


class PsSetError(IoError):
    """A PS-set file is malformed or would be overwritten; the message names the file."""


class EstimatorLoadError(SampexAttError, ValueError):
    """An estimator of the registry cannot be loaded; the message names it and its module."""


# -- params and nodes: parameters, params files and start-up ---------------------------


class ParamsFileError(SampexAttError, ValueError):
    """A params file is missing, unreadable, not YAML, or lacks the node's section."""


class ParameterError(SampexAttError):
    """A node parameter has a bad value; the message names the parameter."""


class NodeStartError(SampexAttError):
    """A node cannot start (missing input, unknown type, ...); the message names what."""


# -- sim: the simulator's inputs ---------------------------------------------------------


class SimError(SampexAttError):
    """Bad simulator input: an environment array, a parameter or an initial state."""


class ScenarioError(SimError):
    """A scenario or its mode schedule is inconsistent (unknown mode, unsorted segments...)."""
