"""The Real-Time Sequential Filter of seed 002 (gyroless EKF with Markov rate corrections).

- :mod:`.config`: :class:`RtsfConfig`, every tunable number of the filter.
- :mod:`.model`: pure step functions (kinematics, Euler equation, transition
  matrix, process noise, FSS and TAM measurement models, the Kalman update).
- :mod:`.da`: the TAM-only deterministic algorithm of seed 002 section 7.
- :mod:`.filter`: :class:`RtsfFilter`, the estimator core (``predict``/``correct``/
  ``take``/``flush``/``counters``), and :data:`RTSF`, its spec.
- :mod:`.records`: :class:`RtsfStates`, the output record.
"""

from sampex_att_ros.core.rtsf.config import RtsfConfig
from sampex_att_ros.core.rtsf.filter import RtsfFilter
from sampex_att_ros.core.rtsf.records import RtsfStates

__all__ = ["RtsfConfig", "RtsfFilter", "RtsfStates"]
