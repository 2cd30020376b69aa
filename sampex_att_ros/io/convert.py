"""Record <-> message converters: one pair per telemetry and truth stream and per output of the
built-in estimators.

The stream table (:mod:`sampex_att_ros.io.streams`) names each stream once: topic,
message type, record type and its two functions (those of an estimator output as
``module:function`` in its registration, :mod:`sampex_att_ros.io.registry`, so an estimator
outside the package brings its own).  Call them through it:
``stream("fss").to_messages(record, types=...)`` and ``stream("fss").from_messages(msgs)``.

``*_to_messages(record, b)`` builds one message per sample with the
:class:`MessageBuilder` ``b``, which carries the stream's message class
(``b.cls``) and the class resolver: :func:`rosbags_types` (the default; the
project type store) or the nodes' ``message_class`` (the generated rclpy classes).  Both
kinds of class are built with keyword arguments of the same names, with plain
Python scalars and numpy arrays for sequences, so one code path serves bags and
nodes.  ``*_from_messages(messages)`` only reads attributes, so it accepts
rosbags and rclpy messages alike.

Frames: body-frame streams carry ``header.frame_id = "sampex_body"``; ephemeris,
AS sets and truth carry ``"gei"``.  ``MagneticField.magnetic_field_covariance``
is all zeros (ROS: unknown) unless a noise sigma is given (diagonal sigma^2).
Values are copied as they are: a NaN field is written as NaN.  Float64 record
fields are carried in float64 message fields (bit-exact); RS counts are float32
in the message (integers up to 2**24 are exact).  Time stamps:
:mod:`sampex_att_ros.io.timestamps`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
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
    "MessageBuilder",
    "TypeResolver",
    "rosbags_types",
]

BODY_FRAME = "sampex_body"
GEI_FRAME = "gei"
WHEEL_JOINT = "momentum_wheel"

TypeResolver = Callable[[str], Any]


# -- message classes ------------------------------------------------------------------------
def rosbags_types(name: str) -> Any:
    """The rosbags class of ``name`` (``pkg/msg/Name``) from the project type store."""
    try:
        return project_typestore().types[name]
    except KeyError:
        raise KeyError(f"message type {name}: not in the project type store") from None


def _stamps(msgs: Sequence[Any]) -> FloatArray:
    return ns_to_t_s(np.fromiter((stamp_ns(m.header.stamp) for m in msgs), dtype=np.int64, count=len(msgs)))


class MessageBuilder:
    """The message class of one stream (``cls``) and its common sub-messages, for one resolver."""

    def __init__(self, msgtype: str, types: TypeResolver | None = None) -> None:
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


def _vec3(vs: Sequence[Any]) -> FloatArray:
    return np.array([(v.x, v.y, v.z) for v in vs], dtype=np.float64).reshape(len(vs), 3)


def _quat(qs: Sequence[Any]) -> FloatArray:
    return np.array([(q.x, q.y, q.z, q.w) for q in qs], dtype=np.float64).reshape(len(qs), 4)


# -- FSS ------------------------------------------------------------------------------------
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
        t_s=_stamps(msgs),
        sun_present=np.array([bool(m.sun_present) for m in msgs], dtype=np.bool_),
        alpha_rad=np.array([m.alpha for m in msgs], dtype=np.float64),
        beta_rad=np.array([m.beta for m in msgs], dtype=np.float64),
        sun_body=_vec3([m.sun_body for m in msgs]),
    )


# -- TAM ------------------------------------------------------------------------------------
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
    return TamSamples(t_s=_stamps(msgs), b_body_T=_vec3([m.magnetic_field for m in msgs]))


# -- wheel ----------------------------------------------------------------------------------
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
    return WheelSamples(t_s=_stamps(msgs), speed_rps=speeds)


# -- MTA ------------------------------------------------------------------------------------
def mta_to_messages(mta: MtaSamples, b: MessageBuilder) -> list[Any]:
    """Vector3Stamped messages: commanded dipole, A m^2, frame sampex_body."""
    cls = b.cls
    ns = t_s_to_ns(mta.t_s)
    return [
        cls(header=b.header(ns[i], BODY_FRAME), vector=b.vec(mta.dipole_body_Am2[i])) for i in range(len(mta))
    ]


def mta_from_messages(msgs: Sequence[Any]) -> MtaSamples:
    """MtaSamples of Vector3Stamped messages."""
    return MtaSamples(t_s=_stamps(msgs), dipole_body_Am2=_vec3([m.vector for m in msgs]))


# -- PS sets --------------------------------------------------------------------------------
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
        t_s=_stamps(msgs),
        sequence=np.array([m.sequence for m in msgs], dtype=np.int64),
        r_gei_m=_vec3([m.position for m in msgs]),
        v_gei_mps=_vec3([m.velocity for m in msgs]),
        lat_rad=np.array([m.latitude for m in msgs], dtype=np.float64),
        lon_rad=np.array([m.longitude for m in msgs], dtype=np.float64),
        alt_m=np.array([m.altitude for m in msgs], dtype=np.float64),
        b_model_gei_T=_vec3([m.b_model for m in msgs]),
        sun_gei=_vec3([m.sun for m in msgs]),
        in_eclipse=np.array([bool(m.in_eclipse) for m in msgs], dtype=np.bool_),
        **_mdf_fields(msgs, "mdf_quaternion_age", "mdf_quaternion_age_s"),
    )


def _mdf_message_fields(b: MessageBuilder, sets: PsSets | RsSets, i: int) -> dict[str, Any]:
    """The MDF attitude fields of Ephemeris / RateSet message ``i`` of PS or RS sets."""
    return {"mdf_orientation": b.quat(sets.q_mdf_gei_body[i]), "mdf_pitch": float(sets.mdf_pitch_rad[i]),
            "mdf_zenith": float(sets.mdf_zenith_rad[i]), "mdf_azimuth": float(sets.mdf_azimuth_rad[i])}


def _mdf_fields(msgs: Sequence[Any], extra: str, extra_field: str) -> dict[str, Any]:
    """The MDF attitude fields of Ephemeris / RateSet messages; {} (record fill values) for
    messages recorded before those fields existed."""
    if not msgs or not hasattr(msgs[0], "mdf_orientation"):
        return {}
    out: dict[str, Any] = {
        "q_mdf_gei_body": _quat([m.mdf_orientation for m in msgs]),
        "mdf_pitch_rad": np.array([m.mdf_pitch for m in msgs], dtype=np.float64),
        "mdf_zenith_rad": np.array([m.mdf_zenith for m in msgs], dtype=np.float64),
        "mdf_azimuth_rad": np.array([m.mdf_azimuth for m in msgs], dtype=np.float64),
    }
    dtype = np.bool_ if extra == "mdf_coast" else np.float64
    out[extra_field] = np.array([getattr(m, extra) for m in msgs], dtype=dtype)
    return out


# -- AS sets (/sampex/as_set and /acs/attitude) ---------------------------------------------
def as_sets_to_messages(as_sets: AsSets, b: MessageBuilder) -> list[Any]:
    """QuaternionStamped messages (sampex_body in gei, frame gei) of AS sets."""
    cls = b.cls
    ns = t_s_to_ns(as_sets.t_s)
    return [cls(header=b.header(ns[i], GEI_FRAME), quaternion=b.quat(as_sets.q_gei_body[i]))
            for i in range(len(as_sets))]


def as_sets_from_messages(msgs: Sequence[Any]) -> AsSets:
    """AsSets of QuaternionStamped messages."""
    return AsSets(t_s=_stamps(msgs), q_gei_body=_quat([m.quaternion for m in msgs]))


# -- RS sets --------------------------------------------------------------------------------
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
        t_s=_stamps(msgs),
        sequence=np.array([m.sequence for m in msgs], dtype=np.int64),
        counts=counts,
        **_mdf_fields(msgs, "mdf_coast", "mdf_coast"),
    )


# -- RS-set truth ---------------------------------------------------------------------------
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
        t_s=_stamps(msgs),
        sequence=np.array([m.sequence for m in msgs], dtype=np.int64),
        accumulation_start_s=np.array([stamp_to_t_s(m.accumulation_start) for m in msgs], dtype=np.float64),
        jitter_s=np.array([m.jitter for m in msgs], dtype=np.int64),
    )


# -- truth ----------------------------------------------------------------------------------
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
        t_s=_stamps(msgs),
        q_gei_body=_quat([m.orientation for m in msgs]),
        omega_body_rps=_vec3([m.angular_velocity for m in msgs]),
        wheel_speed_rps=np.array([m.wheel_speed for m in msgs], dtype=np.float64),
        mode=np.array([m.mode for m in msgs], dtype=np.int64),
        in_eclipse=np.array([bool(m.in_eclipse) for m in msgs], dtype=np.bool_),
        illumination=np.array([m.illumination for m in msgs], dtype=np.float64),
        acs_coast=np.array([bool(m.acs_coast) for m in msgs], dtype=np.bool_),
        sun_b_angle_rad=np.array([m.sun_b_angle for m in msgs], dtype=np.float64),
        b_true_gei_T=_vec3([m.b_true for m in msgs]),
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
        t_s=_stamps(msgs),
        coast=np.array([bool(m.coast) for m in msgs], dtype=np.bool_),
        reason=np.array([m.reason for m in msgs], dtype=np.uint8),
        sun_b_angle_rad=np.array([m.sun_b_angle for m in msgs], dtype=np.float64),
        in_eclipse=np.array([bool(m.in_eclipse) for m in msgs], dtype=np.bool_),
        sun_measured=np.array([bool(getattr(m, "sun_measured", False)) for m in msgs], dtype=np.bool_),
    )


# -- ground correction ----------------------------------------------------------------------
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
        t_s=_stamps(msgs),
        q_gei_body=_quat([m.orientation for m in msgs]),
        flag=np.array([m.flag for m in msgs], dtype=np.int64),
        trusted=np.array([bool(m.trusted) for m in msgs], dtype=np.bool_),
        pitch_rad=np.array([m.pitch for m in msgs], dtype=np.float64),
        zenith_rad=np.array([m.zenith for m in msgs], dtype=np.float64),
        azimuth_rad=np.array([m.azimuth for m in msgs], dtype=np.float64),
    )


# -- RTSF -----------------------------------------------------------------------------------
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


def rtsf_odometry_from_messages(msgs: Sequence[Any]) -> RtsfOdometry:
    """RtsfOdometry of Odometry messages."""
    pc = np.array([np.asarray(m.pose.covariance, dtype=np.float64) for m in msgs]).reshape(len(msgs), 6, 6)
    tc = np.array([np.asarray(m.twist.covariance, dtype=np.float64) for m in msgs]).reshape(len(msgs), 6, 6)
    return RtsfOdometry(
        t_s=_stamps(msgs), q_gei_body=_quat([m.pose.pose.orientation for m in msgs]),
        omega_body_rps=_vec3([m.twist.twist.angular for m in msgs]),
        attitude_cov_gei_rad2=np.ascontiguousarray(pc[:, 3:, 3:]),
        rate_cov_body_rps2=np.ascontiguousarray(tc[:, 3:, 3:]),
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
        t_s=_stamps(msgs), omega_body_rps=_vec3([m.rate for m in msgs]),
        b_rps=_vec3([m.rate_correction for m in msgs]),
        covariance_diagonal=np.array([np.asarray(m.covariance_diagonal, dtype=np.float64) for m in msgs]
                                     ).reshape(len(msgs), 6),
        sun_angle_rad=np.array([m.sun_angle for m in msgs], dtype=np.float64),
        nis=np.array([m.nis for m in msgs], dtype=np.float64),
        mode=np.array([m.mode for m in msgs], dtype=np.uint8),
    )
