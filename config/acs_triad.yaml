# Parameters of the acs_triad node: the onboard ACS: TRIAD from the FSS sunline and the TAM field
# against the modelled sun and field, coast gating and AS-set emission (seed 000 sections 2-4).
# Generated from sampex_att_ros.core.acs.config.AcsConfig and
# sampex_att_ros.params.node_configs.EstimatorNodeConfig (node-only) by tools/write_params_files.py
# (every parameter is declared once, there).  Degrees only in *_deg, else SI.
# `sampex-att process --params FILE` reads this file too, as the node does: a `/**` section
# applies, this node's section wins; ROS-standard and node-only keys are skipped.
# Keyed /**/acs_triad: it applies to the node in any namespace (launch namespace:=, -r __ns:=).
/**/acs_triad:
  ros__parameters:
    coast_sunlit_deg: 5.0           # coast if the modelled sun-B angle is below this or above 180
                                    #   minus it, in sunlight (seed 000 section 4) [deg]; a finite
                                    #   number >= 0 and <= 90
    coast_eclipse_deg: 40.0         # the same gate in eclipse, by the PS sets' eclipse flag (seed
                                    #   000 section 4) [deg]; a finite number >= 0 and <= 90
    gating_enabled: true            # false: solve TRIAD even near co-alignment (for study)
    as_threshold_deg: 1.0           # issue an AS set when the inertial attitude changed this much
                                    #   (seed 000 section 3) [deg]; a finite number > 0 and <= 180
    spin_mode: auto                 # AS rule: auto (spin mode detected from the rate), spin (every
                                    #   spin_interval_s), nonspin (1 deg change); one of auto, spin,
                                    #   nonspin
    spin_rate_threshold_rps: 0.035  # auto spin detection: enter spin mode when the rotation rate
                                    #   between successive solutions is above this (1 rpm = 0.105
                                    #   rad/s; one turn per orbit ~ 0.001 rad/s) [rad/s]; a finite
                                    #   number > 0
    spin_exit_fraction: 0.5         # auto spin detection, hysteresis: leave spin mode when the rate
                                    #   falls below this fraction of spin_rate_threshold_rps; a finite
                                    #   number > 0 and <= 1
    spin_detect_max_gap_s: 30.0     # successive solutions further apart give no rate [s]; a finite
                                    #   number > 0
    spin_interval_s: 6.0            # AS cadence in spin mode (seed 000 section 6) [s]; a finite
                                    #   number > 0
    fss_max_age_s: 6.0              # an FSS sample older than this at a TAM time is no measurement
                                    #   [s]; a finite number > 0
    ps_max_gap_s: 60.0              # longest PS-set spacing interpolated across [s]; a finite
                                    #   number > 0
    sun_hold_max_s: 3600.0          # in eclipse (PS flag) the last measured body sunline is used at
                                    #   most this long (seed 000 sections 2 and 4) [s]; a finite
                                    #   number > 0
    sun_hold_sunlit_s: 0.0          # in sunlight without a sun measurement the last one is used at
                                    #   most this long (0: coast, reason NO_SUN) [s]; a finite number
                                    #   >= 0
    max_time_jump_s: 30.0           # a stamp more than this ahead of its stream is dropped unless
                                    #   the next one confirms it [s]; a finite number > 0
    max_wait_s: 0.0                 # live graphs: a TAM sample waits for FSS/PS data at most until
                                    #   the TAM stream is this far past it (stamp time; 0 = wait for
                                    #   the data or the end of the replay, the batch rule; else >=
                                    #   ps_max_gap_s) [s]; a finite number >= 0
    # node-only (nodes/estimator.py)
    use_sim_time: true              # the player publishes /clock
    executor: single_threaded       # rclpy executor spinning the node: 'events'
                                    #   (rclpy.experimental.EventsExecutor) or 'single_threaded'
                                    #   (SingleThreadedExecutor); each node's default is the one that
                                    #   costs it less CPU per message (an estimator node's:
                                    #   single_threaded); one of events, single_threaded
    qos_depth: 10000                # KEEP_LAST depth of the RELIABLE subscriptions and publishers;
                                    #   an integer >= 1
    consumer_name: acs_triad        # name in the player's flow control (ReplayAck.consumer); the
                                    #   node's name unless given
    batch_size: 64                  # feed the estimator once this many messages have arrived; an
                                    #   integer >= 1
    batch_period_s: 0.02            # or once the oldest unfed message has waited this long (wall
                                    #   clock) [s]; a finite number > 0
    ready_timeout_s: 5.0            # before saying hello to the player, wait at most this long for
                                    #   a subscriber on every output [s]; a finite number >= 0
    exit_on_finished: false         # end the node (exit 0) once the replay is FINISHED or ABORTED
                                    #   and the output flushed (true in the launch file and in sampex-
                                    #   att replay)
