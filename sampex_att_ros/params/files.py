"""ROS params files, read as rcl reads them, for the nodes and for the batch path alike.

``node_name: ros__parameters: {...}`` sections; for a node the sections ``/**`` (all
nodes), ``/**/<node>``, ``/<node>`` and ``<node>`` apply, later ones winning; nested
keys are flattened with '.' (``qos_overrides./t.depth``).  Tags that launch writes
into its temporary params files (``!!python/tuple`` for list arguments) are read as
plain sequences, as rcl does.  Errors are one line naming the file (and the line).

The ROS-standard parameters (:func:`is_ros_standard`: ``use_sim_time``, ``qos_overrides.*``)
are named here without importing rclpy: the nodes accept start values for them, and the
batch path (``sampex-att process --params``) skips them, with the estimator node's own
parameters (:class:`~sampex_att_ros.params.node_configs.EstimatorNodeConfig`), when it
reads a node's file.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml  # type: ignore[import-untyped]

from ..core.config_fields import Config
from ..core.errors import ParamsFileError
from .node_configs import EstimatorNodeConfig

__all__ = [
    "ROS_STANDARD_PARAMETERS",
    "ROS_STANDARD_PREFIXES",
    "config_from_params_file",
    "has_node_section",
    "is_ros_standard",
    "load_params_file",
    "node_parameters",
    "wildcard_names",
]

#: Parameters every rclpy node understands; start values for them are always accepted.
ROS_STANDARD_PARAMETERS = frozenset({"use_sim_time", "start_type_description_service"})
#: Prefixes of ROS-standard parameter families (declared lazily by rclpy).
ROS_STANDARD_PREFIXES = ("qos_overrides.",)


def is_ros_standard(name: str) -> bool:
    """Whether ``name`` (dotted, as rcl flattens nested params-file keys) is ROS-standard."""
    return name in ROS_STANDARD_PARAMETERS or name.startswith(ROS_STANDARD_PREFIXES)


class _Loader(yaml.SafeLoader):  # type: ignore[misc]
    """SafeLoader that also reads the tuple tag launch_ros writes (as a list)."""


def _tuple(loader: Any, node: Any) -> list[Any]:
    return list(loader.construct_sequence(node, deep=True))


_Loader.add_constructor("tag:yaml.org,2002:python/tuple", _tuple)


def load_params_file(path: Path | str) -> dict[str, Any]:
    """The top-level mapping of the params file at ``path`` (ParamsFileError naming it)."""
    path = Path(path)
    if not path.is_file():
        why = "no such file" if not path.exists() else "not a regular file"
        raise ParamsFileError(f"parameters file {path}: {why}")
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
        raise ParamsFileError(f"parameters file {path}: cannot read: {reason}") from None
    try:
        data = yaml.load(text, Loader=_Loader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise ParamsFileError(f"parameters file {path}: invalid YAML{where}: {problem}") from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ParamsFileError(f"parameters file {path}: expected a mapping of node names")
    return data


def _flat(tree: dict[Any, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in tree.items():
        name = f"{prefix}.{key}" if prefix else str(key)
        if isinstance(value, dict):
            out.update(_flat(value, name))
        else:
            out[name] = value
    return out


def _sections(path: Path | str, data: dict[str, Any], node: str) -> list[tuple[str, dict[str, Any]]]:
    out = []
    for key in ("/**", f"/**/{node}", f"/{node}", node):
        section = data.get(key)
        if section is None:
            continue
        params = section.get("ros__parameters") if isinstance(section, dict) else None
        if not isinstance(params, dict):
            raise ParamsFileError(f"parameters file {path}: '{key}' has no 'ros__parameters:' mapping")
        out.append((key, _flat(params)))
    return out


def has_node_section(path: Path | str, node: str) -> bool:
    """Whether the file has a section that applies to ``node`` (``/**`` included)."""
    return bool(_sections(path, load_params_file(path), node))


def node_parameters(path: Path | str, node: str) -> tuple[dict[str, Any], set[str]]:
    """(merged parameters for ``node``, the names set by a section naming the node itself)."""
    data = load_params_file(path)
    sections = _sections(path, data, node)
    if not sections:
        raise ParamsFileError(f"parameters file {path}: no '{node}: ros__parameters:' (or '/**') mapping")
    merged: dict[str, Any] = {}
    own: set[str] = set()
    for key, flat in sections:
        merged.update(flat)
        if key != "/**":
            own |= set(flat)
    return merged, own


def wildcard_names(path: Path | str) -> set[str]:
    """Names set in the file's ``/**`` (all nodes) section."""
    data = load_params_file(path)
    return {n for key, flat in _sections(path, data, "\0") if key == "/**" for n in flat}


def config_from_params_file(config: type[Config], path: Path | str, *, node: str) -> Config:
    """The ``config`` of node ``node`` from its params file, read as the node reads it.

    ROS-standard parameters and the estimator node's own (:class:`EstimatorNodeConfig`)
    are skipped; any other
    key of a section naming the node must be a field of ``config`` (type- and
    range-checked); a ``/**`` key that is not one is meant for other nodes and ignored.
    """
    merged, own = node_parameters(path, node)
    names = set(config.names())
    node_only = set(EstimatorNodeConfig.names())
    values = {k: v for k, v in merged.items()
              if not is_ros_standard(k) and k not in node_only and (k in names or k in own)}
    return config.from_mapping(values, source=f"params file {path} ({node})")
