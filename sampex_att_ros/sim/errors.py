"""Errors of the sim subpackage. Each message names the field or parameter at fault."""

from __future__ import annotations

from ..errors import SampexAttError

__all__ = ["ScenarioError", "SimError"]


class SimError(SampexAttError):
    """Bad simulator input: an environment array, a parameter or an initial state."""


class ScenarioError(SimError):
    """A scenario or its mode schedule is inconsistent (unknown mode, unsorted segments...)."""
