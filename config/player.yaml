# Parameters of the player node (sampex_att_ros.nodes.player).
# Use: player --ros-args --params-file config/player.yaml -p bag:=PATH
# Every value here is the default; the bag has none and must be given.
player:
  ros__parameters:
    # bag: "path/to/bag"       # rosbag2 directory, or a .mcap/.db3 file (required)
    rate: 1.0                  # speed over bag time; 1.0 = real time, 0.0 = as fast as flow control allows
    start_offset_s: 0.0        # bag time skipped after the first message, s
    duration_s: 0.0            # bag time replayed, s (0.0 = to the end)
    topics: []                 # topics to replay (empty = all topics of the bag)
    exclude_topics: []         # topics not to replay
    qos_depth: 10000           # KEEP_LAST depth of the RELIABLE data publishers (> window)
    wait_for: []               # consumers (ReplayAck.consumer names) to wait for before starting; at rate 0
                               # every consumer that says hello is flow-controlled anyway
    window: 2000               # per topic and consumer: most messages published and not yet acknowledged
                               # (each flow-controlled consumer's qos_depth must exceed it)
    min_subscribers: 0         # also wait until every data publisher has this many subscriptions
    min_consumers: 1           # rate 0: wait until this many consumers said hello on /replay/ack (0: none)
    discovery_wait_s: 2.0      # rate 0, wait_for empty: wait this long for running consumers to be discovered
    startup_timeout_s: 30.0    # give up (exit 1, nothing published) when consumers are missing; 0 = never
    stall_timeout_s: 30.0      # give up (exit 1) when waiting and no acknowledged count grew this long; 0 = never
    consumer_timeout_s: 10.0   # a flow-controlled consumer silent this long has left: reported, and a
                               #   wait for it ends the replay (exit 1); 0 = never
    finish_timeout_s: 10.0     # after FINISHED, wait at most this long for consumers to report finished
    linger_s: 1.0              # after FINISHED with no consumer waited for, keep the latched status up this long
    publish_clock: true        # publish /clock (bag time)
    exit_on_finish: true       # exit with code 0 after FINISHED
