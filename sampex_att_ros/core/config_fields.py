"""Configurations: one frozen dataclass per estimator and per node, every field a described parameter.

Every parameter of the project (an estimator's, and a node's: the player's, the recorder's,
the estimator node's) is a field of one such class, declared once, with :func:`param`
(:func:`duration` for a time in seconds)::

    @dataclass(frozen=True)
    class MyConfig(Config):
        tau_s: float = param(5.0, unit="s", lo=0.0, lo_open=True,
                             description="Markov time constant of b (seed 002 eq 9)")
        mode: str = param("full", choices=("full", "no_b"), description="...")

and everything else is derived from it: the type and range checks on construction
(:meth:`Config.__post_init__`, errors name the field), :meth:`Config.from_mapping`
(unknown keys named), :meth:`Config.specs` (what a node declares as ROS parameters,
with description and constraints, and what the documented config/*.yaml is written
from).  Field types: ``float`` (ints accepted and converted), ``int``, ``bool``,
``str``, ``tuple[float, ...]`` (fixed-length vectors such as an inertia diagonal;
lists accepted) and ``tuple[str, ...]`` (lists of names, any length).  Range rules apply
to numbers and to each element of a vector.  Beyond range and choices a field may be
``required`` (an empty value is refused: with an empty default it must be given) or carry
a ``check`` (``value -> None | what is expected``) for a rule of its own; cross-field rules
go in :meth:`Config.validate`.  ``settable`` marks a node parameter that may be set while
the node runs (every other one is read-only).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import MISSING, dataclass, field, fields
from typing import Any, ClassVar, TypeVar

from .errors import ConfigError

__all__ = ["Check", "Config", "ParamInfo", "direction", "duration", "param"]

C = TypeVar("C", bound="Config")

_KINDS = ("float", "int", "bool", "str", "vector", "strings")

#: A field's own rule: None when the value (already of the field's kind) is acceptable,
#: else what is expected (``"absolute topic names"``).
Check = Callable[[Any], "str | None"]


@dataclass(frozen=True)
class ParamInfo:
    """What one configuration field is: kind, default, unit, range, choices, description,
    whether it is required or settable while a node runs, and its own check."""

    name: str
    kind: str
    default: Any
    description: str
    unit: str = ""
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False
    choices: tuple[str, ...] = ()
    length: int | None = None
    required: bool = False
    settable: bool = False
    check: Check | None = None

    def problem(self, value: Any) -> str | None:
        """None if ``value`` (already of the right kind) is acceptable, else what is expected."""
        if self.required and (value == "" or value == ()):
            return "a value (required)"
        if self.kind == "str" and self.choices and value not in self.choices:
            return f"one of {', '.join(self.choices)}"
        if self.kind == "vector" and self.length is not None and len(value) != self.length:
            return f"{self.length} numbers"
        if self.kind in ("float", "int", "vector"):
            items = list(value) if self.kind == "vector" else [value]
            for v in items:
                below = self.lo is not None and (v <= self.lo if self.lo_open else v < self.lo)
                above = self.hi is not None and (v >= self.hi if self.hi_open else v > self.hi)
                if not math.isfinite(v) or below or above:
                    return self.constraints()
        return self.check(value) if self.check is not None else None

    def parse(self, value: Any) -> Any:
        """``value`` as the field's kind (ints as floats, lists as tuples), checked.

        Raises :class:`ConfigError` saying what is expected and what came
        (``expected a finite number >= 0, got -1.0``); the caller names the field.
        """
        converted = _convert(self, value)
        if converted is None:
            expected = {"float": "a number", "int": "an integer", "bool": "bool", "str": "str",
                        "vector": f"a list of {self.length} numbers",
                        "strings": "a list of strings"}[self.kind]
            hint = (" (YAML reads unquoted on/off/yes/no as booleans"
                    + (f"; use {_words(self.choices)}" if self.choices else "") + ")"
                    if self.kind == "str" and isinstance(value, bool) else "")
            raise ConfigError(f"expected {expected}, got {value!r} ({type(value).__name__}){hint}")
        problem = self.problem(converted)
        if problem is not None:
            raise ConfigError(f"expected {problem}, got {value!r}")
        return converted

    def constraints(self) -> str:
        """Human-readable range (``a finite number > 0 and <= 180``), or the choices."""
        if self.choices:
            return f"one of {', '.join(self.choices)}"
        if self.kind not in ("float", "int", "vector"):
            return "required" if self.required else ""
        parts = ["finite numbers" if self.kind == "vector" else "an integer" if self.kind == "int"
                 else "a finite number"]
        if self.lo is not None:
            parts.append(f"{'>' if self.lo_open else '>='} {self.lo:g}")
        if self.hi is not None:
            parts.append(f"{'<' if self.hi_open else '<='} {self.hi:g}")
        text = parts[0] + (" " + " and ".join(parts[1:]) if len(parts) > 1 else "")
        return text + (f" ({self.length} of them)" if self.kind == "vector" and self.length else "")


def param(
    default: Any,
    *,
    description: str,
    unit: str = "",
    lo: float | None = None,
    hi: float | None = None,
    lo_open: bool = False,
    hi_open: bool = False,
    choices: tuple[str, ...] = (),
    required: bool = False,
    settable: bool = False,
    check: Check | None = None,
) -> Any:
    """A dataclass field with its parameter metadata (see the module doc)."""
    meta = {"param": {"description": description, "unit": unit, "lo": lo, "hi": hi,
                      "lo_open": lo_open, "hi_open": hi_open, "choices": tuple(choices),
                      "required": required, "settable": settable, "check": check}}
    return field(default=default, metadata=meta)


def duration(default: float, *, description: str, zero: bool = False, settable: bool = False) -> Any:
    """A duration field: :func:`param` in seconds, > 0 (>= 0 with ``zero``: 0 s allowed)."""
    return param(default, unit="s", lo=0.0, lo_open=not zero, description=description, settable=settable)


def direction(default: tuple[float, ...], *, description: str) -> Any:
    """A direction field: :func:`param` of a vector with entries in [-1, 1], refused when (near)
    zero (norm below 1e-6; the user normalises it)."""
    return param(default, lo=-1.0, hi=1.0, description=description, check=_nonzero_vector)


def _nonzero_vector(v: tuple[float, ...]) -> str | None:
    return "a non-zero 3-vector" if math.sqrt(sum(x * x for x in v)) < 1e-6 else None


def _kind(type_text: str) -> str:
    t = type_text.replace(" ", "")
    if t.startswith("tuple[float"):
        return "vector"
    if t.startswith("tuple[str"):
        return "strings"
    if t in _KINDS:
        return t
    raise TypeError(f"configuration field type {type_text!r} is not one of float, int, bool, str, "
                    "tuple[float, ...], tuple[str, ...]")


class Config:
    """Mixin for frozen dataclass configurations whose fields are declared with :func:`param`."""

    _specs_cache: ClassVar[dict[type, tuple[ParamInfo, ...]]] = {}
    #: the exception raised on bad values (a subclass of :class:`ConfigError`)
    error: ClassVar[type[ConfigError]] = ConfigError
    #: what the parameters are of, in messages ("unknown ACS parameter(s) ...")
    label: ClassVar[str] = ""

    @classmethod
    def specs(cls) -> tuple[ParamInfo, ...]:
        """Every field as a :class:`ParamInfo`, in declaration order."""
        cached = Config._specs_cache.get(cls)
        if cached is not None:
            return cached
        out = []
        for f in fields(cls):  # type: ignore[arg-type]
            meta = f.metadata.get("param")
            if meta is None:
                raise TypeError(f"{cls.__name__}.{f.name}: declare configuration fields with param()")
            if f.default is MISSING:
                raise TypeError(f"{cls.__name__}.{f.name}: a configuration field needs a default")
            default: Any = f.default
            kind = _kind(f.type.__name__ if isinstance(f.type, type) else str(f.type))
            out.append(ParamInfo(name=f.name, kind=kind, default=default,
                                 length=len(default) if kind == "vector" else None, **meta))
        Config._specs_cache[cls] = tuple(out)
        return Config._specs_cache[cls]

    @classmethod
    def names(cls) -> tuple[str, ...]:
        """The field names, in order."""
        return tuple(s.name for s in cls.specs())

    def __post_init__(self) -> None:
        name = type(self).__name__
        for spec in self.specs():
            try:
                object.__setattr__(self, spec.name, spec.parse(getattr(self, spec.name)))
            except ConfigError as exc:
                raise self.error(f"{name}.{spec.name}: {exc}") from None
        self.validate()

    def validate(self) -> None:
        """Cross-field rules of a subclass (raise :class:`ConfigError` naming the fields)."""

    @classmethod
    def from_mapping(cls: type[C], values: Mapping[str, Any], *, source: str | None = None) -> C:
        """Config from a mapping of field names (ROS parameters, a params-file section).

        Unknown keys, wrong types and out-of-range values raise :class:`ConfigError`
        naming the key and ``source``.
        """
        where = source or cls.__name__
        names = cls.names()
        unknown = sorted(set(values) - set(names))
        if unknown:
            label = f"{cls.label} " if cls.label else ""
            raise cls.error(f"{where}: unknown {label}parameter(s) {', '.join(map(str, unknown))} "
                            f"(known: {', '.join(names)})")
        try:
            return cls(**dict(values))
        except ConfigError as exc:
            if source is None:
                raise
            raise cls.error(f"{source}: {exc}") from None

    @classmethod
    def spec(cls, name: str) -> ParamInfo:
        """The :class:`ParamInfo` of field ``name`` (KeyError if there is none)."""
        for s in cls.specs():
            if s.name == name:
                return s
        raise KeyError(f"{cls.__name__} has no parameter {name!r}")

    def as_mapping(self) -> dict[str, Any]:
        """Field name -> value (vectors as lists), e.g. for a params file."""
        return {s.name: list(v) if isinstance(v := getattr(self, s.name), tuple) else v
                for s in self.specs()}


def _words(items: tuple[str, ...]) -> str:
    """``a, b or c``."""
    return items[0] if len(items) == 1 else f"{', '.join(items[:-1])} or {items[-1]}"


def _convert(spec: ParamInfo, value: Any) -> Any:
    """``value`` as the field's kind, or None when it is not one."""
    if spec.kind == "bool":
        return value if isinstance(value, bool) else None
    if isinstance(value, bool):
        return None
    if spec.kind == "float":
        return float(value) if isinstance(value, (int, float)) else None
    if spec.kind == "int":
        return value if isinstance(value, int) else None
    if spec.kind == "str":
        return value if isinstance(value, str) else None
    if not isinstance(value, (list, tuple)):
        return None
    if spec.kind == "strings":
        return tuple(value) if all(isinstance(v, str) for v in value) else None
    if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
        return tuple(float(v) for v in value)
    return None
