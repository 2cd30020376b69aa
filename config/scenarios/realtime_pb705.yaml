# The RTSF's real-time case (seed 002 section 4: "0.5 sec for real-time data", tau =
# 0.5 s) on a PB705-like sun acquisition, with a torquer calibration error (seed 002
# Figure 6: "rate errors of about 1 deg/hour appear in phase with MTA activity ... the
# MTA needs to be calibrated").
name: realtime_pb705
description: >-
  PB705-like sun acquisition then 1-RPO, 1992-07-04, telemetered every 0.5 s (real
  time), torquers miscalibrated.  1.5 hours.  SYNTHETIC orbit.
start: {year: 1992, doy: 186, sod: 3600.0}
duration_s: 5400.0
seed: 705
dt_s: 0.5
orbit:
  # launch-day dawn-dusk plane, as scenario sun_acquisition.
  synthetic: {raan_deg: 191.25, argp_deg: 90.0, mean_anomaly_deg: 0.0}
modes:
  - {start_s: 0.0, mode: sun_acquisition}
  - {start_s: 3600.0, mode: orr}               # ASSUMED: 1 h of acquisition (as sun_acquisition)
telemetry:
  playback_period_s: 0.5                       # real-time stream (seed 002 section 4)
  onboard_period_s: 0.5
sensors:
  # ASSUMED torquer calibration error: +5 / -3 / +4 % per rod, 1 deg misalignment.
  mta: {scale_factor_error: [0.05, -0.03, 0.04], misalignment_deg: [0.6, -0.5, 0.6]}
