"""The ``acs_triad`` node: the onboard ACS (TRIAD + coast gating), the registry's ``acs_triad``.

``ros2 run sampex_att_ros acs_triad --ros-args --params-file config/acs_triad.yaml``

Subscribes /sampex/fss, /sampex/tam and /sampex/ephemeris; publishes /acs/attitude
(AS sets) and /acs/status (per TAM sample).  Everything is the generic estimator node
(:mod:`sampex_att_ros.nodes.estimator`) over
:data:`sampex_att_ros.core.acs.estimator.ACS_TRIAD`.
"""

from __future__ import annotations

from collections.abc import Sequence

from .estimator import run_estimator

__all__ = ["main"]


def main(args: Sequence[str] | None = None) -> int:
    return run_estimator("acs_triad", args)


if __name__ == "__main__":
    raise SystemExit(main())
