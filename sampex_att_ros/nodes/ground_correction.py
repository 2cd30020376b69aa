"""The ``ground_correction`` node: the Data Center's flagged attitude (seed 000 sections 3-7).

``ros2 run sampex_att_ros ground_correction --ros-args --params-file config/ground_correction.yaml``

Subscribes /sampex/as_set (or /acs/attitude with ``as_source: acs_attitude``),
/sampex/tam, /sampex/ephemeris and /sampex/rs_set; publishes /ground/attitude
(sampex_att_msgs/CorrectedAttitude) in time order.  Everything is the generic estimator
node (:mod:`sampex_att_ros.nodes.estimator`) over
:data:`sampex_att_ros.ground_correction.GROUND_CORRECTION`.
"""

from __future__ import annotations

from collections.abc import Sequence

from .estimator import run_estimator

__all__ = ["main"]


def main(args: Sequence[str] | None = None) -> int:
    return run_estimator("ground_correction", args)


if __name__ == "__main__":
    raise SystemExit(main())
