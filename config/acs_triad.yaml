# Parameters of the acs_triad node (onboard ACS: TRIAD + coast gating, seed 000 sections 2-4, 6).
# Same names and defaults as sampex_att_ros.core.acs.processor.AcsConfig; degrees only in *_deg.
# `sampex-att process --acs-params` reads this file too, as the node does: a `/**` section
# applies, this node's section wins; ROS-standard keys (use_sim_time, qos_overrides.*) and the
# last two keys (node-only) are skipped.
acs_triad:
  ros__parameters:
    coast_sunlit_deg: 5.0         # coast if sun-B < 5 deg or > 175 deg in sunlight
    coast_eclipse_deg: 40.0       # coast if sun-B < 40 deg or > 140 deg in eclipse (PS flag)
    gating_enabled: true          # false: solve TRIAD even near co-alignment (study only)
    as_threshold_deg: 1.0         # AS set when the inertial attitude changed by 1 deg
    spin_mode: auto               # auto | spin | nonspin  (AS rule: detect / every 6 s / 1 deg)
    spin_rate_threshold_rps: 0.035  # auto: enter spin mode above 0.035 rad/s (2 deg/s) between solutions
    spin_exit_fraction: 0.5       # auto: leave it below 0.5 x that (hysteresis); rates from solutions with
                                  #   sun-B < coast_sunlit_deg + 10 deg or > 180 - that are ignored
    spin_detect_max_gap_s: 30.0   # solutions further apart give no rate
    spin_interval_s: 6.0          # AS cadence in spin mode ("every 6 s, sometimes a bit less")
    fss_max_age_s: 6.0            # an older FSS sample is no sunline measurement
    ps_max_gap_s: 60.0            # longest PS-set spacing interpolated across
    sun_hold_max_s: 3600.0        # in eclipse (PS flag) the last measured body sunline is used this long
    sun_hold_sunlit_s: 0.0        # in sunlight without a measurement: 0 = coast (reason NO_SUN)
    max_time_jump_s: 30.0         # larger forward stamp steps need the stream's next stamp to confirm.
                                  #   Nominal cadences <= 6 s, <= ps_max_gap_s. Trade-off: a glitch of
                                  #   less than this is accepted (the samples of up to this long after it
                                  #   are dropped as out of order); the first sample after a real gap
                                  #   longer than this waits for the second (latency, no loss)
    max_wait_s: 0.0               # 0: TAM waits for FSS/PS data (node == batch); live graphs: e.g. 300 s
    use_sim_time: true            # the player publishes /clock
    qos_depth: 10000              # RELIABLE KEEP_LAST depth (above the player's window)
    consumer_name: acs_triad      # name in the player's flow control (wait_for)
