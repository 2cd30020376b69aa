# Parameters of the recorder node (sampex_att_ros.nodes.recorder): writes topics of the graph
# to a new bag.
# Generated from sampex_att_ros.params.node_configs.RecorderConfig by tools/write_params_files.py
# (every parameter is declared once, there).
# Use: ros2 run sampex_att_ros recorder --ros-args --params-file config/recorder.yaml -p output:=NEW_BAG
# Every value is the default; the output has none and must be given.
# Keyed /**/recorder: it applies to the node in any namespace (launch namespace:=, -r __ns:=).
/**/recorder:
  ros__parameters:
    executor: events                # rclpy executor spinning the node: 'events'
                                    #   (rclpy.experimental.EventsExecutor) or 'single_threaded'
                                    #   (SingleThreadedExecutor); each node's default is the one that
                                    #   costs it less CPU per message (an estimator node's:
                                    #   single_threaded); one of events, single_threaded
    # output: VALUE                 # (required) bag to create (a new path; an existing one is
                                    #   refused)
    storage: mcap                   # storage of the bag; one of mcap, sqlite3
    topics: []                      # topics to record (empty = every known-type topic of the graph)
    exclude_topics: [/rosout, /parameter_events, /diagnostics, /replay/ack, /replay/status, /clock]
                                    # topics never recorded unless listed in topics
    qos_depth: 10000                # KEEP_LAST depth of the RELIABLE subscriptions (must exceed the
                                    #   player's window); an integer >= 1
    consumer_name: recorder         # name in /replay/ack (the player's wait_for lists it)
    ack_every: 256                  # send an ack after this many messages (and every 50 ms); an
                                    #   integer >= 1
    discovery_period_s: 0.2         # period of the graph scan for new topics [s]; a finite number
                                    #   >= 0.01
    ready_timeout_s: 5.0            # with topics given: say hello after this long even if some
                                    #   listed topic has not appeared [s]; a finite number >= 0
    counts_file: ""                 # when closing, write published and recorded counts per topic to
                                    #   this YAML file (empty: none)
    exit_on_finished: true          # end the node (exit 0) when the replay is FINISHED and complete
                                    #   (every producer's outputs arrived) or ABORTED
    bag_time: receipt               # bag time of a message: 'receipt' (node clock at arrival, as
                                    #   rosbag2) or 'header' (its header stamp where it has one); per-
                                    #   topic order is kept either way; one of receipt, header
    incomplete_timeout_s: 5.0       # after FINISHED with messages still missing, give up after this
                                    #   long with no message: log each topic's shortfall, close the
                                    #   bag, exit 1 [s]; a finite number > 0
