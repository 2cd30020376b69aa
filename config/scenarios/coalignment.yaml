# PB825-like: near co-alignment of the sun and magnetic field vectors on
# 1992-08-23 (seed 002 Table 1, section 6: sun-B angle below 5 deg; TRIAD pitch
# errors ~25 deg).
name: coalignment
description: >-
  Six hours of ORR on 1992-08-23 with a near noon-midnight orbit (beta ~ -11 deg):
  repeated sun-B co-alignment passes and coast periods.  SYNTHETIC orbit.
start: {year: 1992, doy: 236, sod: 0.0}
duration_s: 21600.0
seed: 825
orbit:
  # RAAN precessed from the launch dawn-dusk plane: 138.72 deg at 1992/236.
  synthetic: {raan_deg: 138.72, argp_deg: 90.0, mean_anomaly_deg: 0.0}
modes:
  - {start_s: 0.0, mode: orr}
