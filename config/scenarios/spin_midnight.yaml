# A multi-day span crossing midnight in full spin (Table A1 row "1996/239": full spin
# 1996/239 to 1997/310): the MDF of 1997/310 uses its own first quaternion for the PS
# sets before it (seed 000 section 3), while the ground correction introduces the
# previous day's last quaternion.  An AS-only gap at the start of 1997/310 puts the
# first AS set of that day after its first PS sets.
name: spin_midnight
description: >-
  Full spin from 1997/309 22:00 to 1997/310 02:00 with a 300 s AS-only gap just after
  midnight.  SYNTHETIC orbit.
start: {year: 1997, doy: 309, sod: 79200.0}
duration_s: 14400.0
seed: 309
orbit:
  # ASSUMED orientation: RAAN 80 deg.
  synthetic: {raan_deg: 80.0, argp_deg: 90.0, mean_anomaly_deg: 0.0}
modes:
  - {start_s: 0.0, mode: spin, params: {spin_rate_rps: 0.1053}}
faults:
  - {kind: as_gap, start_s: 7200.0, duration_s: 300.0}   # 00:00-00:05 of 1997/310 (ASSUMED)
