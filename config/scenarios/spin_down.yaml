# The spin-down of 1998/111 on the Table A1 row "1998/014" (seed 000 Appendix A):
# spin-down start 1998/111/54482, complete 1998/111/56588.  The mode segments are
# made from that row of config/spin_table_a1.yaml (sim/spin_schedule.py).  The whole
# UTC day is simulated: 15.1 h at full spin, so it is a spin-algorithm day
# (core.ground.spin_table.SpinTable.spin_day) whose non-spinning part after the
# spin-down is a "partial day" (+10, seed 000 section 7).
name: spin_down
description: >-
  Spin day 1998-04-21 with the spin-down of Table A1 (54482-56588 s), then MORR
  without ram avoidance; a partial spin day.  SYNTHETIC orbit.
start: {year: 1998, doy: 111, sod: 0.0}
duration_s: 86400.0
seed: 1998
orbit:
  # ASSUMED orientation: RAAN 120 deg.
  synthetic: {raan_deg: 120.0, argp_deg: 90.0, mean_anomaly_deg: 0.0}
spin_transition:
  table_a1_row: "1998/014"
  transition: spin_down
  non_spin_mode: morr_noram      # ram avoidance dropped late in 1996 (seed 000 section 1)
  spin_rate_rps: 0.1053
