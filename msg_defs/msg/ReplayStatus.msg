# Player progress; the recorder and the ground correction stop or flush on FINISHED.
uint8 PLAYING = 0
uint8 FINISHED = 1
std_msgs/Header header          # stamp = bag time of the last message published
uint8 state                     # PLAYING or FINISHED
string[] topics                 # topics published, sorted
uint64[] counts                 # messages published so far on each topic, same order
