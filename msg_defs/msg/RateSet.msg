# RS set: payload count rates accumulated for 6 s from the stamp (seed 000 section 3).
std_msgs/Header header          # stamp = RS time as read off the spacecraft clock (drift and jitter included)
uint32 sequence                 # RS set index within the day
float32[] counts                # counts accumulated in 6 s, one per rate channel
# The MDF generator's RS-set attitude on spin days (seed 000 sections 3 and 6), at the
# accumulation midpoint (stamp + 3 s): interpolated between the AS quaternions on either
# side when they are <= 6 s apart, else (coast) rotated at 0.1053 rad/s about body +Y from
# the last quaternion.  NaN on non-spin days and before the first quaternion of the day.
geometry_msgs/Quaternion mdf_orientation  # sampex_body in gei (x, y, z, w)
float64 mdf_pitch               # rad
float64 mdf_zenith              # rad
float64 mdf_azimuth             # rad, [0, 2 pi)
bool mdf_coast                  # true when the coast rule (0.1053 rad/s about +Y) was used
