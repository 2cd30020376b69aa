# Parameters of the recorder node (sampex_att_ros.nodes.recorder).
# Use: recorder --ros-args --params-file config/recorder.yaml -p output:=NEW_BAG
# Every value here is the default; the output has none and must be given.
# Keyed /**/recorder: it applies to the node in any namespace (launch namespace:=, -r __ns:=).
/**/recorder:
  ros__parameters:
    # output: "path/to/new_bag"  # bag directory to create (an existing path is refused; required)
    storage: "mcap"            # mcap or sqlite3
    topics: []                 # topics to record (empty = every topic of the graph whose type is known)
    exclude_topics:            # never recorded unless listed in topics
      - /rosout
      - /parameter_events
      - /diagnostics
      - /replay/ack
      - /replay/status
      - /clock
    qos_depth: 10000           # KEEP_LAST depth of the RELIABLE subscriptions (> the player's window)
    consumer_name: "recorder"  # name in /replay/ack; list it in the player's wait_for
    ack_every: 256             # send an ack after this many messages (and every 50 ms)
    discovery_period_s: 0.2    # graph scan period for new topics, s
    ready_timeout_s: 5.0       # with topics given: say ready after this long even if a listed topic is missing
    counts_file: ""            # when closing, write published and recorded counts per topic here (empty: none)
    exit_on_finished: true     # end the node when the replay is FINISHED and complete (every producer's
                               #   outputs arrived) or ABORTED
    bag_time: "receipt"        # receipt: node clock at arrival (as rosbag2); header: the leading Header/Time stamp
    incomplete_timeout_s: 5.0  # after FINISHED with messages missing (the player's or a producer's): this long
                               #   without any -> log the shortfall, close, exit 1
