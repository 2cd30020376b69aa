"""Errors of the io subpackage. Each message names the file, topic or field at fault."""

from __future__ import annotations

from ..errors import SampexAttError

__all__ = ["BagError", "IoError", "MdfError", "MessageDefinitionError"]


class IoError(SampexAttError):
    """Base class of io errors."""


class MessageDefinitionError(IoError):
    """A message type has no definition, or its definition does not parse."""


class BagError(IoError):
    """A bag is missing, unreadable, truncated, or would be overwritten."""


class MdfError(IoError):
    """An MDF-style set table is missing, malformed, or would be overwritten."""
