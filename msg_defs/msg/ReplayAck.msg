# Flow-control acknowledgement of a replay consumer (see sampex_att_ros.nodes.player).
# Counts are cumulative, so a lost ack is repaired by the next one.
std_msgs/Header header          # stamp = wall time of sending
string consumer                 # consumer name, as listed in the player's wait_for parameter
string[] topics                 # player topics this consumer subscribes to, sorted
uint64[] counts                 # messages received so far on each topic, same order
bool finished                   # true once the consumer has seen ReplayStatus FINISHED and is done
uint32 depth                    # KEEP_LAST depth of the consumer's subscriptions, messages (0 = not told);
                                # the player refuses to start when depth <= its window
string[] published_topics       # topics this consumer publishes (an estimator's outputs), sorted
uint64[] published_counts       # messages published so far on each, same order; in the finished
                                # ack the totals, which the recorder waits for
