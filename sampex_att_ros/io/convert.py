"""Record <-> message converters: one pair per telemetry and truth stream and per output of the
built-in estimators.

The stream table (:mod:`sampex_att_ros.io.streams`) names each stream once: topic,
message type, record type and its two functions (those of an estimator output as
``module:function`` in its registration, :mod:`sampex_att_ros.io.registry`, so an estimator
outside the package brings its own).  Call them through it:
``stream("fss").to_messages(record, types=...)`` and ``stream("fss").from_messages(msgs)``.

Each stream has two pairs of converters.  The columnar pair, ``*_to_columns(record)`` and
``*_from_columns(columns)``, gives the message fields of every sample as columns named by
dotted paths (``header.stamp.sec``, ``sun_body.x``: one array of N rows, or one value every
message shares) and the record of such columns; bags are read and written through them
whole (:mod:`sampex_att_ros.io.cdr_columns` turns columns into CDR bytes and back, every
message of a topic at once).  The message pair serves the nodes, one message at a time:

* ``*_to_messages(record, b)`` builds one message per sample with the
  :class:`MessageBuilder` ``b``, which carries the stream's message class (``b.cls``) and
  the class resolver: :func:`rosbags_types` (the default; the project type store) or the
  nodes' ``message_class`` (the generated rclpy classes).  Both kinds of class are built
  with keyword arguments of the same names, with plain Python scalars and numpy arrays for
  sequences, so one code path serves bags and nodes.
* ``*_from_messages(messages)`` only reads attributes, so it accepts rosbags and rclpy
  messages alike.

The two pairs state each stream's field mapping twice (building messages by a generic walk
over columns, or reading columns of message attributes, costs a node more per message than
these hand-written ones); test_cdr_columns checks on real bags that they agree bit for bit,
both ways.  The simulator's events (TruthEvent: a
free-text detail, a model of any length) have only the message converters.

Frames: body-frame streams carry ``header.frame_id = "sampex_body"``; ephemeris,
AS sets and truth carry ``"gei"``.  ``MagneticField.magnetic_field_covariance``
is all zeros (ROS: unknown) unless a noise sigma is given (diagonal sigma^2).
Values are copied as they are: a NaN field is written as NaN.  Float64 record
fields are carried in float64 message fields (bit-exact); RS counts are float32
in the message (integers up to 2**24 are exact).  Time stamps:
:mod:`sampex_att_ros.io.timestamps`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..core.acs.records import AcsStatusSamples
from ..core.arrays import FloatArray
from ..core.astro.frames import attitude_matrix
from ..core.ground.records import GroundAttitude
from ..core.rtsf.records import RtsfOdometry, RtsfStates, RtsfStateSamples
from ..core.streams.records import AsSets, FssSamples, MtaSamples, PsSets, RsSets, TamSamples, WheelSamples
from ..core.streams.truth import RsTruth, SimEvent, TruthSamples
from .timestamps import NS_PER_S, ns_to_t_s, stamp_ns, stamp_to_t_s, t_s_to_ns
from .typestore import project_typestore

__all__ = [
    "BODY_FRAME",
    "GEI_FRAME",
    "WHEEL_JOINT",
    "Columns",
    "MessageBuilder",
    "TypeResolver",
    "rosbags_types",
]

BODY_FRAME = "sampex_body"
GEI_FRAME = "gei"
WHEEL_JOINT = "momentum_wheel"

TypeResolver = Callable[[str], Any]
#: Message fields by dotted path: an array of N rows (one per message), or one value for all.
Columns = Mapping[str, Any]


# -- message classes ------------------------------------------------------------------------
def rosbags_types(name: str) -> Any:
    """The rosbags class of ``name`` (``pkg/msg/Name``) from the project type store."""
    try:
        return project_typestore().types[name]
    except KeyError:
        raise KeyError(f"message type {name}: not in the project type store") from None


class MessageBuilder:
    """The message type of one stream (``msgtype``, its class ``cls``) and its common
    sub-messages, for one resolver."""

    def __init__(self, msgtype: str, types: TypeResolver | None = None) -> None:
        self.msgtype = msgtype
        self.types = rosbags_types if types is None else types
        self.cls = self.types(msgtype)
        self.Time = self.types("builtin_interfaces/msg/Time")
        self.Header = self.types("std_msgs/msg/Header")
        self.Vector3 = self.types("geometry_msgs/msg/Vector3")
        self.Quaternion = self.types("geometry_msgs/msg/Quaternion")

    def time(self, ns: int) -> Any:
        sec, nsec = divmod(int(ns), NS_PER_S)
        return self.Time(sec=sec, nanosec=nsec)

    def header(self, ns: int, frame_id: str) -> Any:
        return self.Header(stamp=self.time(ns), frame_id=frame_id)

    def vec(self, v: NDArray[np.float64]) -> Any:
        return self.Vector3(x=float(v[0]), y=float(v[1]), z=float(v[2]))

    def quat(self, q: NDArray[np.float64]) -> Any:
        return self.Quaternion(x=float(q[0]), y=float(q[1]), z=float(q[2]), w=float(q[3]))


# -- helpers --------------------------------------------------------------------------------
def _msg_stamps(msgs: Sequence[Any]) -> FloatArray:
    return ns_to_t_s(np.fromiter((stamp_ns(m.header.stamp) for m in msgs), dtype=np.int64, count=len(msgs)))


def _msg_vec3(vs: Sequence[Any]) -> FloatArray:
    return np.array([(v.x, v.y, v.z) for v in vs], dtype=np.float64).reshape(len(vs), 3)


def _msg_quat(qs: Sequence[Any]) -> FloatArray:
    return np.array([(q.x, q.y, q.z, q.w) for q in qs], dtype=np.float64).reshape(len(qs), 4)


def _mdf_message_fields(b: MessageBuilder, sets: PsSets | RsSets, i: int) -> dict[str, Any]:
    """The MDF attitude fields of Ephemeris / RateSet message ``i`` of PS or RS sets."""
    return {"mdf_orientation": b.quat(sets.q_mdf_gei_body[i]), "mdf_pitch": float(sets.mdf_pitch_rad[i]),
            "mdf_zenith": float(sets.mdf_zenith_rad[i]), "mdf_azimuth": float(sets.mdf_azimuth_rad[i])}


def _msg_mdf_fields(msgs: Sequence[Any], extra: str, extra_field: str) -> dict[str, Any]:
    """The MDF attitude fields of Ephemeris / RateSet messages; {} (record fill values) for
    messages recorded before those fields existed."""
    if not msgs or not hasattr(msgs[0], "mdf_orientation"):
        return {}
    out: dict[str, Any] = {
        "q_mdf_gei_body": _msg_quat([m.mdf_orientation for m in msgs]),
        "mdf_pitch_rad": np.array([m.mdf_pitch for m in msgs], dtype=np.float64),
        "mdf_zenith_rad": np.array([m.mdf_zenith for m in msgs], dtype=np.float64),
        "mdf_azimuth_rad": np.array([m.mdf_azimuth for m in msgs], dtype=np.float64),
    }
    dtype = np.bool_ if extra == "mdf_coast" else np.float64
    out[extra_field] = np.array([getattr(m, extra) for m in msgs], dtype=dtype)
    return out


def _stamp_columns(path: str, t_s: Any) -> dict[str, Any]:
    """``path.sec`` and ``path.nanosec`` of float seconds ``t_s`` (nearest ns)."""
    sec, nsec = np.divmod(t_s_to_ns(t_s), NS_PER_S)
    return {f"{path}.sec": sec, f"{path}.nanosec": nsec}


def _header_columns(t_s: Any, frame_id: str) -> dict[str, Any]:
    return {**_stamp_columns("header.stamp", t_s), "header.frame_id": frame_id}


def _vec_columns(path: str, v: Any) -> dict[str, Any]:
    v = np.asarray(v, dtype=np.float64)
    return {f"{path}.x": v[..., 0], f"{path}.y": v[..., 1], f"{path}.z": v[..., 2]}


def _quat_columns(path: str, q: Any) -> dict[str, Any]:
    q = np.asarray(q, dtype=np.float64)
    return {f"{path}.x": q[:, 0], f"{path}.y": q[:, 1], f"{path}.z": q[:, 2], f"{path}.w": q[:, 3]}


def _time_of(c: Columns, path: str) -> FloatArray:
    """Float seconds of the ``path`` Time columns."""
    sec = np.asarray(c[f"{path}.sec"], dtype=np.int64)
    nsec = np.asarray(c[f"{path}.nanosec"], dtype=np.int64)
    return ns_to_t_s(sec * NS_PER_S + nsec)


def _stamps(c: Columns) -> FloatArray:
    return _time_of(c, "header.stamp")


def _f64(c: Columns, path: str) -> FloatArray:
    return np.asarray(c[path], dtype=np.float64)


def _vec3(c: Columns, path: str) -> FloatArray:
    return np.stack([_f64(c, f"{path}.{k}") for k in "xyz"], axis=-1).reshape(-1, 3)


def _quat(c: Columns, path: str) -> FloatArray:
    return np.stack([_f64(c, f"{path}.{k}") for k in "xyzw"], axis=-1).reshape(-1, 4)


def _bools(c: Columns, path: str) -> NDArray[np.bool_]:
    return np.asarray(c[path]).astype(np.bool_)


# -- FSS ------------------------------------------------------------------------------------
def fss_to_columns(fss: FssSamples) -> dict[str, Any]:
    """SunSensor columns (frame sampex_body) of an FSS stream."""
    return {**_header_columns(fss.t_s, BODY_FRAME), "sun_present": fss.sun_present, "alpha": fss.alpha_rad,
            "beta": fss.beta_rad, **_vec_columns("sun_body", fss.sun_body)}


def fss_from_columns(c: Columns) -> FssSamples:
    """FssSamples of SunSensor columns."""
    return FssSamples(t_s=_stamps(c), sun_present=_bools(c, "sun_present"), alpha_rad=_f64(c, "alpha"),
                      beta_rad=_f64(c, "beta"), sun_body=_vec3(c, "sun_body"))


def fss_to_messages(fss: FssSamples, b: MessageBuilder) -> list[Any]:
    """SunSensor messages (frame sampex_body) of an FSS stream."""
    cls = b.cls
    ns = t_s_to_ns(fss.t_s)
    return [
        cls(
            header=b.header(ns[i], BODY_FRAME),
            sun_present=bool(fss.sun_present[i]),
            alpha=float(fss.alpha_rad[i]),
            beta=float(fss.beta_rad[i]),
            sun_body=b.vec(fss.sun_body[i]),
        )
        for i in range(len(fss))
    ]


def fss_from_messages(msgs: Sequence[Any]) -> FssSamples:
    """FssSamples of SunSensor messages."""
    return FssSamples(
        t_s=_msg_stamps(msgs),
        sun_present=np.array([bool(m.sun_present) for m in msgs], dtype=np.bool_),
        alpha_rad=np.array([m.alpha for m in msgs], dtype=np.float64),
        beta_rad=np.array([m.beta for m in msgs], dtype=np.float64),
        sun_body=_msg_vec3([m.sun_body for m in msgs]),
    )


# -- TAM ------------------------------------------------------------------------------------
def tam_to_columns(tam: TamSamples, *, noise_sigma_T: float | None = None) -> dict[str, Any]:
    """MagneticField columns (T, frame sampex_body); covariance zeros or diag(sigma^2)."""
    cov = np.zeros(9, dtype=np.float64)
    if noise_sigma_T is not None:
        cov[[0, 4, 8]] = float(noise_sigma_T) ** 2
    return {**_header_columns(tam.t_s, BODY_FRAME), **_vec_columns("magnetic_field", tam.b_body_T),
            "magnetic_field_covariance": cov}


def tam_from_columns(c: Columns) -> TamSamples:
    """TamSamples of MagneticField columns (covariance ignored)."""
    return TamSamples(t_s=_stamps(c), b_body_T=_vec3(c, "magnetic_field"))


def tam_to_messages(tam: TamSamples, b: MessageBuilder, *, noise_sigma_T: float | None = None) -> list[Any]:
    """MagneticField messages (T, frame sampex_body); covariance zeros or diag(sigma^2)."""
    cls = b.cls
    cov = np.zeros(9, dtype=np.float64)
    if noise_sigma_T is not None:
        cov[[0, 4, 8]] = float(noise_sigma_T) ** 2
    ns = t_s_to_ns(tam.t_s)
    return [
        cls(
            header=b.header(ns[i], BODY_FRAME),
            magnetic_field=b.vec(tam.b_body_T[i]),
            magnetic_field_covariance=cov.copy(),
        )
        for i in range(len(tam))
    ]


def tam_from_messages(msgs: Sequence[Any]) -> TamSamples:
    """TamSamples of MagneticField messages (covariance ignored)."""
    return TamSamples(t_s=_msg_stamps(msgs), b_body_T=_msg_vec3([m.magnetic_field for m in msgs]))


# -- wheel ----------------------------------------------------------------------------------
def wheel_to_columns(wheel: WheelSamples) -> dict[str, Any]:
    """JointState columns: name ["momentum_wheel"], velocity [rad/s], no position/effort."""
    empty = np.zeros(0, dtype=np.float64)
    return {**_header_columns(wheel.t_s, BODY_FRAME), "name": (WHEEL_JOINT,), "position": empty,
            "velocity": np.asarray(wheel.speed_rps, dtype=np.float64).reshape(-1, 1), "effort": empty}


def wheel_from_columns(c: Columns) -> WheelSamples:
    """WheelSamples of JointState columns (velocity of joint "momentum_wheel"; ``name`` and
    ``velocity`` (N, k): every message the same joints)."""
    t_s = _stamps(c)
    names, velocity = np.asarray(c["name"]), np.asarray(c["velocity"])
    hit = names == WHEEL_JOINT
    missing = ~hit.any(axis=1)
    if missing.any():
        i = int(np.argmax(missing))
        raise ValueError(f"JointState message {i}: no joint {WHEEL_JOINT!r} (names {names[i].tolist()})")
    at = hit.argmax(axis=1)
    if at.size and at.max() >= velocity.shape[1]:
        i = int(np.argmax(at >= velocity.shape[1]))
        raise ValueError(f"JointState message {i}: no velocity for joint {WHEEL_JOINT!r}")
    return WheelSamples(t_s=t_s, speed_rps=velocity[np.arange(t_s.shape[0]), at].astype(np.float64))


def wheel_to_messages(wheel: WheelSamples, b: MessageBuilder) -> list[Any]:
    """JointState messages: name ["momentum_wheel"], velocity [rad/s], no position/effort."""
    cls = b.cls
    ns = t_s_to_ns(wheel.t_s)
    empty = np.zeros(0, dtype=np.float64)
    return [
        cls(
            header=b.header(ns[i], BODY_FRAME),
            name=[WHEEL_JOINT],
            position=empty.copy(),
            velocity=np.array([wheel.speed_rps[i]], dtype=np.float64),
            effort=empty.copy(),
        )
        for i in range(len(wheel))
    ]


def wheel_from_messages(msgs: Sequence[Any]) -> WheelSamples:
    """WheelSamples of JointState messages (velocity of joint "momentum_wheel")."""
    speeds = np.empty(len(msgs), dtype=np.float64)
    for i, m in enumerate(msgs):
        names = list(m.name)
        if WHEEL_JOINT not in names:
            raise ValueError(f"JointState message {i}: no joint {WHEEL_JOINT!r} (names {names})")
        speeds[i] = np.asarray(m.velocity, dtype=np.float64)[names.index(WHEEL_JOINT)]
    return WheelSamples(t_s=_msg_stamps(msgs), speed_rps=speeds)


# -- MTA ------------------------------------------------------------------------------------
def mta_to_columns(mta: MtaSamples) -> dict[str, Any]:
    """Vector3Stamped columns: commanded dipole, A m^2, frame sampex_body."""
    return {**_header_columns(mta.t_s, BODY_FRAME), **_vec_columns("vector", mta.dipole_body_Am2)}


def mta_from_columns(c: Columns) -> MtaSamples:
    """MtaSamples of Vector3Stamped columns."""
    return MtaSamples(t_s=_stamps(c), dipole_body_Am2=_vec3(c, "vector"))


def mta_to_messages(mta: MtaSamples, b: MessageBuilder) -> list[Any]:
    """Vector3Stamped messages: commanded dipole, A m^2, frame sampex_body."""
    cls = b.cls
    ns = t_s_to_ns(mta.t_s)
    return [
        cls(header=b.header(ns[i], BODY_FRAME), vector=b.vec(mta.dipole_body_Am2[i])) for i in range(len(mta))
    ]


def mta_from_messages(msgs: Sequence[Any]) -> MtaSamples:
    """MtaSamples of Vector3Stamped messages."""
    return MtaSamples(t_s=_msg_stamps(msgs), dipole_body_Am2=_msg_vec3([m.vector for m in msgs]))


# -- PS sets --------------------------------------------------------------------------------
def ps_to_columns(ps: PsSets) -> dict[str, Any]:
    """Ephemeris columns (frame gei) of PS sets."""
    return {**_header_columns(ps.t_s, GEI_FRAME), "sequence": ps.sequence,
            **_vec_columns("position", ps.r_gei_m), **_vec_columns("velocity", ps.v_gei_mps),
            "latitude": ps.lat_rad, "longitude": ps.lon_rad, "altitude": ps.alt_m,
            **_vec_columns("b_model", ps.b_model_gei_T), **_vec_columns("sun", ps.sun_gei),
            "in_eclipse": ps.in_eclipse, **_mdf_columns(ps), "mdf_quaternion_age": ps.mdf_quaternion_age_s}


def ps_from_columns(c: Columns) -> PsSets:
    """PsSets of Ephemeris columns."""
    return PsSets(
        t_s=_stamps(c), sequence=np.asarray(c["sequence"], dtype=np.int64), r_gei_m=_vec3(c, "position"),
        v_gei_mps=_vec3(c, "velocity"), lat_rad=_f64(c, "latitude"), lon_rad=_f64(c, "longitude"),
        alt_m=_f64(c, "altitude"), b_model_gei_T=_vec3(c, "b_model"), sun_gei=_vec3(c, "sun"),
        in_eclipse=_bools(c, "in_eclipse"), **_mdf_fields(c, "mdf_quaternion_age", "mdf_quaternion_age_s"),
    )


def ps_to_messages(ps: PsSets, b: MessageBuilder) -> list[Any]:
    """Ephemeris messages (frame gei) of PS sets."""
    cls = b.cls
    point = b.types("geometry_msgs/msg/Point")
    ns = t_s_to_ns(ps.t_s)
    r = ps.r_gei_m
    return [
        cls(
            header=b.header(ns[i], GEI_FRAME),
            sequence=int(ps.sequence[i]),
            position=point(x=float(r[i, 0]), y=float(r[i, 1]), z=float(r[i, 2])),
            velocity=b.vec(ps.v_gei_mps[i]),
            latitude=float(ps.lat_rad[i]),
            longitude=float(ps.lon_rad[i]),
            altitude=float(ps.alt_m[i]),
            b_model=b.vec(ps.b_model_gei_T[i]),
            sun=b.vec(ps.sun_gei[i]),
            in_eclipse=bool(ps.in_eclipse[i]),
            **_mdf_message_fields(b, ps, i),
            mdf_quaternion_age=float(ps.mdf_quaternion_age_s[i]),
        )
        for i in range(len(ps))
    ]


def ps_from_messages(msgs: Sequence[Any]) -> PsSets:
    """PsSets of Ephemeris messages."""
    return PsSets(
        t_s=_msg_stamps(msgs),
        sequence=np.array([m.sequence for m in msgs], dtype=np.int64),
        r_gei_m=_msg_vec3([m.position for m in msgs]),
        v_gei_mps=_msg_vec3([m.velocity for m in msgs]),
        lat_rad=np.array([m.latitude for m in msgs], dtype=np.float64),
        lon_rad=np.array([m.longitude for m in msgs], dtype=np.float64),
        alt_m=np.array([m.altitude for m in msgs], dtype=np.float64),
        b_model_gei_T=_msg_vec3([m.b_model for m in msgs]),
        sun_gei=_msg_vec3([m.sun for m in msgs]),
        in_eclipse=np.array([bool(m.in_eclipse) for m in msgs], dtype=np.bool_),
        **_msg_mdf_fields(msgs, "mdf_quaternion_age", "mdf_quaternion_age_s"),
    )


def _mdf_columns(sets: PsSets | RsSets) -> dict[str, Any]:
    """The MDF attitude columns of Ephemeris / RateSet messages of PS or RS sets."""
    return {**_quat_columns("mdf_orientation", sets.q_mdf_gei_body), "mdf_pitch": sets.mdf_pitch_rad,
            "mdf_zenith": sets.mdf_zenith_rad, "mdf_azimuth": sets.mdf_azimuth_rad}


def _mdf_fields(c: Columns, extra: str, extra_field: str) -> dict[str, Any]:
    """The MDF attitude fields of Ephemeris / RateSet columns; {} (record fill values) for
    messages recorded before those fields existed."""
    if "mdf_orientation.x" not in c:
        return {}
    out: dict[str, Any] = {"q_mdf_gei_body": _quat(c, "mdf_orientation"),
                           "mdf_pitch_rad": _f64(c, "mdf_pitch"),
                           "mdf_zenith_rad": _f64(c, "mdf_zenith"), "mdf_azimuth_rad": _f64(c, "mdf_azimuth")}
    out[extra_field] = _bools(c, extra) if extra == "mdf_coast" else _f64(c, extra)
    return out


# -- AS sets (/sampex/as_set and /acs/attitude) ---------------------------------------------
def as_sets_to_columns(as_sets: AsSets) -> dict[str, Any]:
    """QuaternionStamped columns (sampex_body in gei, frame gei) of AS sets."""
    return {**_header_columns(as_sets.t_s, GEI_FRAME), **_quat_columns("quaternion", as_sets.q_gei_body)}


def as_sets_from_columns(c: Columns) -> AsSets:
    """AsSets of QuaternionStamped columns."""
    return AsSets(t_s=_stamps(c), q_gei_body=_quat(c, "quaternion"))


def as_sets_to_messages(as_sets: AsSets, b: MessageBuilder) -> list[Any]:
    """QuaternionStamped messages (sampex_body in gei, frame gei) of AS sets."""
    cls = b.cls
    ns = t_s_to_ns(as_sets.t_s)
    return [cls(header=b.header(ns[i], GEI_FRAME), quaternion=b.quat(as_sets.q_gei_body[i]))
            for i in range(len(as_sets))]


def as_sets_from_messages(msgs: Sequence[Any]) -> AsSets:
    """AsSets of QuaternionStamped messages."""
    return AsSets(t_s=_msg_stamps(msgs), q_gei_body=_msg_quat([m.quaternion for m in msgs]))


# -- RS sets --------------------------------------------------------------------------------
def rs_to_columns(rs: RsSets) -> dict[str, Any]:
    """RateSet columns (counts as float32) of RS sets; frame sampex_body."""
    return {**_header_columns(rs.t_s, BODY_FRAME), "sequence": rs.sequence,
            "counts": np.asarray(rs.counts, dtype=np.float32), **_mdf_columns(rs), "mdf_coast": rs.mdf_coast}


def rs_from_columns(c: Columns) -> RsSets:
    """RsSets of RateSet columns (``counts`` (N, k): every message the same channel count)."""
    t_s = _stamps(c)
    counts = np.asarray(c["counts"])
    width = counts.shape[1] if counts.ndim == 2 else 0
    return RsSets(
        t_s=t_s, sequence=np.asarray(c["sequence"], dtype=np.int64),
        counts=counts.astype(np.float32).astype(np.float64).reshape(t_s.shape[0], width),
        **_mdf_fields(c, "mdf_coast", "mdf_coast"),
    )


def rs_to_messages(rs: RsSets, b: MessageBuilder) -> list[Any]:
    """RateSet messages (counts as float32) of RS sets; frame sampex_body."""
    cls = b.cls
    ns = t_s_to_ns(rs.t_s)
    counts = np.asarray(rs.counts, dtype=np.float32)
    return [
        cls(
            header=b.header(ns[i], BODY_FRAME),
            sequence=int(rs.sequence[i]),
            counts=counts[i].copy(),
            **_mdf_message_fields(b, rs, i),
            mdf_coast=bool(rs.mdf_coast[i]),
        )
        for i in range(len(rs))
    ]


def rs_from_messages(msgs: Sequence[Any]) -> RsSets:
    """RsSets of RateSet messages; every message must have the same channel count."""
    rows = [np.asarray(m.counts, dtype=np.float32) for m in msgs]
    widths = {r.shape[0] for r in rows}
    if len(widths) > 1:
        raise ValueError(f"RateSet messages: counts of different lengths {sorted(widths)}")
    width = widths.pop() if widths else 0
    counts = np.array(rows, dtype=np.float64).reshape(len(msgs), width)
    return RsSets(
        t_s=_msg_stamps(msgs),
        sequence=np.array([m.sequence for m in msgs], dtype=np.int64),
        counts=counts,
        **_msg_mdf_fields(msgs, "mdf_coast", "mdf_coast"),
    )


# -- RS-set truth ---------------------------------------------------------------------------
def rs_truth_to_columns(rs_truth: RsTruth) -> dict[str, Any]:
    """TruthRsSet columns of a sim ``RsTruth`` (stamp = the set's clock stamp)."""
    return {**_header_columns(rs_truth.t_s, BODY_FRAME), "sequence": rs_truth.sequence,
            **_stamp_columns("accumulation_start", rs_truth.accumulation_start_s),
            "jitter": rs_truth.jitter_s}


def rs_truth_from_columns(c: Columns) -> RsTruth:
    """A sim ``RsTruth`` of TruthRsSet columns."""
    return RsTruth(t_s=_stamps(c), sequence=np.asarray(c["sequence"], dtype=np.int64),
                   accumulation_start_s=_time_of(c, "accumulation_start"),
                   jitter_s=np.asarray(c["jitter"], dtype=np.int64))


def rs_truth_to_messages(rs_truth: RsTruth, b: MessageBuilder) -> list[Any]:
    """TruthRsSet messages of a sim ``RsTruth`` (stamp = the set's clock stamp)."""
    cls = b.cls
    ns = t_s_to_ns(rs_truth.t_s)
    start = t_s_to_ns(rs_truth.accumulation_start_s)
    return [
        cls(
            header=b.header(ns[i], BODY_FRAME),
            sequence=int(rs_truth.sequence[i]),
            accumulation_start=b.time(start[i]),
            jitter=int(rs_truth.jitter_s[i]),
        )
        for i in range(ns.shape[0])
    ]


def rs_truth_from_messages(msgs: Sequence[Any]) -> RsTruth:
    """A sim ``RsTruth`` of TruthRsSet messages."""
    return RsTruth(
        t_s=_msg_stamps(msgs),
        sequence=np.array([m.sequence for m in msgs], dtype=np.int64),
        accumulation_start_s=np.array([stamp_to_t_s(m.accumulation_start) for m in msgs], dtype=np.float64),
        jitter_s=np.array([m.jitter for m in msgs], dtype=np.int64),
    )


# -- truth ----------------------------------------------------------------------------------
def truth_to_columns(truth: TruthSamples) -> dict[str, Any]:
    """TruthState columns (frame gei) of a sim ``TruthSamples`` (any object with its fields)."""
    return {**_header_columns(truth.t_s, GEI_FRAME), **_quat_columns("orientation", truth.q_gei_body),
            **_vec_columns("angular_velocity", truth.omega_body_rps), "wheel_speed": truth.wheel_speed_rps,
            "mode": truth.mode, "in_eclipse": truth.in_eclipse, "illumination": truth.illumination,
            "acs_coast": truth.acs_coast, "sun_b_angle": truth.sun_b_angle_rad,
            **_vec_columns("b_true", truth.b_true_gei_T)}


def truth_from_columns(c: Columns) -> TruthSamples:
    """A sim ``TruthSamples`` of TruthState columns."""
    return TruthSamples(
        t_s=_stamps(c), q_gei_body=_quat(c, "orientation"), omega_body_rps=_vec3(c, "angular_velocity"),
        wheel_speed_rps=_f64(c, "wheel_speed"), mode=np.asarray(c["mode"], dtype=np.int64),
        in_eclipse=_bools(c, "in_eclipse"), illumination=_f64(c, "illumination"),
        acs_coast=_bools(c, "acs_coast"), sun_b_angle_rad=_f64(c, "sun_b_angle"),
        b_true_gei_T=_vec3(c, "b_true"),
    )


def truth_to_messages(truth: TruthSamples, b: MessageBuilder) -> list[Any]:
    """TruthState messages (frame gei) of a sim ``TruthSamples`` (any object with its fields)."""
    cls = b.cls
    ns = t_s_to_ns(truth.t_s)
    return [
        cls(
            header=b.header(ns[i], GEI_FRAME),
            orientation=b.quat(truth.q_gei_body[i]),
            angular_velocity=b.vec(truth.omega_body_rps[i]),
            wheel_speed=float(truth.wheel_speed_rps[i]),
            mode=int(truth.mode[i]),
            in_eclipse=bool(truth.in_eclipse[i]),
            illumination=float(truth.illumination[i]),
            acs_coast=bool(truth.acs_coast[i]),
            sun_b_angle=float(truth.sun_b_angle_rad[i]),
            b_true=b.vec(truth.b_true_gei_T[i]),
        )
        for i in range(ns.shape[0])
    ]


def truth_from_messages(msgs: Sequence[Any]) -> TruthSamples:
    """A sim ``TruthSamples`` of TruthState messages."""
    return TruthSamples(
        t_s=_msg_stamps(msgs),
        q_gei_body=_msg_quat([m.orientation for m in msgs]),
        omega_body_rps=_msg_vec3([m.angular_velocity for m in msgs]),
        wheel_speed_rps=np.array([m.wheel_speed for m in msgs], dtype=np.float64),
        mode=np.array([m.mode for m in msgs], dtype=np.int64),
        in_eclipse=np.array([bool(m.in_eclipse) for m in msgs], dtype=np.bool_),
        illumination=np.array([m.illumination for m in msgs], dtype=np.float64),
        acs_coast=np.array([bool(m.acs_coast) for m in msgs], dtype=np.bool_),
        sun_b_angle_rad=np.array([m.sun_b_angle for m in msgs], dtype=np.float64),
        b_true_gei_T=_msg_vec3([m.b_true for m in msgs]),
    )


def events_to_messages(events: Sequence[SimEvent], b: MessageBuilder) -> list[Any]:
    """TruthEvent messages of sim ``SimEvent`` objects; header stamp = event start."""
    cls = b.cls
    out = []
    for e in events:
        start, end = t_s_to_ns([e.start_s, e.end_s])
        out.append(
            cls(
                header=b.header(start, GEI_FRAME),
                kind=int(e.kind),
                start=b.time(start),
                end=b.time(end),
                value=float(e.value),
                value_end=float(e.value_end),
                model=np.asarray(e.model, dtype=np.float64),
                detail=str(e.detail),
            )
        )
    return out


def events_from_messages(msgs: Sequence[Any]) -> tuple[SimEvent, ...]:
    """Sim ``SimEvent`` objects of TruthEvent messages, in message order."""
    return tuple(
        SimEvent(
            kind=int(m.kind),
            start_s=stamp_to_t_s(m.start),
            end_s=stamp_to_t_s(m.end),
            value=float(m.value),
            detail=str(m.detail),
            value_end=float(getattr(m, "value_end", float("nan"))),
            model=tuple(float(c) for c in getattr(m, "model", ())),
        )
        for m in msgs
    )


# -- ACS status -----------------------------------------------------------------------------
def acs_status_to_columns(status: AcsStatusSamples) -> dict[str, Any]:
    """AcsStatus columns (frame sampex_body) of an AcsStatusSamples record."""
    return {**_header_columns(status.t_s, BODY_FRAME), "coast": status.coast, "reason": status.reason,
            "sun_b_angle": status.sun_b_angle_rad, "in_eclipse": status.in_eclipse,
            "sun_measured": status.sun_measured}


def acs_status_from_columns(c: Columns) -> AcsStatusSamples:
    """AcsStatusSamples of AcsStatus columns (sun_measured False when recorded without it)."""
    t_s = _stamps(c)
    measured = _bools(c, "sun_measured") if "sun_measured" in c else np.zeros(t_s.shape[0], dtype=np.bool_)
    return AcsStatusSamples(
        t_s=t_s, coast=_bools(c, "coast"), reason=np.asarray(c["reason"], dtype=np.uint8),
        sun_b_angle_rad=_f64(c, "sun_b_angle"), in_eclipse=_bools(c, "in_eclipse"), sun_measured=measured,
    )


def acs_status_to_messages(status: AcsStatusSamples, b: MessageBuilder) -> list[Any]:
    """AcsStatus messages (frame sampex_body) of an AcsStatusSamples record."""
    cls = b.cls
    ns = t_s_to_ns(status.t_s)
    measured = status.sun_measured
    return [
        cls(
            header=b.header(ns[i], BODY_FRAME),
            coast=bool(status.coast[i]),
            reason=int(status.reason[i]),
            sun_b_angle=float(status.sun_b_angle_rad[i]),
            in_eclipse=bool(status.in_eclipse[i]),
            sun_measured=bool(measured[i]),
        )
        for i in range(ns.shape[0])
    ]


def acs_status_from_messages(msgs: Sequence[Any]) -> AcsStatusSamples:
    """AcsStatusSamples of AcsStatus messages."""
    return AcsStatusSamples(
        t_s=_msg_stamps(msgs),
        coast=np.array([bool(m.coast) for m in msgs], dtype=np.bool_),
        reason=np.array([m.reason for m in msgs], dtype=np.uint8),
        sun_b_angle_rad=np.array([m.sun_b_angle for m in msgs], dtype=np.float64),
        in_eclipse=np.array([bool(m.in_eclipse) for m in msgs], dtype=np.bool_),
        sun_measured=np.array([bool(getattr(m, "sun_measured", False)) for m in msgs], dtype=np.bool_),
    )


# -- ground correction ----------------------------------------------------------------------
def ground_to_columns(att: GroundAttitude) -> dict[str, Any]:
    """CorrectedAttitude columns (frame gei) of ground-corrected records."""
    return {**_header_columns(att.t_s, GEI_FRAME), **_quat_columns("orientation", att.q_gei_body),
            "flag": att.flag, "trusted": att.trusted, "pitch": att.pitch_rad, "zenith": att.zenith_rad,
            "azimuth": att.azimuth_rad}


def ground_from_columns(c: Columns) -> GroundAttitude:
    """GroundAttitude of CorrectedAttitude columns."""
    return GroundAttitude(t_s=_stamps(c), q_gei_body=_quat(c, "orientation"),
                          flag=np.asarray(c["flag"], dtype=np.int64), trusted=_bools(c, "trusted"),
                          pitch_rad=_f64(c, "pitch"), zenith_rad=_f64(c, "zenith"),
                          azimuth_rad=_f64(c, "azimuth"))


def ground_to_messages(att: GroundAttitude, b: MessageBuilder) -> list[Any]:
    """CorrectedAttitude messages (frame gei) of ground-corrected records."""
    cls = b.cls
    ns = t_s_to_ns(att.t_s)
    return [cls(header=b.header(ns[i], GEI_FRAME), orientation=b.quat(att.q_gei_body[i]),
                flag=int(att.flag[i]), trusted=bool(att.trusted[i]), pitch=float(att.pitch_rad[i]),
                zenith=float(att.zenith_rad[i]), azimuth=float(att.azimuth_rad[i]))
            for i in range(len(att))]


def ground_from_messages(msgs: Sequence[Any]) -> GroundAttitude:
    """GroundAttitude of CorrectedAttitude messages."""
    return GroundAttitude(
        t_s=_msg_stamps(msgs),
        q_gei_body=_msg_quat([m.orientation for m in msgs]),
        flag=np.array([m.flag for m in msgs], dtype=np.int64),
        trusted=np.array([bool(m.trusted) for m in msgs], dtype=np.bool_),
        pitch_rad=np.array([m.pitch for m in msgs], dtype=np.float64),
        zenith_rad=np.array([m.zenith for m in msgs], dtype=np.float64),
        azimuth_rad=np.array([m.azimuth for m in msgs], dtype=np.float64),
    )


# -- RTSF -----------------------------------------------------------------------------------
def rtsf_odometry_to_columns(states: RtsfStates) -> dict[str, Any]:
    """nav_msgs/Odometry columns (frame gei, child sampex_body) of RTSF states.

    Pose: position not estimated (zero, variances -1: unknown); orientation q_gei_body,
    its covariance the attitude block of P turned into gei (rotations about the gei
    axes, as REP-103 reads the pose covariance in ``header.frame_id``).  Twist (child
    frame sampex_body): linear unknown (variances -1); angular the corrected rate
    omega(+), its covariance the b block of P.
    """
    n = len(states)
    unknown = np.zeros((n, 6, 6))
    unknown[:, 0, 0] = unknown[:, 1, 1] = unknown[:, 2, 2] = -1.0
    pc, tc = unknown.copy(), unknown
    pc[:, 3:, 3:] = _attitude_cov_gei(states.q_gei_body, states.covariance[:, :3, :3])
    tc[:, 3:, 3:] = states.covariance[:, 3:, 3:]
    return {**_header_columns(states.t_s, GEI_FRAME), "child_frame_id": BODY_FRAME,
            **_vec_columns("pose.pose.position", np.zeros(3)),
            **_quat_columns("pose.pose.orientation", states.q_gei_body), "pose.covariance": pc.reshape(n, 36),
            **_vec_columns("twist.twist.linear", np.zeros(3)),
            **_vec_columns("twist.twist.angular", states.omega_body_rps),
            "twist.covariance": tc.reshape(n, 36)}


def rtsf_odometry_to_messages(states: RtsfStates, b: MessageBuilder) -> list[Any]:
    """nav_msgs/Odometry (frame gei, child sampex_body) of RTSF states.

    Pose: position not estimated (zero, variances -1: unknown); orientation q_gei_body,
    its covariance the attitude block of P turned into gei (rotations about the gei
    axes, as REP-103 reads the pose covariance in ``header.frame_id``).  Twist (child
    frame sampex_body): linear unknown (variances -1); angular the corrected rate
    omega(+), its covariance the b block of P.
    """
    cls = b.cls
    pose_cls = b.types("geometry_msgs/msg/PoseWithCovariance")
    pose_t = b.types("geometry_msgs/msg/Pose")
    point = b.types("geometry_msgs/msg/Point")
    twist_cls = b.types("geometry_msgs/msg/TwistWithCovariance")
    twist_t = b.types("geometry_msgs/msg/Twist")
    ns = t_s_to_ns(states.t_s)
    att_gei = _attitude_cov_gei(states.q_gei_body, states.covariance[:, :3, :3])
    out = []
    for i in range(len(states)):
        pc = np.zeros((6, 6))
        pc[0, 0] = pc[1, 1] = pc[2, 2] = -1.0
        pc[3:, 3:] = att_gei[i]
        tc = np.zeros((6, 6))
        tc[0, 0] = tc[1, 1] = tc[2, 2] = -1.0
        tc[3:, 3:] = states.covariance[i, 3:, 3:]
        out.append(cls(
            header=b.header(ns[i], GEI_FRAME), child_frame_id=BODY_FRAME,
            pose=pose_cls(pose=pose_t(position=point(x=0.0, y=0.0, z=0.0),
                                      orientation=b.quat(states.q_gei_body[i])),
                          covariance=pc.reshape(36)),
            twist=twist_cls(twist=twist_t(linear=b.vec(np.zeros(3)), angular=b.vec(states.omega_body_rps[i])),
                            covariance=tc.reshape(36)),
        ))
    return out


def _attitude_cov_gei(q_gei_body: FloatArray, p_body: FloatArray) -> FloatArray:
    """(N, 3, 3) R(q) P R(q)^T: body attitude-error covariance as rotations about gei axes."""
    out = np.full(p_body.shape, np.nan)
    good = np.all(np.isfinite(q_gei_body), axis=1) & (np.linalg.norm(q_gei_body, axis=1) > 0.0)
    if np.any(good):
        a = attitude_matrix(q_gei_body[good])  # v_body = A v_gei, so R = A^T
        out[good] = np.einsum("nji,njk,nkl->nil", a, p_body[good], a)
    return out


def rtsf_odometry_from_columns(c: Columns) -> RtsfOdometry:
    """RtsfOdometry of Odometry columns."""
    t_s = _stamps(c)
    pc = _f64(c, "pose.covariance").reshape(t_s.shape[0], 6, 6)
    tc = _f64(c, "twist.covariance").reshape(t_s.shape[0], 6, 6)
    return RtsfOdometry(
        t_s=t_s, q_gei_body=_quat(c, "pose.pose.orientation"), omega_body_rps=_vec3(c, "twist.twist.angular"),
        attitude_cov_gei_rad2=np.ascontiguousarray(pc[:, 3:, 3:]),
        rate_cov_body_rps2=np.ascontiguousarray(tc[:, 3:, 3:]),
    )


def rtsf_odometry_from_messages(msgs: Sequence[Any]) -> RtsfOdometry:
    """RtsfOdometry of Odometry messages."""
    pc = np.array([np.asarray(m.pose.covariance, dtype=np.float64) for m in msgs]).reshape(len(msgs), 6, 6)
    tc = np.array([np.asarray(m.twist.covariance, dtype=np.float64) for m in msgs]).reshape(len(msgs), 6, 6)
    return RtsfOdometry(
        t_s=_msg_stamps(msgs), q_gei_body=_msg_quat([m.pose.pose.orientation for m in msgs]),
        omega_body_rps=_msg_vec3([m.twist.twist.angular for m in msgs]),
        attitude_cov_gei_rad2=np.ascontiguousarray(pc[:, 3:, 3:]),
        rate_cov_body_rps2=np.ascontiguousarray(tc[:, 3:, 3:]),
    )


def rtsf_state_to_columns(states: RtsfStates) -> dict[str, Any]:
    """RtsfState columns (frame sampex_body) of RTSF states."""
    return {**_header_columns(states.t_s, BODY_FRAME), **_vec_columns("rate", states.omega_body_rps),
            **_vec_columns("rate_correction", states.b_rps),
            "covariance_diagonal": np.diagonal(states.covariance, axis1=1, axis2=2),
            "sun_angle": states.sun_angle_rad, "nis": states.nis, "mode": states.mode}


def rtsf_state_from_columns(c: Columns) -> RtsfStateSamples:
    """RtsfStateSamples of RtsfState columns."""
    t_s = _stamps(c)
    return RtsfStateSamples(
        t_s=t_s, omega_body_rps=_vec3(c, "rate"), b_rps=_vec3(c, "rate_correction"),
        covariance_diagonal=_f64(c, "covariance_diagonal").reshape(t_s.shape[0], 6),
        sun_angle_rad=_f64(c, "sun_angle"), nis=_f64(c, "nis"), mode=np.asarray(c["mode"], dtype=np.uint8),
    )


def rtsf_state_to_messages(states: RtsfStates, b: MessageBuilder) -> list[Any]:
    """RtsfState messages (frame sampex_body) of RTSF states."""
    cls = b.cls
    ns = t_s_to_ns(states.t_s)
    diag = np.diagonal(states.covariance, axis1=1, axis2=2)
    return [cls(header=b.header(ns[i], BODY_FRAME), rate=b.vec(states.omega_body_rps[i]),
                rate_correction=b.vec(states.b_rps[i]), covariance_diagonal=diag[i].copy(),
                sun_angle=float(states.sun_angle_rad[i]), nis=float(states.nis[i]), mode=int(states.mode[i]))
            for i in range(len(states))]


def rtsf_state_from_messages(msgs: Sequence[Any]) -> RtsfStateSamples:
    """RtsfStateSamples of RtsfState messages."""
    return RtsfStateSamples(
        t_s=_msg_stamps(msgs), omega_body_rps=_msg_vec3([m.rate for m in msgs]),
        b_rps=_msg_vec3([m.rate_correction for m in msgs]),
        covariance_diagonal=np.array([np.asarray(m.covariance_diagonal, dtype=np.float64) for m in msgs]
                                     ).reshape(len(msgs), 6),
        sun_angle_rad=np.array([m.sun_angle for m in msgs], dtype=np.float64),
        nis=np.array([m.nis for m in msgs], dtype=np.float64),
        mode=np.array([m.mode for m in msgs], dtype=np.uint8),
    )
