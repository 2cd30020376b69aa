"""The Real-Time Sequential Filter of seed 002 (gyroless EKF with Markov rate corrections).

- :mod:`.config`: :class:`~.config.RtsfConfig`, every tunable number of the filter.
- :mod:`.model`: the textbook forms (Omega, F, the calibration matrix) the attitude kit's
  compiled step functions (:mod:`sampex_att_ros.core.kit.ekf`) are tested against.
- :mod:`.da`: the TAM-only deterministic algorithm of seed 002 section 7.
- :mod:`.filter`: :class:`~.filter.RtsfFilter`, the estimator core (``predict``/``correct``/
  ``take``/``flush``/``counters``), and :data:`~.filter.RTSF`, its spec.
- :mod:`.records`: :class:`~.records.RtsfStates`, the output record.
"""
