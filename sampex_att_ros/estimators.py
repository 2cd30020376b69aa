"""The registry of estimators: every estimator of the graph, named once.

:data:`BUILTIN` maps each estimator's name (its node and executable) to the
``module:attribute`` of its :class:`~sampex_att_ros.core.streams.feed.EstimatorSpec`;
:data:`DATA` names the loader of each piece of shipped data a spec ``needs`` (core
reads no file: the registry loads the data when the estimator is built and hands it
to the spec's ``build``).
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
from collections.abc import Callable
from dataclasses import replace
from typing import TYPE_CHECKING, Any

from .errors import SampexAttError

if TYPE_CHECKING:
    from .core.streams.feed import EstimatorSpec

__all__ = ["BUILTIN", "DATA", "ENV_VAR", "EstimatorLoadError", "estimator_names", "load_all",
           "load_estimator"]

#: Built-in estimators, in graph start order: name -> "module:attribute" of its spec.
BUILTIN: dict[str, str] = {
    "acs_triad": "sampex_att_ros.core.acs.acs_triad:ACS_TRIAD",
    "rtsf": "sampex_att_ros.core.rtsf.filter:RTSF",
    "ground_correction": "sampex_att_ros.core.ground.correction:GROUND_CORRECTION",
}

#: Shipped data a spec's build takes (``EstimatorSpec.needs``): name -> "module:attribute"
#: of a loader taking no argument.
DATA: dict[str, str] = {
    "spin_table": "sampex_att_ros.io.spin_table_file:load_spin_table",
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
    from .core.streams.feed import EstimatorSpec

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
    if not spec.needs:
        return spec
    loaders = {need: _data_loader(name, need) for need in spec.needs}
    return replace(spec, build=_bound(spec.build, loaders), needs=())


def _data_loader(name: str, need: str) -> Callable[[], Any]:
    target = DATA.get(need)
    if target is None:
        raise EstimatorLoadError(f"estimator {name}: needs {need!r}, which no loader provides "
                                 f"(known: {', '.join(DATA)})")
    module_name, _, attr = target.partition(":")
    loader = getattr(importlib.import_module(module_name), attr)
    return loader  # type: ignore[no-any-return]


def _bound(build: Callable[..., Any], loaders: dict[str, Callable[[], Any]]) -> Callable[[Any], Any]:
    """``build(config, **data)`` with each piece of data loaded when the estimator is built."""

    def build_with_data(config: Any) -> Any:
        return build(config, **{need: load() for need, load in loaders.items()})

    return build_with_data


def load_all() -> list[EstimatorSpec]:
    """Every registered estimator, loaded (the first failure raises)."""
    return [load_estimator(n) for n in estimator_names()]
