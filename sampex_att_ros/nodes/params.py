"""Node parameters from configuration dataclasses: declared up front, checked at start and on every set.

Every parameter of a node is a field of a :class:`~sampex_att_ros.core.config_fields.Config`
(an estimator's configuration in core, or a node's own in
:mod:`sampex_att_ros.params.node_configs`).  :func:`declare_parameters` declares the
fields of the node's configurations as ROS parameters (type from the field's kind,
description with the unit, range or choices as ``additional_constraints``, read-only
unless the field is ``settable``), checks each start value and each later set with the
field's own :meth:`~sampex_att_ros.core.config_fields.ParamInfo.parse`, and :func:`build_config`
builds a configuration from the values (its cross-field rules).  :func:`reject_unknown_overrides`
refuses start values (``-p`` or a params file) for names the node does not declare, so a
misspelled parameter (``rat: 0.0``) is an error rather than silently ignored.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import replace
from typing import Any, TypeVar

from rcl_interfaces.msg import ParameterDescriptor, ParameterType, SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter

from ..core.config_fields import Config, ParamInfo
from ..core.errors import ConfigError, ParameterError
from ..params.files import is_ros_standard

__all__ = [
    "build_config",
    "declare_parameters",
    "parameter_infos",
    "reject_unknown_overrides",
]

C = TypeVar("C", bound=Config)

_TYPES = {
    "bool": (ParameterType.PARAMETER_BOOL, Parameter.Type.BOOL),
    "int": (ParameterType.PARAMETER_INTEGER, Parameter.Type.INTEGER),
    "float": (ParameterType.PARAMETER_DOUBLE, Parameter.Type.DOUBLE),
    "str": (ParameterType.PARAMETER_STRING, Parameter.Type.STRING),
    "strings": (ParameterType.PARAMETER_STRING_ARRAY, Parameter.Type.STRING_ARRAY),
    "vector": (ParameterType.PARAMETER_DOUBLE_ARRAY, Parameter.Type.DOUBLE_ARRAY),
}


def parameter_infos(configs: Sequence[type[Config]],
                    defaults: Mapping[str, Any] | None = None) -> tuple[ParamInfo, ...]:
    """Every field of ``configs`` in order, with the node's own ``defaults`` (name -> value)
    in place of the declared ones (TypeError when two configurations share a name)."""
    out: list[ParamInfo] = []
    seen: set[str] = set()
    for cls in configs:
        for info in cls.specs():
            if info.name in seen:
                raise TypeError(f"parameter {info.name}: declared by two configurations of one node")
            seen.add(info.name)
            if defaults and info.name in defaults:
                info = replace(info, default=defaults[info.name])
            out.append(info)
    return tuple(out)


def _ros_value(value: Any) -> Any:
    """A parsed value as rclpy holds it (tuples as lists)."""
    return list(value) if isinstance(value, tuple) else value


def _parse(info: ParamInfo, value: Any) -> Any:
    try:
        return _ros_value(info.parse(value))
    except ConfigError as exc:
        raise ParameterError(f"parameter {info.name}: {exc}") from None


def _descriptor(info: ParamInfo) -> ParameterDescriptor:
    unit = f" [{info.unit}]" if info.unit else ""
    desc = ParameterDescriptor(name=info.name, description=info.description + unit,
                               read_only=not info.settable, additional_constraints=info.constraints())
    if info.kind == "float":
        desc.dynamic_typing = True  # accept rate:=1 as well as rate:=1.0
    else:
        desc.type = _TYPES[info.kind][0]
    return desc


def declare_parameters(node: Node, configs: Sequence[type[Config]], *,
                       defaults: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """Declare every field of ``configs`` on ``node`` and check it; returns the live dict of values.

    ``defaults`` replaces declared defaults for this node (the estimator node's
    ``consumer_name`` is its own name).  Values are as rclpy holds them (lists for list
    fields).  Raises :class:`ParameterError` naming the parameter when a start value is bad;
    later sets of ``settable`` fields go through the same check (on-set callback) and update
    the dict.
    """
    infos = parameter_infos(configs, defaults)
    values: dict[str, Any] = {}
    by_name = {i.name: i for i in infos}
    for info in infos:
        desc = _descriptor(info)
        try:
            if info.kind == "strings":
                py_type = _TYPES["strings"][1]
                param = node.declare_parameter(info.name, py_type, desc)
                if param.type_ == Parameter.Type.NOT_SET:
                    # rclpy types an empty list value as a byte array, and a parameter declared
                    # with a type only is "not set": one such parameter empties the whole answer of
                    # `ros2 param get/dump`.  Give it its string-array default directly.
                    default = list(info.default)
                    node._parameters[info.name] = Parameter(info.name, py_type, default)
                    value = default
                else:
                    value = param.value
            else:
                value = node.declare_parameter(info.name, _ros_value(info.default), desc).value
        except Exception as exc:  # InvalidParameterTypeException and friends
            raise ParameterError(f"parameter {info.name}: {exc}") from None
        values[info.name] = _parse(info, value)

    def on_set(params: list[Parameter]) -> SetParametersResult:
        for p in params:
            info = by_name.get(p.name)
            if info is None:
                continue
            try:
                _parse(info, p.value)
            except ParameterError as exc:
                return SetParametersResult(successful=False, reason=str(exc))
        return SetParametersResult(successful=True)

    def post_set(params: list[Parameter]) -> None:
        for p in params:
            info = by_name.get(p.name)
            if info is not None:
                values[p.name] = _parse(info, p.value)

    node.add_on_set_parameters_callback(on_set)
    node.add_post_set_parameters_callback(post_set)
    return values


def build_config(config: type[C], values: Mapping[str, Any]) -> C:
    """``config`` from the node's parameter ``values`` (its fields taken from them); a broken
    cross-field rule is a :class:`ParameterError` naming the parameter."""
    try:
        return config.from_mapping({n: values[n] for n in config.names()})
    except ConfigError as exc:
        raise ParameterError(f"parameter {str(exc).removeprefix(config.__name__ + '.')}") from None


def reject_unknown_overrides(
    node: Node, names: Sequence[str], *, shared: frozenset[str] = frozenset()
) -> None:
    """Raise :class:`ParameterError` naming every start value given for an undeclared name.

    Start values come from ``-p name:=value`` and params files (entries for this node
    and for ``/**``).  ROS-standard names (``use_sim_time``, ``qos_overrides.*``) and every
    parameter declared on the node (``names`` and any other) are accepted; names in
    ``shared`` (set in a ``/**`` section, meant for all nodes) are only warned about.
    """
    overrides = getattr(node, "_parameter_overrides", {}) or {}
    known = set(names)
    unknown = sorted(
        name
        for name in overrides
        if name not in known and not node.has_parameter(name) and not is_ros_standard(name)
    )
    ignored = [n for n in unknown if n in shared]
    if ignored:
        node.get_logger().warning(
            f"parameters file /** section: {', '.join(ignored)} not used by node {node.get_name()}"
        )
    unknown = [n for n in unknown if n not in shared]
    if unknown:
        raise ParameterError(
            f"parameter {', '.join(unknown)}: not a parameter of node {node.get_name()} "
            f"(misspelled? it has: {', '.join(names)})"
        )
