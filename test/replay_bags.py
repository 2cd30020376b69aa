"""Seeded synthetic bags for the replay tests and the replay benchmark.

:func:`make_replay_bag` writes ``n_per_topic`` messages on each of seven topics that mix
standard types (MagneticField, QuaternionStamped, JointState, Vector3Stamped) and
sampex_att_msgs types (SunSensor, Ephemeris, RateSet with variable-length counts,
including empty ones), on the 5 s grid of the telemetry, in time order.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from sampex_att_ros.io.bags import open_bag_writer
from sampex_att_ros.io.typestore import project_typestore

__all__ = ["TOPICS", "make_replay_bag"]

TOPICS: dict[str, str] = {
    "/sampex/tam": "sensor_msgs/msg/MagneticField",
    "/sampex/as_set": "geometry_msgs/msg/QuaternionStamped",
    "/sampex/wheel": "sensor_msgs/msg/JointState",
    "/sampex/mta": "geometry_msgs/msg/Vector3Stamped",
    "/sampex/fss": "sampex_att_msgs/msg/SunSensor",
    "/sampex/ephemeris": "sampex_att_msgs/msg/Ephemeris",
    "/sampex/rs_set": "sampex_att_msgs/msg/RateSet",
}

T0_NS = 836_179_200 * 1_000_000_000  # 1996-07-01T00:00:00Z


def make_replay_bag(path: Path, *, n_per_topic: int = 3000, seed: int = 1, storage: str = "mcap") -> int:
    """Write the bag; returns the number of messages."""
    ts = project_typestore()
    T = ts.types
    Time, Header = T["builtin_interfaces/msg/Time"], T["std_msgs/msg/Header"]
    V3, Pt, Q = (
        T["geometry_msgs/msg/Vector3"],
        T["geometry_msgs/msg/Point"],
        T["geometry_msgs/msg/Quaternion"],
    )
    rng = np.random.default_rng(seed)

    def hdr(t_ns: int, frame: str) -> object:
        sec, nsec = divmod(t_ns, 1_000_000_000)
        return Header(stamp=Time(sec=sec, nanosec=nsec), frame_id=frame)

    def v3(cls: type, a: np.ndarray) -> object:
        return cls(x=float(a[0]), y=float(a[1]), z=float(a[2]))

    n = 0
    with open_bag_writer(path, storage=storage) as bag:
        for topic, msgtype in TOPICS.items():
            bag.add_topic(topic, msgtype)
        for i in range(n_per_topic):
            t = T0_NS + i * 5_000_000_000
            h = hdr(t, "sampex_body")
            q = rng.normal(size=4)
            q /= np.linalg.norm(q)
            s = rng.normal(size=3)
            s /= np.linalg.norm(s)
            msgs = {
                "/sampex/tam": T["sensor_msgs/msg/MagneticField"](
                    header=h,
                    magnetic_field=v3(V3, rng.normal(size=3) * 3e-5),
                    magnetic_field_covariance=rng.normal(size=9) * 1e-14,
                ),
                "/sampex/as_set": T["geometry_msgs/msg/QuaternionStamped"](
                    header=hdr(t, "gei"), quaternion=Q(x=q[0], y=q[1], z=q[2], w=q[3])
                ),
                "/sampex/wheel": T["sensor_msgs/msg/JointState"](
                    header=h,
                    name=["momentum_wheel"],
                    position=np.array([], dtype=np.float64),
                    velocity=rng.normal(size=1) * 200.0,
                    effort=np.array([], dtype=np.float64),
                ),
                "/sampex/mta": T["geometry_msgs/msg/Vector3Stamped"](
                    header=h, vector=v3(V3, rng.normal(size=3))
                ),
                "/sampex/fss": T["sampex_att_msgs/msg/SunSensor"](
                    header=h,
                    sun_present=bool(i % 7),
                    alpha=float(np.arctan2(s[0], s[1])),
                    beta=float(np.arctan2(s[2], s[1])),
                    sun_body=v3(V3, s),
                ),
                "/sampex/ephemeris": T["sampex_att_msgs/msg/Ephemeris"](
                    header=hdr(t, "gei"),
                    sequence=i,
                    position=v3(Pt, rng.normal(size=3) * 7e6),
                    velocity=v3(V3, rng.normal(size=3) * 7e3),
                    latitude=float(rng.uniform(-1.4, 1.4)),
                    longitude=float(rng.uniform(-3.1, 3.1)),
                    altitude=float(rng.uniform(5e5, 7e5)),
                    b_model=v3(V3, rng.normal(size=3) * 3e-5),
                    sun=v3(V3, s),
                    in_eclipse=bool(i % 3 == 0),
                    mdf_orientation=Q(x=q[0], y=q[1], z=q[2], w=q[3]),
                    mdf_pitch=float(rng.uniform(0, 3.1)),
                    mdf_zenith=float(rng.uniform(0, 3.1)),
                    mdf_azimuth=float(rng.uniform(0, 6.2)),
                    mdf_quaternion_age=float(rng.uniform(0, 600)),
                ),
                "/sampex/rs_set": T["sampex_att_msgs/msg/RateSet"](
                    header=h,
                    sequence=i,
                    counts=rng.uniform(0, 1e4, size=int(rng.integers(0, 17))).astype(np.float32),
                    mdf_orientation=Q(x=q[0], y=q[1], z=q[2], w=q[3]),
                    mdf_pitch=float(rng.uniform(0, 3.1)),
                    mdf_zenith=float(rng.uniform(0, 3.1)),
                    mdf_azimuth=float(rng.uniform(0, 6.2)),
                    mdf_coast=bool(i % 5 == 0),
                ),
            }
            for topic, msg in msgs.items():
                bag.write(topic, t, msg)
                n += 1
    return n
