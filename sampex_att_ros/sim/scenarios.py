"""Named simulator scenarios: config/scenarios/NAME.yaml -> :class:`Scenario`.

A scenario file is strict YAML: unknown keys, wrong types and missing required
fields raise :class:`ScenarioError` naming the file and the dotted field.
Layout (every assumed number is documented in the file itself)::

    name: str                      # must equal the file stem
    description: str
    start: {year: int, doy: int, sod: float}
    duration_s: float
    seed: int
    dt_s: float                    # truth integration grid (1 or 0.5 s), default 1
    orbit:                         # either tle (lines) or synthetic elements
      tle: {name: str, line1: str, line2: str}
      synthetic: {raan_deg, argp_deg, mean_anomaly_deg, bstar_per_earth_radius,
                  inclination_deg, eccentricity, mean_motion_rev_per_day}
    modes: [{start_s: float (offset from start), mode: NAME, params: {...}}]
    initial: {q_gei_body: [x, y, z, w], omega_body_rps: [3], wheel_speed_rps: float}
    spacecraft: {SpacecraftParams field: value}
    control: {ControlParams field: value}
    sensors: {fss: {...}, tam: {...}, wheel: {...}, mta: {...}}
    telemetry: {TelemetryParams field: value, count_model: {...}}
    faults: [{kind: telemetry_gap|mf_gap|bad_quaternions|ephemeris_offset, ...}]
    acs: {AcsConfig field: value}

Mode names are the ``PointingMode`` names (sun_acquisition, orr, morr_ram,
morr_noram, spin, spin_up, spin_down).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml  # type: ignore[import-untyped]

from sampex_att_ros.core.ephemeris import Tle, synthetic_sampex_tle
from sampex_att_ros.core.errors import CoreError, TleError
from sampex_att_ros.core.geomag import OnboardFieldModel
from sampex_att_ros.core.timescale import decimal_year, utc_from_ydoy

from .control import ControlParams
from .errors import ScenarioError, SimError
from .faults import BadQuaternions, EphemerisOffset, Fault, MfGap, TelemetryGap
from .sensors import FssParams, MtaParams, SensorConfig, TamParams, WheelParams
from .spacecraft import SpacecraftParams
from .telemetry import RsCountModel, TelemetryParams

__all__ = [
    "FIELD_MODEL_YEARS",
    "MODE_NAMES",
    "ModeSpec",
    "Scenario",
    "SyntheticOrbit",
    "load_scenario",
    "scenario_dir",
    "scenario_names",
]

MODE_NAMES = (
    "sun_acquisition",
    "orr",
    "morr_ram",
    "morr_noram",
    "spin",
    "spin_up",
    "spin_down",
)
"""Pointing-law names, in PointingMode order (= sampex_att_msgs/TruthState MODE_*)."""

FIELD_MODEL_YEARS = OnboardFieldModel().valid_years
"""Decimal years a scenario may span: the onboard IGRF-1990 model with its secular
variation (seed 000 section 2; core.geomag.OnboardFieldModel.valid_years), inside
the truth model's IGRF range (ppigrf, 1900-2030)."""


@dataclass(frozen=True)
class SyntheticOrbit:
    """Elements of a SYNTHETIC SAMPEX TLE (core.ephemeris.synthetic_sampex_tle), epoch = start."""

    raan_deg: float = 0.0
    argp_deg: float = 0.0
    mean_anomaly_deg: float = 0.0
    bstar_per_earth_radius: float = 1.0e-5
    inclination_deg: float = 81.7
    eccentricity: float = 0.01254
    mean_motion_rev_per_day: float = 14.895


@dataclass(frozen=True)
class ModeSpec:
    """A pointing-law segment: ``start_s`` offset (s) from the scenario start."""

    start_s: float
    mode: str
    params: dict[str, float] = field(default_factory=dict)

    @property
    def mode_index(self) -> int:
        return MODE_NAMES.index(self.mode)


@dataclass(frozen=True)
class Scenario:
    """A reproducible simulated telemetry span (see module docstring for the file layout)."""

    name: str
    description: str
    start_t_s: float
    duration_s: float
    seed: int
    modes: tuple[ModeSpec, ...]
    tle: Tle | None = None
    orbit: SyntheticOrbit = SyntheticOrbit()
    dt_s: float = 1.0
    initial: dict[str, Any] = field(default_factory=dict)
    spacecraft: SpacecraftParams = field(default_factory=SpacecraftParams)
    control: ControlParams = field(default_factory=ControlParams)
    sensors: SensorConfig = field(default_factory=SensorConfig)
    telemetry: TelemetryParams = field(default_factory=TelemetryParams)
    faults: tuple[Fault, ...] = ()
    acs: dict[str, Any] = field(default_factory=dict)
    source: str = ""

    @property
    def start(self) -> float:
        """Start time, s UTC since 1970 (alias of ``start_t_s``)."""
        return self.start_t_s

    def orbit_tle(self) -> Tle:
        """The scenario TLE, or the SYNTHETIC SAMPEX TLE with epoch at the start."""
        if self.tle is not None:
            return self.tle
        o = self.orbit
        return synthetic_sampex_tle(
            self.start_t_s,
            raan_deg=o.raan_deg,
            argp_deg=o.argp_deg,
            mean_anomaly_deg=o.mean_anomaly_deg,
            bstar_per_earth_radius=o.bstar_per_earth_radius,
            inclination_deg=o.inclination_deg,
            eccentricity=o.eccentricity,
            mean_motion_rev_per_day=o.mean_motion_rev_per_day,
        )


# ---------------------------------------------------------------------------
# file lookup


def scenario_dir() -> Path:
    """config/scenarios of the source tree (or of the installed share directory)."""
    here = Path(__file__).resolve()
    candidates = [here.parents[2] / "config" / "scenarios"]
    for parent in here.parents:
        candidates.append(parent / "share" / "sampex_att_ros" / "config" / "scenarios")
    for c in candidates:
        if c.is_dir():
            return c
    return candidates[0]


def scenario_names() -> list[str]:
    """Names of the shipped scenarios (config/scenarios/*.yaml), sorted."""
    return sorted(p.stem for p in scenario_dir().glob("*.yaml"))


# ---------------------------------------------------------------------------
# strict validation helpers


class _Ctx:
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
# sections

_TOP_REQUIRED = {"name", "description", "start", "duration_s", "seed", "orbit", "modes"}
_TOP_ALLOWED = _TOP_REQUIRED | {
    "dt_s",
    "initial",
    "spacecraft",
    "control",
    "sensors",
    "telemetry",
    "faults",
    "acs",
}


def _start(ctx: _Ctx, value: Any) -> float:
    data = ctx.mapping(value, "start")
    ctx.keys(data, "start", allowed={"year", "doy", "sod"}, required={"year", "doy", "sod"})
    year = ctx.integer(data["year"], "start.year")
    doy = ctx.integer(data["doy"], "start.doy")
    sod = ctx.number(data["sod"], "start.sod")
    try:
        t = float(utc_from_ydoy(year, doy, sod)[0])
    except CoreError as exc:
        raise ctx.fail("start", f"invalid date {year}/{doy:03d}/{sod:g}: {exc}") from exc
    return t


def _check_field_model_range(ctx: _Ctx, t0: float, t1: float, label: str) -> None:
    lo, hi = FIELD_MODEL_YEARS
    y0 = float(decimal_year(t0)[0])
    y1 = float(decimal_year(t1)[0])
    if y0 < lo or y1 >= hi:
        raise ctx.fail(
            "start",
            f"date {label} (decimal year {y0:.3f}-{y1:.3f}) is outside the field model's "
            f"range {lo:.0f}-{hi:.0f}",
        )


def _orbit(ctx: _Ctx, value: Any) -> tuple[Tle | None, SyntheticOrbit]:
    data = ctx.mapping(value, "orbit")
    ctx.keys(data, "orbit", allowed={"tle", "synthetic"}, required=set())
    if ("tle" in data) == ("synthetic" in data):
        raise ctx.fail("orbit", "give exactly one of 'tle' or 'synthetic'")
    if "tle" in data:
        tle_data = ctx.mapping(data["tle"], "orbit.tle")
        ctx.keys(
            tle_data, "orbit.tle", allowed={"name", "line1", "line2"}, required={"line1", "line2"}
        )
        name = ctx.string(tle_data.get("name", "SAMPEX"), "orbit.tle.name")
        l1 = ctx.string(tle_data["line1"], "orbit.tle.line1")
        l2 = ctx.string(tle_data["line2"], "orbit.tle.line2")
        try:
            return Tle(name=name, line1=l1, line2=l2), SyntheticOrbit()
        except TleError as exc:
            raise ctx.fail("orbit.tle", str(exc)) from exc
    orbit = ctx.dataclass_from(SyntheticOrbit, data["synthetic"], "orbit.synthetic")
    return None, orbit


def _modes(ctx: _Ctx, value: Any, duration_s: float) -> tuple[ModeSpec, ...]:
    if not isinstance(value, list) or not value:
        raise ctx.fail("modes", f"expected a non-empty list of mode segments, got {value!r}")
    out: list[ModeSpec] = []
    for i, item in enumerate(value):
        where = f"modes[{i}]"
        data = ctx.mapping(item, where)
        ctx.keys(data, where, allowed={"start_s", "mode", "params"}, required={"start_s", "mode"})
        start = ctx.number(data["start_s"], f"{where}.start_s")
        mode = ctx.string(data["mode"], f"{where}.mode").lower()
        if mode not in MODE_NAMES:
            raise ctx.fail(f"{where}.mode", f"unknown mode {mode!r} (known: {', '.join(MODE_NAMES)})")
        params_raw = ctx.mapping(data.get("params", {}) or {}, f"{where}.params")
        params = {k: ctx.number(v, f"{where}.params.{k}") for k, v in params_raw.items()}
        if out and start <= out[-1].start_s:
            raise ctx.fail(f"{where}.start_s", f"segments must be in increasing time, got {start}")
        if start >= duration_s:
            raise ctx.fail(f"{where}.start_s", f"starts at {start} s, after the end ({duration_s} s)")
        out.append(ModeSpec(start_s=start, mode=mode, params=params))
    if out[0].start_s != 0.0:
        raise ctx.fail("modes[0].start_s", f"the first segment must start at 0, got {out[0].start_s}")
    return tuple(out)


def _initial(ctx: _Ctx, value: Any) -> dict[str, Any]:
    data = ctx.mapping(value, "initial")
    ctx.keys(
        data,
        "initial",
        allowed={"q_gei_body", "omega_body_rps", "wheel_speed_rps"},
        required=set(),
    )
    out: dict[str, Any] = {}
    if "q_gei_body" in data:
        q = np.asarray(ctx.vector(data["q_gei_body"], "initial.q_gei_body", 4))
        if not 0.5 < np.linalg.norm(q) < 1.5:
            raise ctx.fail("initial.q_gei_body", f"not a unit quaternion: {q.tolist()}")
        out["q0_gei_body"] = q / np.linalg.norm(q)
    if "omega_body_rps" in data:
        out["omega0_body_rps"] = np.asarray(ctx.vector(data["omega_body_rps"], "initial.omega_body_rps", 3))
    if "wheel_speed_rps" in data:
        out["wheel_speed0_rps"] = ctx.number(data["wheel_speed_rps"], "initial.wheel_speed_rps")
    return out


def _sensors(ctx: _Ctx, value: Any) -> SensorConfig:
    data = ctx.mapping(value, "sensors")
    classes = {"fss": FssParams, "tam": TamParams, "wheel": WheelParams, "mta": MtaParams}
    ctx.keys(data, "sensors", allowed=set(classes), required=set())
    kwargs = {k: ctx.dataclass_from(classes[k], v, f"sensors.{k}") for k, v in data.items()}
    return SensorConfig(**kwargs)


def _telemetry(ctx: _Ctx, value: Any) -> TelemetryParams:
    data = dict(ctx.mapping(value, "telemetry"))
    extra: dict[str, Any] = {}
    if "count_model" in data:
        extra["count_model"] = ctx.dataclass_from(
            RsCountModel, data.pop("count_model"), "telemetry.count_model"
        )
    if "ps_phase_s" in data and data["ps_phase_s"] is not None:
        phase = ctx.number(data["ps_phase_s"], "telemetry.ps_phase_s")
        if not 0.0 <= phase <= 5.0:
            raise ctx.fail("telemetry.ps_phase_s", f"expected in [0, 5] s, got {phase}")
    result: TelemetryParams = ctx.dataclass_from(TelemetryParams, data, "telemetry", **extra)
    return result


_FAULT_KINDS: dict[str, Any] = {
    "telemetry_gap": TelemetryGap,
    "mf_gap": MfGap,
    "bad_quaternions": BadQuaternions,
    "ephemeris_offset": EphemerisOffset,
}


def _faults(ctx: _Ctx, value: Any) -> tuple[Fault, ...]:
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


def _fault_from(ctx: _Ctx, cls: Any, data: dict[str, Any], where: str) -> Fault:
    kwargs: dict[str, Any] = {}
    for f in dataclasses.fields(cls):
        if f.name not in data:
            continue
        raw = data[f.name]
        w = f"{where}.{f.name}"
        if f.name == "at_s":
            kwargs[f.name] = tuple(raw)
        elif f.name == "count":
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


def _acs(ctx: _Ctx, value: Any) -> dict[str, Any]:
    data = ctx.mapping(value, "acs")
    try:
        from sampex_att_ros.core.acs import AcsConfig
    except ImportError:  # pragma: no cover - core.acs ships with the package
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


def parse_scenario(data: Any, *, source: str, expected_name: str | None = None) -> Scenario:
    """Validate a parsed YAML document; ``source`` names the file in errors."""
    ctx = _Ctx(source)
    top = ctx.mapping(data, "<top>")
    ctx.keys(top, "", allowed=_TOP_ALLOWED, required=_TOP_REQUIRED)
    name = ctx.string(top["name"], "name")
    if expected_name is not None and name != expected_name:
        raise ctx.fail("name", f"expected {expected_name!r} (the file name), got {name!r}")
    description = ctx.string(top["description"], "description")
    t0 = _start(ctx, top["start"])
    duration = ctx.number(top["duration_s"], "duration_s")
    if not 0.0 < duration <= 3.0 * 86400.0:
        raise ctx.fail("duration_s", f"expected in (0, 259200] s, got {duration}")
    s = top["start"]
    _check_field_model_range(ctx, t0, t0 + duration, f"{s['year']}/{s['doy']:03d}")
    seed = ctx.integer(top["seed"], "seed")
    if seed < 0:
        raise ctx.fail("seed", f"expected >= 0, got {seed}")
    dt = ctx.number(top.get("dt_s", 1.0), "dt_s")
    if dt not in (0.5, 1.0):
        raise ctx.fail("dt_s", f"expected 0.5 or 1.0 s, got {dt}")
    tle, orbit = _orbit(ctx, top["orbit"])
    modes = _modes(ctx, top["modes"], duration)
    initial = _initial(ctx, top["initial"]) if "initial" in top else {}
    spacecraft = (
        ctx.dataclass_from(SpacecraftParams, top["spacecraft"], "spacecraft")
        if "spacecraft" in top
        else SpacecraftParams()
    )
    control = (
        ctx.dataclass_from(ControlParams, top["control"], "control")
        if "control" in top
        else ControlParams()
    )
    sensors = _sensors(ctx, top["sensors"]) if "sensors" in top else SensorConfig()
    telemetry = _telemetry(ctx, top["telemetry"]) if "telemetry" in top else TelemetryParams()
    faults = _faults(ctx, top.get("faults"))
    acs = _acs(ctx, top["acs"]) if "acs" in top else {}
    return Scenario(
        name=name,
        description=description,
        start_t_s=t0,
        duration_s=duration,
        seed=seed,
        modes=modes,
        tle=tle,
        orbit=orbit,
        dt_s=dt,
        initial=initial,
        spacecraft=spacecraft,
        control=control,
        sensors=sensors,
        telemetry=telemetry,
        faults=faults,
        acs=acs,
        source=source,
    )


def load_scenario(name_or_path: str | Path) -> Scenario:
    """Load a shipped scenario by name, or a scenario file by path.

    Raises :class:`ScenarioError` for an unknown name (listing the known ones), an
    unreadable or malformed file, or any invalid field (naming file and field).
    """
    text = str(name_or_path)
    path = Path(text)
    if path.suffix in (".yaml", ".yml") or path.exists():
        if not path.is_file():
            raise ScenarioError(f"{path}: scenario file not found")
        expected = None
    else:
        path = scenario_dir() / f"{text}.yaml"
        if not path.is_file():
            raise ScenarioError(
                f"unknown scenario {text!r} (known: {', '.join(scenario_names()) or 'none'})"
            )
        expected = text
    source = str(path)
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except yaml.YAMLError as exc:
        raise ScenarioError(f"{source}: malformed YAML: {exc}") from exc
    except OSError as exc:
        raise ScenarioError(f"{source}: cannot read: {exc}") from exc
    return parse_scenario(data, source=source, expected_name=expected)
