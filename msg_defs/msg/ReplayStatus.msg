# Player progress; the recorder and the estimators flush and stop on FINISHED or ABORTED.
uint8 PLAYING = 0
uint8 FINISHED = 1
uint8 ABORTED = 2               # the player was stopped (SIGINT/SIGTERM) or failed before the end
std_msgs/Header header          # stamp = bag time of the last message published
uint8 state                     # PLAYING, FINISHED or ABORTED
float64 rate                    # the player's rate (0 = as fast as flow control allows)
string[] topics                 # topics published, sorted
uint64[] counts                 # messages published so far on each topic, same order
