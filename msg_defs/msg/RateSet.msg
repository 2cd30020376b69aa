# RS set: payload count rates accumulated for 6 s from the stamp (seed 000 section 3).
std_msgs/Header header          # stamp = RS time as read off the spacecraft clock (drift and jitter included)
uint32 sequence                 # RS set index within the day
float32[] counts                # counts accumulated in 6 s, one per rate channel
