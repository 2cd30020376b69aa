"""Root of the project's exceptions: every error raised on bad input derives from it."""

from __future__ import annotations

__all__ = ["SampexAttError"]


class SampexAttError(Exception):
    """Bad input or configuration; the message names the file, topic, field or parameter."""
