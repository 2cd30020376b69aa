"""Node parameters: declared up front with descriptions, checked at start and on every set.

A :class:`ParamSpec` gives name, default (which fixes the type), description and an
optional check (``value -> None | reason``). :func:`declare_parameters` declares the
specs on a node; :func:`reject_unknown_overrides` refuses start values (``-p`` or a
params file) for names the node does not declare, so a misspelled parameter
(``rat: 0.0``) is an error rather than silently ignored.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from rcl_interfaces.msg import ParameterDescriptor, ParameterType, SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter

from ..params_names import ROS_STANDARD_PARAMETERS, is_ros_standard
from .errors import ParameterError

__all__ = [
    "ROS_STANDARD_PARAMETERS",
    "Check",
    "ParamSpec",
    "at_least",
    "declare_parameters",
    "greater_than",
    "non_empty",
    "one_of",
    "reject_unknown_overrides",
    "topic_list",
]

Check = Callable[[Any], "str | None"]



@dataclass(frozen=True)
class ParamSpec:
    """One node parameter: name, default (fixes the type), description, optional check.

    ``check(value)`` returns None when the value is acceptable, else the reason.
    Float parameters also accept integers (``rate:=1``). ``read_only`` parameters
    can only be given at start.
    """

    name: str
    default: bool | int | float | str | list[str] | list[float]
    description: str
    check: Check | None = None
    read_only: bool = False
    constraints: str = ""

    @property
    def kind(self) -> str:
        d = self.default
        if isinstance(d, bool):
            return "bool"
        if isinstance(d, int):
            return "int"
        if isinstance(d, float):
            return "float"
        if isinstance(d, str):
            return "str"
        if d and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in d):
            return "float_list"
        return "str_list"


_TYPES = {
    "bool": (ParameterType.PARAMETER_BOOL, Parameter.Type.BOOL),
    "int": (ParameterType.PARAMETER_INTEGER, Parameter.Type.INTEGER),
    "float": (ParameterType.PARAMETER_DOUBLE, Parameter.Type.DOUBLE),
    "str": (ParameterType.PARAMETER_STRING, Parameter.Type.STRING),
    "str_list": (ParameterType.PARAMETER_STRING_ARRAY, Parameter.Type.STRING_ARRAY),
    "float_list": (ParameterType.PARAMETER_DOUBLE_ARRAY, Parameter.Type.DOUBLE_ARRAY),
}


def _coerce(spec: ParamSpec, value: Any) -> tuple[Any, str | None]:
    kind = spec.kind
    if kind == "float" and isinstance(value, int) and not isinstance(value, bool):
        value = float(value)
    ok = {
        "bool": lambda v: isinstance(v, bool),
        "int": lambda v: isinstance(v, int) and not isinstance(v, bool),
        "float": lambda v: isinstance(v, float),
        "str": lambda v: isinstance(v, str),
        "str_list": lambda v: isinstance(v, (list, tuple)) and all(isinstance(x, str) for x in v),
        "float_list": lambda v: isinstance(v, (list, tuple)) and all(
            isinstance(x, (int, float)) and not isinstance(x, bool) for x in v),
    }[kind](value)
    if not ok:
        return value, f"expected a {kind.replace('_', ' ')}, got {value!r}"
    if kind == "str_list":
        value = list(value)
    if kind == "float_list":
        value = [float(x) for x in value]
    if spec.check is not None:
        reason = spec.check(value)
        if reason:
            return value, f"{reason} (got {value!r})"
    return value, None


def declare_parameters(node: Node, specs: Sequence[ParamSpec]) -> dict[str, Any]:
    """Declare and check ``specs`` on ``node``; returns the live dict of values.

    Raises :class:`ParameterError` naming the parameter when a start value is bad.
    Later sets go through the same checks (on-set callback) and update the dict.
    """
    values: dict[str, Any] = {}
    by_name = {s.name: s for s in specs}
    for spec in specs:
        ros_type, py_type = _TYPES[spec.kind]
        desc = ParameterDescriptor(
            name=spec.name,
            description=spec.description,
            read_only=spec.read_only,
            additional_constraints=spec.constraints,
        )
        if spec.kind == "float":
            desc.dynamic_typing = True  # accept rate:=1 as well as rate:=1.0
        else:
            desc.type = ros_type
        try:
            if spec.kind == "str_list":
                param = node.declare_parameter(spec.name, py_type, desc)
                if param.type_ == Parameter.Type.NOT_SET:
                    # rclpy types an empty list value as a byte array, and a parameter declared
                    # with a type only is "not set": one such parameter empties the whole answer of
                    # `ros2 param get/dump`.  Give it its (empty) string-array default directly.
                    default = list(spec.default) if isinstance(spec.default, list) else []
                    node._parameters[spec.name] = Parameter(spec.name, py_type, default)
                    value = default
                else:
                    value = param.value
            else:
                value = node.declare_parameter(spec.name, spec.default, desc).value
        except Exception as exc:  # InvalidParameterTypeException and friends
            raise ParameterError(f"parameter {spec.name}: {exc}") from None
        value, reason = _coerce(spec, value)
        if reason:
            raise ParameterError(f"parameter {spec.name}: {reason}")
        values[spec.name] = value

    def on_set(params: list[Parameter]) -> SetParametersResult:
        for p in params:
            spec = by_name.get(p.name)
            if spec is None:
                continue
            _, reason = _coerce(spec, p.value)
            if reason:
                return SetParametersResult(successful=False, reason=f"parameter {p.name}: {reason}")
        return SetParametersResult(successful=True)

    def post_set(params: list[Parameter]) -> None:
        for p in params:
            spec = by_name.get(p.name)
            if spec is not None:
                values[p.name] = _coerce(spec, p.value)[0]

    node.add_on_set_parameters_callback(on_set)
    node.add_post_set_parameters_callback(post_set)
    return values


def reject_unknown_overrides(
    node: Node, specs: Sequence[ParamSpec], *, shared: frozenset[str] = frozenset()
) -> None:
    """Raise :class:`ParameterError` naming every start value given for an undeclared name.

    Start values come from ``-p name:=value`` and params files (entries for this node
    and for ``/**``). ROS-standard names (:data:`ROS_STANDARD_PARAMETERS`,
    ``qos_overrides.*``) and every parameter declared on the node are accepted; names in
    ``shared`` (set in a ``/**`` section, meant for all nodes) are only warned about.
    """
    overrides = getattr(node, "_parameter_overrides", {}) or {}
    known = {s.name for s in specs}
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
        declared = ", ".join(s.name for s in specs)
        raise ParameterError(
            f"parameter {', '.join(unknown)}: not a parameter of node {node.get_name()} "
            f"(misspelled? it has: {declared})"
        )


def at_least(lo: float) -> Check:
    return lambda v: None if v >= lo else f"must be >= {lo}"


def greater_than(lo: float) -> Check:
    return lambda v: None if v > lo else f"must be > {lo}"


def one_of(*choices: str) -> Check:
    return lambda v: None if v in choices else f"must be one of {', '.join(choices)}"


def non_empty(v: Any) -> str | None:
    return None if v else "must not be empty"


def topic_list(v: Sequence[str]) -> str | None:
    """Check for a list of absolute topic names."""
    bad = [t for t in v if not t.startswith("/") or " " in t]
    return f"topic names must be absolute (start with '/'): {', '.join(bad)}" if bad else None
