"""Strict validation of parsed scenario YAML (used by sim.scenarios).

:class:`ScenarioReader` wraps one scenario file: every accessor checks the type
of a value and raises :class:`ScenarioError` naming the file and the dotted
field (``orbit.synthetic.raan_deg``, ``modes[1].start_s`` ...) with the expected
and the actual value; :meth:`ScenarioReader.dataclass_from` builds a frozen
parameter dataclass from a mapping, typed like the dataclass's defaults and
refusing unknown keys.  The ``read_*`` functions parse the generic parameter
sections (sensors, telemetry, faults, acs) of sim.scenarios' file layout.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from sampex_att_ros.core.errors import CoreError

from ..core.errors import ScenarioError, SimError
from .faults import AsGap, BadQuaternions, EphemerisOffset, Fault, MfGap, TelemetryGap
from .sensors import FssParams, MtaParams, SensorConfig, TamParams, WheelParams
from .telemetry import RsCountModel, TelemetryParams

__all__ = ["ScenarioReader", "read_acs", "read_faults", "read_sensors", "read_telemetry"]


class ScenarioReader:
    """Typed, strict accessors for one scenario file ``source`` (named in every error)."""

    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, where: str, msg: str) -> ScenarioError:
        return ScenarioError(f"{self.source}: field '{where}': {msg}")

    def mapping(self, value: Any, where: str) -> dict[str, Any]:
        if not isinstance(value, dict):
            raise self.fail(where, f"expected a mapping, got {type(value).__name__}")
        for k in value:
            if not isinstance(k, str):
                raise self.fail(where, f"keys must be strings, got {k!r}")
        return value

    def keys(
        self, value: dict[str, Any], where: str, *, allowed: set[str], required: set[str]
    ) -> None:
        unknown = sorted(set(value) - allowed)
        if unknown:
            raise self.fail(
                f"{where}.{unknown[0]}" if where else unknown[0],
                f"unknown key (allowed: {', '.join(sorted(allowed))})",
            )
        missing = sorted(required - set(value))
        if missing:
            raise self.fail(f"{where}.{missing[0]}" if where else missing[0], "missing required field")

    def number(self, value: Any, where: str) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.fail(where, f"expected a number, got {type(value).__name__} {value!r}")
        if not np.isfinite(value):
            raise self.fail(where, f"expected a finite number, got {value!r}")
        return float(value)

    def integer(self, value: Any, where: str) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.fail(where, f"expected an integer, got {type(value).__name__} {value!r}")
        return int(value)

    def string(self, value: Any, where: str) -> str:
        if not isinstance(value, str):
            raise self.fail(where, f"expected a string, got {type(value).__name__} {value!r}")
        return value

    def boolean(self, value: Any, where: str) -> bool:
        if not isinstance(value, bool):
            raise self.fail(where, f"expected true/false, got {type(value).__name__} {value!r}")
        return value

    def vector(self, value: Any, where: str, n: int) -> tuple[float, ...]:
        if not isinstance(value, list) or len(value) != n:
            raise self.fail(where, f"expected a list of {n} numbers, got {value!r}")
        return tuple(self.number(v, f"{where}[{i}]") for i, v in enumerate(value))

    def like(self, value: Any, default: Any, where: str) -> Any:
        """Coerce ``value`` to the type of a dataclass default."""
        if isinstance(default, bool):
            return self.boolean(value, where)
        if isinstance(default, int):
            return self.integer(value, where)
        if isinstance(default, float):
            return self.number(value, where)
        if isinstance(default, str):
            return self.string(value, where)
        if isinstance(default, tuple):
            if default and isinstance(default[0], tuple):
                if not isinstance(value, list) or len(value) != len(default):
                    raise self.fail(where, f"expected a {len(default)}x{len(default[0])} matrix")
                return tuple(
                    self.vector(row, f"{where}[{i}]", len(default[0])) for i, row in enumerate(value)
                )
            if not isinstance(value, list):
                raise self.fail(where, f"expected a list, got {value!r}")
            return tuple(self.number(v, f"{where}[{i}]") for i, v in enumerate(value))
        raise self.fail(where, "this field cannot be set from a scenario file")

    def dataclass_from(self, cls: Any, value: Any, where: str, **extra: Any) -> Any:
        """Build a frozen dataclass from a mapping, typed like its defaults."""
        data = self.mapping(value, where)
        fields = {f.name: f for f in dataclasses.fields(cls)}
        allowed = set(fields) - set(extra)
        self.keys(data, where, allowed=allowed, required=set())
        kwargs: dict[str, Any] = dict(extra)
        for key, raw in data.items():
            f = fields[key]
            default = f.default
            w = f"{where}.{key}"
            if default is None:
                if raw is None:
                    kwargs[key] = None
                elif key == "rod_coupling_matrix":
                    kwargs[key] = self.like(raw, ((0.0, 0.0, 0.0),) * 3, w)
                else:
                    kwargs[key] = self.number(raw, w)
            else:
                kwargs[key] = self.like(raw, default, w)
        try:
            return cls(**kwargs)
        except (ValueError, TypeError, SimError) as exc:
            raise self.fail(where, str(exc)) from exc


# ---------------------------------------------------------------------------
# parameter sections


def read_sensors(ctx: ScenarioReader, value: Any) -> SensorConfig:
    data = ctx.mapping(value, "sensors")
    classes = {"fss": FssParams, "tam": TamParams, "wheel": WheelParams, "mta": MtaParams}
    ctx.keys(data, "sensors", allowed=set(classes), required=set())
    kwargs = {k: ctx.dataclass_from(classes[k], v, f"sensors.{k}") for k, v in data.items()}
    return SensorConfig(**kwargs)


def read_telemetry(ctx: ScenarioReader, value: Any) -> TelemetryParams:
    data = dict(ctx.mapping(value, "telemetry"))
    extra: dict[str, Any] = {}
    if "count_model" in data:
        extra["count_model"] = ctx.dataclass_from(
            RsCountModel, data.pop("count_model"), "telemetry.count_model"
        )
    if "rs_phase_s" in data:
        raw = data.pop("rs_phase_s")
        phase = None if raw is None else ctx.integer(raw, "telemetry.rs_phase_s")
        if phase is not None and not 0 <= phase <= 5:
            raise ctx.fail("telemetry.rs_phase_s", f"expected a whole second 0-5, got {phase}")
        extra["rs_phase_s"] = phase
    result: TelemetryParams = ctx.dataclass_from(TelemetryParams, data, "telemetry", **extra)
    return result


_FAULT_KINDS: dict[str, Any] = {
    "telemetry_gap": TelemetryGap,
    "as_gap": AsGap,
    "mf_gap": MfGap,
    "bad_quaternions": BadQuaternions,
    "ephemeris_offset": EphemerisOffset,
}


def read_faults(ctx: ScenarioReader, value: Any) -> tuple[Fault, ...]:
    if value is None:
        return ()
    if not isinstance(value, list):
        raise ctx.fail("faults", f"expected a list, got {type(value).__name__}")
    out: list[Fault] = []
    for i, item in enumerate(value):
        where = f"faults[{i}]"
        data = dict(ctx.mapping(item, where))
        if "kind" not in data:
            raise ctx.fail(f"{where}.kind", "missing required field")
        kind = ctx.string(data.pop("kind"), f"{where}.kind")
        if kind not in _FAULT_KINDS:
            raise ctx.fail(
                f"{where}.kind", f"unknown fault kind {kind!r} (known: {', '.join(_FAULT_KINDS)})"
            )
        cls = _FAULT_KINDS[kind]
        required = {
            f.name
            for f in dataclasses.fields(cls)
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
        }
        ctx.keys(data, where, allowed={f.name for f in dataclasses.fields(cls)}, required=required)
        if "at_s" in data:
            raw = data["at_s"]
            if not isinstance(raw, list):
                raise ctx.fail(f"{where}.at_s", f"expected a list of offsets, got {raw!r}")
            data["at_s"] = [ctx.number(v, f"{where}.at_s[{j}]") for j, v in enumerate(raw)]
        out.append(_fault_from(ctx, cls, data, where))
    return tuple(out)


def _fault_from(ctx: ScenarioReader, cls: Any, data: dict[str, Any], where: str) -> Fault:
    kwargs: dict[str, Any] = {}
    for f in dataclasses.fields(cls):
        if f.name not in data:
            continue
        raw = data[f.name]
        w = f"{where}.{f.name}"
        if f.name == "at_s":
            kwargs[f.name] = tuple(raw)
        elif f.name in ("count", "in_coast"):
            kwargs[f.name] = ctx.integer(raw, w)
        elif f.name == "duration_s" and raw is None and cls is BadQuaternions:
            kwargs[f.name] = None
        else:
            kwargs[f.name] = ctx.number(raw, w)
    try:
        fault: Fault = cls(**kwargs)
    except (ValueError, TypeError) as exc:
        raise ctx.fail(where, str(exc)) from exc
    return fault


def read_acs(ctx: ScenarioReader, value: Any) -> dict[str, Any]:
    data = ctx.mapping(value, "acs")
    try:
        from sampex_att_ros.core.acs.config import AcsConfig
    except ImportError:  # pragma: no cover - core.acs.processor ships with the package
        return dict(data)
    defaults = AcsConfig()
    names = {f.name for f in dataclasses.fields(AcsConfig)}
    ctx.keys(data, "acs", allowed=names, required=set())
    out = {k: ctx.like(v, getattr(defaults, k), f"acs.{k}") for k, v in data.items()}
    try:
        AcsConfig(**out)
    except (ValueError, TypeError, CoreError) as exc:
        raise ctx.fail("acs", str(exc)) from exc
    return out
