"""The registry of estimators: every estimator of the graph, named once.

:data:`BUILTIN` maps each estimator's name (its node and executable) to the
``module:attribute`` of its :class:`~sampex_att_ros.core.streams.estimator.EstimatorSpec`.
``sampex-att process``, ``replay``, ``report``, the generic estimator node, setup.py's
entry points and the install-layout test all read it.  More estimators can be added
without editing the package through the environment variable :data:`ENV_VAR`
(``name=module:attribute`` entries separated by commas), which every process of a
graph inherits.  A module or attribute that cannot be loaded is an error naming it,
never skipped.

This module imports nothing heavy: setup.py reads :data:`BUILTIN` from it.
"""

from __future__ import annotations

import importlib
import os
from typing import TYPE_CHECKING

from .errors import SampexAttError

if TYPE_CHECKING:
    from .core.streams.estimator import EstimatorSpec

__all__ = ["BUILTIN", "ENV_VAR", "EstimatorLoadError", "estimator_names", "load_all", "load_estimator"]

#: Built-in estimators, in graph start order: name -> "module:attribute" of its spec.
BUILTIN: dict[str, str] = {
    "acs_triad": "sampex_att_ros.core.acs.estimator:ACS_TRIAD",
    "rtsf": "sampex_att_ros.core.rtsf.estimator:RTSF",
    "ground_correction": "sampex_att_ros.ground_correction:GROUND_CORRECTION",
}

#: Extra estimators: "name=module:attribute[,name=module:attribute...]".
ENV_VAR = "SAMPEX_ATT_ESTIMATORS"


class EstimatorLoadError(SampexAttError, ValueError):
    """An estimator of the registry cannot be loaded; the message names it and its module."""


def _entries() -> dict[str, str]:
    out = dict(BUILTIN)
    extra = os.environ.get(ENV_VAR, "").strip()
    for item in filter(None, (x.strip() for x in extra.split(","))):
        name, sep, target = item.partition("=")
        if not sep or not name.strip() or ":" not in target:
            raise EstimatorLoadError(f"{ENV_VAR}: entry {item!r} is not name=module:attribute")
        out[name.strip()] = target.strip()
    return out


def estimator_names() -> list[str]:
    """Every registered estimator name (built-in first, then those of :data:`ENV_VAR`)."""
    return list(_entries())


def load_estimator(name: str) -> EstimatorSpec:
    """The spec of estimator ``name``; EstimatorLoadError naming it, its module or attribute."""
    from .core.streams.estimator import EstimatorSpec

    entries = _entries()
    if name not in entries:
        raise EstimatorLoadError(f"estimator {name!r}: not registered (known: {', '.join(entries)})")
    module_name, _, attr = entries[name].partition(":")
    try:
        module = importlib.import_module(module_name)
    except ImportError as exc:
        raise EstimatorLoadError(f"estimator {name}: cannot import module {module_name}: {exc}") from None
    spec = getattr(module, attr, None)
    if not isinstance(spec, EstimatorSpec):
        raise EstimatorLoadError(f"estimator {name}: {module_name}.{attr} is not an EstimatorSpec")
    if spec.name != name:
        raise EstimatorLoadError(f"estimator {name}: {module_name}.{attr} is named {spec.name!r}")
    return spec


def load_all() -> list[EstimatorSpec]:
    """Every registered estimator, loaded (the first failure raises)."""
    return [load_estimator(n) for n in estimator_names()]
