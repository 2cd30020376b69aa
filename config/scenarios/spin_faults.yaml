# A 1 rpm spin day with the faults of seed 000 sections 3 and 6 that the spin-mode
# ground correction must handle (full spin from 1996/239 to 1997/310, Table A1).
name: spin_faults
description: >-
  Full spin 1997-04-10 at 0.1047 rad/s (not the MDF generator's 0.1053): bad AS
  quaternions, AS sets sometimes 5 s apart, an AS-only gap at the day start (the
  first AS set after the first PS sets), a 1500 s AS-only gap with PS and RS sets
  present (flag 103) and a 300 s one (flag 101).  Twelve hours.  SYNTHETIC orbit.
start: {year: 1997, doy: 100, sod: 0.0}
duration_s: 43200.0
seed: 1100
orbit:
  # ASSUMED orientation: RAAN 50 deg (beta ~30 deg), as scenario spin.
  synthetic: {raan_deg: 50.0, argp_deg: 90.0, mean_anomaly_deg: 0.0}
modes:
  # ASSUMED true rate: exactly 1 rpm (2 pi / 60 s = 0.1047 rad/s), 0.6 % slower than
  # the 0.1053 rad/s the MDF generator assumed (seed 000 section 6), so the tuned-rate
  # gap fill has a rate to correct.
  - {start_s: 0.0, mode: spin, params: {spin_rate_rps: 0.1047}}
telemetry:
  spin_as_early_probability: 0.02   # ASSUMED: "sometimes a bit less" than 6 s (section 6)
faults:
  # ASSUMED times and lengths.
  - {kind: as_gap, start_s: 0.0, duration_s: 240.0}       # first AS set of the day after 240 s
  - {kind: as_gap, start_s: 7200.0, duration_s: 1500.0}   # > 1100 s, PS and RS present: flag 103
  - {kind: as_gap, start_s: 18000.0, duration_s: 300.0}   # 6 s < gap <= 1100 s: flag 101
  # isolated sunline jumps well off +Y (section 3), ASSUMED 30 deg
  - {kind: bad_quaternions, count: 6, off_axis_deg: 30.0}
# Sensors: the sim/sensors.py defaults (no sensors section): FSS 0.5 deg and TAM
# 0.3 mG digitisation from seed 002 section 4; the TAM calibration errors ASSUMED.
