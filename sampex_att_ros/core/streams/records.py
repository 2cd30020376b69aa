"""Telemetry streams as immutable stacks of arrays.

These records are what the simulator produces, what bags are converted to and
from, and what the estimators consume.  Every record holds a time stack ``t_s``
(float64 (N,), seconds UTC since 1970) and per-sample arrays whose first axis is
N; construction validates the shapes and names the offending field.

Streams (DESIGN section 4, seed 000 section 3):
- :class:`FssSamples`  5 s playback, /sampex/fss
- :class:`TamSamples`  MF sets (<= 5 s), /sampex/tam
- :class:`WheelSamples` 5 s, /sampex/wheel
- :class:`MtaSamples`  5 s, /sampex/mta
- :class:`PsSets`      6 s ephemeris and onboard-model environment, /sampex/ephemeris
- :class:`RsSets`      6 s accumulations stamped by the spacecraft clock, /sampex/rs_set
- :class:`AsSets`      onboard-ACS quaternions, variable cadence, /sampex/as_set
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import MISSING, dataclass, field, fields
from typing import ClassVar, Self

import numpy as np
from numpy.typing import NDArray

from sampex_att_ros.core.arrays import BoolArray, FloatArray, IntArray

__all__ = [
    "AsSets",
    "FssSamples",
    "MtaSamples",
    "PsSets",
    "RsSets",
    "Shapes",
    "TamSamples",
    "WheelSamples",
    "record_columns",
]

#: dtype of a record field by its annotation (empty records, optional fields).
_DTYPES: dict[str, type[np.generic]] = {
    "FloatArray": np.float64, "IntArray": np.int64, "BoolArray": np.bool_, "NDArray[np.uint8]": np.uint8,
}

#: field name -> trailing shape of its (N, ...) array
Shapes = dict[str, tuple[int, ...]]

_FIELDS: dict[type, tuple[tuple[str, ...], tuple[str, ...]]] = {}


def _fields_of(cls: type) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """The dataclass field names of ``cls`` and those of its optional fields (the ones with a
    default), looked up once per class (records are built per sample in the graph:
    ``dataclasses.fields`` each time costs more than the check)."""
    got = _FIELDS.get(cls)
    if got is None:
        fs = fields(cls)
        got = _FIELDS[cls] = (tuple(f.name for f in fs),
                              tuple(f.name for f in fs if f.default_factory is not MISSING))
    return got


def _field_names(cls: type) -> tuple[str, ...]:
    return _fields_of(cls)[0]


def _check(record: object, trailing: Shapes) -> None:
    """Validate that every array field has first axis N = len(t_s) and its trailing shape."""
    t = record.t_s  # type: ignore[attr-defined]
    if not isinstance(t, np.ndarray) or t.ndim != 1:
        raise ValueError(f"{type(record).__name__}.t_s: expected shape (N,), got {np.shape(t)}")
    n = t.shape[0]
    for name in _field_names(type(record)):
        value = getattr(record, name)
        if not isinstance(value, np.ndarray):
            continue
        want = (n, *trailing.get(name, ()))
        if value.shape != want:
            raise ValueError(
                f"{type(record).__name__}.{name}: expected shape {want}, got {value.shape}"
            )


def _nan(*shape: int) -> FloatArray:
    return np.full(shape, np.nan, dtype=np.float64)


def _fill_optional(record: object) -> None:
    """Replace optional fields (those with a default) left empty by (N, ...) arrays of NaN
    (False for bool fields), ``...`` the trailing shape of the empty default."""
    n = record.t_s.shape[0]  # type: ignore[attr-defined]
    for name in _fields_of(type(record))[1]:
        value = getattr(record, name)
        if isinstance(value, np.ndarray) and value.shape[0] == 0 and n > 0:
            fill = False if value.dtype == np.bool_ else np.nan
            object.__setattr__(record, name, np.full((n, *value.shape[1:]), fill, dtype=value.dtype))


class _Stream:
    """Common behaviour of the records: shape checks, length, selection, empty record, concatenation.

    A subclass is a frozen dataclass of (N, ...) arrays, ``t_s`` first; :attr:`trailing`
    names the shape beyond N of each field that is not (N,).  A field with a default
    (an empty array) is optional: left empty it is filled with NaN (False for bools).
    """

    t_s: FloatArray
    #: field name -> trailing shape of its (N, ...) array (fields not named: (N,))
    trailing: ClassVar[Shapes] = {}

    def __post_init__(self) -> None:
        _fill_optional(self)
        _check(self, self.trailing)

    def __len__(self) -> int:
        return int(self.t_s.shape[0])

    def select(self, mask: BoolArray) -> _Stream:
        """A record of the same type holding the samples where ``mask`` is true."""
        kwargs = {}
        for name in _field_names(type(self)):
            value = getattr(self, name)
            kwargs[name] = value[mask] if isinstance(value, np.ndarray) else value
        return type(self)(**kwargs)

    @classmethod
    def empty(cls) -> Self:
        """A record with no rows (dtypes from the field annotations)."""
        fs = fields(cls)  # type: ignore[arg-type]
        return cls(**{f.name: np.zeros((0, *cls.trailing.get(f.name, ())), dtype=_DTYPES[str(f.type)])
                      for f in fs})

    @classmethod
    def concat(cls, parts: Sequence[Self]) -> Self:
        """The rows of ``parts`` in order (an empty record for none)."""
        if not parts:
            return cls.empty()
        if len(parts) == 1:
            return parts[0]
        kwargs = {}
        for name in _field_names(cls):
            values = [getattr(p, name) for p in parts]
            kwargs[name] = np.concatenate(values) if isinstance(values[0], np.ndarray) else values[0]
        return cls(**kwargs)


@dataclass(frozen=True)
class FssSamples(_Stream):
    """Fine sun sensor: angles (rad) and body unit sun vector (zero when absent)."""

    t_s: FloatArray
    sun_present: BoolArray
    alpha_rad: FloatArray
    beta_rad: FloatArray
    sun_body: FloatArray

    trailing: ClassVar[Shapes] = {"sun_body": (3,)}


@dataclass(frozen=True)
class TamSamples(_Stream):
    """Three-axis magnetometer (MF set): measured field, tesla, sampex_body."""

    t_s: FloatArray
    b_body_T: FloatArray

    trailing: ClassVar[Shapes] = {"b_body_T": (3,)}


@dataclass(frozen=True)
class WheelSamples(_Stream):
    """Momentum-wheel tachometer: speed about body +Y, rad/s."""

    t_s: FloatArray
    speed_rps: FloatArray


@dataclass(frozen=True)
class MtaSamples(_Stream):
    """Magnetic torquer assembly telemetry: commanded dipole, A m^2, sampex_body."""

    t_s: FloatArray
    dipole_body_Am2: FloatArray

    trailing: ClassVar[Shapes] = {"dipole_body_Am2": (3,)}


@dataclass(frozen=True)
class PsSets(_Stream):
    """PS sets: ephemeris (gei), geodetic position, onboard-model field (T, gei), sun (gei).

    The ``mdf_*`` fields are the MDF generator's attitude of each set (seed 000 sections
    3-4): ``q_mdf_gei_body`` (N, 4) the most recent AS quaternion of the day (the first one
    of the day before it; direction cosines A = R(q)^T), pitch/zenith/azimuth (N,) rad
    computed from it with this set's position and model field, and
    ``mdf_quaternion_age_s`` (N,) the PS time minus the time of the AS set used.  NaN
    where unknown (no AS set that day, or a source without them); optional (NaN-filled).
    """

    t_s: FloatArray
    sequence: IntArray
    r_gei_m: FloatArray
    v_gei_mps: FloatArray
    lat_rad: FloatArray
    lon_rad: FloatArray
    alt_m: FloatArray
    b_model_gei_T: FloatArray
    sun_gei: FloatArray
    in_eclipse: BoolArray
    q_mdf_gei_body: FloatArray = field(default_factory=lambda: _nan(0, 4))
    mdf_pitch_rad: FloatArray = field(default_factory=lambda: _nan(0))
    mdf_zenith_rad: FloatArray = field(default_factory=lambda: _nan(0))
    mdf_azimuth_rad: FloatArray = field(default_factory=lambda: _nan(0))
    mdf_quaternion_age_s: FloatArray = field(default_factory=lambda: _nan(0))

    trailing: ClassVar[Shapes] = {"r_gei_m": (3,), "v_gei_mps": (3,), "b_model_gei_T": (3,), "sun_gei": (3,),
                                   "q_mdf_gei_body": (4,)}


@dataclass(frozen=True)
class RsSets(_Stream):
    """RS sets: spacecraft-clock stamps (drift and jitter included) and 6 s counts.

    The ``mdf_*`` fields are the MDF generator's RS-set attitude on spin days (seed 000
    sections 3 and 6) at the accumulation midpoint (stamp + 3 s): ``q_mdf_gei_body``
    (N, 4), pitch/zenith/azimuth (N,) rad, and ``mdf_coast`` (N,) true where the coast
    rule (0.1053 rad/s about +Y from the last quaternion) gave it.  NaN (coast false)
    on non-spin days and where unknown; optional (NaN-filled).
    """

    t_s: FloatArray
    sequence: IntArray
    counts: FloatArray
    q_mdf_gei_body: FloatArray = field(default_factory=lambda: _nan(0, 4))
    mdf_pitch_rad: FloatArray = field(default_factory=lambda: _nan(0))
    mdf_zenith_rad: FloatArray = field(default_factory=lambda: _nan(0))
    mdf_azimuth_rad: FloatArray = field(default_factory=lambda: _nan(0))
    mdf_coast: BoolArray = field(default_factory=lambda: np.zeros(0, dtype=np.bool_))

    def __post_init__(self) -> None:
        if self.counts.ndim != 2:
            raise ValueError(f"RsSets.counts: expected shape (N, channels), got {self.counts.shape}")
        _fill_optional(self)
        _check(self, {"counts": (self.counts.shape[1],), "q_mdf_gei_body": (4,)})


@dataclass(frozen=True)
class AsSets(_Stream):
    """AS sets: onboard-ACS attitude quaternions ``q_gei_body`` (x, y, z, w)."""

    t_s: FloatArray
    q_gei_body: FloatArray

    trailing: ClassVar[Shapes] = {"q_gei_body": (4,)}


def record_columns(record: object) -> dict[str, NDArray[np.generic]]:
    """The array fields of a record as columns; ``t_s`` becomes ``"t"`` (for a Synchroniser)."""
    out: dict[str, NDArray[np.generic]] = {}
    for name in _field_names(type(record)):
        value = getattr(record, name)
        if isinstance(value, np.ndarray):
            out["t" if name == "t_s" else name] = value
    return out
