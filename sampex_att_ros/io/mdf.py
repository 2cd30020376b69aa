"""MDF-style set tables: one whitespace text table per set per UTC day.

The SAMPEX Data Center distributed its sets as whitespace-separated text files
whose header ends with a ``BEGIN DATA`` line (SAMPEX_FACTS "Data Center PS-set
text file").  This module writes and reads the telemetry sets in that style:

=====  =================================================  ==================
file   set                                                record
=====  =================================================  ==================
AS     onboard-ACS attitude quaternions                   AsSets
MF     magnetometer (TAM) field                           TamSamples
PS     ephemeris and onboard-model environment, 6 s       PsSets
RS     rate-set counts, 6 s, spacecraft-clock stamps      RsSets
FSS    playback: fine sun sensor, 5 s                     FssSamples
WHEEL  playback: momentum-wheel tachometer, 5 s           WheelSamples
MTA    playback: magnetic torquer dipole, 5 s             MtaSamples
=====  =================================================  ==================

named ``DIR/<SET>_<YYYYDDD>.txt`` (e.g. ``AS_1992190.txt``).  Each header
documents every column and its unit, then gives the machine-readable line
``COLUMNS name name ...`` and ``BEGIN DATA``.  Every row starts with Year,
Day_of_year and Sec_of_day (UTC, seed 000 section 3 mission time); the sample
time is midnight UTC of that day + Sec_of_day, exactly (the subtraction and
the sum are exact in float64).  Values are SI (rad, T, m, m/s, A m^2) and
printed with ``%.17g``, so every float64 reads back to the same value; NaN is
printed ``nan`` (its payload and sign are not kept); booleans are 0/1.
An empty or absent stream writes no file and reads back as None.

The streams' ``metadata`` (a simulated span's assumed-truth spacecraft constants,
sim.assumed_truth) goes to the side record ``DIR/METADATA.json`` (a JSON object of
strings), read back into ``TelemetryStreams.metadata``.
"""

from __future__ import annotations

import calendar
import json
import re
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..core.astro.timescale import SECONDS_PER_DAY
from ..core.errors import MdfError
from ..core.streams.records import AsSets, FssSamples, MtaSamples, PsSets, RsSets, TamSamples, WheelSamples
from .telemetry_streams import TelemetryStreams, iter_stream_messages
from .text_table import BEGIN_DATA, read_table_lines

__all__ = [
    "MDF_FILE_RE",
    "METADATA_FILE",
    "iter_mdf_messages",
    "mdf_file_name",
    "read_mdf",
    "read_mdf_metadata",
    "read_mdf_table",
    "write_mdf",
]


METADATA_FILE = "METADATA.json"
"""Side record of the streams' metadata strings (module docstring)."""

MDF_FILE_RE = re.compile(r"^(?P<set>[A-Z]+)_(?P<year>\d{4})(?P<doy>\d{3})\.txt$")


@dataclass(frozen=True)
class _Col:
    name: str
    unit: str
    doc: str
    integer: bool = False


_TIME_COLS = (
    _Col("Year", "-", "calendar year (UTC)", True),
    _Col("Day_of_year", "-", "day of year (UTC), 1 = 1 January", True),
    _Col("Sec_of_day", "s", "seconds since 00:00:00 UTC of the day"),
)


def _xyz(prefix: str, unit: str, doc: str, axes: str = "XYZ") -> tuple[_Col, ...]:
    return tuple(_Col(f"{prefix}_{a}", unit, f"{doc}, {a} component") for a in axes)


@dataclass(frozen=True)
class _Table:
    """One set: its record field -> columns, and the record type."""

    key: str  # TelemetryStreams field
    title: str
    record: type
    fields: tuple[tuple[str, tuple[_Col, ...]], ...]
    kinds: dict[str, Any]


_TABLES: dict[str, _Table] = {
    "AS": _Table(
        "as_sets",
        "AS set: onboard-ACS attitude quaternion q_gei_body (sampex_body in gei, v_gei = R(q) v_body), "
        "ROS order (x, y, z, w)",
        AsSets,
        (("q_gei_body", _xyz("Q", "-", "quaternion", "XYZW")),),
        {},
    ),
    "MF": _Table(
        "tam",
        "MF set: three-axis magnetometer (TAM) measured field, sampex_body frame",
        TamSamples,
        (("b_body_T", _xyz("B_body", "T", "measured field, sampex_body")),),
        {},
    ),
    "PS": _Table(
        "ps",
        "PS set: ephemeris (gei = sgp4 TEME as GEI of date) and onboard-model environment, every 6 s",
        PsSets,
        (
            ("sequence", (_Col("Sequence", "-", "PS set index within the day", True),)),
            ("r_gei_m", _xyz("GEI", "m", "position, gei")),
            ("v_gei_mps", _xyz("GEI_V", "m/s", "velocity, gei")),
            ("lat_rad", (_Col("Latitude", "rad", "geodetic latitude (WGS-84)"),)),
            ("lon_rad", (_Col("Longitude", "rad", "longitude, east positive, (-pi, pi]"),)),
            ("alt_m", (_Col("Altitude", "m", "height above the WGS-84 ellipsoid"),)),
            ("b_model_gei_T", _xyz("B_model", "T", "onboard-model field, gei")),
            ("sun_gei", _xyz("Sun", "-", "modelled sun unit vector, gei")),
            ("in_eclipse", (_Col("Eclipse", "0/1", "1 in umbra or penumbra", True),)),
            ("q_mdf_gei_body", _xyz("MDF_Q", "-", "MDF attitude: most recent AS quaternion of the day "
                                    "(the first one before it; seed 000 sections 3-4), sampex_body in gei; "
                                    "direction cosines A = R(q)^T", "XYZW")),
            ("mdf_pitch_rad", (_Col("MDF_Pitch", "rad", "MDF pitch of particles down the boresight"),)),
            ("mdf_zenith_rad", (_Col("MDF_Zenith", "rad", "MDF boresight angle from local zenith"),)),
            ("mdf_azimuth_rad", (_Col("MDF_Azimuth", "rad", "MDF boresight azimuth, north toward east"),)),
            ("mdf_quaternion_age_s", (_Col("MDF_Q_age", "s", "PS time minus time of the AS set used"),)),
        ),
        {"sequence": np.int64, "in_eclipse": np.bool_},
    ),
    "RS": _Table(
        "rs",
        "RS set: payload counts accumulated for 6 s from the stamp "
        "(spacecraft clock, drift and jitter included)",
        RsSets,
        (
            ("sequence", (_Col("Sequence", "-", "RS set index within the day", True),)),
            ("q_mdf_gei_body", _xyz("MDF_Q", "-", "MDF spin-day attitude at stamp + 3 s (seed 000 "
                                    "sections 3, 6), sampex_body in gei, NaN off spin days", "XYZW")),
            ("mdf_pitch_rad", (_Col("MDF_Pitch", "rad", "MDF pitch at stamp + 3 s"),)),
            ("mdf_zenith_rad", (_Col("MDF_Zenith", "rad", "MDF zenith angle at stamp + 3 s"),)),
            ("mdf_azimuth_rad", (_Col("MDF_Azimuth", "rad", "MDF azimuth at stamp + 3 s"),)),
            ("mdf_coast", (_Col("MDF_Coast", "0/1", "1 = coast rule, 0.1053 rad/s about +Y", True),)),
        ),
        {"sequence": np.int64, "mdf_coast": np.bool_},
    ),
    "FSS": _Table(
        "fss",
        "FSS playback: fine sun sensor, boresight +Y; alpha = atan2(s_x, s_y), beta = atan2(s_z, s_y)",
        FssSamples,
        (
            ("sun_present", (_Col("Sun_present", "0/1", "1 when the sun is in the field of view", True),)),
            ("alpha_rad", (_Col("Alpha", "rad", "FSS angle about body Z"),)),
            ("beta_rad", (_Col("Beta", "rad", "FSS angle about body X"),)),
            ("sun_body", _xyz("Sun_body", "-", "measured sun unit vector, sampex_body (0 when absent)")),
        ),
        {"sun_present": np.bool_},
    ),
    "WHEEL": _Table(
        "wheel",
        "WHEEL playback: momentum-wheel tachometer, speed about body +Y",
        WheelSamples,
        (("speed_rps", (_Col("Speed", "rad/s", "wheel speed about body +Y"),)),),
        {},
    ),
    "MTA": _Table(
        "mta",
        "MTA playback: magnetic torquer assembly commanded dipole, sampex_body frame",
        MtaSamples,
        (("dipole_body_Am2", _xyz("Dipole", "A m^2", "commanded dipole, sampex_body")),),
        {},
    ),
}

#: Set name -> TelemetryStreams field of the tables this module writes.
def _rs_count_cols(width: int) -> tuple[_Col, ...]:
    return tuple(_Col(f"Count_{k}", "counts", f"counts of rate channel {k} in 6 s") for k in range(width))


def _columns(name: str, record: Any) -> list[tuple[_Col, NDArray[Any]]]:
    """(column, values (N,)) of a record, time columns excluded."""
    table = _TABLES[name]
    out: list[tuple[_Col, NDArray[Any]]] = []
    for fname, cols in table.fields:
        values = np.asarray(getattr(record, fname))
        values = values.reshape(values.shape[0], -1)
        out.extend((c, values[:, k]) for k, c in enumerate(cols))
    if name == "RS":
        counts = np.asarray(record.counts, dtype=np.float64)
        out.extend((c, counts[:, k]) for k, c in enumerate(_rs_count_cols(counts.shape[1])))
    return out


def _day_start(year: int, doy: int) -> float:
    return float(calendar.timegm((year, 1, 1, 0, 0, 0, 0, 0, 0))) + (doy - 1) * SECONDS_PER_DAY


def mdf_file_name(set_name: str, day_start_s: float) -> str:
    """``<SET>_<YYYYDDD>.txt`` of the UTC day starting at ``day_start_s``."""
    tm = time.gmtime(day_start_s)
    return f"{set_name}_{tm.tm_year:04d}{tm.tm_yday:03d}.txt"


def _header(name: str, cols: list[_Col], day_start_s: float, rows: int) -> str:
    tm = time.gmtime(day_start_s)
    lines = [
        f"SAMPEX telemetry set table: {_TABLES[name].title}",
        f"Day: {tm.tm_year:04d}-{tm.tm_yday:03d} ({time.strftime('%Y-%m-%d', tm)}), rows: {rows}",
        "Time: the sample time (UTC) is 00:00:00 UTC of Year/Day_of_year plus Sec_of_day.",
        "Numbers: SI units; floats printed with 17 significant digits (%.17g, exact float64);",
        "  nan = missing or invalid value; 0/1 columns are booleans; whitespace separated.",
        "Columns (0-based index, name, unit, meaning):",
    ]
    lines += [f"  {i:3d}  {c.name:<14s} {c.unit:<7s} {c.doc}" for i, c in enumerate(cols)]
    lines.append("COLUMNS " + " ".join(c.name for c in cols))
    lines.append(BEGIN_DATA)
    return "\n".join(lines)


def _plan(directory: Path, streams: TelemetryStreams) -> list[tuple[Path, str, str]]:
    """(path, header, body) of every file to write."""
    files: list[tuple[Path, str, str]] = []
    for name, table in _TABLES.items():
        record = getattr(streams, table.key)
        if record is None or len(record) == 0:
            continue
        t = np.asarray(record.t_s, dtype=np.float64)
        if not np.all(np.isfinite(t)):
            raise MdfError(f"{name} set: t_s holds non-finite times")
        day0 = np.floor(t / SECONDS_PER_DAY) * SECONDS_PER_DAY
        sod = t - day0  # exact (Sterbenz): day0 <= t < 2 day0 for t after 2 Jan 1970
        body_cols = _columns(name, record)
        cols = list(_TIME_COLS) + [c for c, _ in body_cols]
        for d in np.unique(day0):
            rows = np.flatnonzero(day0 == d)
            tm = time.gmtime(float(d))
            parts = [np.full(rows.size, tm.tm_year), np.full(rows.size, tm.tm_yday), sod[rows]]
            parts += [v[rows] for _, v in body_cols]
            fmt = ["%d" if c.integer else "%.17g" for c in cols]
            text_rows = [
                " ".join(
                    f % (int(p[i]) if c.integer else float(p[i]))
                    for f, c, p in zip(fmt, cols, parts, strict=True)
                )
                for i in range(rows.size)
            ]
            files.append(
                (
                    directory / mdf_file_name(name, float(d)),
                    _header(name, cols, float(d), rows.size),
                    "\n".join(text_rows),
                )
            )
    return files


def write_mdf(directory: Path | str, streams: TelemetryStreams) -> list[Path]:
    """Write the AS/MF/PS/RS tables (and FSS/WHEEL/MTA playback tables) of ``streams``.

    Creates ``directory`` if needed; refuses (MdfError naming it, nothing written) when
    any target file already exists. Returns the files written, sorted.
    """
    directory = Path(directory)
    if directory.exists() and not directory.is_dir():
        raise MdfError(f"MDF directory {directory}: exists and is not a directory")
    files = _plan(directory, streams)
    if streams.metadata:
        files.append((directory / METADATA_FILE, json.dumps(streams.metadata, sort_keys=True, indent=1), ""))
    clash = [str(p) for p, _, _ in files if p.exists()]
    if clash:
        raise MdfError(f"MDF table {clash[0]}: already exists, not overwriting")
    directory.mkdir(parents=True, exist_ok=True)
    for path, header, body in files:
        path.write_text(header + "\n" + body + ("\n" if body else ""), encoding="ascii")
    return sorted(p for p, _, _ in files)


def read_mdf_table(path: Path | str) -> dict[str, NDArray[np.float64]]:
    """Column name -> float64 values (N,) of one table file, with ``t_s`` added."""
    path = Path(path)
    lines, begin = read_table_lines(path, "MDF table", MdfError)
    names = next((ln.split()[1:] for ln in lines[:begin] if ln.startswith("COLUMNS ")), None)
    if not names or names[:3] != [c.name for c in _TIME_COLS]:
        raise MdfError(f"MDF table {path}: header lacks 'COLUMNS Year Day_of_year Sec_of_day ...'")
    data = np.empty((0, len(names)), dtype=np.float64)
    body = [ln for ln in lines[begin + 1 :] if ln.strip()]
    if body:
        try:
            data = np.array([[float(x) for x in ln.split()] for ln in body], dtype=np.float64)
        except ValueError as exc:
            raise MdfError(f"MDF table {path}: bad number: {exc}") from exc
        if data.ndim != 2 or data.shape[1] != len(names):
            widths = sorted({len(ln.split()) for ln in body})
            raise MdfError(f"MDF table {path}: expected {len(names)} columns per row, got {widths}")
    out = {n: data[:, k] for k, n in enumerate(names)}
    years, doys = out["Year"].astype(np.int64), out["Day_of_year"].astype(np.int64)
    day0 = np.array([_day_start(int(y), int(d)) for y, d in zip(years, doys, strict=True)], dtype=np.float64)
    out["t_s"] = day0 + out["Sec_of_day"]
    return out


def _record(name: str, path_desc: str, cols: dict[str, NDArray[np.float64]]) -> Any:
    table = _TABLES[name]
    kwargs: dict[str, Any] = {"t_s": cols["t_s"]}
    for fname, fcols in table.fields:
        missing = [c.name for c in fcols if c.name not in cols]
        if missing:
            raise MdfError(f"MDF {path_desc}: missing columns {', '.join(missing)}")
        stack = np.stack([cols[c.name] for c in fcols], axis=1)
        value = stack[:, 0] if len(fcols) == 1 else stack
        kind = table.kinds.get(fname)
        kwargs[fname] = value.astype(kind) if kind is not None else value
    if name == "RS":
        keys = sorted((k for k in cols if k.startswith("Count_")), key=lambda k: int(k.split("_")[1]))
        kwargs["counts"] = (
            np.stack([cols[k] for k in keys], axis=1) if keys else np.zeros((len(cols["t_s"]), 0))
        )
    return table.record(**kwargs)


def read_mdf(directory: Path | str) -> TelemetryStreams:
    """The streams of the tables in ``directory`` (inverse of :func:`write_mdf`).

    A set without files is None; truth is never in MDF tables.
    """
    directory = Path(directory)
    if not directory.is_dir():
        raise MdfError(f"MDF directory {directory}: no such directory")
    found: dict[str, list[Path]] = {}
    for p in sorted(directory.iterdir()):
        m = MDF_FILE_RE.match(p.name)
        if m and m.group("set") in _TABLES:
            found.setdefault(m.group("set"), []).append(p)
    values: dict[str, Any] = {}
    for name, paths in found.items():
        tables = [read_mdf_table(p) for p in paths]
        common = set(tables[0])
        for p, t in zip(paths, tables, strict=True):
            if set(t) != common:
                raise MdfError(f"MDF table {p}: columns differ from {paths[0].name}")
        cols = {k: np.concatenate([t[k] for t in tables]) for k in common}
        order = np.argsort(cols["t_s"], kind="stable")
        cols = {k: v[order] for k, v in cols.items()}
        values[_TABLES[name].key] = _record(name, f"{name} tables in {directory}", cols)
    values["metadata"] = read_mdf_metadata(directory)
    return TelemetryStreams(**values)


def read_mdf_metadata(directory: Path | str) -> dict[str, str]:
    """The side record ``DIR/METADATA.json`` (strings; {} when absent); MdfError naming it."""
    side = Path(directory) / METADATA_FILE
    if not side.is_file():
        return {}
    try:
        meta = json.loads(side.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise MdfError(f"MDF metadata {side}: unreadable: {exc}") from exc
    if not isinstance(meta, dict) or not all(isinstance(v, str) for v in meta.values()):
        raise MdfError(f"MDF metadata {side}: expected a JSON object of strings")
    return {str(k): v for k, v in meta.items()}


def iter_mdf_messages(directory: Path | str) -> Iterator[tuple[str, str, int, bytes]]:
    """(topic, msgtype, t_ns, cdr_bytes) of the tables in ``directory``, in time order.

    The same messages :func:`~sampex_att_ros.io.telemetry_bag.write_telemetry_bag` would
    store for these streams, so a player can replay an MDF directory like a bag.
    """
    return iter_stream_messages(read_mdf(directory))
