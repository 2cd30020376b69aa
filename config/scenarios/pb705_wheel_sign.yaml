# Seed 002 Figure 5: PB705 "during the transition to 1-RPO mode ... The wheel speeds
# input to the RTSF, however, were deliberately given the wrong sign during this run".
# The same PB705-like sun acquisition as scenario sun_acquisition, with the wheel
# tachometer telemetry negated (sensors.wheel.sign = -1); the truth is unchanged.
name: pb705_wheel_sign
description: >-
  PB705-like sun acquisition then 1-RPO, 1992-07-04, wheel speed telemetered with
  the wrong sign (seed 002 Figure 5).  Two hours.  SYNTHETIC orbit.
start: {year: 1992, doy: 186, sod: 3600.0}
duration_s: 7200.0
seed: 705
orbit:
  # launch-day dawn-dusk plane: RAAN = sun RA + 90 deg (1992/186: 191.25 deg).
  synthetic: {raan_deg: 191.25, argp_deg: 90.0, mean_anomaly_deg: 0.0}
modes:
  - {start_s: 0.0, mode: sun_acquisition}     # default initial state: PB705-like rates
  - {start_s: 3600.0, mode: orr}               # ASSUMED: 1 h of acquisition
sensors:
  wheel: {sign: -1.0}
