"""Errors of the nodes: a bad parameter, a node that cannot start."""

from __future__ import annotations

from ..errors import SampexAttError

__all__ = ["NodeStartError", "ParameterError"]


class ParameterError(SampexAttError):
    """A node parameter has a bad value; the message names the parameter."""


class NodeStartError(SampexAttError):
    """A node cannot start (missing input, unknown type, ...); the message names what."""
