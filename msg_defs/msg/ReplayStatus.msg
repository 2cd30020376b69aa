# Player progress; the recorder and the estimators flush and stop on FINISHED or ABORTED.
uint8 PLAYING = 0               # waiting for its consumers, or publishing
uint8 FINISHED = 1
uint8 ABORTED = 2               # the player was stopped (SIGINT/SIGTERM) or failed before the end
uint8 PAUSED = 3                # publishing nothing until resumed (start_paused, ~/pause); bag time frozen
std_msgs/Header header          # stamp = bag time of the last message published
uint8 state                     # PLAYING, PAUSED, FINISHED or ABORTED
float64 rate                    # the player's rate (0 = as fast as flow control allows)
string[] topics                 # topics published, sorted
uint64[] counts                 # messages published so far on each topic, same order
