# The spin-up of 1996/239 (seed 000 Appendix A, Table A1): spin-up start
# 1996/239/32343, full spin reached 1996/239/34569.  The span starts at
# 1996/239/28800 (8 h), so the offsets are 3543 s and 5769 s.
name: spin_up
description: >-
  MORR with ram avoidance, spin-up from 1996/239/32343 to full 1 rpm spin at
  1996/239/34569 (Appendix A), then spin; six hours.  SYNTHETIC orbit.
start: {year: 1996, doy: 239, sod: 28800.0}
duration_s: 21600.0
seed: 239
orbit:
  # ASSUMED orientation: RAAN 150 deg (beta ~ -4 deg, near noon-midnight).
  synthetic: {raan_deg: 150.0, argp_deg: 90.0, mean_anomaly_deg: 0.0}
modes:
  - {start_s: 0.0, mode: morr_ram}
  # ramp_s = 34569 - 32343 = 2226 s (Appendix A)
  - {start_s: 3543.0, mode: spin_up, params: {ramp_s: 2226.0, spin_rate_rps: 0.1053}}
  - {start_s: 5769.0, mode: spin, params: {spin_rate_rps: 0.1053}}
# Sensors: the sim/sensors.py defaults (no sensors section).  FSS 0.5 deg and TAM
# 0.3 mG digitisation from seed 002 section 4; TAM bias (+2.0, -1.5, +1.0) mG,
# scale-factor errors (+0.8, -1.0, +0.6) %, misalignment 0.56 deg and 1 mG noise
# ASSUMED (TamParams), ~3 mG rms per axis effective error (seed 002 section 4).
