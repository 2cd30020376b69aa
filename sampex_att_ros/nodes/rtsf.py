"""The ``rtsf`` node: the Real-Time Sequential Filter of seed 002.

``ros2 run sampex_att_ros rtsf --ros-args --params-file config/rtsf.yaml``

Subscribes /sampex/ephemeris, /sampex/wheel, /sampex/mta, /sampex/fss and /sampex/tam;
publishes /rtsf/odometry (nav_msgs/Odometry, frame gei, child sampex_body, covariances
from P) and /rtsf/state (sampex_att_msgs/RtsfState) per measurement epoch.  Everything is
the generic estimator node (:mod:`sampex_att_ros.nodes.estimator`) over
:data:`sampex_att_ros.core.rtsf.estimator.RTSF`.
"""

from __future__ import annotations

from collections.abc import Sequence

from .estimator import run_estimator

__all__ = ["main"]


def main(args: Sequence[str] | None = None) -> int:
    return run_estimator("rtsf", args)


if __name__ == "__main__":
    raise SystemExit(main())
