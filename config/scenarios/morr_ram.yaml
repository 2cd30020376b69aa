# Modified ORR with ram avoidance (seed 000 section 1; Markley et al. 1995):
# implemented in 1994, ram constraint dropped late in 1996.
name: morr_ram
description: >-
  MORR with ram avoidance (boresight >= 90 deg from the velocity), a full day
  1995-05-01.  SYNTHETIC orbit.
start: {year: 1995, doy: 121, sod: 0.0}
duration_s: 86400.0
seed: 1995
orbit:
  # ASSUMED orientation (no historic TLE): RAAN 60 deg, beta ~23 deg.
  synthetic: {raan_deg: 60.0, argp_deg: 90.0, mean_anomaly_deg: 0.0}
modes:
  - {start_s: 0.0, mode: morr_ram}
# Sensors: the sim/sensors.py defaults (no sensors section).  FSS 0.5 deg and TAM
# 0.3 mG digitisation from seed 002 section 4; TAM bias (+2.0, -1.5, +1.0) mG,
# scale-factor errors (+0.8, -1.0, +0.6) %, misalignment 0.56 deg and 1 mG noise
# ASSUMED (TamParams), ~3 mG rms per axis effective error (seed 002 section 4).
